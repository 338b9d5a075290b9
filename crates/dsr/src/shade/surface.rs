//! The shading frame of a hit: a [`SurfacePoint`] holds the hit point, the
//! unit normal facing the incoming ray, the material, the base colour (the
//! material's, a plane's checker or a texture looked up in a second field,
//! Jones 1997, section 5) and the origin of secondary rays.
//!
//! # Normals
//! On a volume surface the normal is the negated, normalised world-space
//! gradient (values above iso are inside, so the gradient points inwards),
//! estimated by [`NormalMethod`]: the paper's interpolated central
//! differences (section 3), or the trilinear interpolant's own gradient.
//!
//! # Textures and NaN
//! A texture value is the second field's trilinear interpolant at the hit;
//! where it is NaN (a NaN sample among the eight around the hit: no data
//! there), the surface keeps its material colour, so that "no data" never
//! looks like a value of the colormap.
//!
//! # Secondary-ray offset
//! Shadow and reflection rays start off the surface they leave, on the side
//! the incoming ray came from: a hit on a volume surface is first moved onto
//! that side of the interpolant's surface (the paper's linear method can
//! place it slightly inside), then [`SPAWN_OFFSET_VOXELS`] of the volume's
//! smallest voxel edge further along the interpolant's gradient (see
//! [`spawn_origin`]); a plane hit moves [`PLANE_OFFSET_RELATIVE`] of the
//! scene's size along the plane normal. So they do not re-hit the surface at
//! their origin.

use super::phong::Material;
use crate::intersect::Hit;
use crate::math::{DVec3, Ray};
use crate::scene::{Plane, Scene};
use crate::volume::sample::{cell_corners, interpolated_gradient, trilinear, trilinear_gradient, value_at};

/// Offset of secondary-ray origins from a volume surface, in voxels.
pub const SPAWN_OFFSET_VOXELS: f64 = 1e-2;
/// Offset of secondary-ray origins from a plane, relative to the scene's diagonal.
pub const PLANE_OFFSET_RELATIVE: f64 = 1e-7;

/// How surface normals are estimated at a hit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalMethod {
    /// The paper's: central-difference gradients at the 8 corners,
    /// trilinearly interpolated.
    #[default]
    Central,
    /// The exact gradient of the trilinear interpolant (the true normal of
    /// the surface being intersected; only C0 across cells).
    Trilinear,
}

impl std::str::FromStr for NormalMethod {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        crate::setting::parse_setting(s, "normal method")
    }
}

/// What shading needs of a hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The hit point (world space).
    pub position: DVec3,
    /// Unit shading normal, facing the incoming ray.
    pub normal: DVec3,
    /// Appearance.
    pub material: Material,
    /// Base colour: the material's, the checker's or the texture's.
    pub color: DVec3,
    /// Where secondary rays start.
    pub spawn: DVec3,
}

impl SurfacePoint {
    /// The frame of a hit on surface `si` of `scene` at parameter `t` of
    /// the world-space `ray`, with normals by the scene's [`NormalMethod`].
    pub fn on_volume(scene: &Scene, si: usize, ray: &Ray, t: f64, hit: &Hit) -> Self {
        let surface = &scene.surfaces[si];
        let volume = &scene.volumes[surface.volume];
        let p = ray.at(t);
        let corners = cell_corners(volume.grid(), hit.cell);
        let g_interp = trilinear_gradient(&corners, hit.local);
        let g_index = match scene.settings.normals {
            NormalMethod::Central => interpolated_gradient(volume.grid(), hit.cell, hit.local),
            NormalMethod::Trilinear => g_interp,
        };
        let g = *volume.normal_from_index() * g_index;
        // values above iso are inside: the outward normal is -gradient
        let n = if g.length_squared() > 0.0 { -g.normalize() } else { -ray.dir.normalize() };
        let color = match &surface.texture {
            Some(tex) => {
                let tv = &scene.volumes[tex.volume];
                let v = value_at(tv.grid(), tv.index_from_world().transform_point3(p));
                let (lo, hi) = tex.range;
                if v.is_nan() {
                    surface.material.color
                } else {
                    tex.colormap.lookup(if hi != lo { (v - lo) / (hi - lo) } else { 0.5 })
                }
            }
            None => surface.material.color,
        };
        let voxel = volume.min_spacing_world();
        let f = trilinear(&corners, hit.local) - surface.iso;
        let g_world = *volume.normal_from_index() * g_interp;
        let eps = SPAWN_OFFSET_VOXELS * voxel;
        let spawn = spawn_origin(p, ray.dir, f, g_world, eps, voxel).unwrap_or(p);
        Self { position: p, normal: n, material: surface.material, color, spawn }.facing(ray, eps)
    }

    /// The frame of a hit on `plane` at parameter `t` of `ray`; secondary
    /// rays start `offset` (world units) off the plane.
    pub fn on_plane(ray: &Ray, t: f64, plane: &Plane, offset: f64) -> Self {
        let p = ray.at(t);
        Self { position: p, normal: plane.normal, material: plane.material, color: plane.color_at(p), spawn: p }
            .facing(ray, offset)
    }

    /// Turns the normal to face `ray`, and moves a spawn point still on the
    /// hit `offset` along that normal.
    #[inline]
    fn facing(mut self, ray: &Ray, offset: f64) -> Self {
        if self.normal.dot(ray.dir) > 0.0 {
            self.normal = -self.normal;
        }
        if self.spawn == self.position {
            self.spawn = self.position + self.normal * offset;
        }
        self
    }
}

/// The origin of secondary rays from a surface hit at `p`, reached along
/// `dir`, where the interpolant minus iso is `f` and its world gradient `g`.
///
/// The hit is first moved onto the side the ray came from (one Newton step
/// along the gradient: a linear-method hit can lie slightly inside), then
/// `eps` further along the gradient direction. Returns `None` where the
/// gradient vanishes. The correction is capped at half a voxel (`voxel`).
pub fn spawn_origin(p: DVec3, dir: DVec3, f: f64, g: DVec3, eps: f64, voxel: f64) -> Option<DVec3> {
    let len = g.length();
    if len.is_nan() || len <= 0.0 {
        return None;
    }
    let g_hat = g / len;
    // entering the solid (f increasing along the ray): came from outside,
    // so move against the gradient until f <= 0, else along it until f > 0
    let (side, excess) = if dir.dot(g) > 0.0 { (-1.0, f.max(0.0)) } else { (1.0, (-f).max(0.0)) };
    let dist = (excess / len).min(0.5 * voxel) + eps;
    Some(p + g_hat * (side * dist))
}
