//! Placement: a grid put into the world ([`Volume`]) by its own affine
//! ([`Grid::physical_from_index`]: spacing, origin and the file's rotation,
//! flips and shear, RAS+ for oriented files) and, composed on top, an
//! optional [`Transform`] (scale, then rotation about the box's centre, then
//! translation), with the maps between index and world space that rays
//! (the inverse) and normals (the inverse transpose) are carried through.

use crate::math::{DAffine3, DMat3, DVec3};
use crate::scene::check::{self, MIN_VOXEL, WORLD_LIMIT};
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
    /// [`Error::InvalidInput`] naming the key: a zero, negative or
    /// non-finite scale, a rotation that is not finite, or a translation
    /// that is not finite or beyond [`WORLD_LIMIT`].
    pub fn matrix(&self, pivot: DVec3) -> Result<DAffine3> {
        if !(self.scale > 0.0 && self.scale.is_finite()) {
            return Err(Error::invalid(format!("transform.scale {} must be positive and finite", self.scale)));
        }
        if !self.rotate_degrees.is_finite() {
            return Err(Error::invalid(format!(
                "transform.rotate {:?} must be finite (degrees)",
                self.rotate_degrees.to_array()
            )));
        }
        check::position("transform.translate", self.translate).map_err(Error::InvalidInput)?;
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
    /// Places `grid` in the world with `transform` on top of its affine
    /// (`transform` pivots about the centre of the grid's physical box).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an invalid transform, a grid with fewer
    /// than two samples along an axis (it has no cells), a box (from the
    /// grid's spacing and origin, or after the transform) that reaches
    /// beyond [`WORLD_LIMIT`], or a voxel narrower than [`MIN_VOXEL`] in
    /// world units: each names the keys that set it.
    pub fn new(name: impl Into<String>, grid: Arc<Grid>, transform: &Transform) -> Result<Self> {
        let name = name.into();
        if grid.dims().iter().any(|&d| d < 2) {
            return Err(Error::invalid(format!(
                "volume {name:?}: dims {:?} need at least 2 samples along every axis",
                grid.dims()
            )));
        }
        let (lo, hi) = grid.world_bounds();
        within_world(lo, hi).map_err(|b| {
            Error::invalid(format!(
                "spacing and origin place the volume's box at {b}, beyond the world limit ±{WORLD_LIMIT:e}"
            ))
        })?;
        let world_from_index = transform.matrix(0.5 * (lo + hi))? * grid.physical_from_index();
        let index_from_world = world_from_index.inverse();
        let lin = world_from_index.matrix3;
        let normal_from_index = lin.inverse().transpose();
        let min_spacing_world = grid.spacing().min_element() * transform.scale;
        if min_spacing_world.is_nan() || min_spacing_world < MIN_VOXEL {
            return Err(Error::invalid(format!(
                "a voxel of {min_spacing_world:e} world units (spacing × transform.scale) is below the limit of \
                 {MIN_VOXEL:e}"
            )));
        }
        let vol = Self { name, grid, world_from_index, index_from_world, normal_from_index, min_spacing_world };
        let (lo, hi) = vol.world_bounds();
        within_world(lo, hi).map_err(|b| {
            Error::invalid(format!("transform places the volume's box at {b}, beyond the world limit ±{WORLD_LIMIT:e}"))
        })?;
        let maps = [vol.index_from_world.matrix3, vol.normal_from_index];
        if !(maps.iter().all(|m| m.is_finite()) && vol.index_from_world.translation.is_finite()) {
            return Err(Error::invalid("the volume's placement (spacing, origin, transform) cannot be inverted"));
        }
        Ok(vol)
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

    /// The smallest voxel edge in world units (the shortest column of the
    /// affine, times the transform's scale).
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

/// `Ok` if the box `[lo, hi]` is finite and within [`WORLD_LIMIT`]; else
/// the box, printed for a message.
fn within_world(lo: DVec3, hi: DVec3) -> std::result::Result<(), String> {
    if check::position("", lo).is_ok() && check::position("", hi).is_ok() {
        Ok(())
    } else {
        Err(format!("{:?} to {:?}", lo.to_array(), hi.to_array()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn place(spacing: f64, origin: f64, t: Transform) -> Result<Volume> {
        let g = Grid::from_fn([4, 4, 4], [spacing; 3], [origin; 3], |i, _, _| i as f32)?;
        Volume::new("v", Arc::new(g), &t)
    }

    #[test]
    fn placements_that_overflow_or_turn_nan_are_refused_naming_the_key() {
        let t = Transform::default();
        let e = |r: Result<Volume>| r.unwrap_err().to_string();
        assert!(e(place(1e307, 0.0, t)).starts_with("spacing and origin place the volume's box at"));
        assert!(e(place(1.0, 1e308, t)).starts_with("spacing and origin"));
        assert!(e(place(1.0, 0.0, Transform { scale: 1e308, ..t })).starts_with("transform places"));
        assert!(e(place(1.0, 0.0, Transform { scale: f64::NAN, ..t })).starts_with("transform.scale NaN"));
        let nan_rotate = Transform { rotate_degrees: DVec3::new(f64::NAN, 0.0, 0.0), ..t };
        assert!(e(place(1.0, 0.0, nan_rotate)).starts_with("transform.rotate [NaN"));
        let inf_rotate = Transform { rotate_degrees: DVec3::new(0.0, f64::INFINITY, 0.0), ..t };
        assert!(e(place(1.0, 0.0, inf_rotate)).starts_with("transform.rotate"));
        let far = Transform { translate: DVec3::new(0.0, 0.0, 1e308), ..t };
        assert!(e(place(1.0, 0.0, far)).starts_with("transform.translate"));
        assert!(e(place(1e-31, 0.0, t)).starts_with("a voxel of 1e-31 world units"));
        assert!(e(place(1.0, 0.0, Transform { scale: 1e-300, ..t })).starts_with("a voxel of"));
        // extreme but legal
        for v in [place(1e-30, 0.0, t), place(1e25, -1e29, t), place(1.0, 0.0, Transform { scale: 1e20, ..t })] {
            let v = v.unwrap();
            assert!(v.index_from_world().matrix3.is_finite() && v.normal_from_index().is_finite());
        }
    }
}
