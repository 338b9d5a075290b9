//! Unbalanced edges of a mesh, and a bound on how fast its winding number
//! can change.
//!
//! The gradient of the solid angle a surface subtends is a line integral over
//! its boundary (the Biot–Savart law: the field of a current loop is the
//! gradient of the solid angle it subtends). Summed over the triangles of a
//! mesh, the integrals along an edge cancel when two triangles traverse it in
//! opposite directions, so only edges with a nonzero *net* count of
//! traversals remain: the boundary of holes, edges of flipped triangles
//! (counted twice), non-manifold edges. With `m_e` that net count,
//!
//! ```text
//! |∇w(q)| ≤ 1/(4π) Σ_e |m_e| · length_e / dist(q, e)²
//! ```
//!
//! away from the surface. A closed, consistently oriented mesh has no such
//! edges: its winding number is constant off the surface. [`Rims`] keeps
//! these edges in a BVH and bounds `|∇w|` over a box; the voxeliser uses the
//! bound to sign whole blocks of samples by one winding number at the block's
//! centre when `|w − ½|` exceeds the largest change the bound allows.
//!
//! Coordinates are those of the triangles given (index space in the voxeliser).

use std::collections::HashMap;
use std::f64::consts::PI;

use glam::DVec3;

use super::bvh::{Bvh, MAX_DEPTH};

/// The unbalanced edges of a mesh, with a tree for gradient bounds, and the
/// mesh's edge counts (the same census as [`crate::mesh::TriMesh::info`]).
pub(crate) struct Rims {
    /// Edge end points.
    edges: Vec<[DVec3; 3]>,
    /// `|m_e| · length_e` per edge.
    weight: Vec<f64>,
    /// Tree over the edges (as degenerate triangles `[a, b, b]`); `None` if there are none.
    bvh: Option<Bvh>,
    /// Sum of `weight` per node.
    node_weight: Vec<f64>,
    /// Edges used by one triangle (after welding).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles (after welding).
    pub nonmanifold_edges: usize,
}

impl Rims {
    /// Finds the unbalanced edges of `triangles` over `positions`; `welded[v]`
    /// names the representative of vertex `v` (vertices at the same position
    /// share one), so that seams of duplicated vertices cancel.
    pub fn new(positions: &[DVec3], triangles: &[[u32; 3]], welded: &[u32]) -> Self {
        // Per undirected edge: (uses, net uses from the lower to the higher index).
        let mut census: HashMap<(u32, u32), (u32, i64)> = HashMap::with_capacity(triangles.len() * 3 / 2);
        for tri in triangles {
            let w = tri.map(|v| welded.get(v as usize).copied().unwrap_or(v));
            if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
                continue; // degenerate after welding: no area, no solid angle
            }
            for e in 0..3 {
                let (a, b) = (w[e], w[(e + 1) % 3]);
                let entry = census.entry((a.min(b), a.max(b))).or_insert((0, 0));
                entry.0 += 1;
                entry.1 += if a < b { 1 } else { -1 };
            }
        }
        let boundary_edges = census.values().filter(|&&(uses, _)| uses == 1).count();
        let nonmanifold_edges = census.values().filter(|&&(uses, _)| uses > 2).count();
        let mut edges = Vec::new();
        let mut weight = Vec::new();
        let mut keys: Vec<_> = census.into_iter().map(|(k, (_, m))| (k, m)).filter(|&(_, m)| m != 0).collect();
        keys.sort_unstable(); // deterministic tree
        for ((a, b), m) in keys {
            if let (Some(&pa), Some(&pb)) = (positions.get(a as usize), positions.get(b as usize)) {
                edges.push([pa, pb, pb]);
                weight.push(m.unsigned_abs() as f64 * (pb - pa).length());
            }
        }
        if edges.is_empty() {
            return Self { edges, weight, bvh: None, node_weight: Vec::new(), boundary_edges, nonmanifold_edges };
        }
        let bvh = Bvh::build(&edges);
        let mut node_weight = vec![0.0; bvh.nodes.len()];
        for n in (0..bvh.nodes.len()).rev() {
            let node = bvh.nodes[n];
            node_weight[n] = if node.is_leaf() {
                bvh.leaf_triangles(&node).iter().map(|&e| weight[e as usize]).sum()
            } else {
                node_weight[n + 1] + node_weight[node.index as usize]
            };
        }
        Self { edges, weight, bvh: Some(bvh), node_weight, boundary_edges, nonmanifold_edges }
    }

    /// Number of unbalanced edges.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// An upper bound on `|∇w|` over the box `[lo, hi]`, assuming no triangle
    /// crosses it; infinite if an unbalanced edge's bounding box touches it.
    pub fn gradient_bound(&self, lo: DVec3, hi: DVec3) -> f64 {
        let Some(bvh) = &self.bvh else { return 0.0 };
        let mut stack = [0u32; MAX_DEPTH];
        let mut top = 1;
        let mut sum = 0.0;
        while top > 0 {
            top -= 1;
            let n = stack[top] as usize;
            let node = &bvh.nodes[n];
            let d2 = box_distance2(node.lo, node.hi, lo, hi);
            let diag2 = (node.hi - node.lo).length_squared();
            if d2 > 0.0 && d2 > 4.0 * diag2 {
                // Every edge below is at least this far away.
                sum += self.node_weight[n] / d2;
            } else if node.is_leaf() {
                for &e in bvh.leaf_triangles(node) {
                    let [a, b, _] = self.edges[e as usize];
                    let d2 = box_distance2(a.min(b), a.max(b), lo, hi);
                    if d2 == 0.0 {
                        return f64::INFINITY;
                    }
                    sum += self.weight[e as usize] / d2;
                }
            } else {
                stack[top] = (n + 1) as u32;
                stack[top + 1] = node.index;
                top += 2;
            }
        }
        sum / (4.0 * PI)
    }
}

/// Squared distance between boxes `[a_lo, a_hi]` and `[b_lo, b_hi]` (0 if they touch).
#[inline]
fn box_distance2(a_lo: DVec3, a_hi: DVec3, b_lo: DVec3, b_hi: DVec3) -> f64 {
    let gap = (b_lo - a_hi).max(a_lo - b_hi).max(DVec3::ZERO);
    gap.length_squared()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{cuboid, uv_sphere};
    use crate::voxelise::testutil::Lcg;
    use crate::voxelise::winding_number;

    #[test]
    fn closed_meshes_have_no_rims_and_open_ones_do() {
        let cube = cuboid(DVec3::ZERO, DVec3::ONE);
        let welded = cube.welded_indices();
        assert_eq!(Rims::new(&cube.positions, &cube.triangles, &welded).len(), 0);
        let mut open = cube.clone();
        open.triangles.truncate(10);
        assert_eq!(Rims::new(&open.positions, &open.triangles, &welded).len(), 4);
        let mut flipped = cube;
        flipped.triangles[0].swap(1, 2);
        // The flipped triangle's three edges each count twice.
        let rims = Rims::new(&flipped.positions, &flipped.triangles, &welded);
        assert_eq!(rims.len(), 3);
    }

    #[test]
    fn bound_holds_against_finite_differences() {
        let mut sphere = uv_sphere(DVec3::ZERO, 1.0, 12, 24);
        sphere.triangles.drain(0..30); // a cap-shaped hole at the north pole
        sphere.triangles[100].swap(1, 2);
        let welded = sphere.welded_indices();
        let rims = Rims::new(&sphere.positions, &sphere.triangles, &welded);
        assert!(rims.len() > 10);
        let mut rng = Lcg(9);
        let h = 1e-5;
        let mut checked = 0;
        while checked < 300 {
            let q = DVec3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
            if (q.length() - 1.0).abs() < 0.1 {
                continue; // keep away from the surface
            }
            let grad = DVec3::new(
                winding_number(&sphere, q + DVec3::X * h) - winding_number(&sphere, q - DVec3::X * h),
                winding_number(&sphere, q + DVec3::Y * h) - winding_number(&sphere, q - DVec3::Y * h),
                winding_number(&sphere, q + DVec3::Z * h) - winding_number(&sphere, q - DVec3::Z * h),
            ) / (2.0 * h);
            let bound = rims.gradient_bound(q, q);
            assert!(grad.length() <= bound * 1.0001 + 1e-6, "at {q}: |grad| {} > bound {bound}", grad.length());
            checked += 1;
        }
    }
}
