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
//! texel keeps the smallest light-space depth `z` of any cell whose
//! projection touches it, over the cells that can stop a shadow ray first:
//! every *transverse* cell of every surface, and every *interior* cell on
//! the face of its grid. The projection of a cell is bounded by the box
//! around its eight projected corners, so the bound is conservative, as in
//! conservative rasterisation (Hasselgren et al. 2005) and in the depth
//! bounds that hybrid shadow-map/ray-traced shadows use to shorten rays.
//!
//! # Why no verdict changes
//! Take a point `x` on the segment from the light to a shadow ray's origin
//! `p` (every such point projects to `p`'s texel `T`) with `z(x) < Z[T]`.
//! It lies in no transverse cell and in no interior cell on a grid's face,
//! or that cell would have lowered `Z[T]` to at most `z(x)`. Nor can it lie
//! in any other interior cell: the segment from the light (outside every
//! active box) to `x` enters a grid through a face cell and moves through
//! cells that touch, and an interior cell (every corner above iso) never
//! touches an exterior one (every corner at most iso), since touching cells
//! share a corner; so it would have met a transverse or interior face cell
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

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::Prepared;
use crate::classify::CellClasses;
use crate::math::{DAffine3, DVec3, Ray};
use crate::scene::Light;

/// Texels per axis at most.
const MAX_TEXELS: usize = 1024;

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
    /// Per texel, row-major: the smallest depth found, minus `z_base`
    /// (so positive), as `f64` bits; `u64::MAX` where no cell projects.
    depth: Vec<u64>,
    /// Subtracted from depths so that stored values are positive.
    z_base: f64,
    /// Cells rasterised.
    pub cells: u64,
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
            Light::Point { position, .. } => (Projection::Perspective { eye: position }, (centre - position).normalize()),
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
            z_base: 0.0,
            cells: 0,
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
        map.z_base = match projection {
            Projection::Perspective { .. } => 0.0,
            Projection::Orthographic => z_near - 1.0 - z_near.abs(),
        };
        let depth: Vec<AtomicU64> = (0..map.size[0] * map.size[1]).map(|_| AtomicU64::new(u64::MAX)).collect();
        let mut cells = 0;
        for (si, classes) in distinct_classes(prep) {
            let m = scene.volumes[scene.surfaces[si].volume].world_from_index();
            cells += map.rasterise(&depth, classes, m);
        }
        map.depth = depth.into_iter().map(AtomicU64::into_inner).collect();
        map.cells = cells;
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
    /// returns how many cells.
    fn rasterise(&self, depth: &[AtomicU64], classes: &CellClasses, m: &DAffine3) -> u64 {
        let cd = classes.cell_dims();
        let lin = CellProjector::new(self, m);
        let words = classes.transverse_words();
        let chunk = 1024;
        let from_bits = words.par_chunks(chunk).enumerate().map(|(ci, ws)| {
            let mut n = 0;
            for (wi, &w) in ws.iter().enumerate() {
                let mut bits = w;
                while bits != 0 {
                    let idx = (ci * chunk + wi) * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let c = [idx % cd[0], (idx / cd[0]) % cd[1], idx / (cd[0] * cd[1])];
                    self.splat(depth, &lin, c);
                    n += 1;
                }
            }
            n
        });
        let mut n: u64 = from_bits.sum();
        // interior cells on the six faces of the grid
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let layers: &[usize] = if cd[a] > 1 { &[0, cd[a] - 1] } else { &[0] };
            for &l in layers {
                for j in 0..cd[b] {
                    for k in 0..cd[c] {
                        let mut cell = [0; 3];
                        (cell[a], cell[b], cell[c]) = (l, j, k);
                        if classes.is_interior(classes.cell_index(cell)) {
                            self.splat(depth, &lin, cell);
                            n += 1;
                        }
                    }
                }
            }
        }
        n
    }

    /// Lowers the depth of every texel that cell `c` may project to.
    #[inline]
    fn splat(&self, depth: &[AtomicU64], lin: &CellProjector, c: [usize; 3]) {
        let (z_min, lo, hi) = lin.bounds(c);
        let z = z_min - self.z_base;
        let stored = (z - DEPTH_MARGIN * z.abs()).max(0.0).to_bits();
        let range = |a: usize| {
            let slack = 1e-9 * (hi[a] - lo[a] + 1.0 / self.per_unit[a]);
            // truncation of a non-negative value is its floor (NaN maps to 0)
            let t = |u: f64| (((u - self.uv0[a]) * self.per_unit[a]).max(0.0) as usize).min(self.size[a] - 1);
            t(lo[a] - slack)..=t(hi[a] + slack)
        };
        let (ru, rv) = (range(0), range(1));
        for j in rv {
            for d in &depth[j * self.size[0]..][ru.clone()] {
                if d.load(Ordering::Relaxed) > stored {
                    d.fetch_min(stored, Ordering::Relaxed);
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
        let bits = self.depth[fv as usize * self.size[0] + fu as usize];
        if bits == u64::MAX {
            return 0.0;
        }
        let bound = f64::from_bits(bits) + self.z_base;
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

/// The light-space depth and texel-plane numerators of a grid's cell
/// corners, as linear functions of the index-space corner (the map from
/// index to world space is affine, so each is one dot product plus a
/// constant, and the eight corners of a cell differ from its lowest one by
/// fixed offsets).
struct CellProjector {
    /// Gradient and constant of `z`, `nu`, `nv` (in that order).
    grad: [DVec3; 3],
    constant: [f64; 3],
    /// Offsets of the eight corners from the lowest one, per quantity.
    offsets: [[f64; 8]; 3],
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
        let offsets = grad.map(|g| std::array::from_fn(|i| g.dot(DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64))));
        CellProjector { grad, constant, offsets, perspective }
    }

    /// The smallest depth and the box of texel-plane coordinates over the
    /// corners of cell `c`.
    #[inline(always)]
    fn bounds(&self, c: [usize; 3]) -> (f64, [f64; 2], [f64; 2]) {
        let p = DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64);
        let base: [f64; 3] = std::array::from_fn(|q| self.grad[q].dot(p) + self.constant[q]);
        // comparisons rather than f64::min/max: nothing here is NaN, and
        // this is the loop the build spends its time in
        let (mut z_min, mut lo, mut hi) = (f64::INFINITY, [f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for i in 0..8 {
            let z = base[0] + self.offsets[0][i];
            let s = if self.perspective { 1.0 / z } else { 1.0 };
            let uv = [(base[1] + self.offsets[1][i]) * s, (base[2] + self.offsets[2][i]) * s];
            if z < z_min {
                z_min = z;
            }
            for a in 0..2 {
                if uv[a] < lo[a] {
                    lo[a] = uv[a];
                }
                if uv[a] > hi[a] {
                    hi[a] = uv[a];
                }
            }
        }
        (z_min, lo, hi)
    }
}

/// Whether building the bounds is likely to pay for itself: when the cells
/// to rasterise (per light) are no more than the camera rays that may meet a
/// surface (the pixels inside the surfaces' footprints, times samples per
/// pixel). A cell costs about as much to rasterise as the bound saves one
/// shadow ray (hydrogen, callgrind: some 400 and 1,100 instructions), and a
/// fraction of those rays hits and casts one.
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

/// The eight corners of the box `[lo, hi]`.
fn box_corners(lo: DVec3, hi: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|i| DVec3::new([lo.x, hi.x][i & 1], [lo.y, hi.y][(i >> 1) & 1], [lo.z, hi.z][i >> 2]))
}
