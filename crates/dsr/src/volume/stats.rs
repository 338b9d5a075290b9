//! Volume statistics (placeholder until the io work lands).
use super::Grid;
/// Summary statistics.
pub struct VolumeStats { pub min: f32, pub max: f32, pub mean: f64, pub histogram: Vec<u64>, pub bin_edges: Vec<f64>, pub suggested_iso: f64 }
/// Placeholder.
pub fn stats(grid: &Grid, bins: usize) -> VolumeStats {
    let (min, max) = grid.value_range();
    VolumeStats { min, max, mean: 0.0, histogram: vec![0; bins], bin_edges: vec![0.0; bins + 1], suggested_iso: 0.5 * (min + max) as f64 }
}
