//! A conservative depth bound seen from a light, which shortens shadow rays
//! without changing any verdict (beyond the paper).
//!
//! # Why
//! A lit shadow ray of the fast test (Jones 1997, section 4) must walk every
//! cell from its surface point to the edge of the active box before it may
//! say "lit": on the hydrogen atom that is about 18 cells in 2.6 straddling
//! blocks, several times the cost of the camera ray that found the point.
//!
//! # What
//! The light's view of the scene is divided into texels (a perspective grid
//! for a point light, an orthographic one for a directional light). Each
//! texel keeps a lower bound of the light-space depth `z` of every cell
//! whose projection touches it, over the cells that can stop a shadow ray
//! first: every *transverse* cell of every surface, and every *interior*
//! cell on the face of its grid. This is conservative rasterisation
//! (Hasselgren et al. 2005), used here the way hybrid shadow-map/ray-traced
//! shadows use depth bounds to shorten rays, with every verdict still taken
//! by the ray. Depth and texel-plane numerators are affine in the grid's
//! index space, so a box of cells projects into a rectangle found from two
//! depths and two numerators per axis; transverse cells are rasterised in
//! groups of 2³ cells, each group's box at the least depth of the
//! transverse cells in it.
//!
//! # Why no verdict changes
//! Take a point `x` on the segment from the light to a shadow ray's origin
//! `p` (every such point projects to `p`'s texel `T`) with `z(x) < Z[T]`.
//! It lies in no transverse cell and in no interior cell on a grid's face,
//! or that cell would have lowered `Z[T]` to at most `z(x)`. Nor can it lie
//! in any other interior cell. The segment from the light to `x` starts
//! outside every active box (outside the grid, or in its empty blocks, whose
//! cells are exterior), enters a grid only through a face cell, and moves
//! through cells that touch; an interior cell (every corner above iso) never
//! touches an exterior one (every corner at most iso), since touching cells
//! share a corner. So it would have met a transverse or interior face cell
//! before `x`, at a smaller depth in the same texel. Hence the part of the
//! shadow ray with `z < Z[T]` crosses exterior cells and empty blocks only,
//! which neither the fast nor the naive test can stop at, and the fast test
//! walks the ray only up to [`LightDepth::walk_limit`]. The bound is lowered
//! by a relative 1e-7 against rounding. The tests check that fast and naive
//! shadows stay pixel-identical.
//!
//! A point light needs every active box in front of it, within about 84° of
//! the view axis; otherwise (a light among the surfaces) there is no bound
//! and shadow rays walk in full.

use rayon::prelude::*;

use super::prepared::Prepared;
use crate::classify::CellClasses;
use crate::math::{box_corners, DAffine3, DVec3, Ray};
use crate::scene::Light;

/// Texels per axis at most.
const MAX_TEXELS: usize = 512;

/// Edge, in cells, of the groups in which transverse cells are rasterised.
const GROUP: usize = 2;

/// Relative margin by which depths are lowered against rounding.
const DEPTH_MARGIN: f64 = 1e-7;

/// How a world point projects to the light's texel plane.
#[derive(Clone, Copy, Debug)]
enum Projection {
    /// A point light at `eye`: `z = (x - eye)·axis`, `(u, v) = ((x - eye)·e1, (x - eye)·e2) / z`.
    Perspective { eye: DVec3 },
    /// A directional light: `z = x·axis`, `(u, v) = (x·e1, x·e2)`.
    Orthographic,
}

/// The depth bound of one light (see the module docs).
#[derive(Debug)]
pub struct LightDepth {
    projection: Projection,
    /// Unit view axis (the light's travel direction for a directional light).
    axis: DVec3,
    e1: DVec3,
    e2: DVec3,
    /// The texel plane's origin and texels per unit, per axis.
    uv0: [f64; 2],
    per_unit: [f64; 2],
    size: [usize; 2],
    /// Per texel, row-major: the least depth found (lowered by a relative
    /// `DEPTH_MARGIN`), `inf` where no cell projects.
    depth: Vec<f64>,
    /// Boxes rasterised (groups of transverse cells, and face cells).
    pub boxes: u64,
}

impl LightDepth {
    /// The bound for `light` over the surfaces of `prep`, or `None` when a
    /// point light lies among the surfaces' active boxes (or beside them, at
    /// more than about 84° from its view axis) or there is nothing to bound.
    pub fn build(prep: &Prepared, light: &Light) -> Option<Self> {
        let scene = prep.scene();
        // the boxes of every surface, world space
        let mut corners = Vec::new();
        let mut voxel = f64::INFINITY;
        for si in 0..scene.surfaces.len() {
            let Some([lo, hi]) = prep.walk_box(si) else { continue };
            let vol = &scene.volumes[scene.surfaces[si].volume];
            let m = vol.world_from_index();
            corners.extend(box_corners(lo, hi).map(|c| m.transform_point3(c)));
            voxel = voxel.min(vol.min_spacing_world());
        }
        if corners.is_empty() {
            return None;
        }
        let centre = corners.iter().fold(DVec3::ZERO, |s, c| s + *c) / corners.len() as f64;
        let (projection, axis) = match *light {
            Light::Point { position, .. } => {
                (Projection::Perspective { eye: position }, (centre - position).normalize())
            }
            Light::Directional { direction, .. } => (Projection::Orthographic, direction.normalize()),
        };
        if !axis.is_finite() {
            return None;
        }
        let (e1, e2) = axis.any_orthonormal_pair();
        let mut map = LightDepth {
            projection,
            axis,
            e1,
            e2,
            uv0: [0.0; 2],
            per_unit: [0.0; 2],
            size: [1, 1],
            depth: Vec::new(),
            boxes: 0,
        };
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut z_near = f64::INFINITY;
        for &c in &corners {
            let (z, uv) = map.project(c);
            if let Projection::Perspective { eye } = projection {
                // in front, well inside a half-space around the axis
                if z.is_nan() || z <= 0.1 * (c - eye).length() {
                    return None;
                }
            }
            z_near = z_near.min(z);
            for a in 0..2 {
                lo[a] = lo[a].min(uv[a]);
                hi[a] = hi[a].max(uv[a]);
            }
        }
        // about one texel per voxel where the boxes are nearest the light
        let texel = match projection {
            Projection::Perspective { .. } => voxel / z_near,
            Projection::Orthographic => voxel,
        };
        for a in 0..2 {
            let extent = (hi[a] - lo[a]).max(texel);
            let n = ((extent / texel).ceil() as usize).clamp(1, MAX_TEXELS);
            map.size[a] = n;
            // a little room on each side: the lookup needs no clamping
            let pad = 1e-6 * extent;
            map.uv0[a] = lo[a] - pad;
            map.per_unit[a] = n as f64 / (extent + 2.0 * pad);
        }
        let mut depth = vec![f64::INFINITY; map.size[0] * map.size[1]];
        let mut boxes = 0;
        for (si, classes) in distinct_classes(prep) {
            let m = scene.volumes[scene.surfaces[si].volume].world_from_index();
            let walk_box = prep.walk_box(si).expect("distinct_classes lists surfaces with a walk box");
            boxes += map.rasterise(&mut depth, classes, m, walk_box);
        }
        map.depth = depth;
        map.boxes = boxes;
        Some(map)
    }

    /// Light-space depth and texel-plane coordinates of world point `x`.
    #[inline(always)]
    fn project(&self, x: DVec3) -> (f64, [f64; 2]) {
        match self.projection {
            Projection::Perspective { eye } => {
                let q = x - eye;
                let z = q.dot(self.axis);
                let inv = 1.0 / z;
                (z, [q.dot(self.e1) * inv, q.dot(self.e2) * inv])
            }
            Projection::Orthographic => (x.dot(self.axis), [x.dot(self.e1), x.dot(self.e2)]),
        }
    }

    /// Rasterises the transverse cells, and the interior cells on the grid's
    /// faces, of `classes` (index space mapped to world by `m`) into `depth`;
    /// returns how many boxes. Transverse cells go in groups of `GROUP`³
    /// cells: the box of each group holding one is rasterised once, at the
    /// least depth of the transverse cells in it (which bounds them all), in
    /// a quarter or so of the work of one box per cell. Slabs of groups are
    /// rasterised in parallel into maps of their own, merged by taking the
    /// least depth (atomic minima cost more than the merge).
    fn rasterise(&self, depth: &mut [f64], classes: &CellClasses, m: &DAffine3, walk_box: [DVec3; 2]) -> u64 {
        let cd = classes.cell_dims();
        let lin = CellProjector::new(self, m);
        // the cells of the walk box (every cell that is not exterior lies in it)
        let c0: [usize; 3] = std::array::from_fn(|a| (walk_box[0][a].max(0.0) as usize).min(cd[a]));
        let c1: [usize; 3] = std::array::from_fn(|a| (walk_box[1][a].ceil().max(0.0) as usize).min(cd[a]));
        let (g0, g1) = (c0.map(|c| c / GROUP), c1.map(|c| c.div_ceil(GROUP)));
        let texels = depth.len();
        let slabs_per_part = (g1[2].saturating_sub(g0[2])).div_ceil(4 * rayon::current_num_threads()).max(1);
        let (part, n) = (g0[2]..g1[2].max(g0[2]))
            .into_par_iter()
            .with_min_len(slabs_per_part)
            .fold(
                || (vec![f64::INFINITY; texels], 0u64, vec![f64::INFINITY; cd[0].div_ceil(GROUP)]),
                |(mut map, mut n, mut nearest), gz| {
                    for gy in g0[1]..g1[1] {
                        // per group of the row, the least depth of its transverse cells
                        let (mut lo, mut hi) = (usize::MAX, 0);
                        for z in gz * GROUP..((gz + 1) * GROUP).min(cd[2]) {
                            for y in gy * GROUP..((gy + 1) * GROUP).min(cd[1]) {
                                for x in classes.transverse_in_row(y, z) {
                                    let g = x / GROUP;
                                    nearest[g] = nearest[g].min(lin.z_min([x, y, z]));
                                    (lo, hi) = (lo.min(g), hi.max(g));
                                }
                            }
                        }
                        for gx in lo..hi.saturating_add(1).min(nearest.len()) {
                            let z = std::mem::replace(&mut nearest[gx], f64::INFINITY);
                            if z.is_finite() {
                                let (_, uv_lo, uv_hi) = lin.bounds([gx * GROUP, gy * GROUP, gz * GROUP], GROUP as f64);
                                self.splat(&mut map, z, uv_lo, uv_hi);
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
                            self.splat(depth, z, lo, hi);
                            n += 1;
                        }
                    }
                }
            }
        }
        n
    }

    /// Lowers to `z_min` the depth of every texel that meets the box
    /// `[lo, hi]` of texel-plane coordinates.
    #[inline]
    fn splat(&self, depth: &mut [f64], z_min: f64, lo: [f64; 2], hi: [f64; 2]) {
        let z = z_min - DEPTH_MARGIN * z_min.abs();
        let range = |a: usize| {
            let slack = 1e-9 * (hi[a] - lo[a] + 1.0 / self.per_unit[a]);
            // truncation of a non-negative value is its floor (NaN maps to 0)
            let t = |u: f64| (((u - self.uv0[a]) * self.per_unit[a]).max(0.0) as usize).min(self.size[a] - 1);
            t(lo[a] - slack)..=t(hi[a] + slack)
        };
        let (ru, rv) = (range(0), range(1));
        for j in rv {
            for d in &mut depth[j * self.size[0]..][ru.clone()] {
                if z < *d {
                    *d = z;
                }
            }
        }
    }

    /// For a shadow ray `origin + t·dir` towards this light (`dir` the
    /// unnormalised direction of [`Light::shadow_direction`], `t` in
    /// `(0, t_max)`): the `t` past which the ray meets only exterior cells
    /// and empty blocks, so its walk may stop there (at most `t_max`; 0: no
    /// cell on the way can stop it).
    #[inline]
    pub fn walk_limit(&self, ray: &Ray, t_max: f64) -> f64 {
        let (z, [u, v]) = self.project(ray.origin);
        let (fu, fv) = ((u - self.uv0[0]) * self.per_unit[0], (v - self.uv0[1]) * self.per_unit[1]);
        // outside the plane's range (or NaN): no bound
        if !(fu >= 0.0 && fv >= 0.0 && fu < self.size[0] as f64 && fv < self.size[1] as f64) {
            return t_max;
        }
        let bound = self.depth[fv as usize * self.size[0] + fu as usize];
        if bound == f64::INFINITY {
            return 0.0;
        }
        let t = match self.projection {
            // z falls linearly from z(origin) at t = 0 to 0 at the light (t = 1)
            Projection::Perspective { .. } if z > 0.0 => 1.0 - bound / z,
            Projection::Perspective { .. } => return t_max,
            // z falls by dir·axis per unit of t
            Projection::Orthographic => {
                let rate = -ray.dir.dot(self.axis);
                if rate.is_nan() || rate <= 0.0 {
                    return t_max;
                }
                (z - bound) / rate
            }
        };
        if t.is_nan() {
            return t_max;
        }
        // a little past the bound, against rounding in t
        (t + DEPTH_MARGIN * t.abs().max(1.0)).clamp(0.0, t_max)
    }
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
    fn new(map: &LightDepth, m: &DAffine3) -> Self {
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

/// Whether building the bounds is likely to pay for itself: when the
/// transverse cells are no more than the camera rays that may meet a
/// surface (the pixels inside the surfaces' footprints, times samples per
/// pixel). On the hydrogen atom (callgrind) the bound costs some 200
/// instructions per transverse cell and saves some 900 per shadow ray, and
/// a fraction of those camera rays hits and casts one; there it breaks even
/// at about 384², where this test starts building it.
pub fn worth_building(prep: &Prepared, footprints: &[Option<[f64; 4]>]) -> bool {
    let scene = prep.scene();
    let (w, h) = (scene.width as f64, scene.height as f64);
    let covered: f64 = footprints
        .iter()
        .map(|f| match f {
            Some([x0, y0, x1, y1]) => (x1.min(w) - x0.max(0.0)).max(0.0) * (y1.min(h) - y0.max(0.0)).max(0.0),
            None => w * h,
        })
        .sum();
    let rays = covered.min(w * h) * (scene.samples * scene.samples) as f64;
    let cells: u64 = distinct_classes(prep).iter().map(|(_, c)| c.counts().0).sum();
    cells > 0 && (cells as f64) <= rays
}

/// The surfaces with something to walk, each with its cell classes, once per
/// distinct classes (surfaces of one volume and isovalue share them).
fn distinct_classes<'a>(prep: &'a Prepared) -> Vec<(usize, &'a CellClasses)> {
    let mut out: Vec<(usize, &CellClasses)> = Vec::new();
    for si in 0..prep.scene().surfaces.len() {
        let classes = prep.classes(si);
        if prep.walk_box(si).is_some() && !out.iter().any(|(_, c)| std::ptr::eq(*c, classes)) {
            out.push((si, classes));
        }
    }
    out
}
