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
//! Only two bits per cell are kept, in two packed bit sets, so a 512³ volume
//! costs 32 MiB of classification. Cells are indexed like samples, x fastest:
//! `cell_index = i + cx * (j + cy * k)` with `[cx, cy, cz] = dims - 1`.

use crate::math::DVec3;
use crate::volume::{sample::cell_corners, Grid};
use rayon::prelude::*;

/// The paper's corner flag of cell `c`: bit `x | y<<1 | z<<2` is set where that
/// corner's value is greater than `iso`.
pub fn corner_flag(grid: &Grid, c: [usize; 3], iso: f64) -> u8 {
    cell_corners(grid, c)
        .iter()
        .enumerate()
        .fold(0u8, |f, (bit, &v)| if v > iso { f | (1 << bit) } else { f })
}

/// Transverse and interior bit sets of every cell, for one (grid, iso) pair.
#[derive(Clone, Debug)]
pub struct CellClasses {
    cell_dims: [usize; 3],
    transverse: Vec<u64>,
    interior: Vec<u64>,
    iso: f64,
}

impl CellClasses {
    /// Classifies every cell of `grid` against `iso` (in parallel; the result
    /// does not depend on the thread count).
    pub fn new(grid: &Grid, iso: f64) -> Self {
        let cell_dims = grid.cell_dims();
        let n_cells: usize = cell_dims.iter().product();
        let n_words = n_cells.div_ceil(64);
        let data = grid.data();
        let [nx, ny, _] = grid.dims();
        let [cx, cy, _] = cell_dims;
        let words: Vec<(u64, u64)> = (0..n_words)
            .into_par_iter()
            .map(|w| {
                let first = w * 64;
                let last = (first + 64).min(n_cells);
                let (mut i, mut j, mut k) = (first % cx, (first / cx) % cy, first / (cx * cy));
                let (mut tw, mut iw) = (0u64, 0u64);
                for bit in 0..(last - first) {
                    let base = i + nx * (j + ny * k);
                    let (sy, sz) = (nx, nx * ny);
                    let v = [
                        data[base],
                        data[base + 1],
                        data[base + sy],
                        data[base + 1 + sy],
                        data[base + sz],
                        data[base + 1 + sz],
                        data[base + sy + sz],
                        data[base + 1 + sy + sz],
                    ];
                    let above = v.iter().filter(|&&x| x as f64 > iso).count();
                    if above == 8 {
                        iw |= 1 << bit;
                    } else if above > 0 {
                        tw |= 1 << bit;
                    }
                    i += 1;
                    if i == cx {
                        i = 0;
                        j += 1;
                        if j == cy {
                            j = 0;
                            k += 1;
                        }
                    }
                }
                (tw, iw)
            })
            .collect();
        let (transverse, interior) = words.into_iter().unzip();
        Self { cell_dims, transverse, interior, iso }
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

    /// Whether the cell with linear index `idx` is transverse (the paper's bit test).
    #[inline(always)]
    pub fn is_transverse(&self, idx: usize) -> bool {
        (self.transverse[idx >> 6] >> (idx & 63)) & 1 != 0
    }

    /// Whether the cell with linear index `idx` is wholly interior (flag 255).
    #[inline(always)]
    pub fn is_interior(&self, idx: usize) -> bool {
        (self.interior[idx >> 6] >> (idx & 63)) & 1 != 0
    }

    /// Whether cell `c` (in range) is not transverse, and is interior exactly
    /// when `interior`: a cell a surface search crosses without a test when
    /// the ray is already on that side of the surface.
    #[inline(always)]
    pub fn is_plain(&self, c: [i64; 3], interior: bool) -> bool {
        let idx = self.cell_index(c.map(|x| x as usize));
        let (w, b) = (idx >> 6, idx & 63);
        (self.transverse[w] >> b) & 1 == 0 && ((self.interior[w] >> b) & 1 != 0) == interior
    }

    /// Numbers of transverse and interior cells.
    pub fn counts(&self) -> (u64, u64) {
        let pop = |v: &[u64]| v.iter().map(|w| w.count_ones() as u64).sum();
        (pop(&self.transverse), pop(&self.interior))
    }

    /// Bytes used by the two bit sets.
    pub fn memory_bytes(&self) -> usize {
        (self.transverse.len() + self.interior.len()) * 8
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
#[derive(Clone, Debug)]
pub struct MinMaxBlocks {
    block_dims: [usize; 3],
    minmax: Vec<[f32; 2]>,
}

impl MinMaxBlocks {
    /// Computes the block ranges of `grid` (in parallel over z-slabs of blocks).
    pub fn new(grid: &Grid) -> Self {
        let cells = grid.cell_dims();
        let block_dims = cells.map(|c| c.div_ceil(BLOCK_CELLS).max(1));
        let [bx, by, bz] = block_dims;
        let dims = grid.dims();
        let minmax: Vec<[f32; 2]> = (0..bx * by * bz)
            .into_par_iter()
            .map(|b| {
                let bc = [b % bx, (b / bx) % by, b / (bx * by)];
                let lo = bc.map(|c| c * BLOCK_CELLS);
                let hi: Vec<usize> = (0..3).map(|a| (lo[a] + BLOCK_CELLS).min(dims[a] - 1)).collect();
                let (mut mn, mut mx) = (f32::INFINITY, f32::NEG_INFINITY);
                for k in lo[2]..=hi[2] {
                    for j in lo[1]..=hi[1] {
                        let row = grid.index(lo[0], j, k);
                        for &v in &grid.data()[row..=row + (hi[0] - lo[0])] {
                            mn = mn.min(v);
                            mx = mx.max(v);
                        }
                    }
                }
                [mn, mx]
            })
            .collect();
        Self { block_dims, minmax }
    }

    /// Blocks per axis.
    pub fn block_dims(&self) -> [usize; 3] {
        self.block_dims
    }

    /// Smallest and largest sample of block `b`.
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
        let to = |v: [usize; 3]| DVec3::new(
            (v[0] * BLOCK_CELLS).min(cell_dims[0]) as f64,
            (v[1] * BLOCK_CELLS).min(cell_dims[1]) as f64,
            (v[2] * BLOCK_CELLS).min(cell_dims[2]) as f64,
        );
        Some([to(lo), to(hi)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
