//! The numeric rules every scene value obeys, in one place: positions are
//! finite and within [`WORLD_LIMIT`] of the world origin, directions are
//! finite, non-zero and normalise to a finite unit vector ([`unit()`], which
//! scales a vector whose length over- or underflows before normalising, so
//! `[1e308; 3]` is the unit diagonal, not zero or NaN), colours are finite
//! and non-negative, and a voxel is at least [`MIN_VOXEL`] wide.
//!
//! The limits keep every distance a renderer computes finite: a camera ray
//! runs a few times the scene's size, depth buffers are `f32`
//! (`f32::MAX` ≈ 3.4e38), and index space is world space divided by the
//! voxel size.

use crate::math::DVec3;

/// The largest magnitude of a world coordinate (volume boxes, camera,
/// lights, planes): `1e30`.
pub const WORLD_LIMIT: f64 = 1e30;

/// The largest colour component, material coefficient (ambient, diffuse,
/// specular, shininess) and light intensity: `1e6`, so that no product of
/// them in the shading overflows an `f32` pixel.
pub const MAX_COEFFICIENT: f64 = 1e6;

/// The smallest voxel edge in world units: `1e-30`, so that index
/// coordinates (world / voxel) stay far from overflow.
pub const MIN_VOXEL: f64 = 1e-30;

/// `v` scaled to unit length, or `None` if it is zero or not finite.
///
/// Where `v.normalize()` is finite it is used as is (bit for bit the same
/// as before); a vector whose squared length overflows or underflows is
/// first divided by its largest component's magnitude, which is exact
/// enough and brings the length into `[1, √3]`.
#[inline]
pub fn unit(v: DVec3) -> Option<DVec3> {
    if !v.is_finite() {
        return None;
    }
    v.try_normalize().or_else(|| {
        let m = v.abs().max_element();
        if m > 0.0 {
            (v / m).try_normalize()
        } else {
            None
        }
    })
}

/// `Ok` if every component of the position `p` is finite and within
/// [`WORLD_LIMIT`]; else the message `{key} [..] must be finite and within ±1e30`.
///
/// # Errors
/// The message, naming `key`.
pub fn position(key: &str, p: DVec3) -> Result<DVec3, String> {
    if p.is_finite() && p.abs().max_element() <= WORLD_LIMIT {
        Ok(p)
    } else {
        Err(format!("{key} {:?} must be finite and within ±{WORLD_LIMIT:e}", p.to_array()))
    }
}

/// The unit vector along `d` ([`unit()`]).
///
/// # Errors
/// `{key} [..] must be a finite, non-zero vector`, naming `key`.
pub fn direction(key: &str, d: DVec3) -> Result<DVec3, String> {
    unit(d).ok_or_else(|| format!("{key} {:?} must be a finite, non-zero vector", d.to_array()))
}

/// `Ok` if every component of the linear RGB colour `c` is finite,
/// non-negative and at most [`MAX_COEFFICIENT`] (values above 1 are
/// allowed: they saturate in the PNG).
///
/// # Errors
/// `{key} [..] must be finite, non-negative and at most 1e6`, naming `key`.
pub fn color(key: &str, c: DVec3) -> Result<DVec3, String> {
    if c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= MAX_COEFFICIENT {
        Ok(c)
    } else {
        Err(format!("{key} {:?} must be finite, non-negative and at most {MAX_COEFFICIENT:e}", c.to_array()))
    }
}

/// `Ok` if `v` is in `[0, MAX_COEFFICIENT]` (a material coefficient).
///
/// # Errors
/// `{key} {v} must be finite, non-negative and at most 1e6`, naming `key`.
pub fn coefficient(key: &str, v: f64) -> Result<f64, String> {
    if (0.0..=MAX_COEFFICIENT).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{key} {} must be finite, non-negative and at most {MAX_COEFFICIENT:e}", num(v)))
    }
}

/// `Ok` if `v` is in `[0, 1]` (an opacity).
///
/// # Errors
/// `{key} {v} must be in [0, 1]`, naming `key`.
pub fn unit_interval(key: &str, v: f64) -> Result<f64, String> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{key} {} must be in [0, 1]", num(v)))
    }
}

/// `Ok` if `v` is finite, positive and at most [`WORLD_LIMIT`] (a length:
/// a plane's size, a checker tile, an orthographic view height).
///
/// # Errors
/// `{key} {v} must be positive and at most 1e30`, naming `key`.
pub fn length(key: &str, v: f64) -> Result<f64, String> {
    if v > 0.0 && v <= WORLD_LIMIT {
        Ok(v)
    } else {
        Err(format!("{key} {} must be positive and at most {WORLD_LIMIT:e}", num(v)))
    }
}

/// `v` for a message: plain, or in exponent form when that is shorter
/// (`1e300`, not 301 digits).
fn num(v: f64) -> String {
    let (plain, exp) = (format!("{v}"), format!("{v:e}"));
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_keeps_ordinary_vectors_bit_for_bit_and_scales_extreme_ones() {
        for v in [DVec3::new(1.0, -1.0, -2.0), DVec3::new(0.3, 0.0, 1e-3), DVec3::new(-4.0, 5.0, 6.0)] {
            assert_eq!(unit(v), Some(v.normalize()));
        }
        let d = unit(DVec3::splat(1e308)).unwrap();
        assert!((d - DVec3::splat(1.0 / 3f64.sqrt())).length() < 1e-15, "{d:?}");
        let d = unit(DVec3::new(-f64::MAX, 0.0, f64::MAX)).unwrap();
        assert!((d - DVec3::new(-1.0, 0.0, 1.0).normalize()).length() < 1e-15, "{d:?}");
        let d = unit(DVec3::new(0.0, 5e-324, 0.0)).unwrap();
        assert_eq!(d, DVec3::Y);
        let d = unit(DVec3::splat(1e-300)).unwrap();
        assert!((d.length() - 1.0).abs() < 1e-15);
        for bad in [DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 1.0), DVec3::new(f64::INFINITY, 0.0, 0.0)] {
            assert_eq!(unit(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn positions_colours_and_lengths_have_their_ranges() {
        assert!(position("p", DVec3::splat(1e30)).is_ok());
        assert_eq!(
            position("camera.eye", DVec3::new(0.0, 2e30, 0.0)).unwrap_err(),
            "camera.eye [0.0, 2e30, 0.0] must be finite and within ±1e30"
        );
        assert!(position("p", DVec3::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(color("c", DVec3::new(0.0, 2.0, 0.5)).is_ok());
        assert!(color("c", DVec3::new(0.0, -0.1, 0.5)).is_err());
        assert!(color("c", DVec3::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(color("c", DVec3::new(0.0, 2e6, 0.0)).is_err());
        assert!(coefficient("k", 1e6).is_ok() && coefficient("k", 0.0).is_ok());
        for bad in [-1e-9, f64::NAN, f64::INFINITY, 1.1e6] {
            assert!(coefficient("k", bad).is_err(), "{bad}");
        }
        assert!(length("l", 1e-300).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e31] {
            assert!(length("l", bad).is_err(), "{bad}");
        }
        assert_eq!(direction("n", DVec3::ZERO).unwrap_err(), "n [0.0, 0.0, 0.0] must be a finite, non-zero vector");
    }
}
