//! The B-spline prefilter behind `[volumes.NAME] smooth = true` (issue 17
//! item 2's `smooth_surface`): the surface of a stair-stepped field (a 0/1
//! label mask, a thresholded segmentation) follows the uniform cubic
//! B-spline whose control points are the samples, instead of their
//! trilinear interpolant.
//!
//! At the grid points that spline takes the values `(c[i-1] + 4·c[i] +
//! c[i+1]) / 6` along each axis (the B-spline's weights at integer knots),
//! so the filter replaces every sample by the separable [1 4 1]/6 average
//! of its neighbourhood; the renderer then interpolates those values
//! trilinearly, which matches the spline at the samples and approximates it
//! between them. Faces repeat their edge sample. A NaN neighbour ("no
//! data") is left out and the remaining weights renormalised; a NaN sample
//! stays NaN, so no data never gains a value.
//!
//! The filter moves surfaces by a fraction of a voxel where the field
//! curves (a sphere's surface shrinks by about its curvature times the
//! spline's variance, 1/3 voxel² per axis): use it for masks and stairs, not
//! where the file's isosurface is the measurement.

use super::Grid;
use crate::Result;

/// The samples of `grid` replaced by their separable [1 4 1]/6 average (see
/// the module docs), on the same points and affine.
///
/// # Errors
/// Those of [`Grid::new`] (the memory budget for the new samples).
pub fn bspline_prefilter(grid: &Grid) -> Result<Grid> {
    let dims = grid.dims();
    let mut data = grid.data().to_vec();
    let stride = [1, dims[0], dims[0] * dims[1]];
    let mut line = Vec::new();
    for axis in 0..3 {
        let n = dims[axis];
        let (s, others) = (stride[axis], [(axis + 1) % 3, (axis + 2) % 3]);
        for b in 0..dims[others[1]] {
            for a in 0..dims[others[0]] {
                let start = a * stride[others[0]] + b * stride[others[1]];
                line.clear();
                line.extend((0..n).map(|i| data[start + i * s]));
                for i in 0..n {
                    let c = line[i];
                    if c.is_nan() {
                        continue;
                    }
                    let (l, r) = (line[i.saturating_sub(1)], line[(i + 1).min(n - 1)]);
                    let (mut sum, mut w) = (4.0 * c as f64, 4.0);
                    for v in [l, r] {
                        if !v.is_nan() {
                            sum += v as f64;
                            w += 1.0;
                        }
                    }
                    data[start + i * s] = (sum / w) as f32;
                }
            }
        }
    }
    let mut out = Grid::new(dims, data, grid.spacing().to_array(), grid.origin().to_array())?;
    out.set_physical_from_index(grid.physical_from_index())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_field_is_unchanged_inside_and_a_step_is_smoothed() {
        let g = Grid::from_fn([5, 4, 3], [1.0; 3], [0.0; 3], |i, j, k| (2 * i + j + 3 * k) as f32).unwrap();
        let f = bspline_prefilter(&g).unwrap();
        // away from the faces a linear field is its own B-spline
        assert_eq!(f.get(2, 1, 1), g.get(2, 1, 1));
        assert_eq!(f.get(3, 2, 1), g.get(3, 2, 1));
        let step = Grid::from_fn([4, 3, 3], [1.0; 3], [0.0; 3], |i, _, _| if i >= 2 { 1.0 } else { 0.0 }).unwrap();
        let f = bspline_prefilter(&step).unwrap();
        assert!((f.get(1, 1, 1) - 1.0 / 6.0).abs() < 1e-6 && (f.get(2, 1, 1) - 5.0 / 6.0).abs() < 1e-6);
        assert_eq!((f.get(0, 0, 0), f.get(3, 2, 2)), (0.0, 1.0));
        assert_eq!(f.physical_from_index(), step.physical_from_index());
    }

    #[test]
    fn no_data_stays_no_data_and_is_left_out_of_its_neighbours() {
        let mut d = vec![1.0f32; 27];
        d[13] = f32::NAN; // the centre of 3×3×3
        d[12] = 4.0;
        let g = Grid::new([3, 3, 3], d, [1.0; 3], [0.0; 3]).unwrap();
        let f = bspline_prefilter(&g).unwrap();
        assert!(f.get(1, 1, 1).is_nan());
        assert!(f.data().iter().filter(|v| v.is_nan()).count() == 1);
        assert!(f.data().iter().all(|v| v.is_nan() || v.is_finite()));
    }
}
