//! Rays and axis-aligned boxes (glam's `f64` vectors underneath).
//!
//! A ray is `origin + t * dir`; `dir` need not be unit length. Mapping a ray
//! by an affine transform (world to index space) maps `origin` and `dir`
//! separately and **keeps `t`**, so hits found in different volumes' index
//! spaces compare directly in world `t`.

pub use glam::{DAffine3, DMat3, DVec3};

/// A ray `origin + t * dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: DVec3,
    /// Direction (not necessarily normalised).
    pub dir: DVec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    pub fn new(origin: DVec3, dir: DVec3) -> Self {
        Self { origin, dir }
    }

    /// The point at parameter `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }

    /// The same ray in the space `m` maps into (same `t`).
    pub fn transformed(&self, m: &DAffine3) -> Ray {
        Ray { origin: m.transform_point3(self.origin), dir: m.transform_vector3(self.dir) }
    }
}

/// Clips the ray's interval `[t_min, t_max]` to the box `[lo, hi]` (slab test).
///
/// Components of `dir` equal to zero (either sign) are handled explicitly:
/// the ray is inside that slab for all `t` or for none. Returns `None` when
/// the clipped interval is empty. Points on the box surface count as inside,
/// so grazing rays along a face or edge are kept.
pub fn clip_to_box(ray: &Ray, lo: DVec3, hi: DVec3, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
    clip_to_box_inv(ray, ray.dir.recip(), lo, hi, t_min, t_max)
}

/// [`clip_to_box`] given `inv`, the reciprocal of the ray's direction (per
/// axis, as `DVec3::recip` gives it), so that a walk that clips to several
/// boxes and then sets up its DDA divides once.
#[inline(always)]
pub fn clip_to_box_inv(ray: &Ray, inv: DVec3, lo: DVec3, hi: DVec3, t_min: f64, t_max: f64) -> Option<(f64, f64)> {
    let (o, d, inv) = (ray.origin.to_array(), ray.dir.to_array(), inv.to_array());
    let (lo, hi) = (lo.to_array(), hi.to_array());
    let (mut t0, mut t1) = (t_min, t_max);
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((lo[a] - o[a]) * inv[a], (hi[a] - o[a]) * inv[a]);
        let (near, far) = if ta > tb { (tb, ta) } else { (ta, tb) };
        // comparisons, not f64::max/min: a NaN bound (a subnormal direction
        // from a point on the plane) constrains nothing
        if near > t0 {
            t0 = near;
        }
        if far < t1 {
            t1 = far;
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The smaller of `a` and `b` (`b` if either is NaN): one instruction in
/// the hot loops, where `f64::min` adds the NaN handling IEEE `minNum` asks for.
#[inline(always)]
pub fn min_of(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The larger of `a` and `b` (`b` if either is NaN); see [`min_of`].
#[inline(always)]
pub fn max_of(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// `u` clamped into the unit cube, per axis, by [`min_of`] and [`max_of`]
/// (a NaN component becomes 0, as with `DVec3::clamp`).
#[inline(always)]
pub fn clamp_unit(u: DVec3) -> DVec3 {
    DVec3::new(min_of(max_of(u.x, 0.0), 1.0), min_of(max_of(u.y, 0.0), 1.0), min_of(max_of(u.z, 0.0), 1.0))
}

/// The eight corners of the box `[lo, hi]`, corner `i` taking `hi` on axis
/// `a` where bit `a` of `i` is set.
pub fn box_corners(lo: DVec3, hi: DVec3) -> [DVec3; 8] {
    std::array::from_fn(|i| DVec3::new([lo.x, hi.x][i & 1], [lo.y, hi.y][(i >> 1) & 1], [lo.z, hi.z][i >> 2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_handles_negative_zero_and_grazing() {
        let (lo, hi) = (DVec3::ZERO, DVec3::splat(4.0));
        let r = Ray::new(DVec3::new(-1.0, 2.0, 2.0), DVec3::new(1.0, -0.0, -0.0));
        assert_eq!(clip_to_box(&r, lo, hi, 0.0, f64::INFINITY), Some((1.0, 5.0)));
        let graze = Ray::new(DVec3::new(-1.0, 4.0, 0.0), DVec3::new(1.0, 0.0, 0.0));
        assert_eq!(clip_to_box(&graze, lo, hi, 0.0, f64::INFINITY), Some((1.0, 5.0)));
        let miss = Ray::new(DVec3::new(-1.0, 4.0001, 0.0), DVec3::new(1.0, 0.0, 0.0));
        assert_eq!(clip_to_box(&miss, lo, hi, 0.0, f64::INFINITY), None);
        let inside = Ray::new(DVec3::splat(2.0), DVec3::new(0.0, 0.0, -2.0));
        assert_eq!(clip_to_box(&inside, lo, hi, 0.0, f64::INFINITY), Some((0.0, 1.0)));
    }
}
