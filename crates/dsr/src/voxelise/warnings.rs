//! The voxeliser's warnings about the mesh: open (boundary or non-manifold
//! edges), inconsistently oriented, or inside out. One sentence each, for the
//! caller to show; the library never prints.

use glam::DVec3;

use super::rim::Rims;

/// What the caller should know about a mesh with these unbalanced edges
/// (`rims`) and these triangles (`tris`, in index space).
pub(super) fn mesh_warnings(rims: &Rims, tris: &[[DVec3; 3]]) -> Vec<String> {
    let mut warnings = Vec::new();
    if rims.boundary_edges > 0 || rims.nonmanifold_edges > 0 {
        let nonmanifold = if rims.nonmanifold_edges > 0 {
            format!(", {} non-manifold edges", rims.nonmanifold_edges)
        } else {
            String::new()
        };
        warnings.push(format!(
            "mesh is not closed: {} boundary edges{nonmanifold}; inside/outside decided by winding number",
            rims.boundary_edges
        ));
    } else if rims.len() > 0 {
        warnings.push(format!(
            "mesh orientation is inconsistent: {} edges are traversed twice in the same direction \
             (flipped triangles); inside/outside decided by winding number",
            rims.len()
        ));
    } else if tris.iter().map(|[a, b, c]| a.dot(b.cross(*c))).sum::<f64>() < 0.0 {
        warnings.push(
            "mesh is inside out: its signed volume is negative (triangles face inward), so the \
             winding number is -1 inside and the field has no inside; reverse the triangles"
                .to_string(),
        );
    }
    warnings
}
