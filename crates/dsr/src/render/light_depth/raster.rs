//! Conservative rasterisation of a grid's cells into a light's depth map:
//! transverse (and no-data) cells in groups, interior cells on the grid's
//! faces (see the parent module for why these bound every shadow ray's
//! first stop).

use super::view::{LightView, Projection};
use crate::classify::CellClasses;
use crate::math::{DAffine3, DVec3};
use rayon::prelude::*;

/// Edge, in cells, of the groups in which transverse cells are rasterised
/// where a cell is few camera rays across (single cells above: see
/// [`crate::render::camera_bound::fine_cells`]).
pub(super) const GROUP: usize = 2;

/// Rasterises the transverse cells, and the interior cells on the grid's
/// faces, of `classes` (index space mapped to world by `m`) into `depth`;
/// returns how many boxes. Transverse cells go in groups of `G`³
/// cells: the box of each group holding one is rasterised once, at the
/// least depth of the transverse cells in it (which bounds them all), in
/// a quarter or so of the work of one box per cell. Slabs of groups are
/// rasterised in parallel into maps of their own, merged by taking the
/// least depth (atomic minima cost more than the merge).
pub(super) fn rasterise<const G: usize>(
    view: &LightView,
    depth: &mut [f64],
    classes: &CellClasses,
    m: &DAffine3,
    walk_box: [DVec3; 2],
) -> u64 {
    let cd = classes.cell_dims();
    let lin = CellProjector::new(view, m);
    // the cells of the walk box (every cell that is not exterior lies in it)
    let c0: [usize; 3] = std::array::from_fn(|a| (walk_box[0][a].max(0.0) as usize).min(cd[a]));
    let c1: [usize; 3] = std::array::from_fn(|a| (walk_box[1][a].ceil().max(0.0) as usize).min(cd[a]));
    let (g0, g1) = (c0.map(|c| c / G), c1.map(|c| c.div_ceil(G)));
    let texels = depth.len();
    let slabs_per_part = (g1[2].saturating_sub(g0[2])).div_ceil(4 * rayon::current_num_threads()).max(1);
    let (part, n) = (g0[2]..g1[2].max(g0[2]))
        .into_par_iter()
        .with_min_len(slabs_per_part)
        .fold(
            || (vec![f64::INFINITY; texels], 0u64, vec![f64::INFINITY; cd[0].div_ceil(G)]),
            |(mut map, mut n, mut nearest), gz| {
                for gy in g0[1]..g1[1] {
                    // per group of the row, the least depth of its transverse
                    // (and no-data) cells
                    let (mut lo, mut hi) = (usize::MAX, 0);
                    for z in gz * G..((gz + 1) * G).min(cd[2]) {
                        for y in gy * G..((gy + 1) * G).min(cd[1]) {
                            for x in classes.transverse_or_no_data_in_row(y, z) {
                                let g = x / G;
                                nearest[g] = nearest[g].min(lin.z_min([x, y, z]));
                                (lo, hi) = (lo.min(g), hi.max(g));
                            }
                        }
                    }
                    for gx in lo..hi.saturating_add(1).min(nearest.len()) {
                        let z = std::mem::replace(&mut nearest[gx], f64::INFINITY);
                        if z.is_finite() {
                            let (_, uv_lo, uv_hi) = lin.bounds([gx * G, gy * G, gz * G], G as f64);
                            view.splat(&mut map, z, uv_lo, uv_hi);
                            n += 1;
                        }
                    }
                }
                (map, n, nearest)
            },
        )
        .map(|(map, n, _)| (map, n))
        .reduce(
            || (vec![f64::INFINITY; texels], 0),
            |(mut a, na), (b, nb)| {
                lower(&mut a, &b);
                (a, na + nb)
            },
        );
    lower(depth, &part);
    let mut n = n;
    // interior cells on the six faces of the grid, where the walk box
    // reaches them
    for a in 0..3 {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let mut layers = Vec::with_capacity(2);
        if c0[a] == 0 {
            layers.push(0);
        }
        if c1[a] == cd[a] && cd[a] > 1 {
            layers.push(cd[a] - 1);
        }
        for l in layers {
            for j in c0[b]..c1[b] {
                for k in c0[c]..c1[c] {
                    let mut cell = [0; 3];
                    (cell[a], cell[b], cell[c]) = (l, j, k);
                    if classes.is_interior(classes.cell_index(cell)) {
                        let (z, lo, hi) = lin.bounds(cell, 1.0);
                        view.splat(depth, z, lo, hi);
                        n += 1;
                    }
                }
            }
        }
    }
    n
}

/// Bounds of a grid's cells in light space. The depth `z` and the
/// texel-plane numerators `nu`, `nv` (`u = nu / z` for a point light, `nu`
/// for a directional one) are affine in the index-space point, so over a
/// cell each ranges over its value at the cell's lowest corner plus a fixed
/// interval (the same for every cell). The texel-plane box of a cell is
/// then bounded by the four corners of `[nu] / [z]` (and likewise for `v`):
/// a little wider than the box around the eight projected corners, and
/// much cheaper.
struct CellProjector {
    /// Gradient and constant of `z`, `nu`, `nv` (in that order).
    grad: [DVec3; 3],
    constant: [f64; 3],
    /// The least and greatest change of each over a cell, from its lowest corner.
    spread: [[f64; 2]; 3],
    /// `false`: orthographic (`u = nu`, no division by `z`).
    perspective: bool,
}

impl CellProjector {
    fn new(map: &LightView, m: &DAffine3) -> Self {
        let (origin, perspective) = match map.projection {
            Projection::Perspective { eye } => (m.translation - eye, true),
            Projection::Orthographic => (m.translation, false),
        };
        let lin = m.matrix3.transpose();
        let axes = [map.axis, map.e1, map.e2];
        let grad = axes.map(|a| lin * a);
        let constant = axes.map(|a| origin.dot(a));
        // per axis, a negative gradient lowers the value across the cell
        let spread = grad.map(|g| {
            let [x, y, z] = g.to_array();
            [x.min(0.0) + y.min(0.0) + z.min(0.0), x.max(0.0) + y.max(0.0) + z.max(0.0)]
        });
        CellProjector { grad, constant, spread, perspective }
    }

    /// The smallest depth over cell `c`.
    #[inline(always)]
    fn z_min(&self, c: [usize; 3]) -> f64 {
        self.grad[0].dot(DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64)) + self.constant[0] + self.spread[0][0]
    }

    /// The smallest depth and a box of texel-plane coordinates holding the
    /// projection of the box of `size`³ cells from cell `c` on.
    #[inline(always)]
    fn bounds(&self, c: [usize; 3], size: f64) -> (f64, [f64; 2], [f64; 2]) {
        let p = DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64);
        let range = |q: usize| {
            let base = self.grad[q].dot(p) + self.constant[q];
            [base + size * self.spread[q][0], base + size * self.spread[q][1]]
        };
        let [z_lo, z_hi] = range(0);
        let (mut lo, mut hi) = ([0.0; 2], [0.0; 2]);
        for a in 0..2 {
            let [n_lo, n_hi] = range(a + 1);
            if self.perspective {
                // z > 0 over the cell: n / z is monotone in each of n and z
                let (r_near, r_far) = (1.0 / z_lo, 1.0 / z_hi);
                let q = [n_lo * r_near, n_lo * r_far, n_hi * r_near, n_hi * r_far];
                lo[a] = q[0].min(q[1]).min(q[2]).min(q[3]);
                hi[a] = q[0].max(q[1]).max(q[2]).max(q[3]);
            } else {
                (lo[a], hi[a]) = (n_lo, n_hi);
            }
        }
        (z_lo, lo, hi)
    }
}

/// Lowers each depth of `a` to the one of `b` where that is less.
fn lower(a: &mut [f64], b: &[f64]) {
    for (x, y) in a.iter_mut().zip(b) {
        if *y < *x {
            *x = *y;
        }
    }
}
