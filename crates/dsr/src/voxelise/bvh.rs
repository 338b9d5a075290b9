//! A bounding volume hierarchy over triangles.
//!
//! Binary tree built top-down by splitting at the median centroid along the
//! longest axis of the node's centroid bounds (so depth is at most
//! `ceil(log2(n / LEAF_SIZE)) + 1`, whatever the geometry). Nodes are stored
//! flat in depth-first order: an inner node's left child is the next node,
//! its right child is named. Leaves hold a range of [`Bvh::order`], the
//! triangle indices sorted so that each node's triangles are contiguous.
//!
//! The tree carries only boxes; per-node data for particular queries (the
//! dipole moments of the fast winding number, [`super::winding`]) are kept
//! beside it, indexed like [`Bvh::nodes`].

use glam::DVec3;

/// Triangles per leaf, at most.
pub(crate) const LEAF_SIZE: usize = 8;

/// Upper bound on the traversal stack for any tree this module builds
/// (depth is at most 33 for 2^32 triangles).
pub(crate) const MAX_DEPTH: usize = 64;

/// One BVH node.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    /// Bounding box of the node's triangles.
    pub lo: DVec3,
    /// Bounding box of the node's triangles.
    pub hi: DVec3,
    /// Leaf: first entry in `order`. Inner: index of the right child.
    pub index: u32,
    /// Leaf: number of triangles (> 0). Inner: 0.
    pub count: u32,
}

impl Node {
    /// Whether the node is a leaf.
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A BVH over a set of triangles given by their corners.
#[derive(Clone, Debug)]
pub(crate) struct Bvh {
    /// Nodes, root first, in depth-first order.
    pub nodes: Vec<Node>,
    /// Triangle indices, grouped by leaf.
    pub order: Vec<u32>,
}

impl Bvh {
    /// Builds the tree over `tris` (three corners each; at least one).
    pub fn build(tris: &[[DVec3; 3]]) -> Self {
        debug_assert!(!tris.is_empty() && tris.len() <= u32::MAX as usize);
        let centroids: Vec<DVec3> = tris.iter().map(|t| (t[0] + t[1] + t[2]) / 3.0).collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF_SIZE + 1);
        build_node(tris, &centroids, &mut order, 0, &mut nodes);
        Self { nodes, order }
    }

    /// The triangle indices of leaf `node`.
    #[inline]
    pub fn leaf_triangles(&self, node: &Node) -> &[u32] {
        &self.order[node.index as usize..(node.index + node.count) as usize]
    }
}

/// Builds the subtree for `order` (which starts at `offset` in the full
/// order array) and returns its node index.
fn build_node(
    tris: &[[DVec3; 3]],
    centroids: &[DVec3],
    order: &mut [u32],
    offset: usize,
    nodes: &mut Vec<Node>,
) -> usize {
    // Bound the triangles and their centroids.
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let (mut c_lo, mut c_hi) = (lo, hi);
    for &t in order.iter() {
        for p in tris[t as usize] {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        c_lo = c_lo.min(centroids[t as usize]);
        c_hi = c_hi.max(centroids[t as usize]);
    }
    let me = nodes.len();
    nodes.push(Node { lo, hi, index: offset as u32, count: order.len() as u32 });
    if order.len() <= LEAF_SIZE {
        return me;
    }

    // Split at the median centroid along the longest axis.
    let extent = c_hi - c_lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis]));
    let (left, right) = order.split_at_mut(mid);
    build_node(tris, centroids, left, offset, nodes);
    let right_index = build_node(tris, centroids, right, offset + mid, nodes);
    nodes[me].index = right_index as u32;
    nodes[me].count = 0;
    me
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn every_triangle_is_in_exactly_one_leaf_inside_its_boxes() {
        let tris: Vec<[DVec3; 3]> = (0..1000)
            .map(|i| {
                let p = DVec3::new((i % 10) as f64, ((i / 10) % 10) as f64, (i / 100) as f64);
                [p, p + DVec3::X * 0.5, p + DVec3::Y * 0.5]
            })
            .collect();
        let bvh = Bvh::build(&tris);
        let mut seen = vec![0; tris.len()];
        // Walk with the parent's box, checking containment.
        let mut stack = vec![(0usize, DVec3::splat(-1e9), DVec3::splat(1e9), 0usize)];
        let mut max_depth = 0;
        while let Some((n, plo, phi, depth)) = stack.pop() {
            max_depth = max_depth.max(depth);
            let node = bvh.nodes[n];
            assert!(node.lo.cmpge(plo).all() && node.hi.cmple(phi).all());
            if node.is_leaf() {
                for &t in bvh.leaf_triangles(&node) {
                    seen[t as usize] += 1;
                    for p in tris[t as usize] {
                        assert!(p.cmpge(node.lo).all() && p.cmple(node.hi).all());
                    }
                }
            } else {
                stack.push((n + 1, node.lo, node.hi, depth + 1));
                stack.push((node.index as usize, node.lo, node.hi, depth + 1));
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        assert!(max_depth <= 8, "depth {max_depth}");
    }
}
