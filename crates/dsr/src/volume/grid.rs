//! [`Grid`]: the sample array with its placement in physical space, a
//! general affine map from index space (spacing, origin, and the file's
//! rotation, flips and shear).

use std::borrow::Cow;

use super::samples::{with_samples, Sample, Samples};
use crate::io::DType;
use crate::{limits, Error, Result};
use glam::{DAffine3, DVec3};
use rayon::prelude::*;

/// A regular 3D grid of samples, stored in the file's own type ([`Samples`]:
/// u8, i16, u16 or f32), placed in physical space by an affine map
/// ([`Grid::physical_from_index`]); [`Grid::new`] gives the axis-aligned one
/// of a spacing and an origin.
///
/// See the [module docs](crate::volume) for the memory layout, the
/// cell-corner convention and what a NaN sample means. (Equality compares
/// samples as `f32`s, whatever their stored types, so a grid holding NaN is
/// not equal to itself.)
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    dims: [usize; 3],
    samples: Samples,
    physical_from_index: DAffine3,
    /// How many samples are NaN, counted once at construction (the samples
    /// cannot change afterwards): the NaN-aware code paths run only when it
    /// is not zero.
    nan_count: usize,
    /// The samples' bytes, counted against the memory budget while the grid lives.
    charge: limits::Charge,
}

impl Grid {
    /// Builds a grid from `f32` samples in x-fastest order.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if a dimension is zero, `data.len()` differs
    /// from the product of `dims`, a spacing is not finite and positive, the
    /// origin is not finite, or a sample is infinite (its index is named).
    /// NaN samples are allowed: they mean "no data" and are counted
    /// ([`Grid::nan_count`]).
    pub fn new(dims: [usize; 3], data: Vec<f32>, spacing: [f64; 3], origin: [f64; 3]) -> Result<Self> {
        Self::from_samples(dims, Samples::F32(data), spacing, origin)
    }

    /// Builds a grid from samples of any stored type in x-fastest order,
    /// keeping their type.
    ///
    /// # Errors
    /// As [`Grid::new`].
    pub fn from_samples(
        dims: [usize; 3],
        samples: impl Into<Samples>,
        spacing: [f64; 3],
        origin: [f64; 3],
    ) -> Result<Self> {
        let samples = samples.into();
        if dims.contains(&0) {
            return Err(Error::invalid(format!("grid dims {dims:?} contain a zero")));
        }
        let n = limits::checked_bytes(&dims, 1, "grid")?;
        if n != samples.len() as u128 {
            return Err(Error::invalid(format!(
                "grid dims {dims:?} need {n} samples but {} were given",
                samples.len()
            )));
        }
        validate_spacing(spacing)?;
        if origin.iter().any(|o| !o.is_finite()) {
            return Err(Error::invalid(format!("origin {origin:?} is not finite")));
        }
        let nan_count = match &samples {
            Samples::F32(data) => count_nan(data, dims)?,
            _ => 0,
        };
        let physical_from_index = DAffine3::from_scale(DVec3::from(spacing)).with_translation(DVec3::from(origin));
        let charge = limits::Charge::new(samples.memory_bytes());
        Ok(Self { dims, samples, physical_from_index, nan_count, charge })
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

    /// The samples as `f32`, x fastest: borrowed for an `f32` grid, a
    /// converted copy for the others (the hot paths read
    /// [`Grid::samples`] instead).
    pub fn data(&self) -> Cow<'_, [f32]> {
        self.samples.to_f32()
    }

    /// The samples in their stored type, x fastest.
    #[inline(always)]
    pub fn samples(&self) -> &Samples {
        &self.samples
    }

    /// The stored sample type: `u8`, `i16`, `u16` (kept from the file) or
    /// `f32` (every other type, and computed grids).
    pub fn dtype(&self) -> DType {
        self.samples.dtype()
    }

    /// Consumes the grid, returning its samples as `f32` (no copy for an `f32` grid).
    pub fn into_data(self) -> Vec<f32> {
        self.samples.into_f32()
    }

    /// Physical units per voxel along the index axes i, j, k: the lengths of
    /// the columns of [`Grid::physical_from_index`].
    pub fn spacing(&self) -> DVec3 {
        let m = self.physical_from_index.matrix3;
        DVec3::new(m.x_axis.length(), m.y_axis.length(), m.z_axis.length())
    }

    /// Physical position of sample (0, 0, 0).
    pub fn origin(&self) -> DVec3 {
        self.physical_from_index.translation
    }

    /// Replaces the spacing, keeping the orientation: each column of
    /// [`Grid::physical_from_index`] gets the new length and keeps its direction.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if a component is not finite and positive.
    pub fn set_spacing(&mut self, spacing: [f64; 3]) -> Result<()> {
        validate_spacing(spacing)?;
        let m = &mut self.physical_from_index.matrix3;
        for (col, s) in [&mut m.x_axis, &mut m.y_axis, &mut m.z_axis].into_iter().zip(spacing) {
            *col = direction(*col) * s;
        }
        Ok(())
    }

    /// Replaces the origin (the affine's translation).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if a component is not finite.
    pub fn set_origin(&mut self, origin: [f64; 3]) -> Result<()> {
        if origin.iter().any(|o| !o.is_finite()) {
            return Err(Error::invalid(format!("origin {origin:?} is not finite")));
        }
        self.physical_from_index.translation = DVec3::from(origin);
        Ok(())
    }

    /// Replaces the whole map from index to physical space (rotation, flips,
    /// spacing, shear and translation).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if an entry is not finite or the matrix is
    /// singular (a zero-length or degenerate axis: it has no inverse).
    pub fn set_physical_from_index(&mut self, physical_from_index: DAffine3) -> Result<()> {
        validate_affine(&physical_from_index)?;
        self.physical_from_index = physical_from_index;
        Ok(())
    }

    /// Drops the orientation: the axis-aligned map with the same spacing
    /// (column lengths) and origin (translation). Index axis i then runs
    /// along physical +x, j along +y, k along +z.
    pub fn axis_aligned(&mut self) {
        let (spacing, origin) = (self.spacing(), self.origin());
        self.physical_from_index = DAffine3::from_scale(spacing).with_translation(origin);
    }

    /// The orientation code of [`Grid::physical_from_index`] in RAS+ terms, as
    /// nibabel's `aff2axcodes` writes it: for each index axis i, j, k the
    /// direction it points to, `R`/`L` (+x/-x), `A`/`P` (+y/-y), `S`/`I`
    /// (+z/-z); e.g. `"RAS"` (axis-aligned, positive spacing), `"LAS"`
    /// (x flipped), `"LPS"`. `"oblique"` if an axis is not along a world axis.
    pub fn orientation(&self) -> String {
        let m = self.physical_from_index.matrix3;
        let mut code = String::new();
        for col in [m.x_axis, m.y_axis, m.z_axis] {
            let a = col.abs();
            let world = if a.x >= a.y && a.x >= a.z {
                0
            } else if a.y >= a.z {
                1
            } else {
                2
            };
            let off_axis = (0..3).filter(|&c| c != world).map(|c| a[c]).fold(0.0, f64::max);
            if off_axis > ORIENTATION_TOLERANCE * a[world] {
                return "oblique".to_string();
            }
            let letters = [['R', 'L'], ['A', 'P'], ['S', 'I']][world];
            code.push(letters[usize::from(col[world] < 0.0)]);
        }
        code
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
        self.samples.get(self.index(i, j, k))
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
        let (lo, hi) = with_samples!(&self.samples, d => d
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| (lo.min(v.to_f32()), hi.max(v.to_f32()))));
        (lo <= hi).then_some((lo, hi))
    }

    /// The affine map from index space to the grid's *physical* space, the
    /// frame the file (or the caller) gave the samples in, **before** any
    /// scene placement: for files with orientation, RAS+ millimetres (see
    /// [`crate::io`]); for [`Grid::new`], `origin + spacing * index`. World
    /// space is one step further: [`crate::scene::Volume::world_from_index`]
    /// is the placement transform composed with this map.
    pub fn physical_from_index(&self) -> DAffine3 {
        self.physical_from_index
    }

    /// Axis-aligned extent of the grid's box in its physical space (see
    /// [`Grid::physical_from_index`]), before any scene placement: for an
    /// axis-aligned grid, `origin` to `origin + spacing * (dims - 1)`.
    pub fn world_bounds(&self) -> (DVec3, DVec3) {
        let d = DVec3::new((self.dims[0] - 1) as f64, (self.dims[1] - 1) as f64, (self.dims[2] - 1) as f64);
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in crate::math::box_corners(DVec3::ZERO, d) {
            let w = self.physical_from_index.transform_point3(p);
            lo = lo.min(w);
            hi = hi.max(w);
        }
        (lo, hi)
    }
}

/// The number of NaN samples of `data`.
///
/// # Errors
/// [`Error::InvalidInput`] naming the first infinite sample.
fn count_nan(data: &[f32], dims: [usize; 3]) -> Result<usize> {
    // on the bits (NaN: all-ones exponent and a non-zero mantissa; inf:
    // a zero one), in chunks small enough to stay in cache, so that each
    // count vectorises; in parallel for big grids
    let scan = |c: &[f32]| {
        let magnitude = |v: &f32| v.to_bits() & 0x7fff_ffff;
        let nan = c.iter().map(|v| u32::from(magnitude(v) > 0x7f80_0000)).sum::<u32>();
        let inf = c.iter().map(|v| u32::from(magnitude(v) == 0x7f80_0000)).sum::<u32>();
        (nan as usize, inf > 0)
    };
    let (nan_count, any_inf) = data.par_chunks(1 << 16).map(scan).reduce(|| (0, false), |a, b| (a.0 + b.0, a.1 | b.1));
    if any_inf {
        let pos = data.iter().position(|v| v.is_infinite()).unwrap_or(0);
        let (i, j, k) = (pos % dims[0], (pos / dims[0]) % dims[1], pos / (dims[0] * dims[1]));
        return Err(Error::invalid(format!(
            "sample ({i}, {j}, {k}) is {} (infinite samples are not allowed; NaN means no data)",
            data[pos]
        )));
    }
    Ok(nan_count)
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

/// Largest off-axis part of a column, relative to its main component, that
/// still counts as along a world axis in [`Grid::orientation`] (float noise
/// of a quaternion stored as `f32`).
const ORIENTATION_TOLERANCE: f64 = 1e-5;

/// The unit vector along `col`, exact for a column along a world axis (so an
/// axis-aligned grid keeps bit-exact spacing when it is replaced).
fn direction(col: DVec3) -> DVec3 {
    let nonzero = col.to_array().iter().filter(|c| **c != 0.0).count();
    if nonzero == 1 {
        DVec3::from(col.to_array().map(|c| {
            if c > 0.0 {
                1.0
            } else if c < 0.0 {
                -1.0
            } else {
                0.0
            }
        }))
    } else {
        col / col.length()
    }
}

/// Checks that `a` can place a grid: finite entries and an invertible matrix.
///
/// # Errors
/// [`Error::InvalidInput`] naming the affine otherwise.
pub(crate) fn validate_affine(a: &DAffine3) -> Result<()> {
    let m = a.matrix3;
    let finite = m.to_cols_array().iter().chain(a.translation.to_array().iter()).all(|v| v.is_finite());
    if !finite {
        return Err(Error::invalid(format!("affine {} is not finite", describe_affine(a))));
    }
    let scale = m.x_axis.length() * m.y_axis.length() * m.z_axis.length();
    if !(scale > 0.0 && m.determinant().abs() > 1e-9 * scale) {
        return Err(Error::invalid(format!(
            "affine {} is singular (determinant {}): its axes do not span 3-D space",
            describe_affine(a),
            m.determinant()
        )));
    }
    Ok(())
}

/// The 3×4 matrix `[[r00 r01 r02 t0] [...] [...]]`, rows as written in files.
fn describe_affine(a: &DAffine3) -> String {
    let m = a.matrix3;
    let t = a.translation;
    let row = |r: usize| format!("[{} {} {} {}]", m.col(0)[r], m.col(1)[r], m.col(2)[r], t[r]);
    format!("[{} {} {}]", row(0), row(1), row(2))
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
