//! Volume statistics: value range, mean, histogram and a suggested iso value.
//!
//! # Conventions
//! * The histogram has `bins` equal-width bins over `[min, max]`; a sample
//!   equal to `max` falls in the last bin (as `numpy.histogram`). A constant
//!   volume uses the range `[min - 0.5, max + 0.5]`, again as numpy does.
//! * `suggested_iso` is Otsu's threshold: over a separate 256-bin histogram of
//!   the same range, the bin boundary that maximises the between-class
//!   variance `w0 * w1 * (mu0 - mu1)^2` of the samples below and above it.
//!   When several adjacent boundaries tie (two modes separated by empty
//!   bins), the middle of that run is taken, so a two-valued volume gets the
//!   midpoint of its two values. A constant volume gets its value.
//! * NaN samples ("no data") are counted in `nan` and left out of everything
//!   else; a volume with no finite sample has `min`, `max`, `mean` and
//!   `suggested_iso` NaN and an all-zero histogram over `[-0.5, 0.5]`.

use crate::volume::{with_samples, Sample};
use crate::Grid;

/// Summary of a grid's samples; see the [module docs](self).
#[derive(Clone, Debug, PartialEq)]
pub struct VolumeStats {
    /// Smallest finite sample.
    pub min: f32,
    /// Largest finite sample.
    pub max: f32,
    /// Mean of the finite samples.
    pub mean: f64,
    /// Number of NaN samples ("no data").
    pub nan: u64,
    /// Sample counts per bin (`bins` entries).
    pub histogram: Vec<u64>,
    /// Bin boundaries (`bins + 1` entries, increasing).
    pub bin_edges: Vec<f64>,
    /// Otsu's threshold over a 256-bin histogram: a reasonable first iso value.
    pub suggested_iso: f64,
}

/// Number of histogram bins used for Otsu's threshold.
pub const OTSU_BINS: usize = 256;

/// Computes [`VolumeStats`] with a histogram of `bins` bins (0 is treated as 1).
pub fn stats(grid: &Grid, bins: usize) -> VolumeStats {
    with_samples!(grid.samples(), d => stats_of(grid, d, bins))
}

/// [`stats`] over `grid`'s samples `data`, in their stored type.
fn stats_of<S: Sample>(grid: &Grid, data: &[S], bins: usize) -> VolumeStats {
    let (min, max) = grid.value_range();
    let nan = grid.nan_count() as u64;
    let finite = data.len() as u64 - nan;
    let mean = data.iter().filter(|v| !v.is_nan()).map(|&v| v.to_f64()).sum::<f64>() / finite as f64;
    let (lo, hi) = if finite == 0 { (-0.5, 0.5) } else { histogram_range(min, max) };
    let (histogram, bin_edges) = bin_counts(data, bins.max(1), lo, hi);
    let suggested_iso = if finite == 0 || min == max {
        min as f64
    } else {
        let (counts, edges) = bin_counts(data, OTSU_BINS, lo, hi);
        otsu(&counts, &edges).unwrap_or((lo + hi) / 2.0)
    };
    VolumeStats { min, max, mean, nan, histogram, bin_edges, suggested_iso }
}

fn histogram_range(min: f32, max: f32) -> (f64, f64) {
    let (lo, hi) = (min as f64, max as f64);
    if lo == hi {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// Counts and edges of `bins` equal bins over `[lo, hi]` (`hi > lo`); NaN
/// samples are not counted.
fn bin_counts<S: Sample>(data: &[S], bins: usize, lo: f64, hi: f64) -> (Vec<u64>, Vec<f64>) {
    debug_assert!(hi > lo && bins > 0);
    let width = hi - lo;
    let edges: Vec<f64> = (0..=bins).map(|b| lo + width * (b as f64 / bins as f64)).collect();
    let scale = bins as f64 / width;
    let mut counts = vec![0u64; bins];
    for &v in data.iter().filter(|v| !v.is_nan()) {
        let b = (((v.to_f64() - lo) * scale) as usize).min(bins - 1);
        counts[b] += 1;
    }
    (counts, edges)
}

/// Otsu's threshold for `counts` over `edges`: the upper edge of the last
/// bin of the lower class; `None` if no split separates anything.
fn otsu(counts: &[u64], edges: &[f64]) -> Option<f64> {
    let total: f64 = counts.iter().map(|&c| c as f64).sum();
    let centre = |b: usize| 0.5 * (edges[b] + edges[b + 1]);
    let sum_all: f64 = counts.iter().enumerate().map(|(b, &c)| c as f64 * centre(b)).sum();
    // Between-class variance (up to the constant factor 1/total^2) for the
    // split after bin k, k = 0 .. bins-2.
    let mut w0 = 0.0;
    let mut sum0 = 0.0;
    let mut variance = Vec::with_capacity(counts.len().saturating_sub(1));
    for (k, &c) in counts.iter().enumerate().take(counts.len().saturating_sub(1)) {
        w0 += c as f64;
        sum0 += c as f64 * centre(k);
        let w1 = total - w0;
        variance.push(if w0 > 0.0 && w1 > 0.0 {
            let d = sum0 / w0 - (sum_all - sum0) / w1;
            w0 * w1 * d * d
        } else {
            0.0
        });
    }
    let best = variance.iter().copied().fold(0.0f64, f64::max);
    if best <= 0.0 {
        return None;
    }
    // Relative tolerance for ties: the variance is flat, up to rounding,
    // across empty bins between two modes.
    let tie = best * (1.0 - 1e-9);
    let first = variance.iter().position(|&v| v >= tie)?;
    let run = variance[first..].iter().take_while(|&&v| v >= tie).count();
    let last = first + run - 1;
    Some(0.5 * (edges[first + 1] + edges[last + 1]))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn range_mean_and_histogram() {
        let g = Grid::new([4, 1, 1], vec![0.0, 1.0, 2.0, 4.0], [1.0; 3], [0.0; 3]).unwrap();
        let s = stats(&g, 4);
        assert_eq!((s.min, s.max), (0.0, 4.0));
        assert_eq!(s.mean, 1.75);
        assert_eq!(s.bin_edges, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.histogram, vec![1, 1, 1, 1]); // 4.0 falls in the last bin
        assert_eq!(s.histogram.iter().sum::<u64>(), 4);
    }

    #[test]
    fn nan_samples_are_counted_and_left_out() {
        let g = Grid::new([5, 1, 1], vec![0.0, f32::NAN, 1.0, 2.0, 4.0], [1.0; 3], [0.0; 3]).unwrap();
        let s = stats(&g, 4);
        assert_eq!((s.min, s.max, s.nan), (0.0, 4.0, 1));
        assert_eq!(s.mean, 1.75);
        assert_eq!(s.histogram, vec![1, 1, 1, 1]);
        let all = Grid::new([2, 1, 1], vec![f32::NAN; 2], [1.0; 3], [0.0; 3]).unwrap();
        let s = stats(&all, 3);
        assert_eq!((s.nan, s.histogram.iter().sum::<u64>()), (2, 0));
        assert!(s.min.is_nan() && s.mean.is_nan() && s.suggested_iso.is_nan());
    }

    #[test]
    fn constant_volume() {
        let g = Grid::new([2, 2, 2], vec![3.0; 8], [1.0; 3], [0.0; 3]).unwrap();
        let s = stats(&g, 0);
        assert_eq!(s.histogram, vec![8]);
        assert_eq!(s.bin_edges, vec![2.5, 3.5]);
        assert_eq!(s.suggested_iso, 3.0);
    }

    #[test]
    fn otsu_on_two_values_is_their_midpoint() {
        let g = Grid::from_fn([8, 8, 8], [1.0; 3], [0.0; 3], |i, _, _| if i < 3 { 10.0 } else { 110.0 }).unwrap();
        let s = stats(&g, 16);
        assert!((s.suggested_iso - 60.0).abs() < 1e-9, "{}", s.suggested_iso);
    }

    #[test]
    fn otsu_on_a_bimodal_grid_lands_between_the_modes() {
        // Background around 20 and a ball around 200, each with deterministic spread.
        let g = Grid::from_fn([32, 32, 32], [1.0; 3], [0.0; 3], |i, j, k| {
            let r2 = (i as f32 - 16.0).powi(2) + (j as f32 - 16.0).powi(2) + (k as f32 - 16.0).powi(2);
            let jitter = ((i * 7 + j * 13 + k * 29) % 21) as f32 - 10.0;
            if r2 < 100.0 {
                200.0 + 2.0 * jitter
            } else {
                20.0 + jitter
            }
        })
        .unwrap();
        let s = stats(&g, 64);
        assert!(s.suggested_iso > 30.0 && s.suggested_iso < 180.0, "{}", s.suggested_iso);
        assert_eq!(s.histogram.len(), 64);
        assert_eq!(s.bin_edges.len(), 65);
        assert_eq!(s.histogram.iter().sum::<u64>(), 32 * 32 * 32);
    }
}
