//! Generalised winding numbers: exact and fast (hierarchical).
//!
//! The generalised winding number of a triangle soup at a point `q` is the
//! signed solid angle it subtends, over 4π (Jacobson, Kavan and
//! Sorkine-Hornung, *Robust Inside-Outside Segmentation using Generalized
//! Winding Numbers*, SIGGRAPH 2013). For a closed, consistently oriented mesh
//! with outward normals it is 1 inside and 0 outside; for meshes with holes,
//! flipped triangles or self-intersections it degrades smoothly, so
//! `w > 0.5` is a robust inside test away from the defects.
//!
//! * [`solid_angle`]: one triangle, by the formula of van Oosterom and
//!   Strackee (1983), `Ω = 2 atan2(a·(b×c), |a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|)`.
//!   Positive when the triangle's counter-clockwise normal points away from `q`.
//! * [`winding_number`]: the exact sum over all triangles, O(n) per query.
//! * [`FastWinding`]: the tree-based approximation of Barill, Dickson,
//!   Schmidt, Levin and Jacobson, *Fast Winding Numbers for Soups and Clouds*
//!   (SIGGRAPH 2018), at first order: a BVH node far from `q` (distance
//!   greater than `beta` times the radius of a ball around its expansion
//!   centre that holds all its triangles) contributes as a dipole,
//!   `(p̃ − q)·N / |p̃ − q|³`, with `p̃` the area-weighted centroid and `N` the
//!   sum of area-weighted normals of its triangles; nearer nodes are opened,
//!   and leaves are summed exactly, so near the surface every nearby triangle
//!   is exact. About the area-weighted centroid the first Taylor correction
//!   vanishes for flat patches, so the error is second order in
//!   `radius / distance`: at most 0.035 of a winding unit on a test sphere at
//!   `beta = 2` (the worst case is deep inside, where every node is far).
//!   [`FastWinding::eval_for_sign`] re-evaluates values within 0.15 of the 0.5
//!   threshold with `beta = 6` (0.0025 worst case there), so the inside
//!   test keeps a wide margin even where errors of many nodes add up.
//!
//! Winding numbers are invariant under translation and positive uniform
//! scaling, so the voxeliser evaluates them in index space.

use std::f64::consts::PI;

use glam::DVec3;

use super::bvh::{Bvh, MAX_DEPTH};
use crate::mesh::TriMesh;

/// Opening criterion: a node is treated as a dipole if `q` is farther than
/// `BETA` times its radius from its centre (Barill et al. use 2).
const BETA: f64 = 2.0;

/// The stricter criterion [`FastWinding::inside`] uses near the threshold.
const BETA_REFINE: f64 = 6.0;

/// Signed solid angle of triangle `(a, b, c)` seen from `q`, in steradians
/// (in `[-2π, 2π]`).
#[inline]
pub(crate) fn solid_angle(q: DVec3, tri: &[DVec3; 3]) -> f64 {
    let (a, b, c) = (tri[0] - q, tri[1] - q, tri[2] - q);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let numerator = a.dot(b.cross(c));
    let denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * numerator.atan2(denominator)
}

/// The exact generalised winding number of `mesh` at `p` (world space): the
/// sum of the triangles' signed solid angles over 4π. 1 inside and 0 outside
/// a closed mesh with outward (counter-clockwise) triangles. O(triangles).
pub fn winding_number(mesh: &TriMesh, p: DVec3) -> f64 {
    let mut sum = 0.0;
    for tri in &mesh.triangles {
        if let [Some(&a), Some(&b), Some(&c)] = tri.map(|v| mesh.positions.get(v as usize)) {
            sum += solid_angle(p, &[a, b, c]);
        }
    }
    sum / (4.0 * PI)
}

/// Splits triangles whose longest edge exceeds `max_edge` by repeated
/// longest-edge bisection, keeping orientation. Solid angles add up exactly
/// over the pieces of a flat triangle, so winding numbers are unchanged; the
/// pieces only make the tree's far-field test effective for meshes of long
/// slivers (lathed or CAD models), whose nodes would otherwise be large
/// everywhere. If more than `budget` pieces would result, `max_edge` is doubled.
pub(crate) fn subdivide(tris: &[[DVec3; 3]], mut max_edge: f64, budget: usize) -> Vec<[DVec3; 3]> {
    'retry: loop {
        let limit2 = max_edge * max_edge;
        let mut out = Vec::with_capacity(tris.len());
        let mut stack = Vec::new();
        for &tri in tris {
            stack.push(tri);
            while let Some([a, b, c]) = stack.pop() {
                let (ab, bc, ca) = ((b - a).length_squared(), (c - b).length_squared(), (a - c).length_squared());
                let longest = ab.max(bc).max(ca);
                if longest <= limit2 || longest.is_nan() {
                    out.push([a, b, c]);
                    if out.len() > budget {
                        max_edge *= 2.0;
                        continue 'retry;
                    }
                    continue;
                }
                // Rotate so that the longest edge is (p, q), then split it.
                let [p, q, r] = if longest == ab {
                    [a, b, c]
                } else if longest == bc {
                    [b, c, a]
                } else {
                    [c, a, b]
                };
                let m = 0.5 * (p + q);
                stack.push([p, m, r]);
                stack.push([m, q, r]);
            }
        }
        return out;
    }
}

/// One node of the fast winding number's tree: dipole data and links.
#[derive(Clone, Copy, Debug)]
struct Node {
    /// Expansion centre `p̃`: area-weighted centroid (box centre if area is 0).
    center: DVec3,
    /// `N = Σ a_t n_t`, with `a_t n_t = ½ (b − a) × (c − a)`.
    normal: DVec3,
    /// `r²`, `r` the radius of a ball about `center` holding the node's triangles.
    radius2: f64,
    /// Leaf: first triangle. Inner: index of the right child (the left one is next).
    index: u32,
    /// Leaf: number of triangles (> 0). Inner: 0.
    count: u32,
}

/// The fast (hierarchical) winding number of a fixed set of triangles.
#[derive(Clone, Debug)]
pub(crate) struct FastWinding {
    /// The triangles, in leaf order.
    tris: Vec<[DVec3; 3]>,
    nodes: Vec<Node>,
}

impl FastWinding {
    /// Precomputes the dipoles of every node of `bvh`, built over `tris`.
    pub fn new(tris: &[[DVec3; 3]], bvh: &Bvh) -> Self {
        let count = bvh.nodes.len();
        let ordered: Vec<[DVec3; 3]> = bvh.order.iter().map(|&t| tris[t as usize]).collect();
        let mut nodes =
            vec![Node { center: DVec3::ZERO, normal: DVec3::ZERO, radius2: 0.0, index: 0, count: 0 }; count];
        // Area-weighted moments; children come after their parent in
        // depth-first order, so go backwards.
        let mut area = vec![0.0; count];
        let mut moment = vec![DVec3::ZERO; count];
        for n in (0..count).rev() {
            let node = bvh.nodes[n];
            nodes[n].index = node.index;
            nodes[n].count = node.count;
            let leaf = &ordered[node.index as usize..(node.index + node.count) as usize];
            if node.is_leaf() {
                for &[a, b, c] in leaf {
                    let an = 0.5 * (b - a).cross(c - a);
                    let ar = an.length();
                    nodes[n].normal += an;
                    area[n] += ar;
                    moment[n] += ar * (a + b + c) / 3.0;
                }
            } else {
                let (l, r) = (n + 1, node.index as usize);
                nodes[n].normal = nodes[l].normal + nodes[r].normal;
                area[n] = area[l] + area[r];
                moment[n] = moment[l] + moment[r];
            }
            let box_center = 0.5 * (node.lo + node.hi);
            let center = if area[n] > 0.0 { moment[n] / area[n] } else { box_center };
            // A ball about the centre holding every triangle: the farthest box
            // corner bounds it; for leaves the farthest vertex is exact, for
            // inner nodes the children's balls give another bound.
            let reach = (center - node.lo).abs().max((node.hi - center).abs());
            let mut radius2 = reach.length_squared();
            if node.is_leaf() {
                let farthest = leaf.iter().flatten().map(|&v| (v - center).length_squared()).fold(0.0, f64::max);
                radius2 = radius2.min(farthest);
            } else {
                let (l, r) = (&nodes[n + 1], &nodes[node.index as usize]);
                let via_children = ((l.center - center).length() + l.radius2.sqrt())
                    .max((r.center - center).length() + r.radius2.sqrt());
                radius2 = radius2.min(via_children * via_children);
            }
            nodes[n].center = center;
            nodes[n].radius2 = radius2;
        }
        Self { tris: ordered, nodes }
    }

    /// The approximate winding number at `q` (in the triangles' space).
    pub fn eval(&self, q: DVec3) -> f64 {
        self.eval_with(q, BETA)
    }

    /// The winding number at `q` with the stricter opening criterion.
    pub fn eval_precise(&self, q: DVec3) -> f64 {
        self.eval_with(q, BETA_REFINE)
    }

    /// The winding number for an inside test: re-evaluated with the
    /// stricter opening criterion when the first estimate is within 0.15 of ½.
    pub fn eval_for_sign(&self, q: DVec3) -> f64 {
        let w = self.eval(q);
        if (w - 0.5).abs() >= 0.15 {
            return w;
        }
        self.eval_with(q, BETA_REFINE)
    }

    /// Whether `q` is inside: [`FastWinding::eval_for_sign`] `> 0.5`.
    pub fn inside(&self, q: DVec3) -> bool {
        self.eval_for_sign(q) > 0.5
    }

    fn eval_with(&self, q: DVec3, beta: f64) -> f64 {
        let beta2 = beta * beta;
        let mut stack = [0u32; MAX_DEPTH];
        let mut top = 1;
        let mut omega = 0.0;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            let r = node.center - q;
            let dist2 = r.length_squared();
            if dist2 > beta2 * node.radius2 {
                omega += r.dot(node.normal) / (dist2 * dist2.sqrt());
            } else if node.count > 0 {
                let first = node.index as usize;
                for tri in &self.tris[first..first + node.count as usize] {
                    omega += solid_angle(q, tri);
                }
            } else {
                stack[top] += 1;
                stack[top + 1] = node.index;
                top += 2;
            }
        }
        omega / (4.0 * PI)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::mesh::shapes::uv_sphere;
    use crate::mesh::unit_cube;
    use crate::voxelise::testutil::Lcg;

    #[test]
    fn cube_winding_is_one_inside_zero_outside() {
        let cube = unit_cube();
        assert!((winding_number(&cube, DVec3::splat(0.5)) - 1.0).abs() < 1e-12);
        assert!((winding_number(&cube, DVec3::new(0.1, 0.9, 0.2)) - 1.0).abs() < 1e-12);
        assert!(winding_number(&cube, DVec3::new(1.5, 0.5, 0.5)).abs() < 1e-12);
        assert!(winding_number(&cube, DVec3::splat(-3.0)).abs() < 1e-12);
    }

    #[test]
    fn subdivision_keeps_winding_numbers() {
        let mesh = crate::mesh::shapes::cuboid(DVec3::ZERO, DVec3::new(4.0, 1.0, 0.5));
        let tris: Vec<[DVec3; 3]> = (0..mesh.triangles.len()).map(|t| mesh.corners(t)).collect();
        let fine = subdivide(&tris, 0.3, 100_000);
        assert!(fine.len() > 100);
        assert!(fine.iter().all(|t| (t[1] - t[0]).length() <= 0.3 + 1e-12));
        let coarse = subdivide(&tris, 0.3, 50);
        assert!(coarse.len() <= 50 && coarse.len() >= tris.len());
        let bvh = Bvh::build(&fine);
        let fast = FastWinding::new(&fine, &bvh);
        for q in [DVec3::new(2.0, 0.5, 0.25), DVec3::new(3.9, 0.1, 0.4), DVec3::new(-1.0, 0.5, 0.2), DVec3::splat(7.0)]
        {
            let exact = winding_number(&mesh, q);
            let sum: f64 = fine.iter().map(|t| solid_angle(q, t)).sum::<f64>() / (4.0 * PI);
            assert!((sum - exact).abs() < 1e-9, "{sum} vs {exact}");
            assert!((fast.eval(q) - exact).abs() < 0.05);
        }
    }

    #[test]
    fn fast_winding_matches_exact() {
        let mesh = uv_sphere(DVec3::new(0.3, -0.2, 0.1), 1.0, 48, 96);
        let tris: Vec<[DVec3; 3]> = (0..mesh.triangles.len()).map(|t| mesh.corners(t)).collect();
        let bvh = Bvh::build(&tris);
        let fast = FastWinding::new(&tris, &bvh);
        let mut rng = Lcg(7);
        let (mut max_err, mut max_refined): (f64, f64) = (0.0, 0.0);
        for _ in 0..2000 {
            let q = DVec3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
            let exact = winding_number(&mesh, q);
            max_err = max_err.max((fast.eval(q) - exact).abs());
            max_refined = max_refined.max((fast.eval_with(q, BETA_REFINE) - exact).abs());
            assert_eq!(fast.inside(q), exact > 0.5, "at {q}");
        }
        eprintln!(
            "fast winding number: max |error| {max_err:.2e} (beta {BETA}), {max_refined:.2e} (beta {BETA_REFINE}) over 2000 points"
        );
        assert!(max_err < 0.05 && max_refined < 0.01, "max error {max_err}, refined {max_refined}");
    }
}
