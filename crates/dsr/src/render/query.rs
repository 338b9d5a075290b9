//! Ray queries on a prepared scene, for callers outside the render loop
//! (tests, the Python bindings, tools): the first hit over every surface and
//! plane, occlusion of a segment, and where a secondary ray would start.
//! They run the same [`Tracer`] code the renderer does.

use super::prepared::Prepared;
use super::tracer::{Target, Tracer, ALL_SURFACES};
use crate::math::{DVec3, Ray};

/// A ray's first hit in the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneHit {
    /// Ray parameter.
    pub t: f64,
    /// World-space hit point.
    pub point: DVec3,
    /// Unit normal, facing the ray.
    pub normal: DVec3,
    /// Index of the surface hit, if a surface.
    pub surface: Option<usize>,
    /// Index of the plane hit, if a plane.
    pub plane: Option<usize>,
    /// Index of the clip whose cut face (cap) of `surface` was hit, if a cap.
    pub clip: Option<usize>,
    /// Index of the slice hit, if a slice.
    pub slice: Option<usize>,
}

impl Prepared<'_> {
    /// The first hit of a world-space `ray` with `t` in `(t_min, t_max]`
    /// over every surface and plane, with the unit normal facing the ray.
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<SceneHit> {
        let mut tracer = Tracer::new(self, &[]);
        let (t, target) = tracer.nearest(ray, t_min, t_max, ALL_SURFACES)?;
        let sp = tracer.surface_point(ray, t, &target);
        let (plane, clip, slice) = match target {
            Target::Surface(..) => (None, None, None),
            Target::Plane(pi) => (Some(pi), None, None),
            Target::Cap { clip, .. } => (None, Some(clip), None),
            Target::Slice(k, _) => (None, None, Some(k)),
        };
        Some(SceneHit { t, point: sp.position, normal: sp.normal, surface: target.surface(), plane, clip, slice })
    }

    /// Whether the segment `origin + t·dir`, `t` in `(0, t_max)`, is blocked,
    /// by the scene's shadow mode (`own_surface`: the surface the ray leaves).
    pub fn occluded(&self, ray: &Ray, t_max: f64, own_surface: Option<usize>) -> bool {
        let mut tracer = Tracer::new(self, &[]);
        tracer.occluded(ray, t_max, own_surface, None)
    }

    /// The origin for secondary rays leaving the first hit of `ray` (see
    /// [`crate::shade::surface::spawn_origin`]).
    pub fn spawn_point(&self, ray: &Ray, t_max: f64) -> Option<DVec3> {
        let mut tracer = Tracer::new(self, &[]);
        let (t, target) = tracer.nearest(ray, 0.0, t_max, ALL_SURFACES)?;
        Some(tracer.surface_point(ray, t, &target).spawn)
    }
}
