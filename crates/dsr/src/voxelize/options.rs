//! What [`voxelize`](super::voxelize) is asked for ([`VoxelizeOptions`]:
//! resolution, padding, band width) and what it returns ([`Voxelized`]: the
//! field and its warnings).

use crate::Grid;

/// Options of [`voxelize`].
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelizeOptions {
    /// Samples along the longest axis of the mesh bounds, padding included
    /// (at least `2 * padding + 2`).
    pub resolution: usize,
    /// Samples of margin beyond the mesh bounds on every side (default 2).
    pub padding: usize,
    /// Half-width of the band of exact distances, in voxels (default 3):
    /// samples farther than this from the surface hold `±band_voxels * spacing`.
    pub band_voxels: f64,
}

impl Default for VoxelizeOptions {
    fn default() -> Self {
        Self { resolution: 128, padding: 2, band_voxels: 3.0 }
    }
}

/// The result of [`voxelize`]: the field and what the caller should know.
#[derive(Clone, Debug, PartialEq)]
pub struct Voxelized {
    /// The signed distance field.
    pub grid: Grid,
    /// Recoverable oddities (an open mesh, ...), one sentence each, for the
    /// caller to show; the library never prints.
    pub warnings: Vec<String>,
}
