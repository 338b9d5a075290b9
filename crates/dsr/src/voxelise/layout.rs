//! Grid sizing: where the samples of a voxelised field go (dims, isotropic
//! spacing, origin), fitted to a bounding box with a margin and centred.

use glam::DVec3;

use crate::{Error, Result};

/// Where the samples go: `dims`, isotropic `spacing`, world `origin`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Layout {
    pub dims: [usize; 3],
    pub spacing: f64,
    pub origin: DVec3,
}

impl Layout {
    /// Fits `bounds` with `padding` samples of margin and `resolution`
    /// samples along the longest axis; shorter axes are centred.
    pub(crate) fn new(bounds: (DVec3, DVec3), resolution: usize, padding: usize) -> Result<Self> {
        let (lo, hi) = bounds;
        let extent = hi - lo;
        let longest = extent.max_element();
        if !lo.is_finite() || !hi.is_finite() || extent.min_element() < 0.0 {
            return Err(Error::invalid(format!("bounds {lo} to {hi} are not a finite box")));
        }
        if longest <= 0.0 {
            return Err(Error::invalid(format!("bounds {lo} to {hi} have no extent (a single point)")));
        }
        if resolution > u32::MAX as usize || padding > u32::MAX as usize {
            return Err(Error::invalid(format!(
                "resolution {resolution} or padding {padding} is beyond any grid that fits in memory"
            )));
        }
        let min_resolution = 2 * padding + 2;
        if resolution < min_resolution {
            return Err(Error::invalid(format!(
                "resolution {resolution} is too small: with padding {padding} it must be at least {min_resolution}"
            )));
        }
        let cells = (resolution - 1 - 2 * padding) as f64;
        let spacing = longest / cells;
        let center = 0.5 * (lo + hi);
        let mut dims = [0; 3];
        let mut origin = DVec3::ZERO;
        for a in 0..3 {
            dims[a] = if extent[a] == longest {
                resolution
            } else {
                // Tolerance: extent / spacing may land a hair above an integer.
                (extent[a] / spacing - 1e-9).ceil().max(0.0) as usize + 1 + 2 * padding
            };
            origin[a] = center[a] - 0.5 * (dims[a] - 1) as f64 * spacing;
        }
        Ok(Self { dims, spacing, origin })
    }
}
