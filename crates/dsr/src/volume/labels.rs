//! Label maps (segmentations): grids whose samples are integer labels, one
//! per structure. [`label_counts`] lists the labels present and
//! [`label_field`] derives, for a set of labels, the field whose isosurface
//! at 0.5 bounds the voxels carrying them (1 on those samples, 0 elsewhere,
//! interpolated trilinearly as every field is), on the same samples and
//! affine as the label map.
//!
//! NaN samples (no data) stay NaN; any other sample must be an integer.

use std::collections::BTreeMap;

use crate::{Error, Grid, Result};

/// The first sample of `grid` that is neither NaN nor an integer: its
/// index `(i, j, k)` and value.
fn first_non_integer(grid: &Grid) -> Option<([usize; 3], f32)> {
    if grid.dtype() != crate::io::DType::F32 {
        return None; // integer samples
    }
    let [nx, ny, _] = grid.dims();
    grid.data().iter().position(|v| !v.is_nan() && v.fract() != 0.0 || v.is_infinite()).map(|p| {
        let v = grid.data()[p];
        ([p % nx, (p / nx) % ny, p / (nx * ny)], v)
    })
}

/// Refuses a grid holding a sample that is neither NaN nor an integer.
fn check_integer(grid: &Grid) -> Result<()> {
    match first_non_integer(grid) {
        Some(([i, j, k], v)) => {
            Err(Error::invalid(format!("not a label map: sample ({i}, {j}, {k}) is {v}, not an integer")))
        }
        None => Ok(()),
    }
}

/// The distinct labels of `grid` with their sample counts, in increasing
/// order (NaN samples are left out).
///
/// # Errors
/// [`Error::InvalidInput`] naming the first sample that is not an integer.
pub fn label_counts(grid: &Grid) -> Result<BTreeMap<i64, u64>> {
    check_integer(grid)?;
    let mut counts = BTreeMap::new();
    for &v in grid.data().iter() {
        if !v.is_nan() {
            *counts.entry(v as i64).or_insert(0u64) += 1;
        }
    }
    Ok(counts)
}

/// The indicator field of `labels` over `grid`: 1.0 where a sample is one of
/// them, 0.0 where it is another, NaN where it is NaN; same dims and affine.
/// Its isosurface at 0.5 (`iso = 0.5`) is the boundary of those samples.
/// Also returns the labels that occur nowhere in `grid` (their surface is
/// empty; the caller warns).
///
/// # Errors
/// [`Error::InvalidInput`] for a label that is not an integer (or beyond
/// ±2^24, where `f32` samples stop being exact) and for a grid with a
/// non-integer sample (see [`label_counts`]).
pub fn label_field(grid: &Grid, labels: &[f64]) -> Result<(Grid, Vec<i64>)> {
    const EXACT: f64 = 16_777_216.0;
    for &l in labels {
        if !(l.is_finite() && l.fract() == 0.0 && l.abs() <= EXACT) {
            return Err(Error::invalid(format!("label {l} is not an integer (in ±2^24)")));
        }
    }
    check_integer(grid)?;
    let wanted: Vec<f32> = labels.iter().map(|&l| l as f32).collect();
    let mut found = vec![false; wanted.len()];
    let data: Vec<f32> = grid
        .data()
        .iter()
        .map(|&v| {
            if v.is_nan() {
                return f32::NAN;
            }
            match wanted.iter().position(|&l| l == v) {
                Some(p) => {
                    found[p] = true;
                    1.0
                }
                None => 0.0,
            }
        })
        .collect();
    let s = grid.spacing();
    let mut field = Grid::new(grid.dims(), data, s.to_array(), grid.origin().to_array())?;
    field.set_physical_from_index(grid.physical_from_index())?;
    let missing = labels.iter().zip(&found).filter(|(_, &f)| !f).map(|(&l, _)| l as i64).collect();
    Ok((field, missing))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg() -> Grid {
        // labels 0, 2 and 5 along x, a NaN at the end
        let mut g = Grid::from_fn([4, 2, 2], [1.0; 3], [0.0; 3], |i, _, _| [0.0, 2.0, 5.0, 5.0][i]).unwrap();
        let mut d = g.clone().into_data();
        d[15] = f32::NAN;
        g = Grid::new([4, 2, 2], d, [1.0; 3], [0.0; 3]).unwrap();
        g
    }

    #[test]
    fn counts_list_each_label_once_in_order_without_nan() {
        let c = label_counts(&seg()).unwrap();
        assert_eq!(c.into_iter().collect::<Vec<_>>(), vec![(0, 4), (2, 4), (5, 7)]);
    }

    #[test]
    fn the_field_is_one_on_the_labels_and_keeps_the_affine() {
        let g = seg();
        let (f, missing) = label_field(&g, &[2.0, 9.0]).unwrap();
        assert_eq!(missing, vec![9]);
        assert_eq!(f.physical_from_index(), g.physical_from_index());
        assert_eq!((f.get(0, 0, 0), f.get(1, 0, 0), f.get(2, 1, 1)), (0.0, 1.0, 0.0));
        assert!(f.get(3, 1, 1).is_nan());
    }

    #[test]
    fn non_integer_labels_and_data_are_refused() {
        assert!(label_field(&seg(), &[2.5]).unwrap_err().to_string().contains("label 2.5 is not an integer"));
        let g = Grid::from_fn([2, 2, 2], [1.0; 3], [0.0; 3], |i, _, _| i as f32 * 0.5).unwrap();
        let e = label_counts(&g).unwrap_err().to_string();
        assert_eq!(e, "not a label map: sample (1, 0, 0) is 0.5, not an integer");
        assert!(label_field(&g, &[1.0]).is_err());
    }
}
