//! The shading frames of what looking inside adds: the cap of a clipped
//! surface (its cut face, on the clip plane) and a slice plane's point.
//!
//! A cap is shaded with its surface's material; its colour is the clip's
//! `cap_texture` at the point, else the surface's texture, else the
//! material colour (a NaN texture value keeps the material colour, as on
//! surfaces). A slice point takes the data's colour through the slice's
//! colour map, with a material without highlights for a lit slice.
//! Secondary rays start off the plane on the side the ray came from, by the
//! surface's (or the volume's) spawn offset.

use super::phong::Material;
use super::surface::SurfacePoint;
use crate::math::{DVec3, Ray};
use crate::scene::{Scene, Texture};
use crate::volume::sample::value_at;

/// The colour `tex` gives at world point `p`, or `None` where its field is
/// NaN (no data).
pub fn texture_color(scene: &Scene, tex: &Texture, p: DVec3) -> Option<DVec3> {
    let tv = &scene.volumes[tex.volume];
    let v = value_at(tv.grid(), tv.index_from_world().transform_point3(p));
    let (lo, hi) = tex.range;
    (!v.is_nan()).then(|| tex.colormap.lookup(if hi != lo { (v - lo) / (hi - lo) } else { 0.5 }))
}

impl SurfacePoint {
    /// The frame of the cap of surface `si` on the plane of half-space
    /// `plane` of clip `clip`, at parameter `t` of `ray`; secondary rays
    /// start `offset` off the plane.
    pub fn on_cap(scene: &Scene, si: usize, clip: usize, plane: usize, ray: &Ray, t: f64, offset: f64) -> Self {
        let surface = &scene.surfaces[si];
        let c = &scene.clips[clip];
        let p = ray.at(t);
        let tex = c.cap_texture.as_ref().or(surface.texture.as_ref());
        let color = tex.and_then(|tex| texture_color(scene, tex, p)).unwrap_or(surface.material.color);
        let normal = c.keep[plane].normal;
        Self::flat(ray, p, normal, surface.material, color, offset)
    }

    /// The frame of slice `k` at parameter `t` of `ray`, where the data is
    /// `value`; secondary rays start `offset` off the plane.
    pub fn on_slice(scene: &Scene, k: usize, ray: &Ray, t: f64, value: f64, offset: f64) -> Self {
        let s = &scene.slices[k];
        let color = s.color(value);
        let material = Material { color, specular: 0.0, reflectivity: 0.0, ..Material::default() };
        Self::flat(ray, ray.at(t), s.normal, material, color, offset)
    }

    /// A frame on a plane through `p` with unit `normal`, turned to face
    /// `ray`, secondary rays starting `offset` off it.
    fn flat(ray: &Ray, p: DVec3, normal: DVec3, material: Material, color: DVec3, offset: f64) -> Self {
        let normal = if normal.dot(ray.dir) > 0.0 { -normal } else { normal };
        let spawn = p + normal * offset;
        Self { position: p, normal, material, color, spawn, shadow_spawn: spawn }
    }
}
