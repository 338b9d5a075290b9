//! The shading frame of a hit: a [`SurfacePoint`] holds the hit point, the
//! unit normal facing the incoming ray, the material, the base colour (the
//! material's, a plane's checker or a texture looked up in a second field,
//! Jones 1997, section 5) and the origin of secondary rays.
//!
//! # Normals
//! On a volume surface the normal is the negated, normalised world-space
//! gradient (values above iso are inside, so the gradient points inwards),
//! estimated by [`NormalMethod`]: the paper's interpolated central
//! differences (section 3), the trilinear interpolant's own gradient, or a
//! 5³ filtered gradient (`smooth`, for quantised data).
//!
//! **The facing rule** ([`shading_normal`]): the shading normal takes its
//! side from the crossing (the ray goes inside there or out: [`Hit::entering`]),
//! never from its own dot product with the ray, and it never faces the side
//! the ray came from less than the geometric normal (the interpolant's
//! gradient at the hit, on that side) does, up to a cosine of
//! [`MIN_FACING`]. So an estimate that disagrees with the crossing at a
//! grazing hit is not flipped to the inside of the surface (the cause of the
//! ~180° errors and dark speckles of issue 17), and neither is a hit of the
//! linear method, which lies on the chord between a cell's entry and exit
//! and can sit where the interpolant's own gradient points the other way
//! (the dark speckles along silhouettes seen in issue 20's peer images).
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
use crate::volume::cell_cache::CellCache;
use crate::volume::sample::{
    cell_corners, corners_and_gradients, interpolate_corners, smooth_gradient, trilinear, trilinear_gradient, value_at,
};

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
    /// A separable 5³ filtered gradient (Farid and Simoncelli's 5-tap
    /// derivative and prefilter) at the corners, interpolated: no cell-sized
    /// pattern on 8-bit data (see [`smooth_gradient`] and `docs/accuracy.md`).
    Smooth,
}

impl std::str::FromStr for NormalMethod {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        crate::setting::parse_setting(s, "normal method")
    }
}

/// The corner values and corner gradients of the cells shaded last
/// ([`corners_and_gradients`]).
pub type GradientCache = CellCache<([f64; 8], [DVec3; 8])>;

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
    /// Where reflection rays start.
    pub spawn: DVec3,
    /// Where shadow and ambient-occlusion rays start: `spawn`, moved off a
    /// volume surface by the shadow-terminator offset
    /// ([`super::terminator`]) where it applies.
    pub shadow_spawn: DVec3,
}

impl SurfacePoint {
    /// The frame of a hit on surface `si` of `scene` at parameter `t` of
    /// the world-space `ray`, with normals by the scene's [`NormalMethod`];
    /// the cell's corner values and gradients come through `cache`.
    pub fn on_volume(scene: &Scene, si: usize, ray: &Ray, t: f64, hit: &Hit, cache: &mut GradientCache) -> Self {
        let surface = &scene.surfaces[si];
        let volume = &scene.volumes[surface.volume];
        let p = ray.at(t);
        let settings = &scene.settings;
        // the corners' gradients: the paper's normals and the terminator's planes
        // (shadow rays, and occlusion rays, which run with shadows off too)
        let terminator = settings.terminator_offset
            && settings.normals != NormalMethod::Trilinear
            && ((settings.shadows != crate::scene::ShadowMode::Off && !scene.lights.is_empty())
                || settings.ambient_occlusion.is_some());
        // the corner values, and with them the gradients from one read of the samples
        const NO_GRADIENTS: [DVec3; 8] = [DVec3::ZERO; 8];
        let (corners, grads) = if settings.normals == NormalMethod::Central || terminator {
            let grid = volume.grid();
            let (v, g) = cache.get(grid, hit.cell, |(v, g)| *v = corners_and_gradients(grid, hit.cell, g));
            (*v, g)
        } else {
            (cell_corners(volume.grid(), hit.cell), &NO_GRADIENTS)
        };
        let g_interp = trilinear_gradient(&corners, hit.local);
        let g_index = match settings.normals {
            NormalMethod::Central => interpolate_corners(grads, hit.local),
            NormalMethod::Smooth => smooth_gradient(volume.grid(), hit.cell, hit.local).1,
            NormalMethod::Trilinear => g_interp,
        };
        let g_world = *volume.normal_from_index() * g_interp;
        let g = *volume.normal_from_index() * g_index;
        let n = shading_normal(g, g_world, ray.dir, hit.entering);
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
        let eps = SPAWN_OFFSET_VOXELS * voxel;
        let spawn = spawn_origin(p, hit.entering, f, g_world, eps, voxel).unwrap_or(p);
        let mut point = Self { position: p, normal: n, material: surface.material, color, spawn, shadow_spawn: spawn }
            .facing(ray, eps);
        if terminator {
            // the ray came from the side of values below iso if it enters
            let outside = hit.entering;
            let shift =
                super::terminator::offset_with_geometric(&corners, grads, g_interp, hit.local, surface.iso, outside);
            point.shadow_spawn = point.spawn + volume.world_from_index().transform_vector3(shift);
        }
        point
    }

    /// The frame of a hit on `plane` at parameter `t` of `ray`; secondary
    /// rays start `offset` (world units) off the plane.
    pub fn on_plane(ray: &Ray, t: f64, plane: &Plane, offset: f64) -> Self {
        let p = ray.at(t);
        let color = plane.color_at(p);
        Self { position: p, normal: plane.normal, material: plane.material, color, spawn: p, shadow_spawn: p }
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
            self.shadow_spawn = self.spawn;
        }
        self
    }
}

/// The least cosine between a shading normal and the way back along the
/// ray, where the geometric normal's cosine is larger (see [`shading_normal`]).
pub const MIN_FACING: f64 = 0.05;

/// The unit shading normal at a volume hit reached along `dir`, from the
/// estimated world gradient `g` (of the [`NormalMethod`]), the geometric
/// one `g_geo` (the interpolant's own gradient at the hit) and whether the
/// ray goes inside there (`entering`, the crossing's direction).
///
/// Values above iso are inside, so a normal is a negated gradient. Both
/// normals are put on the side the ray came from by the crossing: the
/// outward normal where it enters, the inward one where it leaves; the
/// shading normal `n_s` is never turned by its own cosine: flipping an
/// estimate that disagrees with the crossing in sign (a grazing hit) would
/// turn it to the inside of the surface. (At an exact crossing the
/// geometric gradient agrees with the crossing's direction but where the
/// interpolant only touches iso; a linear-method hit lies on a chord and
/// may not.) Then, with `v = -dir` normalised, the rule: `n_s · v >=
/// min(n_g · v, MIN_FACING)` — a shading normal never faces the side the
/// ray came from less than the geometric normal does (up to
/// [`MIN_FACING`]): where it would, it is turned towards `n_g`, on the arc
/// between the two, until equality (an estimate that faces the ray less
/// than the crossing does is wrong there: a thin plate that central
/// differences see from both sides, say, so the crossing's normal is the
/// better one). An estimate in agreement is returned
/// bit for bit as before. Where the geometric gradient vanishes, `n_s` is
/// turned to face the ray by itself; where `g` vanishes, the normal is `v`.
#[inline]
pub fn shading_normal(g: DVec3, g_geo: DVec3, dir: DVec3, entering: bool) -> DVec3 {
    let usable = |x: DVec3| x.length_squared() > 0.0; // false for zero and NaN
    if !usable(g) {
        return -dir.normalize();
    }
    // values above iso are inside: the outward normal is -gradient
    let n = -g.normalize();
    if !usable(g_geo) {
        return if n.dot(dir) > 0.0 { -n } else { n };
    }
    // the crossing gives the side: entering, the outward normal faces the ray
    let flip = !entering;
    let n = if flip { -n } else { n };
    // n . v >= MIN_FACING, without normalising dir (the common case)
    let back = -n.dot(dir);
    if back > 0.0 && back * back >= MIN_FACING * MIN_FACING * dir.length_squared() {
        return n;
    }
    let v = -dir.normalize();
    let c_s = n.dot(v);
    let n_g = if flip { g_geo.normalize() } else { -g_geo.normalize() };
    let c = n_g.dot(v).min(MIN_FACING);
    if c_s >= c {
        return n;
    }
    // turn n towards n_g, on the arc between them, until n . v = c: at
    // s = 0 the cosine is below c, at s = 1 it is n_g . v >= c
    let at = |s: f64| (n + (n_g - n) * s).normalize_or_zero();
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if at(m).dot(v) < c {
            lo = m;
        } else {
            hi = m;
        }
    }
    let out = at(hi);
    if out == DVec3::ZERO {
        n_g
    } else {
        out
    }
}

/// The origin of secondary rays from a surface hit at `p`, reached by a ray
/// that goes inside there if `entering`, where the interpolant minus iso is
/// `f` and its world gradient `g`.
///
/// The hit is first moved onto the side the ray came from (one Newton step
/// along the gradient: a linear-method hit can lie slightly inside), then
/// `eps` further along the gradient direction. Returns `None` where the
/// gradient vanishes. The correction is capped at half a voxel (`voxel`).
pub fn spawn_origin(p: DVec3, entering: bool, f: f64, g: DVec3, eps: f64, voxel: f64) -> Option<DVec3> {
    let len = g.length();
    if len.is_nan() || len <= 0.0 {
        return None;
    }
    let g_hat = g / len;
    // entering the solid: came from outside, so move against the gradient
    // until f <= 0, else along it until f > 0
    let (side, excess) = if entering { (-1.0, f.max(0.0)) } else { (1.0, (-f).max(0.0)) };
    let dist = (excess / len).min(0.5 * voxel) + eps;
    Some(p + g_hat * (side * dist))
}
