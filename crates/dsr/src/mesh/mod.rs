//! Triangle meshes and their loaders.
//!
//! A [`TriMesh`] is an indexed triangle list in `f64` world coordinates: the
//! input of the voxeliser ([`crate::voxelise`], which turns it into a signed
//! distance volume as in Jones 1996, *The production of volume data from
//! triangular meshes using voxelisation*).
//!
//! # Conventions
//! * Triangles are `[u32; 3]` indices into `positions`. Counter-clockwise
//!   order seen from outside (outward normals) is the usual orientation, but
//!   nothing here depends on it: inside/outside is decided later by the
//!   generalised winding number, which tolerates flipped triangles and holes.
//! * [`TriMesh::new`] is the validating constructor (at least one triangle,
//!   indices in range, finite coordinates). The fields are public for cheap
//!   access; code that builds a `TriMesh` by hand should still go through
//!   `new`, and [`crate::voxelise::voxelise`] re-validates its input.
//! * "Closed" means watertight after welding: every edge is shared by exactly
//!   two triangles once vertices with bit-identical positions are merged
//!   (so STL files, which repeat vertices per facet, can be closed too).
//!
//! # Loaders
//! [`load_mesh`] picks the format by file extension: `.obj` ([`obj`], via
//! `tobj`), `.stl` ([`stl`], binary and ASCII, via `stl_io`), `.ply` ([`ply`],
//! binary and ASCII, via `ply-rs-bw`) and `.off` ([`off`], hand-written).
//! Polygons are triangulated as fans. Every error names the file; no input
//! makes a loader panic. [`shapes`] generates closed test meshes (box, UV
//! sphere, torus).

pub mod obj;
pub mod off;
pub mod ply;
pub mod shapes;
pub mod stl;
mod trimesh;

use std::path::Path;

#[cfg(test)]
use glam::DVec3;

use crate::{Error, Result};
pub use trimesh::{MeshInfo, TriMesh};

/// The file extensions [`load_mesh`] understands.
pub const SUPPORTED_EXTENSIONS: [&str; 4] = ["obj", "stl", "ply", "off"];

/// Loads a triangle mesh, choosing the format by extension (case-insensitive):
/// `.obj`, `.stl` (binary or ASCII), `.ply` (binary or ASCII), `.off`.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read; [`Error::Format`] naming the file
/// for an unknown extension (the supported ones are listed), malformed,
/// truncated or empty content, a file without triangles (only points or
/// lines), out-of-range indices or non-finite coordinates.
pub fn load_mesh(path: &Path) -> Result<TriMesh> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let loader: fn(&Path, &[u8]) -> Result<TriMesh> = match ext.as_deref() {
        Some("obj") => obj::parse,
        Some("stl") => stl::parse,
        Some("ply") => ply::parse,
        Some("off") => off::parse,
        _ => {
            return Err(Error::format(
                path,
                format!(
                    "unknown mesh format; supported extensions: {}",
                    SUPPORTED_EXTENSIONS.map(|e| format!(".{e}")).join(", ")
                ),
            ))
        }
    };
    let bytes = crate::input::read_limited(path, crate::input::MAX_MESH_BYTES, "mesh file")?;
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(Error::format(path, "file is empty"));
    }
    loader(path, &bytes)
}

/// A unit cube `[0, 1]^3` with outward triangles; used by tests across the crate.
#[cfg(test)]
pub(crate) fn unit_cube() -> TriMesh {
    shapes::cuboid(DVec3::ZERO, DVec3::ONE)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn cube_is_closed_and_missing_face_is_not() {
        let cube = unit_cube();
        assert!(cube.is_closed());
        let info = cube.info();
        assert_eq!((info.triangles, info.vertices, info.boundary_edges), (12, 8, 0));
        assert_eq!(info.bounds, (DVec3::ZERO, DVec3::ONE));

        let mut open = cube.clone();
        open.triangles.truncate(10);
        assert!(!open.is_closed());
        assert_eq!(open.info().boundary_edges, 4);
    }

    #[test]
    fn closedness_welds_duplicate_positions() {
        // A cube stored STL-style: three fresh vertices per triangle.
        let cube = unit_cube();
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for t in 0..cube.triangles.len() {
            let base = positions.len() as u32;
            positions.extend(cube.corners(t));
            triangles.push([base, base + 1, base + 2]);
        }
        let soup = TriMesh::new(positions, triangles).unwrap();
        assert!(soup.is_closed());
    }

    #[test]
    fn new_refuses_bad_meshes() {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        assert!(TriMesh::new(p.clone(), vec![]).is_err());
        let e = TriMesh::new(p.clone(), vec![[0, 1, 3]]).unwrap_err();
        assert!(e.to_string().contains("triangle 0"), "{e}");
        let mut bad = p;
        bad[1].y = f64::NAN;
        let e = TriMesh::new(bad, vec![[0, 1, 2]]).unwrap_err();
        assert!(e.to_string().contains("vertex 1"), "{e}");
    }

    #[test]
    fn unknown_extension_lists_supported_ones() {
        let e = load_mesh(Path::new("model.xyz")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("model.xyz") && msg.contains(".obj") && msg.contains(".off"), "{msg}");
    }

    #[test]
    fn missing_file_is_an_io_error_naming_it() {
        let e = load_mesh(Path::new("/nonexistent/dir/cube.obj")).unwrap_err();
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("cube.obj"));
    }
}
