//! Constructive solid geometry on positive-inside fields.
//!
//! For fields that are positive inside and negative outside (as
//! [`super::voxelise`] and [`super::implicit`] produce), the set operations
//! are sample-wise min/max (Ricci 1973; Wyvill et al. 1999 for the field
//! view): union `max(a, b)`, intersection `min(a, b)`, difference
//! `min(a, −b)`. For signed distance fields the result is exact outside the
//! union and a bound elsewhere: its zero set is right, its magnitude may
//! overestimate the distance near the new edges. [`csg`] needs both grids on
//! the same samples; [`resample_onto`] puts one onto the other's grid first.

use glam::DVec3;
use rayon::prelude::*;

use crate::{Error, Grid, Result};

/// A boolean operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsgOp {
    /// `a ∪ b`: `max(a, b)`.
    Union,
    /// `a ∩ b`: `min(a, b)`.
    Intersection,
    /// `a − b`: `min(a, −b)`.
    Difference,
}

/// Combines two positive-inside fields sampled on the same grid.
///
/// # Errors
/// [`Error::InvalidInput`] naming both grids' dims (and spacing and origin)
/// if they differ: `dims` exactly, spacing and origin to within 1e-9 of the
/// spacing. Use [`resample_onto`] first for grids that differ.
pub fn csg(op: CsgOp, a: &Grid, b: &Grid) -> Result<Grid> {
    let tolerance = 1e-9 * a.spacing().max_element();
    let close = |p: DVec3, q: DVec3| (p - q).abs().max_element() <= tolerance;
    if a.dims() != b.dims() || !close(a.spacing(), b.spacing()) || !close(a.origin(), b.origin()) {
        return Err(Error::invalid(format!(
            "csg needs grids on the same samples: the first has dims {:?}, spacing {}, origin {}; \
             the second has dims {:?}, spacing {}, origin {} (resample one onto the other first)",
            a.dims(),
            a.spacing(),
            a.origin(),
            b.dims(),
            b.spacing(),
            b.origin()
        )));
    }
    let f: fn(f32, f32) -> f32 = match op {
        CsgOp::Union => f32::max,
        CsgOp::Intersection => f32::min,
        CsgOp::Difference => |a, b| a.min(-b),
    };
    let data = a.data().par_iter().zip(b.data().par_iter()).map(|(&x, &y)| f(x, y)).collect();
    Grid::new(a.dims(), data, a.spacing().to_array(), a.origin().to_array())
}

/// Resamples `src` onto the samples of `like` (its dims, spacing and origin),
/// by trilinear interpolation in world space. Points outside `src`'s box get
/// `src`'s minimum value: "outside" for a positive-inside field, so an object
/// never extends beyond the grid it was sampled on.
pub fn resample_onto(src: &Grid, like: &Grid) -> Grid {
    let outside = src.value_range().0;
    let [nx, ny, _] = like.dims();
    let (origin, spacing) = (like.origin(), like.spacing());
    let mut data = vec![0f32; like.data().len()];
    data.par_chunks_mut(nx * ny).enumerate().for_each(|(k, slice)| {
        for (s, v) in slice.iter_mut().enumerate() {
            let p = origin + spacing * DVec3::new((s % nx) as f64, (s / nx) as f64, k as f64);
            *v = trilinear(src, p).unwrap_or(outside);
        }
    });
    // Cannot fail: dims, spacing and origin come from a valid grid, and
    // trilinear interpolation of finite samples is finite.
    Grid::new(like.dims(), data, spacing.to_array(), origin.to_array())
        .expect("resampled grid has valid dims and finite samples")
}

/// Trilinear interpolation of `g` at world point `p`; `None` outside its box
/// (a tolerance of 1e-6 voxel admits points on the faces).
fn trilinear(g: &Grid, p: DVec3) -> Option<f32> {
    const EDGE: f64 = 1e-6;
    let q = (p - g.origin()) / g.spacing();
    let dims = g.dims();
    let mut base = [0usize; 3];
    let mut frac = [0f64; 3];
    for a in 0..3 {
        let last = (dims[a] - 1) as f64;
        if !(q[a] >= -EDGE && q[a] <= last + EDGE) {
            return None;
        }
        let c = q[a].clamp(0.0, last);
        // The cell's lower corner; the last sample uses the cell below it.
        let i = (c.floor() as usize).min(dims[a].saturating_sub(2));
        base[a] = i;
        frac[a] = (c - i as f64).clamp(0.0, 1.0);
    }
    let mut v = 0.0;
    for corner in 0..8 {
        let mut w = 1.0;
        let mut idx = [0usize; 3];
        for a in 0..3 {
            let up = (corner >> a) & 1 == 1;
            w *= if up { frac[a] } else { 1.0 - frac[a] };
            idx[a] = (base[a] + usize::from(up)).min(dims[a] - 1);
        }
        if w != 0.0 {
            v += w * f64::from(g.get(idx[0], idx[1], idx[2]));
        }
    }
    Some(v as f32)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::voxelise::implicit::{voxelise_implicit, Implicit};

    fn bounds() -> (DVec3, DVec3) {
        (DVec3::new(-2.0, -1.5, -1.5), DVec3::new(2.0, 1.5, 1.5))
    }

    fn sphere(x: f64) -> Grid {
        voxelise_implicit(&Implicit::Sphere { center: DVec3::new(x, 0.0, 0.0), radius: 1.0 }, bounds(), 41).unwrap()
    }

    /// The grid value at world point `p` (a sample).
    fn at(g: &Grid, p: DVec3) -> f32 {
        let q = ((p - g.origin()) / g.spacing()).round();
        g.get(q.x as usize, q.y as usize, q.z as usize)
    }

    #[test]
    fn boolean_ops_on_two_spheres() {
        let (a, b) = (sphere(-0.5), sphere(0.5));
        let only_a = DVec3::new(-1.2, 0.0, 0.0);
        let both = DVec3::ZERO;
        let only_b = DVec3::new(1.2, 0.0, 0.0);
        let neither = DVec3::new(0.0, 1.3, 0.0);
        let expect = [
            (CsgOp::Union, [true, true, true, false]),
            (CsgOp::Intersection, [false, true, false, false]),
            (CsgOp::Difference, [true, false, false, false]),
        ];
        for (op, inside) in expect {
            let g = csg(op, &a, &b).unwrap();
            for (p, want) in [only_a, both, only_b, neither].into_iter().zip(inside) {
                assert_eq!(at(&g, p) > 0.0, want, "{op:?} at {p}");
            }
        }
    }

    #[test]
    fn mismatched_grids_are_refused_naming_both_dims() {
        let a = sphere(0.0);
        let b = voxelise_implicit(&Implicit::Sphere { center: DVec3::ZERO, radius: 1.0 }, bounds(), 21).unwrap();
        let e = csg(CsgOp::Union, &a, &b).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("[41, 31, 31]") && msg.contains("[21, 16, 16]"), "{msg}");
    }

    #[test]
    fn resampling_makes_grids_combinable() {
        let a = sphere(-0.5);
        let coarse = voxelise_implicit(
            &Implicit::Sphere { center: DVec3::new(0.5, 0.0, 0.0), radius: 1.0 },
            (DVec3::new(-1.0, -1.2, -1.2), DVec3::new(2.0, 1.2, 1.2)),
            25,
        )
        .unwrap();
        let b = resample_onto(&coarse, &a);
        assert_eq!((b.dims(), b.spacing(), b.origin()), (a.dims(), a.spacing(), a.origin()));
        // Inside the coarse grid, a linear-ish field is reproduced closely.
        let p = DVec3::new(0.5, 0.0, 0.0);
        assert!((at(&b, p) - 1.0).abs() < 0.05, "{}", at(&b, p));
        // Outside the coarse grid: its minimum.
        assert_eq!(at(&b, DVec3::new(-1.8, 0.0, 0.0)), coarse.value_range().0);
        let u = csg(CsgOp::Union, &a, &b).unwrap();
        assert!(at(&u, DVec3::new(1.2, 0.0, 0.0)) > 0.0 && at(&u, DVec3::new(-1.2, 0.0, 0.0)) > 0.0);
        // Resampling onto itself is the identity (to rounding).
        let same = resample_onto(&a, &a);
        let diff = same.data().iter().zip(a.data().iter()).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
        assert!(diff < 1e-6, "{diff}");
    }
}
