//! Placement: a grid put into the world ([`Volume`]) by its own affine
//! ([`Grid::physical_from_index`]: spacing, origin and the file's rotation,
//! flips and shear, RAS+ for oriented files) and, composed on top, an
//! optional [`Transform`] (scale, then rotation about the box's centre, then
//! translation), with the maps between index and world space that rays
//! (the inverse) and normals (the inverse transpose) are carried through.

use crate::math::{DAffine3, DMat3, DVec3};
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
    /// Places `grid` in the world with `transform` on top of its affine
    /// (`transform` pivots about the centre of the grid's physical box).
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
