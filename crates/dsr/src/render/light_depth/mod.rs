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
//! With NaN ("no data"), an interior cell may touch a no-data cell (a NaN
//! corner) instead of a transverse one, so the no-data cells are rasterised
//! with the transverse ones: the argument above then holds with "transverse
//! or no-data" for "transverse".
//!
//! A point light needs every active box in front of it, within about 84° of
//! the view axis; otherwise (a light among the surfaces) there is no bound
//! and shadow rays walk in full.

mod raster;
mod view;

use super::prepared::Prepared;
use crate::math::{box_corners, DVec3, Ray};
use crate::scene::{Light, LightFocus};
use view::{LightView, Projection, DEPTH_MARGIN};

/// Texels per axis at most.
const MAX_TEXELS: usize = 512;

/// The depth bound of one light (see the module docs).
#[derive(Debug)]
pub struct LightDepth {
    /// The light's texel plane.
    view: LightView,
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
        let (projection, axis) = match light.focus()? {
            LightFocus::Point(position) => (Projection::Perspective { eye: position }, (centre - position).normalize()),
            LightFocus::Direction(direction) => (Projection::Orthographic, direction.normalize()),
        };
        if !axis.is_finite() {
            return None;
        }
        let (e1, e2) = axis.any_orthonormal_pair();
        let mut map = LightView { projection, axis, e1, e2, uv0: [0.0; 2], per_unit: [0.0; 2], size: [1, 1] };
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
        for (si, classes) in prep.distinct_classes() {
            let m = scene.volumes[scene.surfaces[si].volume].world_from_index();
            let walk_box = prep.walk_box(si).expect("distinct_classes lists surfaces with a walk box");
            // single cells where camera rays, hence shadow rays, are dense
            boxes += if super::camera_bound::fine_cells(scene, m, walk_box) {
                raster::rasterise::<1>(&map, &mut depth, classes, m, walk_box)
            } else {
                raster::rasterise::<{ raster::GROUP }>(&map, &mut depth, classes, m, walk_box)
            };
        }
        Some(LightDepth { view: map, depth, boxes })
    }

    /// For a shadow ray `origin + t·dir` towards this light (`dir` the
    /// unnormalised `to_light` of [`Light::sample`], `t` in
    /// `(0, t_max)`): the `t` past which the ray meets only exterior cells
    /// and empty blocks, so its walk may stop there (at most `t_max`; 0: no
    /// cell on the way can stop it).
    #[inline]
    pub fn walk_limit(&self, ray: &Ray, t_max: f64) -> f64 {
        let (z, [u, v]) = self.view.project(ray.origin);
        let (fu, fv) = ((u - self.view.uv0[0]) * self.view.per_unit[0], (v - self.view.uv0[1]) * self.view.per_unit[1]);
        // outside the plane's range (or NaN): no bound
        if !(fu >= 0.0 && fv >= 0.0 && fu < self.view.size[0] as f64 && fv < self.view.size[1] as f64) {
            return t_max;
        }
        let bound = self.depth[fv as usize * self.view.size[0] + fu as usize];
        if bound == f64::INFINITY {
            return 0.0;
        }
        let t = match self.view.projection {
            // z falls linearly from z(origin) at t = 0 to 0 at the light (t = 1)
            Projection::Perspective { .. } if z > 0.0 => 1.0 - bound / z,
            Projection::Perspective { .. } => return t_max,
            // z falls by dir·axis per unit of t
            Projection::Orthographic => {
                let rate = -ray.dir.dot(self.view.axis);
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
    let cells: u64 = prep.distinct_classes().iter().map(|(_, c)| c.counts().0).sum();
    cells > 0 && (cells as f64) <= rays
}
