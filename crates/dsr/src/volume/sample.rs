//! Trilinear reconstruction of values and gradients (Jones 1997, section 3).
//!
//! All positions here are in **index space** (sample `(i, j, k)` at point
//! `(i, j, k)`); gradients are per index unit. Converting a gradient to world
//! space (dividing by the spacing, applying a scene transform) is the caller's
//! job: multiply by the inverse-transpose of `world_from_index`.

use super::{with_samples, Grid, Sample};
use glam::DVec3;

/// The eight corner values of cell `c`, ordered by corner bits `x | y<<1 | z<<2`.
#[inline(always)]
pub fn cell_corners(grid: &Grid, c: [usize; 3]) -> [f64; 8] {
    with_samples!(grid.samples(), d => corners_in(d, grid.dims(), c))
}

/// [`cell_corners`] in the samples `d` of a grid of `dims`, in their stored type.
#[inline(always)]
pub fn corners_in<S: Sample>(d: &[S], dims: [usize; 3], c: [usize; 3]) -> [f64; 8] {
    let [nx, ny, _] = dims;
    let base = c[0] + nx * (c[1] + ny * c[2]);
    let (sy, sz) = (nx, nx * ny);
    [
        d[base].to_f64(),
        d[base + 1].to_f64(),
        d[base + sy].to_f64(),
        d[base + 1 + sy].to_f64(),
        d[base + sz].to_f64(),
        d[base + 1 + sz].to_f64(),
        d[base + sy + sz].to_f64(),
        d[base + 1 + sy + sz].to_f64(),
    ]
}

/// Trilinear interpolation of corner values `v` at local coordinates `u` in [0, 1]³.
#[inline(always)]
pub fn trilinear(v: &[f64; 8], u: DVec3) -> f64 {
    let x00 = v[0] + (v[1] - v[0]) * u.x;
    let x10 = v[2] + (v[3] - v[2]) * u.x;
    let x01 = v[4] + (v[5] - v[4]) * u.x;
    let x11 = v[6] + (v[7] - v[6]) * u.x;
    let y0 = x00 + (x10 - x00) * u.y;
    let y1 = x01 + (x11 - x01) * u.y;
    y0 + (y1 - y0) * u.z
}

/// The exact gradient of the trilinear interpolant of `v` at local `u`.
#[inline]
pub fn trilinear_gradient(v: &[f64; 8], u: DVec3) -> DVec3 {
    let (x, y, z) = (u.x, u.y, u.z);
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let gx = lerp(lerp(v[1] - v[0], v[3] - v[2], y), lerp(v[5] - v[4], v[7] - v[6], y), z);
    let gy = lerp(lerp(v[2] - v[0], v[3] - v[1], x), lerp(v[6] - v[4], v[7] - v[5], x), z);
    let gz = lerp(lerp(v[4] - v[0], v[5] - v[1], x), lerp(v[6] - v[2], v[7] - v[3], x), y);
    DVec3::new(gx, gy, gz)
}

/// The cell containing index-space point `p` and the local coordinates in it,
/// clamped to the grid (points on the far faces belong to the last cell).
#[inline]
pub fn locate(grid: &Grid, p: DVec3) -> ([usize; 3], DVec3) {
    let dims = grid.dims();
    let mut c = [0usize; 3];
    let mut u = DVec3::ZERO;
    for a in 0..3 {
        let cells = dims[a].saturating_sub(1);
        if cells == 0 {
            continue;
        }
        let x = p[a].clamp(0.0, cells as f64);
        let i = (x.floor() as usize).min(cells - 1);
        c[a] = i;
        u[a] = x - i as f64;
    }
    (c, u)
}

/// Trilinearly interpolated value at index-space point `p` (clamped to the grid).
pub fn value_at(grid: &Grid, p: DVec3) -> f64 {
    if grid.dims().iter().any(|&d| d < 2) {
        return nearest(grid, p);
    }
    let (c, u) = locate(grid, p);
    trilinear(&cell_corners(grid, c), u)
}

fn nearest(grid: &Grid, p: DVec3) -> f64 {
    let dims = grid.dims();
    let idx = |a: usize| (p[a].round().max(0.0) as usize).min(dims[a] - 1);
    grid.get(idx(0), idx(1), idx(2)) as f64
}

/// Central-difference gradient at sample `(i, j, k)`, per index unit;
/// one-sided differences on the border, zero along an axis of one sample.
///
/// Next to NaN ("no data"), a NaN neighbour is replaced by the sample
/// itself, so the difference is one-sided from the finite neighbour (and
/// zero along an axis with NaN on both sides). Without NaN neighbours this
/// is exactly the central difference.
#[inline]
pub fn sample_gradient(grid: &Grid, i: usize, j: usize, k: usize) -> DVec3 {
    let dims = grid.dims();
    let at = [i, j, k];
    let mut g = DVec3::ZERO;
    for a in 0..3 {
        let n = dims[a];
        if n < 2 {
            continue;
        }
        let (mut lo, mut hi) = (at[a].saturating_sub(1), (at[a] + 1).min(n - 1));
        let mut pl = at;
        let mut ph = at;
        pl[a] = lo;
        ph[a] = hi;
        let (mut vl, mut vh) = (grid.get(pl[0], pl[1], pl[2]), grid.get(ph[0], ph[1], ph[2]));
        if vl.is_nan() {
            (lo, vl) = (at[a], grid.get(i, j, k));
        }
        if vh.is_nan() {
            (hi, vh) = (at[a], grid.get(i, j, k));
        }
        if hi > lo {
            g[a] = (vh as f64 - vl as f64) / (hi - lo) as f64;
        }
    }
    g
}

/// The paper's normal estimate: central-difference gradients at the eight
/// corners of cell `c`, trilinearly interpolated at local `u` (per index unit).
/// Next to NaN, the corner gradients are one-sided ([`sample_gradient`]).
pub fn interpolated_gradient(grid: &Grid, c: [usize; 3], u: DVec3) -> DVec3 {
    interpolate_corners(&corner_gradients(grid, c), u)
}

/// The central-difference gradients (per index unit) at the eight corners
/// of cell `c`, in [`cell_corners`]' order (one-sided next to the border
/// and NaN, as [`sample_gradient`]).
pub fn corner_gradients(grid: &Grid, c: [usize; 3]) -> [DVec3; 8] {
    let mut g = [DVec3::ZERO; 8];
    corners_and_gradients(grid, c, &mut g);
    g
}

/// [`cell_corners`] of cell `c`, returned, and its [`corner_gradients`],
/// written to `g`, at once: away from the border and NaN, from one read of
/// the 32 distinct samples they need (the same numbers as the two apart).
/// (`g` is written in place: a returned array of eight vectors cost a
/// `memcpy` per hit.)
#[inline(always)]
pub fn corners_and_gradients(grid: &Grid, c: [usize; 3], g: &mut [DVec3; 8]) -> [f64; 8] {
    let dims = grid.dims();
    if grid.nan_count() == 0 && (0..3).all(|a| c[a] >= 1 && c[a] + 3 <= dims[a]) {
        // away from the border: central differences straight from the
        // samples' strides (the same numbers as `sample_gradient`)
        with_samples!(grid.samples(), d => inner_corners_and_gradients(d, dims, c, g))
    } else {
        border_corners_and_gradients(grid, c, g)
    }
}

/// [`corners_and_gradients`] next to the border or NaN: per sample.
#[cold]
#[inline(never)]
fn border_corners_and_gradients(grid: &Grid, c: [usize; 3], g: &mut [DVec3; 8]) -> [f64; 8] {
    for (bit, gi) in g.iter_mut().enumerate() {
        *gi = sample_gradient(grid, c[0] + (bit & 1), c[1] + ((bit >> 1) & 1), c[2] + (bit >> 2));
    }
    cell_corners(grid, c)
}

/// [`corners_and_gradients`] of a cell at least one sample from every face,
/// in the samples `d` of a grid of `dims`, without NaN.
///
/// The 32 samples are read as rows along x (one bounds check a row): the
/// four rows through the cell's corners, from one sample before the cell
/// to one after, and the corners' neighbours before and after the cell
/// along y and along z. A difference of two samples in `f64` is
/// [`Sample::minus`] bit for bit, and halving is exact.
#[inline(always)]
fn inner_corners_and_gradients<S: Sample>(d: &[S], dims: [usize; 3], c: [usize; 3], g: &mut [DVec3; 8]) -> [f64; 8] {
    let (sy, sz) = (dims[0], dims[0] * dims[1]);
    let base = c[0] + sy * c[1] + sz * c[2];
    // x[j][k]: the samples x = -1..=2 of the row through corners (0, j, k), (1, j, k)
    let x = [[row::<S, 4>(d, base - 1), row(d, base - 1 + sz)], [row(d, base - 1 + sy), row(d, base - 1 + sy + sz)]];
    // the samples x = 0, 1 at y = -1 and y = 2 (by z), and at z = -1 and z = 2 (by y)
    let y_lo = [row::<S, 2>(d, base - sy), row(d, base - sy + sz)];
    let y_hi = [row::<S, 2>(d, base + 2 * sy), row(d, base + 2 * sy + sz)];
    let z_lo = [row::<S, 2>(d, base - sz), row(d, base + sy - sz)];
    let z_hi = [row::<S, 2>(d, base + 2 * sz), row(d, base + sy + 2 * sz)];
    let mut v = [0.0; 8];
    for bit in 0..8 {
        let (i, j, k) = (bit & 1, (bit >> 1) & 1, bit >> 2);
        let r = &x[j][k];
        // the neighbours of corner (i, j, k) before and after it along y and z
        let (y0, y1) = if j == 0 { (y_lo[k][i], x[1][k][i + 1]) } else { (x[0][k][i + 1], y_hi[k][i]) };
        let (z0, z1) = if k == 0 { (z_lo[j][i], x[j][1][i + 1]) } else { (x[j][0][i + 1], z_hi[j][i]) };
        v[bit] = r[i + 1];
        g[bit] = DVec3::new((r[i + 2] - r[i]) / 2.0, (y1 - y0) / 2.0, (z1 - z0) / 2.0);
    }
    v
}

/// The `N` samples of `d` from `start` on, as `f64` (one bounds check).
#[inline(always)]
fn row<S: Sample, const N: usize>(d: &[S], start: usize) -> [f64; N] {
    let r = &d[start..][..N];
    let mut out = [0.0; N];
    for (o, s) in out.iter_mut().zip(r) {
        *o = s.to_f64();
    }
    out
}

/// The trilinear interpolation of eight corner vectors at local `u`.
#[inline]
pub fn interpolate_corners(g: &[DVec3; 8], u: DVec3) -> DVec3 {
    let lerp = |a: DVec3, b: DVec3, t: f64| a + (b - a) * t;
    let y0 = lerp(lerp(g[0], g[1], u.x), lerp(g[2], g[3], u.x), u.y);
    let y1 = lerp(lerp(g[4], g[5], u.x), lerp(g[6], g[7], u.x), u.y);
    lerp(y0, y1, u.z)
}

/// Uniform cubic B-spline weights at fraction `t` in [0, 1] for the samples
/// at offsets -1, 0, 1, 2, and the weights of its derivative.
#[inline(always)]
fn bspline_weights(t: f64) -> ([f64; 4], [f64; 4]) {
    let (t2, s) = (t * t, 1.0 - t);
    let t3 = t2 * t;
    let w =
        [s * s * s / 6.0, (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0, (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0, t3 / 6.0];
    let d = [-0.5 * s * s, 1.5 * t2 - 2.0 * t, -1.5 * t2 + t + 0.5, 0.5 * t2];
    (w, d)
}

/// Farid and Simoncelli's 5-tap derivative and its matched prefilter
/// ("Differentiation of discrete multidimensional signals", IEEE TIP 2004).
const FARID_D: [f64; 5] = [-0.104550, -0.292315, 0.0, 0.292315, 0.104550];
const FARID_W: [f64; 5] = [0.030320, 0.249724, 0.439911, 0.249724, 0.030320];

/// The 5-tap filters at the cell's two corners along an axis, linearly
/// interpolated at `t`: six taps for the samples at offsets -2..=3.
#[inline(always)]
fn farid_weights(t: f64) -> ([f64; 6], [f64; 6]) {
    let (mut w, mut d) = ([0.0; 6], [0.0; 6]);
    for k in 0..5 {
        w[k] += (1.0 - t) * FARID_W[k];
        d[k] += (1.0 - t) * FARID_D[k];
        w[k + 1] += t * FARID_W[k];
        d[k + 1] += t * FARID_D[k];
    }
    (w, d)
}

/// The smoothed value and gradient (per index unit) at local `u` of cell
/// `c`, from the `N`³ samples starting `N / 2 - 1` before the cell along
/// each axis, with the separable per-axis value and derivative weights
/// `weights(t)`. Samples beyond the grid's faces repeat the face's (clamp to
/// edge); a NaN among them gives NaN.
#[inline(always)]
fn separable<const N: usize>(
    grid: &Grid,
    c: [usize; 3],
    u: DVec3,
    weights: fn(f64) -> ([f64; N], [f64; N]),
) -> (f64, DVec3) {
    with_samples!(grid.samples(), d => separable_in(d, grid.dims(), c, u, weights))
}

/// [`separable`] in the samples `d` of a grid of `dims`, in their stored type.
#[inline(always)]
fn separable_in<S: Sample, const N: usize>(
    d: &[S],
    dims: [usize; 3],
    c: [usize; 3],
    u: DVec3,
    weights: fn(f64) -> ([f64; N], [f64; N]),
) -> (f64, DVec3) {
    let (wx, dx) = weights(u.x);
    let (wy, dy) = weights(u.y);
    let (wz, dz) = weights(u.z);
    let first = N as isize / 2 - 1;
    // the sample indices along each axis, clamped to the grid
    let axis = |a: usize| -> [usize; N] {
        let n = dims[a] as isize;
        std::array::from_fn(|o| (c[a] as isize - first + o as isize).clamp(0, n - 1) as usize)
    };
    let (ix, iy, iz) = (axis(0), axis(1), axis(2));
    let (sy, sz) = (dims[0], dims[0] * dims[1]);
    let (mut val, mut g) = (0.0, DVec3::ZERO);
    for z in 0..N {
        // over y: the x-smoothed and x-differentiated rows, weighted
        let (mut sxy, mut dxy, mut sxdy) = (0.0, 0.0, 0.0);
        for y in 0..N {
            let row = sy * iy[y] + sz * iz[z];
            let (mut sx, mut gx) = (0.0, 0.0);
            for x in 0..N {
                let v = d[row + ix[x]].to_f64();
                sx += wx[x] * v;
                gx += dx[x] * v;
            }
            sxy += wy[y] * sx;
            dxy += wy[y] * gx;
            sxdy += dy[y] * sx;
        }
        val += wz[z] * sxy;
        g += DVec3::new(wz[z] * dxy, wz[z] * sxdy, dz[z] * sxy);
    }
    (val, g)
}

/// The value and the gradient (per index unit) of the tricubic B-spline
/// approximation of the samples at local `u` of cell `c` (Sigg and
/// Hadwiger, GPU Gems 2, chapter 20, evaluated directly from the 4³ samples
/// around the cell; clamp to edge). Measured against [`smooth_gradient`] in
/// `docs/accuracy.md`, where it lost: on 8-bit data its error is about that
/// of central differences. NaN where a sample among the 64 is NaN.
pub fn bspline_gradient(grid: &Grid, c: [usize; 3], u: DVec3) -> (f64, DVec3) {
    separable::<4>(grid, c, u, bspline_weights)
}

/// The `smooth` normal estimate: a separable 5³ filtered gradient (Farid
/// and Simoncelli's 5-tap derivative and prefilter) at the cell's eight
/// corners, trilinearly interpolated at local `u` (per index unit); with it
/// the filtered value. Both are one separable 6³ filter, evaluated directly.
///
/// The prefilter low-passes the quantisation error of 8-bit data, so the
/// gradient draws no cell-sized pattern (see `docs/accuracy.md` for the
/// error against an analytic gradient). Samples beyond the grid's faces
/// repeat the face's (clamp to edge). A NaN sample among the 216 makes the
/// estimate fall back to [`interpolated_gradient`] (one-sided next to NaN)
/// and the value to the trilinear one.
pub fn smooth_gradient(grid: &Grid, c: [usize; 3], u: DVec3) -> (f64, DVec3) {
    let (v, g) = separable::<6>(grid, c, u, farid_weights);
    if v.is_nan() || g.is_nan() {
        return (trilinear(&cell_corners(grid, c), u), interpolated_gradient(grid, c, u));
    }
    (v, g)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear_grid() -> Grid {
        Grid::from_fn([4, 5, 6], [1.0; 3], [0.0; 3], |i, j, k| (2 * i + 3 * j) as f32 - k as f32).unwrap()
    }

    #[test]
    fn trilinear_reproduces_linear_field() {
        let g = linear_grid();
        let p = DVec3::new(1.3, 2.7, 4.1);
        assert!((value_at(&g, p) - (2.0 * 1.3 + 3.0 * 2.7 - 4.1)).abs() < 1e-9);
    }

    /// The interior fast path gives the same numbers as the per-sample
    /// gradients, next to the border and inside.
    #[test]
    fn interpolated_gradient_matches_sample_gradients_everywhere() {
        let g = Grid::from_fn([6, 7, 5], [1.0; 3], [0.0; 3], |i, j, k| ((i * 7 + j * 13 + k * 29) % 11) as f32 * 0.37)
            .unwrap();
        let u = DVec3::new(0.3, 0.61, 0.87);
        for k in 0..4 {
            for j in 0..6 {
                for i in 0..5 {
                    let mut s = [DVec3::ZERO; 8];
                    for (bit, si) in s.iter_mut().enumerate() {
                        *si = sample_gradient(&g, i + (bit & 1), j + ((bit >> 1) & 1), k + (bit >> 2));
                    }
                    let lerp = |a: DVec3, b: DVec3, t: f64| a + (b - a) * t;
                    let y0 = lerp(lerp(s[0], s[1], u.x), lerp(s[2], s[3], u.x), u.y);
                    let y1 = lerp(lerp(s[4], s[5], u.x), lerp(s[6], s[7], u.x), u.y);
                    assert_eq!(interpolated_gradient(&g, [i, j, k], u), lerp(y0, y1, u.z), "cell {i},{j},{k}");
                }
            }
        }
    }

    /// The one-read interior path gives the corners and gradients of the
    /// per-sample path bit for bit, in every stored type, in every cell.
    #[test]
    fn corners_and_gradients_match_per_sample_in_every_type() {
        let dims = [6, 7, 5];
        let n = dims.iter().product::<usize>();
        let f = |x: usize| ((x * 37 + (x / 6) * 13 + (x / 42) * 29) % 251) as u8;
        let grids = [
            Grid::from_samples(dims, (0..n).map(f).collect::<Vec<u8>>(), [1.0; 3], [0.0; 3]).unwrap(),
            Grid::from_samples(dims, (0..n).map(|x| f(x) as i16 * -129).collect::<Vec<i16>>(), [1.0; 3], [0.0; 3])
                .unwrap(),
            Grid::from_samples(dims, (0..n).map(|x| f(x) as u16 * 257).collect::<Vec<u16>>(), [1.0; 3], [0.0; 3])
                .unwrap(),
            Grid::from_samples(dims, (0..n).map(|x| f(x) as f32 * 0.37).collect::<Vec<f32>>(), [1.0; 3], [0.0; 3])
                .unwrap(),
        ];
        for g in &grids {
            for k in 0..4 {
                for j in 0..6 {
                    for i in 0..5 {
                        let want: [DVec3; 8] = std::array::from_fn(|bit| {
                            sample_gradient(g, i + (bit & 1), j + ((bit >> 1) & 1), k + (bit >> 2))
                        });
                        let mut grads = [DVec3::ZERO; 8];
                        let v = corners_and_gradients(g, [i, j, k], &mut grads);
                        assert_eq!(v.map(f64::to_bits), cell_corners(g, [i, j, k]).map(f64::to_bits));
                        assert_eq!(
                            grads.map(|x| x.to_array().map(f64::to_bits)),
                            want.map(|x| x.to_array().map(f64::to_bits))
                        );
                        assert_eq!(corner_gradients(g, [i, j, k]), want, "{:?} cell {i},{j},{k}", g.dtype());
                    }
                }
            }
        }
    }

    /// Next to NaN the gradient is one-sided from the finite neighbours, so a
    /// linear field stays exact wherever a sample has one finite neighbour per axis.
    #[test]
    fn gradients_next_to_nan_are_one_sided_and_finite() {
        let lin = linear_grid();
        let mut data = lin.data().to_vec();
        // NaN in the whole slab i = 0 and at one sample inside; (3, 3, 3) is
        // on the x border with NaN at its only x neighbour: zero along x
        for k in 0..6 {
            for j in 0..5 {
                data[lin.index(0, j, k)] = f32::NAN;
            }
        }
        data[lin.index(2, 3, 3)] = f32::NAN;
        let g = Grid::new(lin.dims(), data, [1.0; 3], [0.0; 3]).unwrap();
        let want = DVec3::new(2.0, 3.0, -1.0);
        for (i, j, k) in [(1, 2, 2), (1, 0, 0), (2, 2, 3), (2, 3, 2), (2, 3, 4)] {
            let s = sample_gradient(&g, i, j, k);
            assert!((s - want).length() < 1e-12, "sample {i},{j},{k}: {s}");
        }
        assert_eq!(sample_gradient(&g, 3, 3, 3), DVec3::new(0.0, 3.0, -1.0));
        // the fast path is off with NaN: cell (1, 1, 2), whose corner
        // (2, 2, 3) is next to the NaN sample (2, 3, 3), gets the exact gradient too
        let got = interpolated_gradient(&g, [1, 1, 2], DVec3::splat(0.5));
        assert!((got - want).length() < 1e-12, "{got}");
        // NaN on both sides along x: zero along x
        let g = Grid::new([3, 1, 1], vec![f32::NAN, 1.0, f32::NAN], [1.0; 3], [0.0; 3]).unwrap();
        assert_eq!(sample_gradient(&g, 1, 0, 0), DVec3::ZERO);
    }

    #[test]
    fn gradients_of_linear_field_are_exact() {
        let g = linear_grid();
        let want = DVec3::new(2.0, 3.0, -1.0);
        assert!((sample_gradient(&g, 0, 0, 0) - want).length() < 1e-12, "border one-sided");
        assert!((sample_gradient(&g, 2, 2, 2) - want).length() < 1e-12);
        let (c, u) = locate(&g, DVec3::new(2.5, 3.99, 5.0));
        assert_eq!(c, [2, 3, 4]);
        assert!((interpolated_gradient(&g, c, u) - want).length() < 1e-12);
        assert!((trilinear_gradient(&cell_corners(&g, c), u) - want).length() < 1e-12);
    }
}
