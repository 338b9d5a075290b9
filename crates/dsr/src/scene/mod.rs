//! The in-memory scene: placed volumes, isosurfaces on them, planes, lights,
//! a camera and render settings. [`desc`] is the TOML scene file's schema,
//! [`build`] turns it (or the Python bindings' arguments) into a [`Scene`].
//!
//! # Placement
//! A volume's samples are mapped to world space by
//! `world_from_index = transform ∘ (origin + spacing · index)`, where the
//! optional [`Transform`] scales by `scale` and rotates about x, then y, then
//! z (degrees) **about the centre of the volume's box**, then translates by
//! `translate`. Rays are mapped into each volume's index space, where cells
//! are unit cubes, without changing the ray parameter `t`.

pub mod build;
pub mod camera;
pub mod desc;
pub mod light;
pub mod placement;
pub mod plane;
mod settings;
pub mod source;
pub mod surface;

pub use crate::shade::NormalMethod;
pub use build::{build_scene, load_scene, load_scene_with_warnings, SceneParts};
pub use camera::{Camera, Projection};
pub use light::{Light, LightError, LightFocus, LightSample};
pub use placement::{Transform, Volume};
pub use plane::{Checker, Plane};
pub use settings::{RenderSettings, ShadowBound, ShadowMode};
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
        // colour buffer plus depth and normals
        let bytes = crate::limits::checked_bytes(&[self.width as usize, self.height as usize], 12 + 4 + 12, "image")?;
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
        }
        for (i, p) in self.planes.iter().enumerate() {
            validate_material(&p.material).map_err(|e| Error::invalid(format!("plane {i}: {e}")))?;
        }
        Ok(())
    }

    /// The world-space box around every volume and finite plane (used to
    /// scale epsilons and frame automatic cameras).
    pub fn world_bounds(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for v in &self.volumes {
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
}

/// A camera that frames the box `[lo, hi]`: looking at its centre from the
/// direction `(1, -1.5, 1)` (slightly above, front-right), z up, with a 30°
/// vertical field of view and the whole bounding sphere in view.
pub fn auto_camera(lo: DVec3, hi: DVec3) -> Camera {
    let c = 0.5 * (lo + hi);
    let r = (0.5 * (hi - lo).length()).max(1e-9);
    let fov = 30f64.to_radians();
    let dist = r / (0.5 * fov).sin() * 1.05;
    let dir = DVec3::new(1.0, -1.5, 1.0).normalize();
    // the direction is never parallel to z, so this cannot fail
    Camera::new(c + dir * dist, c, DVec3::Z, Projection::Perspective { fov_y_radians: fov })
        .unwrap_or_else(|_| unreachable!("auto camera is always valid"))
}
