//! Implicit models sampled onto grids: sphere, torus, gyroid, soft blobs.
//!
//! Every field is **positive inside, negative outside, zero on the surface**,
//! like the voxelised meshes, so the renderer shows them at iso value 0:
//!
//! * [`Implicit::Sphere`]: signed distance `radius − |p − center|` (world units).
//! * [`Implicit::Torus`]: signed distance `minor − |(ρ − major, z)|`, with `ρ`
//!   the distance from the z axis through `center` and `z` the height above
//!   `center` (world units).
//! * [`Implicit::Gyroid`]: a sheet of thickness `thickness` (world units)
//!   around Schoen's gyroid `g(x) = sin x cos y + sin y cos z + sin z cos x`,
//!   `x = 2π p / scale`, so `scale` is the period (the side of one unit cell).
//!   The field is `thickness/2 − |g| / |∇g|`: the first-order distance
//!   estimate to `g = 0`, exact to first order near the sheet, with the
//!   estimate capped at `scale/4` where `∇g` vanishes.
//! * [`Implicit::Blobs`]: soft objects of Wyvill, McPheeters and Wyvill,
//!   *Data structure for soft objects* (The Visual Computer, 1986): each blob
//!   contributes `strength · C(r)` with
//!   `C(r) = 1 − 4/9 (r/R)^6 + 17/9 (r/R)^4 − 22/9 (r/R)^2` for `r < R` (so
//!   `C(0) = 1`, `C(R/2) = ½`, `C(R) = 0` with zero slope), 0 beyond; the
//!   field is the sum minus `threshold`. Not a distance: its units are those
//!   of `strength`. Nearby blobs merge smoothly where their contributions add
//!   up past the threshold.

use std::f64::consts::PI;

use glam::DVec3;
use rayon::prelude::*;

use super::Layout;
use crate::{limits, Error, Grid, Result};

/// One soft-object blob (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct Blob {
    /// Centre (world units).
    pub center: DVec3,
    /// Radius of influence `R`: the blob contributes nothing beyond it.
    pub radius: f64,
    /// Weight of the contribution (negative subtracts).
    pub strength: f64,
}

/// An analytic model, positive inside (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub enum Implicit {
    /// A ball.
    Sphere {
        /// Centre (world units).
        center: DVec3,
        /// Radius (world units).
        radius: f64,
    },
    /// A torus around the z axis through `center`.
    Torus {
        /// Centre (world units).
        center: DVec3,
        /// Distance from the axis to the centre of the tube.
        major: f64,
        /// Radius of the tube.
        minor: f64,
    },
    /// A gyroid sheet filling space.
    Gyroid {
        /// Period: side of one unit cell (world units).
        scale: f64,
        /// Sheet thickness (world units).
        thickness: f64,
    },
    /// A sum of soft-object blobs minus a threshold.
    Blobs {
        /// The blobs.
        blobs: Vec<Blob>,
        /// The iso level of the summed field that becomes the surface.
        threshold: f64,
    },
}

/// The Wyvill–McPheeters–Wyvill falloff `C(r)` for radius `big_r`.
#[inline]
pub fn soft_falloff(r: f64, big_r: f64) -> f64 {
    if r >= big_r {
        return 0.0;
    }
    let x = (r / big_r).powi(2);
    1.0 - 4.0 / 9.0 * x * x * x + 17.0 / 9.0 * x * x - 22.0 / 9.0 * x
}

impl Implicit {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the first parameter that is not finite
    /// or not positive where it must be.
    pub fn validate(&self) -> Result<()> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::invalid(format!("{name} must be finite, not {v}")))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(format!("{name} must be finite and positive, not {v}")))
            }
        };
        let point = |name: &str, p: DVec3| {
            if p.is_finite() {
                Ok(())
            } else {
                Err(Error::invalid(format!("{name} {p} must be finite")))
            }
        };
        match self {
            Implicit::Sphere { center, radius } => {
                point("sphere center", *center)?;
                positive("sphere radius", *radius)
            }
            Implicit::Torus { center, major, minor } => {
                point("torus center", *center)?;
                positive("torus major radius", *major)?;
                positive("torus minor radius", *minor)
            }
            Implicit::Gyroid { scale, thickness } => {
                positive("gyroid scale", *scale)?;
                positive("gyroid thickness", *thickness)
            }
            Implicit::Blobs { blobs, threshold } => {
                if blobs.is_empty() {
                    return Err(Error::invalid("blobs: at least one blob is needed"));
                }
                for (i, b) in blobs.iter().enumerate() {
                    point(&format!("blob {i} center"), b.center)?;
                    positive(&format!("blob {i} radius"), b.radius)?;
                    finite(&format!("blob {i} strength"), b.strength)?;
                }
                finite("blobs threshold", *threshold)
            }
        }
    }

    /// The field at world point `p` (positive inside).
    pub fn eval(&self, p: DVec3) -> f64 {
        match self {
            Implicit::Sphere { center, radius } => radius - (p - *center).length(),
            Implicit::Torus { center, major, minor } => {
                let q = p - *center;
                minor - (q.truncate().length() - major).hypot(q.z)
            }
            Implicit::Gyroid { scale, thickness } => {
                let k = 2.0 * PI / scale;
                let (sx, cx) = (k * p.x).sin_cos();
                let (sy, cy) = (k * p.y).sin_cos();
                let (sz, cz) = (k * p.z).sin_cos();
                let g = sx * cy + sy * cz + sz * cx;
                let grad = k * DVec3::new(cx * cy - sz * sx, cy * cz - sx * sy, cz * cx - sy * sz);
                let cap = scale / 4.0;
                let grad_len = grad.length();
                let estimate = if grad_len * cap > g.abs() { g.abs() / grad_len } else { cap };
                thickness / 2.0 - estimate
            }
            Implicit::Blobs { blobs, threshold } => {
                blobs.iter().map(|b| b.strength * soft_falloff((p - b.center).length(), b.radius)).sum::<f64>()
                    - threshold
            }
        }
    }
}

/// Samples `model` on a grid covering `bounds` (world units), with
/// `resolution` samples along the longest axis and isotropic spacing
/// `longest / (resolution − 1)`; shorter axes get the samples their extent
/// needs, centred. The first sample is at `bounds.0` along the longest axis.
///
/// # Errors
/// [`Error::InvalidInput`] for invalid model parameters, bounds that are not
/// a finite box with extent, or `resolution < 2`; [`Error::TooLarge`] if the
/// grid would not fit in memory.
pub fn voxelise_implicit(model: &Implicit, bounds: (DVec3, DVec3), resolution: usize) -> Result<Grid> {
    model.validate()?;
    let layout = Layout::new(bounds, resolution, 0)?;
    let [nx, ny, nz] = layout.dims;
    let what = format!("a {nx}x{ny}x{nz} grid");
    limits::check_allocation(limits::checked_bytes(&layout.dims, 4, &what)?, &what)?;
    let h = layout.spacing;
    let mut values = vec![0f32; nx * ny * nz];
    values.par_chunks_mut(nx * ny).enumerate().for_each(|(k, slice)| {
        for (s, v) in slice.iter_mut().enumerate() {
            let p = layout.origin + h * DVec3::new((s % nx) as f64, (s / nx) as f64, k as f64);
            *v = model.eval(p) as f32;
        }
    });
    Grid::new(layout.dims, values, [h; 3], layout.origin.to_array())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn cube(half: f64) -> (DVec3, DVec3) {
        (DVec3::splat(-half), DVec3::splat(half))
    }

    #[test]
    fn sphere_is_positive_inside_and_zero_on_the_radius() {
        let c = DVec3::new(0.5, 0.0, 0.0);
        let s = Implicit::Sphere { center: c, radius: 1.0 };
        assert!((s.eval(c) - 1.0).abs() < 1e-12);
        assert!(s.eval(c + DVec3::new(0.6, 0.8, 0.0)).abs() < 1e-12);
        assert!(s.eval(c + DVec3::splat(2.0)) < 0.0);

        let g = voxelise_implicit(&s, cube(2.0), 41).unwrap();
        assert_eq!(g.dims(), [41, 41, 41]);
        assert!((g.spacing().x - 0.1).abs() < 1e-12);
        // Sample (25, 20, 20) is at x = 0.5 = the centre.
        assert!((g.get(25, 20, 20) - 1.0).abs() < 1e-6);
        // Sample (35, 20, 20) is at x = 1.5, on the sphere.
        assert!(g.get(35, 20, 20).abs() < 1e-6);
        assert!(g.get(0, 0, 0) < 0.0);
    }

    #[test]
    fn torus_has_a_hole() {
        let t = Implicit::Torus { center: DVec3::ZERO, major: 1.0, minor: 0.25 };
        assert!((t.eval(DVec3::X) - 0.25).abs() < 1e-12);
        assert!(t.eval(DVec3::ZERO) < 0.0);
        assert!(t.eval(DVec3::new(0.0, 1.25, 0.0)).abs() < 1e-12);
        assert!(t.eval(DVec3::new(0.0, 1.0, 0.2)) > 0.0);
    }

    #[test]
    fn gyroid_sheet_is_thin_and_periodic() {
        let gy = Implicit::Gyroid { scale: 2.0, thickness: 0.2 };
        // g = 0 at the origin: inside the sheet, by half the thickness.
        assert!((gy.eval(DVec3::ZERO) - 0.1).abs() < 1e-12);
        let p = DVec3::new(0.3, 0.7, 0.1);
        assert!((gy.eval(p) - gy.eval(p + DVec3::new(2.0, -4.0, 6.0))).abs() < 1e-9);
        // At p = scale/8 (1, 1, 1), g = 1.5 is its maximum and ∇g = 0: outside.
        assert!(gy.eval(DVec3::splat(0.25)) < 0.0);
        let g = voxelise_implicit(&gy, cube(1.0), 33).unwrap();
        let (lo, hi) = g.value_range();
        assert!(lo < 0.0 && hi > 0.0 && hi <= 0.1 + 1e-6);
    }

    #[test]
    fn blobs_merge_when_close_and_stay_apart_when_far() {
        assert!((soft_falloff(0.0, 2.0) - 1.0).abs() < 1e-12);
        assert!((soft_falloff(1.0, 2.0) - 0.5).abs() < 1e-12);
        assert!(soft_falloff(2.0, 2.0).abs() < 1e-12 && soft_falloff(3.0, 2.0) == 0.0);
        let pair = |gap: f64| Implicit::Blobs {
            blobs: vec![
                Blob { center: DVec3::new(-gap / 2.0, 0.0, 0.0), radius: 1.0, strength: 1.0 },
                Blob { center: DVec3::new(gap / 2.0, 0.0, 0.0), radius: 1.0, strength: 1.0 },
            ],
            threshold: 0.5,
        };
        // Each blob alone reaches the threshold at r = R/2 = 0.5: at a gap of
        // 1.2 the midpoint (0.6 from each) is outside alone but inside together.
        assert!(soft_falloff(0.6, 1.0) < 0.5);
        assert!(pair(1.2).eval(DVec3::ZERO) > 0.0, "close blobs merge");
        assert!(pair(3.0).eval(DVec3::ZERO) < 0.0, "far blobs stay apart");
        assert!(pair(3.0).eval(DVec3::new(1.5, 0.0, 0.0)) > 0.0);
    }

    #[test]
    fn invalid_models_and_bounds_are_refused() {
        let s = Implicit::Sphere { center: DVec3::ZERO, radius: 1.0 };
        assert!(voxelise_implicit(&s, cube(1.0), 1).is_err());
        assert!(voxelise_implicit(&s, (DVec3::ONE, DVec3::ZERO), 8).is_err());
        assert!(voxelise_implicit(&s, (DVec3::ZERO, DVec3::ZERO), 8).is_err());
        assert!(voxelise_implicit(&s, cube(1.0), 1 << 22).is_err());
        for bad in [
            Implicit::Sphere { center: DVec3::ZERO, radius: -1.0 },
            Implicit::Torus { center: DVec3::NAN, major: 1.0, minor: 0.1 },
            Implicit::Gyroid { scale: 0.0, thickness: 0.1 },
            Implicit::Blobs { blobs: vec![], threshold: 0.5 },
            Implicit::Blobs {
                blobs: vec![Blob { center: DVec3::ZERO, radius: 1.0, strength: f64::INFINITY }],
                threshold: 0.5,
            },
        ] {
            assert!(matches!(voxelise_implicit(&bad, cube(1.0), 8), Err(Error::InvalidInput(_))), "{bad:?}");
        }
    }
}
