//! Triangle meshes and their loaders.
//!
//! A [`TriMesh`] is an indexed triangle list in `f64` world coordinates: the
//! input of the voxeliser ([`crate::voxelize`], which turns it into a signed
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
//!   `new`, and [`crate::voxelize::voxelize`] re-validates its input.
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

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;

use crate::{Error, Result};

/// An indexed triangle mesh in world coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    /// Vertex positions (world units).
    pub positions: Vec<DVec3>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// A summary of a mesh, for printing (`dsr voxelise`, `dsr info`).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshInfo {
    /// Number of triangles.
    pub triangles: usize,
    /// Number of vertices (as stored, before welding).
    pub vertices: usize,
    /// Bounding box `(min, max)` of the vertices used by triangles.
    pub bounds: (DVec3, DVec3),
    /// Whether every edge is shared by exactly two triangles (after welding).
    pub closed: bool,
    /// Edges used by a single triangle (after welding).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles (after welding).
    pub nonmanifold_edges: usize,
}

/// Edge statistics after welding identical positions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct EdgeReport {
    pub boundary: usize,
    pub nonmanifold: usize,
}

impl TriMesh {
    /// Builds a mesh, validating it.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if there are no triangles, a triangle refers to
    /// a vertex that does not exist (the triangle is named), or a vertex has a
    /// NaN or infinite coordinate (the vertex is named).
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        let mesh = Self { positions, triangles };
        mesh.validate()?;
        Ok(mesh)
    }

    /// Checks the invariants that [`TriMesh::new`] promises.
    pub(crate) fn validate(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::invalid("mesh has no triangles"));
        }
        if let Some((i, p)) = self.positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(Error::invalid(format!("vertex {i} has a non-finite coordinate ({}, {}, {})", p.x, p.y, p.z)));
        }
        let n = self.positions.len();
        if let Some((t, tri)) = self.triangles.iter().enumerate().find(|(_, tri)| tri.iter().any(|&v| v as usize >= n))
        {
            return Err(Error::invalid(format!(
                "triangle {t} refers to vertex {tri:?} but the mesh has only {n} vertices"
            )));
        }
        Ok(())
    }

    /// Bounding box `(min, max)` of the vertices that triangles use
    /// (unreferenced vertices are ignored).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for tri in &self.triangles {
            for &v in tri {
                if let Some(&p) = self.positions.get(v as usize) {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
        (lo, hi)
    }

    /// The three corners of triangle `t`.
    ///
    /// # Panics
    /// If `t` or its indices are out of range (never for a validated mesh).
    #[inline]
    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        self.triangles[t].map(|v| self.positions[v as usize])
    }

    /// Whether every edge is shared by exactly two triangles, after welding
    /// vertices with identical positions. Triangles that degenerate to a
    /// segment or point after welding are ignored.
    pub fn is_closed(&self) -> bool {
        let r = self.edge_report();
        r.boundary == 0 && r.nonmanifold == 0
    }

    /// A summary: counts, bounds, closedness.
    pub fn info(&self) -> MeshInfo {
        let r = self.edge_report();
        MeshInfo {
            triangles: self.triangles.len(),
            vertices: self.positions.len(),
            bounds: self.bounds(),
            closed: r.boundary == 0 && r.nonmanifold == 0,
            boundary_edges: r.boundary,
            nonmanifold_edges: r.nonmanifold,
        }
    }

    /// Counts boundary and non-manifold edges after welding.
    pub(crate) fn edge_report(&self) -> EdgeReport {
        let welded = self.welded_indices();
        let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.triangles.len() * 3 / 2);
        for tri in &self.triangles {
            let w = tri.map(|v| welded.get(v as usize).copied().unwrap_or(v));
            if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
                continue;
            }
            for e in 0..3 {
                let (a, b) = (w[e], w[(e + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        let mut report = EdgeReport::default();
        for &count in edges.values() {
            match count {
                1 => report.boundary += 1,
                2 => {}
                _ => report.nonmanifold += 1,
            }
        }
        report
    }

    /// For each vertex, the index of the first vertex with the same position.
    pub(crate) fn welded_indices(&self) -> Vec<u32> {
        let mut first: HashMap<[u64; 3], u32> = HashMap::with_capacity(self.positions.len());
        self.positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                // +0.0 and -0.0 are the same position.
                let key = [p.x, p.y, p.z].map(|c| (c + 0.0).to_bits());
                *first.entry(key).or_insert(i as u32)
            })
            .collect()
    }
}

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
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(Error::format(path, "file is empty"));
    }
    loader(path, &bytes)
}

/// Builds a validated mesh for a loader, turning validation errors into
/// [`Error::Format`] naming `path`.
pub(crate) fn mesh_from_parts(path: &Path, positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<TriMesh> {
    if triangles.is_empty() {
        return Err(Error::format(path, "no triangles found (the file holds only points or lines, or nothing)"));
    }
    TriMesh::new(positions, triangles).map_err(|e| match e {
        Error::InvalidInput(msg) => Error::format(path, msg),
        other => other,
    })
}

/// Appends the fan triangulation of polygon `face` to `out`; polygons with
/// fewer than three corners are skipped (returns `false`).
pub(crate) fn push_fan(face: &[u32], out: &mut Vec<[u32; 3]>) -> bool {
    if face.len() < 3 {
        return false;
    }
    for i in 1..face.len() - 1 {
        out.push([face[0], face[i], face[i + 1]]);
    }
    true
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
