//! [`Grid`]: the sample array with its spacing and origin.

use crate::{limits, Error, Result};
use glam::{DAffine3, DVec3};
use rayon::prelude::*;

/// A regular 3D grid of `f32` samples with voxel spacing and origin.
///
/// See the [module docs](crate::volume) for the memory layout, the
/// cell-corner convention and what a NaN sample means. (Equality compares
/// samples as `f32`s, so a grid holding NaN is not equal to itself.)
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    dims: [usize; 3],
    data: Vec<f32>,
    spacing: DVec3,
    origin: DVec3,
    /// How many samples are NaN, counted once at construction (the samples
    /// cannot change afterwards): the NaN-aware code paths run only when it
    /// is not zero.
    nan_count: usize,
}

impl Grid {
    /// Builds a grid from samples in x-fastest order.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if a dimension is zero, `data.len()` differs
    /// from the product of `dims`, a spacing is not finite and positive, the
    /// origin is not finite, or a sample is infinite (its index is named).
    /// NaN samples are allowed: they mean "no data" and are counted
    /// ([`Grid::nan_count`]).
    pub fn new(dims: [usize; 3], data: Vec<f32>, spacing: [f64; 3], origin: [f64; 3]) -> Result<Self> {
        if dims.contains(&0) {
            return Err(Error::invalid(format!("grid dims {dims:?} contain a zero")));
        }
        let n = limits::checked_bytes(&dims, 1, "grid")?;
        if n != data.len() as u128 {
            return Err(Error::invalid(format!("grid dims {dims:?} need {n} samples but {} were given", data.len())));
        }
        validate_spacing(spacing)?;
        if origin.iter().any(|o| !o.is_finite()) {
            return Err(Error::invalid(format!("origin {origin:?} is not finite")));
        }
        // chunked so that the count vectorises, and in parallel for big grids
        let scan = |c: &[f32]| {
            c.iter().fold((0usize, false), |(nan, inf), v| (nan + v.is_nan() as usize, inf | v.is_infinite()))
        };
        let (nan_count, any_inf) =
            data.par_chunks(1 << 16).map(scan).reduce(|| (0, false), |a, b| (a.0 + b.0, a.1 | b.1));
        if any_inf {
            let pos = data.iter().position(|v| v.is_infinite()).unwrap_or(0);
            let (i, j, k) = (pos % dims[0], (pos / dims[0]) % dims[1], pos / (dims[0] * dims[1]));
            return Err(Error::invalid(format!(
                "sample ({i}, {j}, {k}) is {} (infinite samples are not allowed; NaN means no data)",
                data[pos]
            )));
        }
        Ok(Self { dims, data, spacing: DVec3::from(spacing), origin: DVec3::from(origin), nan_count })
    }

    /// Builds a grid by evaluating `f(i, j, k)` at every sample.
    ///
    /// # Errors
    /// As [`Grid::new`]; also [`Error::TooLarge`] if the grid would not fit in memory.
    pub fn from_fn(
        dims: [usize; 3],
        spacing: [f64; 3],
        origin: [f64; 3],
        mut f: impl FnMut(usize, usize, usize) -> f32,
    ) -> Result<Self> {
        let bytes = limits::checked_bytes(&dims, 4, "grid")?;
        limits::check_allocation(bytes, &format!("a {}x{}x{} grid", dims[0], dims[1], dims[2]))?;
        let mut data = Vec::with_capacity(dims.iter().product());
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    data.push(f(i, j, k));
                }
            }
        }
        Self::new(dims, data, spacing, origin)
    }

    /// Samples per axis `[nx, ny, nz]`.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Cells per axis `[nx-1, ny-1, nz-1]` (zero along an axis of one sample).
    pub fn cell_dims(&self) -> [usize; 3] {
        self.dims.map(|d| d.saturating_sub(1))
    }

    /// The samples, x fastest.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// Consumes the grid, returning its samples.
    pub fn into_data(self) -> Vec<f32> {
        self.data
    }

    /// World units per voxel along x, y, z.
    pub fn spacing(&self) -> DVec3 {
        self.spacing
    }

    /// World position of sample (0, 0, 0).
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// Replaces the spacing.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if a component is not finite and positive.
    pub fn set_spacing(&mut self, spacing: [f64; 3]) -> Result<()> {
        validate_spacing(spacing)?;
        self.spacing = DVec3::from(spacing);
        Ok(())
    }

    /// Replaces the origin.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if a component is not finite.
    pub fn set_origin(&mut self, origin: [f64; 3]) -> Result<()> {
        if origin.iter().any(|o| !o.is_finite()) {
            return Err(Error::invalid(format!("origin {origin:?} is not finite")));
        }
        self.origin = DVec3::from(origin);
        Ok(())
    }

    /// Linear index of sample `(i, j, k)`.
    #[inline(always)]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        debug_assert!(i < self.dims[0] && j < self.dims[1] && k < self.dims[2]);
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    /// The sample at `(i, j, k)`.
    #[inline(always)]
    pub fn get(&self, i: usize, j: usize, k: usize) -> f32 {
        self.data[self.index(i, j, k)]
    }

    /// How many samples are NaN ("no data").
    #[inline(always)]
    pub fn nan_count(&self) -> usize {
        self.nan_count
    }

    /// Smallest and largest sample, NaN ignored; `(NaN, NaN)` when every
    /// sample is NaN (see [`Grid::finite_range`]).
    pub fn value_range(&self) -> (f32, f32) {
        self.finite_range().unwrap_or((f32::NAN, f32::NAN))
    }

    /// Smallest and largest finite sample; `None` when every sample is NaN.
    pub fn finite_range(&self) -> Option<(f32, f32)> {
        // `f32::min` and `max` return the other operand for a NaN one
        let (lo, hi) = self.data.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        (lo <= hi).then_some((lo, hi))
    }

    /// The affine map from index space to the grid's *physical* space:
    /// `origin + spacing * index`, the frame the file (or the caller) gave the
    /// samples in, **before** any scene placement. World space is one step
    /// further: [`crate::scene::Volume::world_from_index`] is the placement
    /// transform composed with this map.
    pub fn physical_from_index(&self) -> DAffine3 {
        DAffine3::from_scale(self.spacing).with_translation(self.origin)
    }

    /// Extent of the grid in its physical space (see [`Grid::physical_from_index`]):
    /// `origin` to `origin + spacing * (dims - 1)`, before any scene placement.
    pub fn world_bounds(&self) -> (DVec3, DVec3) {
        let d = DVec3::new((self.dims[0] - 1) as f64, (self.dims[1] - 1) as f64, (self.dims[2] - 1) as f64);
        (self.origin, self.origin + self.spacing * d)
    }
}

trait WithTranslation {
    fn with_translation(self, t: DVec3) -> Self;
}

impl WithTranslation for DAffine3 {
    fn with_translation(mut self, t: DVec3) -> Self {
        self.translation = t;
        self
    }
}

fn validate_spacing(spacing: [f64; 3]) -> Result<()> {
    if spacing.iter().any(|s| !s.is_finite() || *s <= 0.0) {
        return Err(Error::invalid(format!("spacing {spacing:?} must be finite and positive along every axis")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_x_fastest() {
        let g = Grid::from_fn([3, 4, 5], [1.0; 3], [0.0; 3], |i, j, k| (i + 10 * j + 100 * k) as f32).unwrap();
        assert_eq!(g.get(2, 1, 3), 312.0);
        assert_eq!(g.data()[2 + 3 * (1 + 4 * 3)], 312.0);
    }

    #[test]
    fn refuses_bad_input() {
        assert!(Grid::new([2, 2, 2], vec![0.0; 7], [1.0; 3], [0.0; 3]).is_err());
        assert!(Grid::new([0, 2, 2], vec![], [1.0; 3], [0.0; 3]).is_err());
        assert!(Grid::new([1, 1, 1], vec![0.0], [0.0, 1.0, 1.0], [0.0; 3]).is_err());
        let e = Grid::new([2, 1, 1], vec![0.0, f32::INFINITY], [1.0; 3], [0.0; 3]).unwrap_err();
        assert!(e.to_string().contains("(1, 0, 0)") && e.to_string().contains("inf"), "{e}");
        let e = Grid::new([3, 1, 1], vec![f32::NAN, 0.0, f32::NEG_INFINITY], [1.0; 3], [0.0; 3]).unwrap_err();
        assert!(e.to_string().contains("(2, 0, 0)"), "{e}");
    }

    #[test]
    fn nan_samples_are_counted_not_refused() {
        let g = Grid::new([2, 2, 1], vec![1.0, f32::NAN, -2.0, f32::NAN], [1.0; 3], [0.0; 3]).unwrap();
        assert_eq!(g.nan_count(), 2);
        assert_eq!(g.value_range(), (-2.0, 1.0));
        assert_eq!(g.finite_range(), Some((-2.0, 1.0)));
        let all = Grid::new([2, 1, 1], vec![f32::NAN; 2], [1.0; 3], [0.0; 3]).unwrap();
        assert_eq!((all.nan_count(), all.finite_range()), (2, None));
        assert!(all.value_range().0.is_nan());
        let big = Grid::from_fn(
            [70, 40, 30],
            [1.0; 3],
            [0.0; 3],
            |i, j, k| if (i + j + k) % 7 == 0 { f32::NAN } else { 0.0 },
        )
        .unwrap();
        let want = (0..70 * 40 * 30).filter(|&n| (n % 70 + (n / 70) % 40 + n / 2800) % 7 == 0).count();
        assert_eq!(big.nan_count(), want);
        assert_eq!(Grid::new([1, 1, 1], vec![3.0], [1.0; 3], [0.0; 3]).unwrap().nan_count(), 0);
    }

    #[test]
    fn physical_from_index_uses_spacing_and_origin() {
        let g = Grid::new([2, 2, 2], vec![0.0; 8], [1.0, 2.0, 3.0], [10.0, 0.0, -1.0]).unwrap();
        let p = g.physical_from_index().transform_point3(DVec3::new(1.0, 1.0, 1.0));
        assert_eq!(p, DVec3::new(11.0, 2.0, 2.0));
    }
}
