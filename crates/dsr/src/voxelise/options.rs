//! What [`voxelise`](super::voxelise) is asked for ([`VoxeliseOptions`]:
//! resolution, padding, band width) and what it returns ([`Voxelised`]: the
//! field and its warnings).

use crate::Grid;

/// Options of [`voxelise`](super::voxelise()).
#[derive(Clone, Debug, PartialEq)]
pub struct VoxeliseOptions {
    /// Samples along the longest axis of the mesh bounds, padding included
    /// (at least `2 * padding + 2`).
    pub resolution: usize,
    /// Samples of margin beyond the mesh bounds on every side (default 2).
    pub padding: usize,
    /// Half-width of the band of exact distances, in voxels (default 3):
    /// samples farther than this from the surface hold `±band_voxels * spacing`.
    pub band_voxels: f64,
}

impl Default for VoxeliseOptions {
    fn default() -> Self {
        Self { resolution: 128, padding: 2, band_voxels: 3.0 }
    }
}

/// The result of [`voxelise`](super::voxelise()): the field and what the caller should know.
#[derive(Clone, Debug, PartialEq)]
pub struct Voxelised {
    /// The signed distance field.
    pub grid: Grid,
    /// Recoverable oddities (an open mesh, ...), one sentence each, for the
    /// caller to show; the library never prints.
    pub warnings: Vec<String>,
}
