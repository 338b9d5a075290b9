//! The indexed triangle mesh ([`TriMesh`]), its validation, and what the
//! loaders and the voxeliser ask of it: a summary, welding and edge counts
//! (closed or open), and the helpers every loader builds a mesh with.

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
