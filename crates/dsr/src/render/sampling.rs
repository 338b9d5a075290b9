//! Deterministic sample points for soft shadows and ambient occlusion.
//!
//! No random state lives in a thread: every number comes from a hash of
//! where it is used. The render loops give each camera ray a seed from its
//! pixel and sub-sample index ([`ray_seed`]); the tracer counts the hits it
//! shades along that ray (mirror bounces, translucent layers) and hashes
//! the seed with that count and the light's index ([`mix`]). So an image is
//! bit for bit the same for any thread count and tile order.
//!
//! The `n` points of one shaded point and light are a Fibonacci lattice,
//! `((i + ½)/n, frac(i·φ⁻¹))`, shifted by a per-point random offset modulo
//! 1 (a Cranley–Patterson rotation): stratified for any `n` (not only
//! squares), and uncorrelated between neighbouring pixels, so what is left
//! of the noise is fine-grained rather than banded. The hash is splitmix64's
//! finaliser (Steele, Lea & Flood 2014).

use crate::math::DVec3;

/// splitmix64's finaliser: a bijection of `u64` whose outputs pass as
/// independent for consecutive inputs.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A hash of `a` and `b` (order matters).
#[inline]
pub fn mix(a: u64, b: u64) -> u64 {
    mix64(a ^ mix64(b.wrapping_add(0x9e37_79b9_7f4a_7c15)))
}

/// The seed of the camera ray through sub-sample `sample` of pixel `(x, y)`.
#[inline]
pub fn ray_seed(x: u32, y: u32, sample: u32) -> u64 {
    mix(mix64(u64::from(x) | (u64::from(y) << 32)), u64::from(sample))
}

/// A number in `[0, 1)` from the top 53 bits of `h`.
#[inline]
pub fn unit_f64(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The golden ratio's inverse, φ⁻¹ = (√5 − 1)/2.
const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// Point `i` of the `n` points of a Fibonacci lattice shifted by the
/// offset that `key` hashes to (see the module docs); each coordinate in `[0, 1)`.
#[inline]
pub fn lattice_point(key: u64, i: u32, n: u32) -> [f64; 2] {
    let shift = [unit_f64(mix(key, 1)), unit_f64(mix(key, 2))];
    let u = [(i as f64 + 0.5) / n as f64 + shift[0], (i as f64 * INV_PHI).fract() + shift[1]];
    u.map(|v| v - v.floor())
}

/// A cosine-weighted direction about unit `n` for `u` in the unit square
/// (Malley's method: a uniform point of the disc lifted to the hemisphere).
#[inline]
pub fn cosine_direction(n: DVec3, u: [f64; 2]) -> DVec3 {
    let r = u[0].sqrt();
    let (s, c) = (std::f64::consts::TAU * u[1]).sin_cos();
    let (e1, e2) = n.any_orthonormal_pair();
    let z = (1.0 - u[0]).max(0.0).sqrt();
    (e1 * (r * c) + e2 * (r * s) + n * z).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_points_are_stratified_in_both_coordinates() {
        for n in [1, 4, 16, 17, 64] {
            for key in [0, 1, 0xdead_beef] {
                let mut rows = vec![0; n as usize];
                let mut cols = vec![0; n as usize];
                for i in 0..n {
                    let u = lattice_point(key, i, n);
                    assert!(u.iter().all(|v| (0.0..1.0).contains(v)), "{u:?}");
                    rows[(u[0] * n as f64) as usize] += 1;
                    cols[(u[1] * n as f64) as usize] += 1;
                }
                // the first coordinate is a shifted regular grid: one per stratum
                assert!(rows.iter().all(|&c| c == 1), "n {n}: {rows:?}");
                // the second is close to it (a Fibonacci lattice): at most 2 per stratum
                assert!(cols.iter().all(|&c| c <= 2), "n {n}: {cols:?}");
            }
        }
    }

    #[test]
    fn seeds_differ_between_pixels_and_samples_and_are_reproducible() {
        let mut seen = std::collections::HashSet::new();
        for y in 0..32 {
            for x in 0..32 {
                for s in 0..4 {
                    assert!(seen.insert(ray_seed(x, y, s)));
                }
            }
        }
        assert_eq!(ray_seed(3, 4, 5), ray_seed(3, 4, 5));
    }

    /// Cosine weighting: the mean of cos θ over the hemisphere is 2/3.
    #[test]
    fn cosine_directions_have_the_cosine_weighted_mean() {
        let n = DVec3::new(0.3, -0.4, 0.866).normalize();
        let m = 256;
        let mut mean = 0.0;
        for i in 0..m {
            let d = cosine_direction(n, lattice_point(7, i, m));
            assert!((d.length() - 1.0).abs() < 1e-12 && d.dot(n) >= 0.0);
            mean += d.dot(n);
        }
        mean /= m as f64;
        assert!((mean - 2.0 / 3.0).abs() < 2e-3, "{mean}");
    }
}
