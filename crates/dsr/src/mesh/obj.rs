//! Wavefront OBJ loading via `tobj`.
//!
//! All objects and groups of the file are merged into one mesh. Polygons are
//! triangulated as fans by `tobj`. Points (`p`) and polylines (`l`) are
//! removed before parsing (`tobj` would read `l 1 2 3` as a triangle), and
//! faces of fewer than three corners are ignored, so a file holding only
//! points or lines is refused as having no triangles. Materials (`mtllib`) are not read: the voxeliser needs geometry
//! only.

use std::io::BufReader;
use std::path::Path;

use glam::DVec3;

use super::trimesh::{mesh_from_parts, TriMesh};
use crate::{Error, Result};

/// Parses OBJ text; `path` is used in error messages only.
///
/// # Errors
/// [`Error::Format`] naming `path` for malformed content, out-of-range
/// indices, non-finite coordinates or a file without triangles.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let options = tobj::LoadOptions { single_index: false, triangulate: true, ignore_points: true, ignore_lines: true };
    let text = without_points_and_lines(bytes);
    let mut reader = BufReader::new(&text[..]);
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| Error::format(path, format!("not a valid OBJ file: {e}")))?;

    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let base = positions.len();
        positions.extend(
            mesh.positions.chunks_exact(3).map(|c| DVec3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2]))),
        );
        let local_count = positions.len() - base;
        for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
            if let Some(&bad) = tri.iter().find(|&&v| v as usize >= local_count) {
                return Err(Error::format(
                    path,
                    format!("object {:?}: triangle {t} refers to missing vertex {bad}", model.name),
                ));
            }
            let index = |v: u32| u32::try_from(base + v as usize);
            match (index(tri[0]), index(tri[1]), index(tri[2])) {
                (Ok(a), Ok(b), Ok(c)) => triangles.push([a, b, c]),
                _ => return Err(Error::format(path, "more than 2^32 vertices")),
            }
        }
    }
    mesh_from_parts(path, positions, triangles)
}

/// `bytes` without `p` and `l` statements (and their `\\` continuation lines).
fn without_points_and_lines(bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len());
    let mut skipping = false;
    for line in bytes.split_inclusive(|&b| b == b'\n') {
        let trimmed = line.trim_ascii();
        let starts =
            |keyword: u8| trimmed.first() == Some(&keyword) && trimmed.get(1).is_some_and(u8::is_ascii_whitespace);
        if !skipping && (starts(b'l') || starts(b'p')) {
            skipping = true;
        }
        if skipping {
            skipping = trimmed.ends_with(b"\\");
            out.push(b'\n'); // keep line numbers
            continue;
        }
        out.extend_from_slice(line);
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const CUBE: &str = "# unit cube\n\
        v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n\
        f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";

    #[test]
    fn parses_quads_into_a_closed_cube() {
        let m = parse(Path::new("cube.obj"), CUBE.as_bytes()).unwrap();
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.positions.len(), 8);
        assert!(m.is_closed());
    }

    #[test]
    fn lines_only_is_an_error_naming_the_file() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 1 2 3\nl 1 \\\n 2 3\np 1\n";
        let e = parse(Path::new("wire.obj"), text.as_bytes()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("wire.obj") && msg.contains("no triangles"), "{msg}");
    }

    #[test]
    fn out_of_range_index_is_an_error() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
        let e = parse(Path::new("bad.obj"), text.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("bad.obj"), "{e}");
    }

    #[test]
    fn nan_vertex_is_an_error() {
        let text = "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
        let e = parse(Path::new("nan.obj"), text.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("nan.obj"), "{e}");
    }
}
