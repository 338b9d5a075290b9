//! The in-memory scene: placed volumes, isosurfaces on them, planes, lights,
//! a camera and render settings. [`desc`] is the TOML scene file's schema,
//! [`build`] turns it (or the Python bindings' arguments) into a [`Scene`];
//! [`quick`] makes one from a single volume file (a quick look) and holds
//! the named views of the world frame.
//!
//! # Placement
//! A volume's samples are mapped to world space by
//! `world_from_index = transform ∘ (origin + spacing · index)`, where the
//! optional [`Transform`] scales by `scale` and rotates about x, then y, then
//! z (degrees) **about the centre of the volume's box**, then translates by
//! `translate`. Rays are mapped into each volume's index space, where cells
//! are unit cubes, without changing the ray parameter `t`.

pub mod animation;
pub mod build;
pub mod camera;
pub mod check;
pub mod clip;
pub mod desc;
pub mod light;
pub mod placement;
pub mod plane;
pub mod quick;
mod settings;
pub mod slice;
pub mod source;
pub mod surface;

pub use crate::shade::NormalMethod;
pub use build::{
    build_scene, build_scene_preloaded, build_scene_preloaded_with_keyframes, build_scene_with_keyframes, load_scene,
    load_scene_with_keyframes, load_scene_with_warnings, Preloaded, SceneParts,
};
pub use camera::{Camera, CameraChange, Projection};
pub use clip::{Clip, HalfSpace};
pub use light::{Light, LightError, LightFocus, LightSample};
pub use placement::{Transform, Volume};
pub use plane::{Checker, Plane};
pub use quick::{
    change_camera, load_quick_scene, orbit_camera, scene_surface_bounds, surface_bounds, view_camera, QuickLook, View,
};
pub use settings::{
    check_light_samples, check_max_depth, AmbientOcclusion, Antialias, RenderSettings, ShadowBound, ShadowMode,
    MAX_DEPTH_LIMIT, MAX_LIGHT_SAMPLES,
};
pub use slice::Slice;
pub use surface::{validate_material, Surface, Texture};

use crate::math::DVec3;
use crate::{Error, Result};

/// Everything needed to render an image.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// `samples × samples` stratified rays per pixel.
    pub samples: u32,
    /// Where those rays are cast: every pixel (`Grid`) or only where
    /// neighbours differ (`Adaptive`).
    pub antialias: Antialias,
    /// Colour of rays that hit nothing (linear RGB).
    pub background: DVec3,
    /// The camera.
    pub camera: Camera,
    /// Light sources.
    pub lights: Vec<Light>,
    /// Render settings.
    pub settings: RenderSettings,
    /// Placed volumes.
    pub volumes: Vec<Volume>,
    /// Isosurfaces of the volumes.
    pub surfaces: Vec<Surface>,
    /// Planes.
    pub planes: Vec<Plane>,
    /// Clip planes and boxes (see [`clip`]).
    pub clips: Vec<Clip>,
    /// Slice planes (see [`mod@slice`]).
    pub slices: Vec<Slice>,
}

impl Scene {
    /// Checks the image size and every cross-reference.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a zero-size or too large image, zero
    /// samples, a surface or texture naming a missing volume, or a material
    /// out of range.
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::invalid(format!("image size {}x{} must be at least 1x1", self.width, self.height)));
        }
        if self.samples == 0 || self.samples > 64 {
            return Err(Error::invalid(format!("samples = {} must be in 1..=64", self.samples)));
        }
        self.settings.check()?;
        check::color("background", self.background).map_err(Error::InvalidInput)?;
        // colour buffer plus depth and normals (adaptive: the first pass's
        // colours, sRGB codes and hit targets too)
        let per_pixel = if self.antialias == Antialias::Adaptive { 12 + 4 + 12 + 12 + 4 + 4 } else { 12 + 4 + 12 };
        let bytes = crate::limits::checked_bytes(&[self.width as usize, self.height as usize], per_pixel, "image")?;
        crate::limits::check_allocation(bytes, &format!("a {}x{} image", self.width, self.height))?;
        for (i, s) in self.surfaces.iter().enumerate() {
            if s.volume >= self.volumes.len() {
                return Err(Error::invalid(format!(
                    "surface {i} names volume index {} but there are {}",
                    s.volume,
                    self.volumes.len()
                )));
            }
            if let Some(t) = &s.texture {
                if t.volume >= self.volumes.len() {
                    return Err(Error::invalid(format!("surface {i} texture names a missing volume")));
                }
            }
            validate_material(&s.material).map_err(|e| Error::invalid(format!("surface {i}: {e}")))?;
            if !s.iso.is_finite() {
                return Err(Error::invalid(format!("surface {i}: iso must be finite")));
            }
            check::unit_interval("opacity", s.opacity).map_err(|e| Error::invalid(format!("surface {i}: {e}")))?;
        }
        for (i, c) in self.clips.iter().enumerate() {
            let bad_volume = c.volumes.iter().flatten().chain(c.cap_texture.iter().map(|t| &t.volume));
            if bad_volume.into_iter().any(|&v| v >= self.volumes.len()) {
                return Err(Error::invalid(format!("clip {i} names a missing volume")));
            }
        }
        for (i, s) in self.slices.iter().enumerate() {
            if s.volume >= self.volumes.len() {
                return Err(Error::invalid(format!("slice {i} names a missing volume")));
            }
            check::unit_interval("opacity", s.opacity).map_err(|e| Error::invalid(format!("slice {i}: {e}")))?;
        }
        for (i, p) in self.planes.iter().enumerate() {
            validate_material(&p.material).map_err(|e| Error::invalid(format!("plane {i}: {e}")))?;
        }
        Ok(())
    }

    /// Whether any surface or slice is translucent (opacity below 1): then
    /// camera rays composite every layer they cross
    /// ([`crate::render::composite`]).
    pub fn has_translucency(&self) -> bool {
        self.surfaces.iter().any(|s| s.opacity < 1.0) || self.slices.iter().any(|s| s.opacity < 1.0)
    }

    /// The world-space box around every volume and finite plane (used to
    /// scale epsilons and frame automatic cameras).
    pub fn world_bounds(&self) -> (DVec3, DVec3) {
        volumes_bounds(&self.volumes)
    }
}

/// The world-space box around `volumes` (`[0, 1]³` for none); see
/// [`Scene::world_bounds`].
pub fn volumes_bounds(volumes: &[Volume]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for v in volumes {
        let (a, b) = v.world_bounds();
        lo = lo.min(a);
        hi = hi.max(b);
    }
    if lo.x > hi.x {
        (DVec3::ZERO, DVec3::ONE)
    } else {
        (lo, hi)
    }
}

/// A camera that frames the box `[lo, hi]`: looking at its centre from the
/// direction `(1, -1.5, 1)` (slightly above, front-right), z up, with a 30°
/// vertical field of view and the whole bounding sphere in view.
///
/// # Errors
/// [`Error::InvalidInput`] for a box that is not finite or not within the
/// world limit ([`check::WORLD_LIMIT`]; scene volumes are refused before),
/// or one too small to frame at its distance from the world origin: below
/// about 1e-10 of that distance, `f64` cannot place an eye that sees it
/// whole (give a `[camera]`, or move the volume nearer the origin).
pub fn auto_camera(lo: DVec3, hi: DVec3) -> Result<Camera> {
    let toward_eye = DVec3::new(1.0, -1.5, 1.0).normalize();
    // the direction is never parallel to z
    camera::frame_box(lo, hi, toward_eye, DVec3::Z, 30f64.to_radians(), "the volumes' box")
        .map_err(|e| Error::invalid(format!("automatic camera: {e}; give a [camera]")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_automatic_camera_frames_tiny_and_huge_boxes_and_refuses_what_it_cannot() {
        for (lo, hi) in [
            (DVec3::ZERO, DVec3::ONE),
            (DVec3::ZERO, DVec3::splat(3.1e-29)),
            (DVec3::splat(-1e29), DVec3::splat(1e29)),
            (DVec3::splat(5.0), DVec3::new(5.0, 5.0, 5.001)),
        ] {
            let cam = auto_camera(lo, hi).unwrap();
            let c = 0.5 * (lo + hi);
            assert!(cam.eye() != c && cam.eye().is_finite(), "{lo:?} {hi:?}");
            let r = cam.ray(0, 0, 0.5, 0.5, 1, 1);
            assert!((r.origin + r.dir * (c - r.origin).length() - c).length() < 1e-6 * (hi - lo).length());
        }
        let refused = [
            (DVec3::splat(f64::NAN), DVec3::ONE),
            (DVec3::ZERO, DVec3::splat(f64::INFINITY)),
            (DVec3::splat(-1e300), DVec3::splat(1e300)),
            (DVec3::splat(1000.0), DVec3::splat(1000.0 + 1e-25)),
            (DVec3::ONE, DVec3::ONE),
        ];
        for (lo, hi) in refused {
            let e = auto_camera(lo, hi).unwrap_err().to_string();
            assert!(e.starts_with("automatic camera: ") && e.ends_with("give a [camera]"), "{e}");
        }
    }
}
