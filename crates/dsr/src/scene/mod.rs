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
pub mod plane;
mod settings;
pub mod source;

pub use crate::shade::NormalMethod;
pub use build::{build_scene, load_scene, load_scene_with_warnings, SceneParts};
pub use camera::{Camera, Projection};
pub use light::{Light, LightError, LightFocus, LightSample};
pub use plane::{Checker, Plane};
pub use settings::{RenderSettings, ShadowBound, ShadowMode};

use crate::colormap::Colormap;
use crate::math::{DAffine3, DMat3, DVec3};
use crate::shade::Material;
use crate::{Error, Grid, Result};
use std::sync::Arc;

/// Scale, rotation (degrees about x, then y, then z) and translation of a volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Translation added last, world units.
    pub translate: DVec3,
    /// Rotation angles in degrees, applied about x, then y, then z.
    pub rotate_degrees: DVec3,
    /// Uniform scale factor (positive).
    pub scale: f64,
}

impl Default for Transform {
    fn default() -> Self {
        Self { translate: DVec3::ZERO, rotate_degrees: DVec3::ZERO, scale: 1.0 }
    }
}

impl Transform {
    /// The affine map, scaling and rotating about `pivot`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a zero, negative or non-finite scale.
    pub fn matrix(&self, pivot: DVec3) -> Result<DAffine3> {
        if !(self.scale > 0.0 && self.scale.is_finite()) {
            return Err(Error::invalid(format!("transform scale {} must be positive", self.scale)));
        }
        let r = self.rotate_degrees;
        let rot = DMat3::from_rotation_z(r.z.to_radians())
            * DMat3::from_rotation_y(r.y.to_radians())
            * DMat3::from_rotation_x(r.x.to_radians());
        let lin = rot * self.scale;
        Ok(DAffine3::from_translation(pivot + self.translate)
            * DAffine3::from_mat3(lin)
            * DAffine3::from_translation(-pivot))
    }
}

/// A grid placed in the world.
#[derive(Clone, Debug)]
pub struct Volume {
    /// Name used by surfaces and textures.
    pub name: String,
    grid: Arc<Grid>,
    world_from_index: DAffine3,
    index_from_world: DAffine3,
    normal_from_index: DMat3,
    min_spacing_world: f64,
}

impl Volume {
    /// Places `grid` in the world with `transform` on top of its spacing and origin.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an invalid transform or a grid with fewer
    /// than two samples along an axis (it has no cells).
    pub fn new(name: impl Into<String>, grid: Arc<Grid>, transform: &Transform) -> Result<Self> {
        let name = name.into();
        if grid.dims().iter().any(|&d| d < 2) {
            return Err(Error::invalid(format!(
                "volume {name:?}: dims {:?} need at least 2 samples along every axis",
                grid.dims()
            )));
        }
        let (lo, hi) = grid.world_bounds();
        let world_from_index = transform.matrix(0.5 * (lo + hi))? * grid.physical_from_index();
        let index_from_world = world_from_index.inverse();
        let lin = world_from_index.matrix3;
        let normal_from_index = lin.inverse().transpose();
        let min_spacing_world = grid.spacing().min_element() * transform.scale;
        Ok(Self { name, grid, world_from_index, index_from_world, normal_from_index, min_spacing_world })
    }

    /// The samples.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The shared samples.
    pub fn grid_arc(&self) -> &Arc<Grid> {
        &self.grid
    }

    /// Index space to world space.
    pub fn world_from_index(&self) -> &DAffine3 {
        &self.world_from_index
    }

    /// World space to index space.
    pub fn index_from_world(&self) -> &DAffine3 {
        &self.index_from_world
    }

    /// Maps an index-space gradient to a world-space one (inverse transpose).
    pub fn normal_from_index(&self) -> &DMat3 {
        &self.normal_from_index
    }

    /// The smallest voxel edge in world units.
    pub fn min_spacing_world(&self) -> f64 {
        self.min_spacing_world
    }

    /// World-space axis-aligned bounds of the placed grid's box.
    pub fn world_bounds(&self) -> (DVec3, DVec3) {
        let d = self.grid.cell_dims();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in crate::math::box_corners(DVec3::ZERO, DVec3::new(d[0] as f64, d[1] as f64, d[2] as f64)) {
            let w = self.world_from_index.transform_point3(p);
            lo = lo.min(w);
            hi = hi.max(w);
        }
        (lo, hi)
    }
}

/// A second field mapped through a colour map as the diffuse colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Index into [`Scene::volumes`] of the field sampled at the hit.
    pub volume: usize,
    /// The colour map.
    pub colormap: Colormap,
    /// Field values mapped to the ends of the colour map.
    pub range: (f64, f64),
}

/// An isosurface of one volume.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Index into [`Scene::volumes`].
    pub volume: usize,
    /// The isovalue tau: values above it are inside.
    pub iso: f64,
    /// Appearance.
    pub material: Material,
    /// Optional second field mapped onto the surface.
    pub texture: Option<Texture>,
}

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

/// Checks a material's ranges.
///
/// # Errors
/// A message naming the offending field.
pub fn validate_material(m: &Material) -> std::result::Result<(), String> {
    if !(0.0..=1.0).contains(&m.reflectivity) {
        return Err(format!("reflectivity {} must be in [0, 1]", m.reflectivity));
    }
    for (name, v) in
        [("ambient", m.ambient), ("diffuse", m.diffuse), ("specular", m.specular), ("shininess", m.shininess)]
    {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(format!("{name} {v} must be finite and non-negative"));
        }
    }
    if !m.color.is_finite() || m.color.min_element() < 0.0 {
        return Err(format!("color {:?} must be finite and non-negative", m.color.to_array()));
    }
    Ok(())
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
