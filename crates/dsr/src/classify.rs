//! Cell classification for an isovalue: the paper's pre-processing step
//! (Jones 1997, section 3, equation (1), and section 4).
//!
//! Each cell (the cube between eight neighbouring samples) gets an 8-bit
//! corner flag `b8..b1` with bit `i` set where the value of corner `i` is
//! **greater than** `tau`. A cell is
//! * *transverse* when its flag is neither 0 nor 255 (it may contain surface),
//! * *interior* when its flag is 255 (it is wholly inside: trilinear
//!   interpolation is a convex combination of the corners, so every point of
//!   the cell is above `tau`; this is what makes the fast shadow test exact),
//! * *exterior* otherwise.
//!
//! **NaN means no data.** A NaN corner's bit is clear (NaN is not above
//! `tau`), and a cell with a NaN corner is *no-data*: it holds no surface and
//! is not interior, so primary and shadow rays pass through it, and a ray
//! leaving it knows nothing of the side it is on. The no-data cells are a
//! third bit set, built only when the grid has NaN ([`Grid::nan_count`]);
//! they are also marked in the transverse set, so that a walk's runs of
//! plain cells stop at them at no cost, and [`CellClasses::is_transverse`]
//! leaves them out.
//!
//! Only two bits per cell are kept, in two packed bit sets, so a 512³ volume
//! costs 32 MiB of classification. Cells are indexed like samples, x fastest:
//! `cell_index = i + cx * (j + cy * k)` with `[cx, cy, cz] = dims - 1`.

use crate::math::DVec3;
use crate::volume::{sample::cell_corners, with_samples, Grid, Sample, Samples};
use rayon::prelude::*;

/// The bits of one z slab of cells, one per cell, x fastest: transverse,
/// interior, and (only for a grid with NaN) no-data.
type SlabBits = (Vec<u64>, Vec<u64>, Option<Vec<u64>>);

/// The paper's corner flag of cell `c`: bit `x | y<<1 | z<<2` is set where that
/// corner's value is greater than `iso` (never for a NaN corner).
pub fn corner_flag(grid: &Grid, c: [usize; 3], iso: f64) -> u8 {
    cell_corners(grid, c).iter().enumerate().fold(0u8, |f, (bit, &v)| if v > iso { f | (1 << bit) } else { f })
}

/// Whether a corner of cell `c` is NaN (a no-data cell; see the [module docs](self)).
pub fn has_nan_corner(grid: &Grid, c: [usize; 3]) -> bool {
    cell_corners(grid, c).iter().any(|v| v.is_nan())
}

/// Transverse and interior bit sets of every cell, for one (grid, iso) pair.
#[derive(Clone, Debug)]
pub struct CellClasses {
    cell_dims: [usize; 3],
    /// Transverse cells and no-data cells: every cell a run of plain cells stops at.
    transverse: Vec<u64>,
    interior: Vec<u64>,
    /// Cells with a NaN corner; `None` when the grid has no NaN.
    no_data: Option<Vec<u64>>,
    iso: f64,
    /// The bit sets' bytes, counted against the memory budget (only when
    /// built by [`CellClasses::try_new`]).
    _charge: Option<crate::limits::Charge>,
}

impl CellClasses {
    /// Classifies every cell of `grid` against `iso` (in parallel; the result
    /// does not depend on the thread count).
    ///
    /// Bit-parallel: each row of samples becomes a bit string of "above
    /// iso"; the four sample rows around a row of cells are combined with
    /// AND (all above) and OR (any above), and each with itself shifted by
    /// one sample, so 64 cells are classified in a handful of word
    /// operations. Slabs of cells (one per z) are done in parallel and
    /// stitched together.
    pub fn new(grid: &Grid, iso: f64) -> Self {
        Self::build(grid, iso, None)
    }

    /// [`CellClasses::new`], checked first against the memory budget (see
    /// [`crate::limits`]): the sample bits and both copies of the cell bits
    /// at the peak, and the held bit sets counted while the classes live.
    ///
    /// # Errors
    /// [`crate::Error::TooLarge`] if they do not fit in what is left.
    pub fn try_new(grid: &Grid, iso: f64) -> crate::Result<Self> {
        let sets = if grid.nan_count() > 0 { 3 } else { 2 };
        let [nx, ny, nz] = grid.dims();
        let cell_bytes = grid.cell_dims().iter().product::<usize>().div_ceil(64) * 8 * sets;
        let sample_bytes = nx.div_ceil(64) * ny * nz * 8 * (sets - 1);
        let [cx, cy, cz] = grid.cell_dims();
        let what = format!("the cell classes of a {cx}x{cy}x{cz}-cell grid");
        crate::limits::check_allocation((sample_bytes + 2 * cell_bytes) as u128, &what)?;
        Ok(Self::build(grid, iso, Some(crate::limits::Charge::new(cell_bytes))))
    }

    fn build(grid: &Grid, iso: f64, charge: Option<crate::limits::Charge>) -> Self {
        let cell_dims = grid.cell_dims();
        let [cx, cy, cz] = cell_dims;
        let n_cells: usize = cell_dims.iter().product();
        let n_words = n_cells.div_ceil(64);
        let [nx, ny, _] = grid.dims();
        let row_words = nx.div_ceil(64);
        // "above iso" bits of every sample row (j, k), at row_words * (j + ny * k),
        // compared in the samples' type against the greatest value at most
        // iso (the same verdict as comparing in f64, see `Sample::at_most`)
        let bits = with_samples!(grid.samples(), d => above_bits(d, nx, row_words, iso));
        // "is NaN" bits of every sample row, only when there is NaN (only
        // f32 samples can be NaN)
        let nan_bits = match grid.samples() {
            Samples::F32(d) if grid.nan_count() > 0 => Some(row_bits(d.as_slice(), nx, row_words, f32::is_nan)),
            _ => None,
        };
        fn row_of(bits: &[u64], row_words: usize, ny: usize, j: usize, k: usize) -> &[u64] {
            &bits[row_words * (j + ny * k)..][..row_words]
        }
        let row = |bits, j, k| row_of(bits, row_words, ny, j, k);
        let slab_bits = cx * cy;
        let slab_words = slab_bits.div_ceil(64);
        let slabs: Vec<SlabBits> = (0..cz)
            .into_par_iter()
            .map(|k| {
                let mut t = vec![0u64; slab_words];
                let mut i = vec![0u64; slab_words];
                let mut n = nan_bits.as_ref().map(|_| vec![0u64; slab_words]);
                let (mut all, mut any) = (vec![0u64; row_words], vec![0u64; row_words]);
                let (mut row_t, mut row_i) = (vec![0u64; row_words], vec![0u64; row_words]);
                let mut row_n = vec![0u64; if n.is_some() { row_words } else { 0 }];
                for j in 0..cy {
                    let (a, b, c, d) =
                        (row(&bits, j, k), row(&bits, j + 1, k), row(&bits, j, k + 1), row(&bits, j + 1, k + 1));
                    for w in 0..row_words {
                        all[w] = a[w] & b[w] & c[w] & d[w];
                        any[w] = a[w] | b[w] | c[w] | d[w];
                    }
                    // cell x uses samples x and x + 1
                    for w in 0..row_words {
                        let carry = |v: &[u64]| if w + 1 < row_words { v[w + 1] << 63 } else { 0 };
                        let interior = all[w] & ((all[w] >> 1) | carry(&all));
                        let touched = any[w] | (any[w] >> 1) | carry(&any);
                        row_i[w] = interior;
                        row_t[w] = touched & !interior;
                    }
                    if let (Some(nan), Some(n)) = (&nan_bits, &mut n) {
                        // a cell with a NaN corner: never interior (NaN is not
                        // above iso), marked in the transverse set and in its own
                        let (a, b, c, d) =
                            (row(nan, j, k), row(nan, j + 1, k), row(nan, j, k + 1), row(nan, j + 1, k + 1));
                        for w in 0..row_words {
                            any[w] = a[w] | b[w] | c[w] | d[w];
                        }
                        for w in 0..row_words {
                            let carry = if w + 1 < row_words { any[w + 1] << 63 } else { 0 };
                            row_n[w] = any[w] | (any[w] >> 1) | carry;
                            row_t[w] |= row_n[w];
                        }
                        or_bits(n, cx * j, &row_n, cx);
                    }
                    or_bits(&mut t, cx * j, &row_t, cx);
                    or_bits(&mut i, cx * j, &row_i, cx);
                }
                (t, i, n)
            })
            .collect();
        let mut transverse = vec![0u64; n_words];
        let mut interior = vec![0u64; n_words];
        let mut no_data = nan_bits.as_ref().map(|_| vec![0u64; n_words]);
        for (k, (t, i, n)) in slabs.iter().enumerate() {
            or_bits(&mut transverse, slab_bits * k, t, slab_bits);
            or_bits(&mut interior, slab_bits * k, i, slab_bits);
            if let (Some(all), Some(n)) = (&mut no_data, n) {
                or_bits(all, slab_bits * k, n, slab_bits);
            }
        }
        Self { cell_dims, transverse, interior, no_data, iso, _charge: charge }
    }

    /// The isovalue these classes were computed for.
    pub fn iso(&self) -> f64 {
        self.iso
    }

    /// Cells per axis.
    pub fn cell_dims(&self) -> [usize; 3] {
        self.cell_dims
    }

    /// Linear index of cell `c`.
    #[inline(always)]
    pub fn cell_index(&self, c: [usize; 3]) -> usize {
        c[0] + self.cell_dims[0] * (c[1] + self.cell_dims[1] * c[2])
    }

    /// Whether the cell with linear index `idx` is transverse (the paper's
    /// bit test); a no-data cell is not.
    #[inline(always)]
    pub fn is_transverse(&self, idx: usize) -> bool {
        self.is_transverse_or_no_data(idx) && !self.is_no_data(idx)
    }

    /// Whether the cell with linear index `idx` is transverse or no-data: one
    /// bit test, the walk's; [`CellClasses::is_no_data`] then tells them apart.
    #[inline(always)]
    pub fn is_transverse_or_no_data(&self, idx: usize) -> bool {
        (self.transverse[idx >> 6] >> (idx & 63)) & 1 != 0
    }

    /// Whether the cell with linear index `idx` has a NaN corner (always
    /// `false`, with no bit test, when the grid has no NaN).
    #[inline(always)]
    pub fn is_no_data(&self, idx: usize) -> bool {
        match &self.no_data {
            Some(n) => (n[idx >> 6] >> (idx & 63)) & 1 != 0,
            None => false,
        }
    }

    /// Whether the grid these classes were built from has NaN (so that some
    /// cells may be no-data).
    #[inline(always)]
    pub fn has_no_data(&self) -> bool {
        self.no_data.is_some()
    }

    /// Whether the cell with linear index `idx` is wholly interior (flag 255).
    #[inline(always)]
    pub fn is_interior(&self, idx: usize) -> bool {
        (self.interior[idx >> 6] >> (idx & 63)) & 1 != 0
    }

    /// Whether cell `c` (in range) is neither transverse nor no-data, and is
    /// interior exactly when `interior`: a cell a surface search crosses without a test when
    /// the ray is already on that side of the surface.
    #[inline(always)]
    pub fn is_plain(&self, c: [i64; 3], interior: bool) -> bool {
        let idx = self.cell_index(c.map(|x| x as usize));
        let (w, b) = (idx >> 6, idx & 63);
        (self.transverse[w] >> b) & 1 == 0 && ((self.interior[w] >> b) & 1 != 0) == interior
    }

    /// The `x` of every transverse cell `(x, y, z)` in the row `(y, z)`, ascending.
    pub fn transverse_in_row(&self, y: usize, z: usize) -> impl Iterator<Item = usize> + '_ {
        self.row_cells(y, z, true)
    }

    /// The `x` of every transverse or no-data cell `(x, y, z)` in the row
    /// `(y, z)`, ascending.
    pub fn transverse_or_no_data_in_row(&self, y: usize, z: usize) -> impl Iterator<Item = usize> + '_ {
        self.row_cells(y, z, false)
    }

    /// The `x` of every interior cell `(x, y, z)` in the row `(y, z)`, ascending.
    pub fn interior_in_row(&self, y: usize, z: usize) -> impl Iterator<Item = usize> + '_ {
        self.row_bits(&self.interior, None, y, z)
    }

    fn row_cells(&self, y: usize, z: usize, transverse_only: bool) -> impl Iterator<Item = usize> + '_ {
        let no_data = self.no_data.as_deref().filter(|_| transverse_only);
        self.row_bits(&self.transverse, no_data, y, z)
    }

    /// The `x` of every cell of row `(y, z)` set in `set` and not in `minus`.
    fn row_bits<'a>(
        &'a self,
        set: &'a [u64],
        minus: Option<&'a [u64]>,
        y: usize,
        z: usize,
    ) -> impl Iterator<Item = usize> + 'a {
        let start = self.cell_index([0, y, z]);
        let end = start + self.cell_dims[0];
        (start / 64..end.div_ceil(64)).flat_map(move |w| {
            let base = w * 64;
            // the bits of this word inside [start, end)
            let lo = start.saturating_sub(base).min(64);
            let hi = (end - base).min(64);
            let mask = (u64::MAX >> (64 - (hi - lo))) << lo;
            let mut bits = set[w] & !minus.map_or(0, |n| n[w]) & mask;
            std::iter::from_fn(move || {
                (bits != 0).then(|| {
                    let b = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    base + b - start
                })
            })
        })
    }

    /// Numbers of transverse and interior cells (no-data cells are neither).
    pub fn counts(&self) -> (u64, u64) {
        (pop(&self.transverse) - self.no_data_count(), pop(&self.interior))
    }

    /// Whether any cell is transverse (stops at the first word with one).
    pub fn has_transverse(&self) -> bool {
        match &self.no_data {
            None => self.transverse.iter().any(|&w| w != 0),
            Some(n) => self.transverse.iter().zip(n).any(|(&t, &n)| t & !n != 0),
        }
    }

    /// Number of no-data cells (with a NaN corner).
    pub fn no_data_count(&self) -> u64 {
        self.no_data.as_deref().map_or(0, pop)
    }

    /// Bytes used by the bit sets.
    pub fn memory_bytes(&self) -> usize {
        (self.transverse.len() + self.interior.len() + self.no_data.as_ref().map_or(0, Vec::len)) * 8
    }
}

/// The "above `iso`" bits of every sample row of `data` ([`row_bits`]),
/// compared in the samples' own type against [`Sample::at_most`] (the
/// verdict of comparing in f64).
fn above_bits<S: Sample>(data: &[S], nx: usize, row_words: usize, iso: f64) -> Vec<u64> {
    match S::at_most(iso) {
        Some(t) => row_bits(data, nx, row_words, |v| v > t),
        None => row_bits(data, nx, row_words, |_| true),
    }
}

/// The bits of `test` over every sample row of `data` (rows of `nx`
/// samples, `row_words` words each), in parallel over tasks of many rows.
fn row_bits<S: Sample>(data: &[S], nx: usize, row_words: usize, test: impl Fn(S) -> bool + Sync) -> Vec<u64> {
    let rows = data.len() / nx;
    let rows_per_task = rows.div_ceil(8 * rayon::current_num_threads()).clamp(1, 4096);
    let mut bits = vec![0u64; row_words * rows];
    bits.par_chunks_mut(row_words * rows_per_task).zip(data.par_chunks(nx * rows_per_task)).for_each(|(out, rows)| {
        for (out, row) in out.chunks_mut(row_words).zip(rows.chunks(nx)) {
            for (w, chunk) in out.iter_mut().zip(row.chunks(64)) {
                *w = pack_bits(chunk, &test);
            }
        }
    });
    bits
}

/// The bit string (least significant bit first) of `test` over up to 64
/// samples: bytes of 0 or 1 first (a fixed-length loop over a full chunk,
/// which vectorises), then eight at a time packed with one multiply (bit
/// `i` of the top byte of `bytes * 0x0102040810204080` is byte `i`, with
/// no carries).
#[inline(always)]
fn pack_bits<S: Copy>(chunk: &[S], test: impl Fn(S) -> bool) -> u64 {
    debug_assert!(chunk.len() <= 64);
    let mut b = [0u8; 64];
    if let Ok(full) = <&[S; 64]>::try_from(chunk) {
        for (o, &v) in b.iter_mut().zip(full) {
            *o = test(v) as u8;
        }
    } else {
        for (o, &v) in b.iter_mut().zip(chunk) {
            *o = test(v) as u8;
        }
    }
    let mut w = 0u64;
    for (k, eight) in b.chunks_exact(8).enumerate() {
        let bytes =
            u64::from_le_bytes([eight[0], eight[1], eight[2], eight[3], eight[4], eight[5], eight[6], eight[7]]);
        w |= (bytes.wrapping_mul(0x0102_0408_1020_4080) >> 56) << (8 * k);
    }
    w
}

fn pop(v: &[u64]) -> u64 {
    v.iter().map(|w| w.count_ones() as u64).sum()
}

/// ORs the first `n` bits of the bit string `src` (least significant bit
/// first) into `dst` from bit `offset` on.
fn or_bits(dst: &mut [u64], offset: usize, src: &[u64], n: usize) {
    let (w0, shift) = (offset / 64, offset % 64);
    for (k, &word) in src.iter().enumerate() {
        let valid = n.saturating_sub(k * 64).min(64);
        if valid == 0 {
            break;
        }
        let word = if valid < 64 { word & ((1u64 << valid) - 1) } else { word };
        dst[w0 + k] |= word << shift;
        if shift != 0 {
            let spill = word >> (64 - shift);
            if spill != 0 {
                dst[w0 + k + 1] |= spill;
            }
        }
    }
}

/// Edge length, in cells, of the min/max blocks used for empty-space skipping.
pub const BLOCK_CELLS: usize = 8;

/// Smallest and largest sample over each block of `BLOCK_CELLS`³ cells (the
/// samples at the corners of all its cells), for empty-space skipping as in
/// Parker et al. 1998 and Open VKL's macrocells.
///
/// This does **not** depend on the isovalue: a block is empty for `iso` when
/// its max is at most `iso` (every cell exterior) and full when its min is
/// above `iso` (every cell interior), so changing the isovalue, or rendering
/// several isovalues of one volume, never rebuilds it. 8 bytes per block:
/// 1/64 byte per cell.
///
/// With NaN: the max is the largest finite sample (`-inf` for a block of
/// NaN only), so a block whose finite samples are at most `iso` is empty
/// (its cells are exterior or no-data); the min of a block holding a NaN is
/// NaN, so it is never full (no comparison with NaN is true).
#[derive(Clone, Debug)]
pub struct MinMaxBlocks {
    block_dims: [usize; 3],
    minmax: Vec<[f32; 2]>,
}

impl MinMaxBlocks {
    /// Computes the block ranges of `grid`, in parallel over rows of
    /// blocks (fixed y and z): the samples of a row of blocks are reduced
    /// first across their rows, element by element over x (contiguous, so
    /// it vectorises), then over each block's nine x positions.
    pub fn new(grid: &Grid) -> Self {
        with_samples!(grid.samples(), d => Self::build(grid, d))
    }

    /// [`MinMaxBlocks::new`] over `grid`'s samples `data`, in their stored type.
    fn build<S: Sample>(grid: &Grid, data: &[S]) -> Self {
        let cells = grid.cell_dims();
        let block_dims = cells.map(|c| c.div_ceil(BLOCK_CELLS).max(1));
        let [bx, by, bz] = block_dims;
        let dims = grid.dims();
        let nx = dims[0];
        let mut minmax = vec![[0f32; 2]; bx * by * bz];
        minmax.par_chunks_mut(bx).enumerate().for_each_init(
            || (vec![0f32; nx], vec![0f32; nx]),
            |(row_min, row_max), (r, out)| {
                let (b1, b2) = (r % by, r / by);
                let (j0, k0) = (b1 * BLOCK_CELLS, b2 * BLOCK_CELLS);
                let (j1, k1) = ((j0 + BLOCK_CELLS).min(dims[1] - 1), (k0 + BLOCK_CELLS).min(dims[2] - 1));
                row_min.fill(f32::INFINITY);
                row_max.fill(f32::NEG_INFINITY);
                for k in k0..=k1 {
                    for j in j0..=j1 {
                        let row = &data[grid.index(0, j, k)..][..nx];
                        for ((mn, mx), &v) in row_min.iter_mut().zip(row_max.iter_mut()).zip(row) {
                            // plain comparisons, one instruction each (a NaN
                            // sample fails both and changes nothing)
                            let v = v.to_f32();
                            *mn = if v < *mn { v } else { *mn };
                            *mx = if v > *mx { v } else { *mx };
                        }
                    }
                }
                for (b0, o) in out.iter_mut().enumerate() {
                    let i0 = b0 * BLOCK_CELLS;
                    let i1 = (i0 + BLOCK_CELLS).min(nx - 1);
                    let mn = row_min[i0..=i1].iter().fold(f32::INFINITY, |m, &v| if v < m { v } else { m });
                    let mx = row_max[i0..=i1].iter().fold(f32::NEG_INFINITY, |m, &v| if v > m { v } else { m });
                    let hi = [i1, j1, k1];
                    *o = if grid.nan_count() > 0 && block_has_nan(grid, data, [i0, j0, k0], &hi) {
                        [f32::NAN, mx]
                    } else {
                        [mn, mx]
                    };
                }
            },
        );
        Self { block_dims, minmax }
    }

    /// Blocks per axis.
    pub fn block_dims(&self) -> [usize; 3] {
        self.block_dims
    }

    /// Smallest and largest sample of block `b` (NaN and the largest finite
    /// sample for a block holding NaN).
    #[inline(always)]
    pub fn range(&self, b: [usize; 3]) -> [f32; 2] {
        self.minmax[b[0] + self.block_dims[0] * (b[1] + self.block_dims[1] * b[2])]
    }

    /// Bytes used.
    pub fn memory_bytes(&self) -> usize {
        self.minmax.len() * 8
    }

    /// The index-space box around every block that is not empty for `iso`
    /// (whose max is above it), clipped to the grid's `cell_dims`; `None` if
    /// every block is empty. Rays that miss this box cannot meet the surface.
    pub fn active_bounds(&self, iso: f64, cell_dims: [usize; 3]) -> Option<[DVec3; 2]> {
        let [bx, by, _] = self.block_dims;
        let mut lo = [usize::MAX; 3];
        let mut hi = [0usize; 3];
        for (b, mm) in self.minmax.iter().enumerate() {
            if mm[1] as f64 > iso {
                let c = [b % bx, (b / bx) % by, b / (bx * by)];
                for a in 0..3 {
                    lo[a] = lo[a].min(c[a]);
                    hi[a] = hi[a].max(c[a] + 1);
                }
            }
        }
        if lo[0] == usize::MAX {
            return None;
        }
        let to = |v: [usize; 3]| {
            DVec3::new(
                (v[0] * BLOCK_CELLS).min(cell_dims[0]) as f64,
                (v[1] * BLOCK_CELLS).min(cell_dims[1]) as f64,
                (v[2] * BLOCK_CELLS).min(cell_dims[2]) as f64,
            )
        };
        Some([to(lo), to(hi)])
    }
}

/// Whether a sample of the block from sample `lo` to `hi` (inclusive) is NaN.
fn block_has_nan<S: Sample>(grid: &Grid, data: &[S], lo: [usize; 3], hi: &[usize]) -> bool {
    (lo[2]..=hi[2]).any(|k| {
        (lo[1]..=hi[1]).any(|j| {
            let row = grid.index(lo[0], j, k);
            data[row..=row + (hi[0] - lo[0])].iter().any(|v| v.is_nan())
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transverse_in_row_lists_the_rows_transverse_cells() {
        // rows of 70 cells cross word boundaries at different offsets
        let g = Grid::from_fn([71, 5, 4], [1.0; 3], [0.0; 3], |i, j, k| ((i * 7 + j * 3 + k * 5) % 11) as f32).unwrap();
        let c = CellClasses::new(&g, 4.5);
        let mut total = 0;
        for z in 0..3 {
            for y in 0..4 {
                let want: Vec<usize> = (0..70).filter(|&x| c.is_transverse(c.cell_index([x, y, z]))).collect();
                let got: Vec<usize> = c.transverse_in_row(y, z).collect();
                assert_eq!(got, want, "row ({y}, {z})");
                total += got.len();
            }
        }
        assert!(total > 100);
    }

    fn sphere(n: usize) -> Grid {
        let c = (n - 1) as f64 / 2.0;
        Grid::from_fn([n, n + 1, n + 2], [1.0; 3], [0.0; 3], |i, j, k| {
            let d = ((i as f64 - c).powi(2) + (j as f64 - c).powi(2) + (k as f64 - c).powi(2)).sqrt();
            (c * 0.7 - d) as f32
        })
        .unwrap()
    }

    #[test]
    fn classes_agree_with_corner_flags() {
        let g = sphere(13);
        let cls = CellClasses::new(&g, 0.0);
        let [cx, cy, cz] = g.cell_dims();
        let (mut t, mut i) = (0, 0);
        for k in 0..cz {
            for j in 0..cy {
                for ii in 0..cx {
                    let f = corner_flag(&g, [ii, j, k], 0.0);
                    let idx = cls.cell_index([ii, j, k]);
                    assert_eq!(cls.is_transverse(idx), f != 0 && f != 255);
                    assert_eq!(cls.is_interior(idx), f == 255);
                    t += (f != 0 && f != 255) as u64;
                    i += (f == 255) as u64;
                }
            }
        }
        assert_eq!(cls.counts(), (t, i));
        assert!(t > 0 && i > 0);
    }

    /// The bit-parallel classification against the corner flag of every
    /// cell, on sizes that put rows and slabs across word boundaries.
    #[test]
    fn classes_agree_with_corner_flags_across_word_boundaries() {
        let mut seed = 7u64;
        for dims in [[2, 2, 2], [65, 3, 2], [66, 4, 3], [130, 2, 5], [64, 7, 3], [9, 70, 4], [129, 3, 3]] {
            let g = Grid::from_fn(dims, [1.0; 3], [0.0; 3], |_, _, _| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((seed >> 33) % 4) as f32
            })
            .unwrap();
            for iso in [0.0, 0.5, 1.0, 2.5] {
                let cls = CellClasses::new(&g, iso);
                let [cx, cy, cz] = g.cell_dims();
                for k in 0..cz {
                    for j in 0..cy {
                        for i in 0..cx {
                            let f = corner_flag(&g, [i, j, k], iso);
                            let idx = cls.cell_index([i, j, k]);
                            assert_eq!(
                                cls.is_transverse(idx),
                                f != 0 && f != 255,
                                "{dims:?} iso {iso} cell {i},{j},{k}"
                            );
                            assert_eq!(cls.is_interior(idx), f == 255, "{dims:?} iso {iso} cell {i},{j},{k}");
                        }
                    }
                }
                // no bit beyond the last cell
                let n: usize = g.cell_dims().iter().product();
                let (t, i) = cls.counts();
                assert!(t + i <= n as u64);
            }
        }
    }

    /// With NaN: a cell with a NaN corner is no-data, neither transverse nor
    /// interior, on sizes across word boundaries; the other cells are as the
    /// corner flag says, and the no-NaN path gives the same bits.
    #[test]
    fn cells_with_a_nan_corner_are_no_data() {
        let mut seed = 11u64;
        for dims in [[65, 3, 2], [66, 4, 3], [130, 2, 5], [9, 70, 4]] {
            let g = Grid::from_fn(dims, [1.0; 3], [0.0; 3], |_, _, _| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                match (seed >> 33) % 9 {
                    0 => f32::NAN,
                    v => (v % 4) as f32,
                }
            })
            .unwrap();
            assert!(g.nan_count() > 0);
            for iso in [0.5, 1.5, 2.5] {
                let cls = CellClasses::new(&g, iso);
                assert!(cls.has_no_data());
                let [cx, cy, cz] = g.cell_dims();
                let (mut t, mut i, mut n) = (0, 0, 0);
                for k in 0..cz {
                    for j in 0..cy {
                        let mut row = vec![];
                        for x in 0..cx {
                            let f = corner_flag(&g, [x, j, k], iso);
                            let nan = has_nan_corner(&g, [x, j, k]);
                            let idx = cls.cell_index([x, j, k]);
                            let at = format!("{dims:?} iso {iso} cell {x},{j},{k}");
                            assert_eq!(cls.is_no_data(idx), nan, "{at}");
                            assert_eq!(cls.is_transverse(idx), !nan && f != 0 && f != 255, "{at}");
                            assert_eq!(cls.is_transverse_or_no_data(idx), nan || (f != 0 && f != 255), "{at}");
                            assert_eq!(cls.is_interior(idx), f == 255, "{at}");
                            assert!(!(nan && f == 255), "{at}");
                            assert!(!cls.is_plain([x, j, k].map(|c| c as i64), false) || (!nan && f == 0), "{at}");
                            if cls.is_transverse(idx) {
                                row.push(x);
                            }
                            (t, i, n) = (t + cls.is_transverse(idx) as u64, i + (f == 255) as u64, n + nan as u64);
                        }
                        assert_eq!(cls.transverse_in_row(j, k).collect::<Vec<_>>(), row);
                    }
                }
                assert_eq!((cls.counts(), cls.no_data_count()), ((t, i), n));
                assert_eq!(cls.has_transverse(), t > 0);
                assert!(n > 0 && t > 0);
            }
        }
    }

    #[test]
    fn a_block_holding_nan_is_never_full_and_empty_by_its_finite_max() {
        // 17 samples: blocks of cells 0..8 and 8..16 per axis
        let g = Grid::from_fn([17, 17, 17], [1.0; 3], [0.0; 3], |i, j, k| match (i, j, k) {
            (3, 3, 3) => f32::NAN,
            _ if i > 8 && j > 8 && k > 8 => f32::NAN,
            _ if i <= 8 => 5.0,
            _ => 0.0,
        })
        .unwrap();
        let b = MinMaxBlocks::new(&g);
        let [mn, mx] = b.range([0, 0, 0]);
        assert!(mn.is_nan() && mx == 5.0, "{mn} {mx}");
        // a full block but for one NaN: not full for iso 1 (no comparison with NaN holds)
        assert_ne!((mn as f64).partial_cmp(&1.0), Some(std::cmp::Ordering::Greater));
        // NaN but for the plane i = 8 (at 5) it shares with block (0, 1, 1)
        let [mn, mx] = b.range([1, 1, 1]);
        assert!(mn.is_nan() && mx == 5.0, "{mn} {mx}");
        let [mn, mx] = b.range([1, 0, 0]);
        assert_eq!([mn, mx], [0.0, 5.0]);
        let none = Grid::new([2, 2, 2], vec![f32::NAN; 8], [1.0; 3], [0.0; 3]).unwrap();
        let [mn, mx] = MinMaxBlocks::new(&none).range([0, 0, 0]);
        assert!(mn.is_nan() && mx == f32::NEG_INFINITY);
        assert_eq!(MinMaxBlocks::new(&none).active_bounds(0.0, [1, 1, 1]), None);
    }

    #[test]
    fn block_ranges_bound_every_cell_of_the_block() {
        let g = sphere(21);
        let b = MinMaxBlocks::new(&g);
        assert_eq!(b.block_dims(), [3, 3, 3]);
        let [cx, cy, cz] = g.cell_dims();
        for k in 0..cz {
            for j in 0..cy {
                for i in 0..cx {
                    let [mn, mx] = b.range([i / BLOCK_CELLS, j / BLOCK_CELLS, k / BLOCK_CELLS]);
                    for v in crate::volume::sample::cell_corners(&g, [i, j, k]) {
                        assert!(v >= mn as f64 && v <= mx as f64);
                    }
                }
            }
        }
    }

    #[test]
    fn value_equal_to_iso_counts_as_outside() {
        let g = Grid::new([2, 2, 2], vec![5.0; 8], [1.0; 3], [0.0; 3]).unwrap();
        assert_eq!(corner_flag(&g, [0, 0, 0], 5.0), 0);
        assert_eq!(corner_flag(&g, [0, 0, 0], 4.9), 255);
    }
}
