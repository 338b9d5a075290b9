//! Exact unsigned distances from grid samples to triangles, within a band.
//!
//! Distances are computed by *scattering* triangles into the grid rather than
//! by querying for each sample (the approach of OpenVDB's `MeshToVolume` and
//! of Jones 1996, which evaluates each triangle over the voxels near it). For
//! z-slice `k`, each triangle whose z-extent comes within `radius` of the slice
//! is clipped to the slab `|z − k| ≤ radius`; for each row `j` within reach,
//! the clipped polygon is clipped again to `|y − j| ≤ radius`, and only the
//! samples with `|x − x_tri| ≤ radius` are tested (rows are clipped only for
//! triangles wider than the band; a sample whose distance to the triangle's
//! plane already exceeds its best distance so far is skipped). A sample within `radius` of
//! a triangle is within `radius` of its closest point along every axis, so no
//! such sample is missed, and the work is proportional to the band volume
//! whatever the triangles' sizes or orientations.
//!
//! Everything here is in *index space* (voxel units): sample `(i, j, k)` is
//! the point `(i, j, k)`. Point–triangle distance follows Ericson,
//! *Real-Time Collision Detection* (2005), §5.1.5, with a segment fallback
//! for degenerate triangles.

use glam::DVec3;

use crate::{limits, Result};

/// Squared distance from `p` to the segment `a`–`b` (any length, also zero).
#[inline]
fn segment_dist2(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length_squared()
}

/// Squared distance from `p` to the triangle `tri` (closed, possibly degenerate).
#[inline]
pub fn point_triangle_dist2(p: DVec3, tri: &[DVec3; 3]) -> f64 {
    let d2 = ericson_dist2(p, tri);
    if d2.is_finite() {
        d2
    } else {
        // Degenerate (zero-area) triangle: the barycentric divisions were 0/0.
        let [a, b, c] = *tri;
        segment_dist2(p, a, b).min(segment_dist2(p, b, c)).min(segment_dist2(p, c, a))
    }
}

/// Ericson's Voronoi-region closest point, returning the squared distance
/// (NaN for some degenerate triangles).
#[inline]
fn ericson_dist2(p: DVec3, tri: &[DVec3; 3]) -> f64 {
    let [a, b, c] = *tri;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length_squared(); // vertex a
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length_squared(); // vertex b
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (ap - ab * v).length_squared(); // edge ab
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length_squared(); // vertex c
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (ap - ac * w).length_squared(); // edge ac
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (bp - (c - b) * w).length_squared(); // edge bc
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (ap - ab * v - ac * w).length_squared() // face
}

/// A convex polygon of at most 8 corners (a triangle clipped by four planes).
#[derive(Clone, Copy)]
struct Poly {
    pts: [DVec3; 8],
    n: usize,
}

impl Poly {
    fn triangle(tri: &[DVec3; 3]) -> Self {
        let mut pts = [DVec3::ZERO; 8];
        pts[..3].copy_from_slice(tri);
        Self { pts, n: 3 }
    }

    /// Clips to `lo ≤ p[axis] ≤ hi` (Sutherland–Hodgman, two planes).
    fn clip(&self, axis: usize, lo: f64, hi: f64) -> Self {
        self.clip_half(axis, lo, 1.0).clip_half(axis, hi, -1.0)
    }

    /// Keeps the part with `sign * (p[axis] - at) ≥ 0`.
    fn clip_half(&self, axis: usize, at: f64, sign: f64) -> Self {
        let mut out = Self { pts: [DVec3::ZERO; 8], n: 0 };
        for i in 0..self.n {
            let (p, q) = (self.pts[i], self.pts[(i + 1) % self.n]);
            let (dp, dq) = (sign * (p[axis] - at), sign * (q[axis] - at));
            if dp >= 0.0 {
                out.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let t = dp / (dp - dq);
                out.push(p + (q - p) * t);
            }
        }
        out
    }

    fn push(&mut self, p: DVec3) {
        // A convex polygon gains at most one corner per half-plane: 3 + 4 ≤ 8.
        if self.n < self.pts.len() {
            self.pts[self.n] = p;
            self.n += 1;
        }
    }

    /// `(min, max)` of coordinate `axis`, or `None` if empty.
    fn range(&self, axis: usize) -> Option<(f64, f64)> {
        let pts = &self.pts[..self.n];
        let first = pts.first()?[axis];
        Some(pts.iter().fold((first, first), |(lo, hi), p| (lo.min(p[axis]), hi.max(p[axis]))))
    }
}

/// The sample indices `ceil(lo − r) ..= floor(hi + r)` clamped to `0..n`.
#[inline]
fn reach(lo: f64, hi: f64, r: f64, n: usize) -> Option<(usize, usize)> {
    let first = (lo - r).ceil().max(0.0);
    let last = (hi + r).floor().min(n as f64 - 1.0);
    (first <= last).then_some((first as usize, last as usize))
}

/// For each z-slice, the triangles that come within `radius` of it.
pub(crate) struct SliceBuckets {
    offsets: Vec<usize>,
    items: Vec<u32>,
}

impl SliceBuckets {
    /// Buckets `tris` (index space) over `nz` slices.
    ///
    /// # Errors
    /// [`crate::Error::TooLarge`] if the lists would not fit in memory.
    pub fn new(tris: &[[DVec3; 3]], nz: usize, radius: f64) -> Result<Self> {
        let span = |t: &[DVec3; 3]| {
            let lo = t[0].z.min(t[1].z).min(t[2].z);
            let hi = t[0].z.max(t[1].z).max(t[2].z);
            reach(lo, hi, radius, nz)
        };
        // Count the triangles per slice, then lay the lists out back to back.
        let mut counts = vec![0usize; nz];
        for t in tris {
            if let Some((k0, k1)) = span(t) {
                for c in &mut counts[k0..=k1] {
                    *c += 1;
                }
            }
        }
        let mut offsets = vec![0usize; nz + 1];
        for k in 0..nz {
            offsets[k + 1] = offsets[k] + counts[k];
        }
        let total = offsets[nz];
        limits::check_allocation(limits::checked_bytes(&[total], 4, "triangle lists")?, "voxeliser triangle lists")?;
        let mut items = vec![0u32; total];
        let mut fill = offsets[..nz].to_vec();
        for (t, tri) in tris.iter().enumerate() {
            if let Some((k0, k1)) = span(tri) {
                for f in &mut fill[k0..=k1] {
                    items[*f] = t as u32;
                    *f += 1;
                }
            }
        }
        Ok(Self { offsets, items })
    }

    /// The triangles near slice `k`.
    pub fn slice(&self, k: usize) -> &[u32] {
        &self.items[self.offsets[k]..self.offsets[k + 1]]
    }
}

/// Lowers `d2[i + nx * j]` to the squared distance from sample `(i, j, k)`
/// to each triangle in `bucket`, for samples within `radius` of it.
/// `d2` must hold `nx * ny` values, initialised to at least `radius²`.
pub(crate) fn scan_slice(
    tris: &[[DVec3; 3]],
    bucket: &[u32],
    k: usize,
    [nx, ny]: [usize; 2],
    radius: f64,
    d2: &mut [f64],
) {
    debug_assert_eq!(d2.len(), nx * ny);
    let z = k as f64;
    for &t in bucket {
        let tri = &tris[t as usize];
        // The supporting plane: its distance bounds the triangle's from below.
        let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let unit_normal = normal.try_normalize();
        // Clip to the slab of the slice.
        let slab = Poly::triangle(tri).clip(2, z - radius, z + radius);
        let Some((y_lo, y_hi)) = slab.range(1) else { continue };
        let Some((j0, j1)) = reach(y_lo, y_hi, radius, ny) else {
            continue;
        };
        let Some((x_lo, x_hi)) = slab.range(0) else { continue };
        // Clipping each row pays off only for triangles wide in x.
        let clip_rows = x_hi - x_lo > 2.0 * radius;
        for j in j0..=j1 {
            let y = j as f64;
            let (x_lo, x_hi) = if clip_rows {
                // Clip to the slab of the row.
                match slab.clip(1, y - radius, y + radius).range(0) {
                    Some(r) => r,
                    None => continue,
                }
            } else {
                (x_lo, x_hi)
            };
            let Some((i0, i1)) = reach(x_lo, x_hi, radius, nx) else {
                continue;
            };
            let line = &mut d2[nx * j..nx * (j + 1)];
            for (i, d) in line.iter_mut().enumerate().take(i1 + 1).skip(i0) {
                let p = DVec3::new(i as f64, y, z);
                if let Some(n) = unit_normal {
                    let plane = n.dot(p - tri[0]);
                    if plane * plane >= *d {
                        continue;
                    }
                }
                let dist2 = point_triangle_dist2(p, tri);
                if dist2 < *d {
                    *d = dist2;
                }
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::voxelise::testutil::Lcg;

    /// Brute force: the minimum over a fine sampling of the triangle.
    fn sampled_dist2(p: DVec3, tri: &[DVec3; 3]) -> f64 {
        let n = 300;
        let mut best = f64::INFINITY;
        for a in 0..=n {
            for b in 0..=n - a {
                let (u, v) = (a as f64 / n as f64, b as f64 / n as f64);
                let q = tri[0] + (tri[1] - tri[0]) * u + (tri[2] - tri[0]) * v;
                best = best.min((p - q).length_squared());
            }
        }
        best
    }

    #[test]
    fn point_triangle_distance_matches_sampling() {
        let mut rng = Lcg(3);
        for _ in 0..200 {
            let mut v = || DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let tri = [v(), v(), v()];
            let p = v() * 2.0;
            let exact = point_triangle_dist2(p, &tri).sqrt();
            let sampled = sampled_dist2(p, &tri).sqrt();
            assert!(exact <= sampled + 1e-12 && sampled - exact < 0.02, "{exact} vs {sampled}");
        }
    }

    #[test]
    fn degenerate_triangles_give_finite_distances() {
        let p = DVec3::new(0.5, 1.0, 0.0);
        let seg = [DVec3::ZERO, DVec3::X, DVec3::X * 0.5];
        assert!((point_triangle_dist2(p, &seg) - 1.0).abs() < 1e-12);
        let point = [DVec3::ONE; 3];
        assert!((point_triangle_dist2(DVec3::ZERO, &point) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn scan_matches_brute_force_over_a_grid() {
        let mut rng = Lcg(11);
        let dims = [12, 10, 9];
        let radius = 2.5;
        let mut v = || DVec3::new(rng.range(0.0, 11.0), rng.range(0.0, 9.0), rng.range(0.0, 8.0));
        let tris: Vec<[DVec3; 3]> = (0..20).map(|_| [v(), v(), v()]).collect();
        let buckets = SliceBuckets::new(&tris, dims[2], radius).unwrap();
        for k in 0..dims[2] {
            let mut d2 = vec![radius * radius; dims[0] * dims[1]];
            scan_slice(&tris, buckets.slice(k), k, [dims[0], dims[1]], radius, &mut d2);
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let p = DVec3::new(i as f64, j as f64, k as f64);
                    let brute = tris.iter().map(|t| point_triangle_dist2(p, t)).fold(radius * radius, f64::min);
                    assert!((d2[i + dims[0] * j] - brute).abs() < 1e-9, "({i},{j},{k})");
                }
            }
        }
    }
}
