//! Stanford PLY loading (ASCII and binary, either byte order) via `ply-rs-bw`.
//!
//! Reads the `vertex` element's `x`, `y`, `z` properties (any numeric type)
//! and the `face` element's index list (`vertex_indices` or `vertex_index`,
//! any integer type). Faces are triangulated as fans; faces with fewer than
//! three corners are skipped. Other elements and properties (normals,
//! colours, edges) are ignored. A PLY without faces (a point cloud) is
//! refused as having no triangles.

use std::io::BufReader;
use std::path::Path;

use glam::DVec3;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};

use super::trimesh::{mesh_from_parts, push_fan, TriMesh};
use crate::{Error, Result};

/// Parses a PLY file's bytes; `path` is used in error messages only.
///
/// # Errors
/// [`Error::Format`] naming `path` for a malformed header or body, missing
/// coordinates, negative or out-of-range indices, non-finite coordinates or a
/// file without faces.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let parser = Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(&mut BufReader::new(bytes))
        .map_err(|e| Error::format(path, format!("not a valid PLY file: {}", ply_error(&e))))?;

    let Some(vertices) = ply.payload.get("vertex") else {
        return Err(Error::format(path, "no `vertex` element"));
    };
    let mut positions = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let coord = |name: &str| {
            v.get(name)
                .and_then(scalar_f64)
                .ok_or_else(|| Error::format(path, format!("vertex {i} has no numeric `{name}` property")))
        };
        positions.push(DVec3::new(coord("x")?, coord("y")?, coord("z")?));
    }

    let Some(faces) = ply.payload.get("face") else {
        return Err(Error::format(path, "no triangles found: the file has no `face` element (a point cloud?)"));
    };
    let mut triangles = Vec::with_capacity(faces.len());
    for (f, face) in faces.iter().enumerate() {
        let list = face
            .get("vertex_indices")
            .or_else(|| face.get("vertex_index"))
            .ok_or_else(|| Error::format(path, format!("face {f} has no `vertex_indices` list")))?;
        let indices = list
            .to_u32_list()
            .ok_or_else(|| Error::format(path, format!("face {f}: indices must be a list of non-negative integers")))?;
        push_fan(&indices, &mut triangles);
    }
    mesh_from_parts(path, positions, triangles)
}

/// A PLY parser error in one line: its first line, with the text of the
/// line that did not parse where the parser quotes it (`String: '...'`).
fn ply_error(e: &impl std::fmt::Display) -> String {
    let text = e.to_string();
    let head = crate::error::first_line(&text);
    let quoted = text.lines().find_map(|l| l.trim().strip_prefix("String: '")).map(|q| q.trim_end_matches('\''));
    match quoted {
        Some(q) if !q.trim().is_empty() => format!("{head}: `{}`", q.trim()),
        _ => head,
    }
}

/// A scalar property as `f64` (lists give `None`).
fn scalar_f64(p: &Property) -> Option<f64> {
    match *p {
        Property::Char(v) => Some(f64::from(v)),
        Property::UChar(v) => Some(f64::from(v)),
        Property::Short(v) => Some(f64::from(v)),
        Property::UShort(v) => Some(f64::from(v)),
        Property::Int(v) => Some(f64::from(v)),
        Property::UInt(v) => Some(f64::from(v)),
        Property::Float(v) => Some(f64::from(v)),
        Property::Double(v) => Some(v),
        _ => None,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::mesh::unit_cube;

    fn header(format: &str, nv: usize, nf: usize) -> String {
        format!(
            "ply\nformat {format} 1.0\ncomment test cube\nelement vertex {nv}\n\
             property float x\nproperty float y\nproperty float z\n\
             element face {nf}\nproperty list uchar int vertex_indices\nend_header\n"
        )
    }

    /// The cube as six quads, in ASCII.
    fn ascii_cube() -> String {
        let cube = unit_cube();
        let mut s = header("ascii", 8, 6);
        for p in &cube.positions {
            s.push_str(&format!("{} {} {}\n", p.x, p.y, p.z));
        }
        for q in cube.triangles.chunks(2) {
            s.push_str(&format!("4 {} {} {} {}\n", q[0][0], q[0][1], q[0][2], q[1][2]));
        }
        s
    }

    fn binary_cube() -> Vec<u8> {
        let cube = unit_cube();
        let mut b = header("binary_little_endian", 8, 12).into_bytes();
        for p in &cube.positions {
            for c in [p.x, p.y, p.z] {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        for t in &cube.triangles {
            b.push(3);
            for &v in t {
                b.extend_from_slice(&(v as i32).to_le_bytes());
            }
        }
        b
    }

    #[test]
    fn parser_errors_are_one_line_quoting_the_bad_header_line() {
        let bad = header("ascii", 8, 6).replace("element vertex 8", "element vertex -3");
        let e = parse(Path::new("neg.ply"), bad.as_bytes()).unwrap_err().to_string();
        assert_eq!(e, "neg.ply: not a valid PLY file: Line 4: Couldn't parse line: `element vertex -3`");
        // a binary file claiming billions of vertices, with none in it
        let big = header("binary_little_endian", 4_000_000_000, 1);
        let e = parse(Path::new("big.ply"), big.as_bytes()).unwrap_err().to_string();
        assert!(e.starts_with("big.ply: not a valid PLY file: ") && e.contains("4000000000"), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }

    #[test]
    fn ascii_quads_are_triangulated() {
        let m = parse(Path::new("cube.ply"), ascii_cube().as_bytes()).unwrap();
        assert_eq!((m.triangles.len(), m.positions.len()), (12, 8));
        assert!(m.is_closed());
    }

    #[test]
    fn binary_cube_parses() {
        let m = parse(Path::new("cube.ply"), &binary_cube()).unwrap();
        assert_eq!(m.triangles, unit_cube().triangles);
        assert!(m.is_closed());
    }

    #[test]
    fn truncated_binary_is_an_error_naming_the_file() {
        let b = binary_cube();
        for cut in [b.len() - 1, b.len() - 30, 200] {
            let e = parse(Path::new("cut.ply"), &b[..cut]).unwrap_err();
            assert!(e.to_string().contains("cut.ply"), "{e}");
        }
    }

    #[test]
    fn point_cloud_and_bad_index_are_errors() {
        let cloud = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
                     property float z\nend_header\n0 0 0\n";
        let e = parse(Path::new("cloud.ply"), cloud.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("no triangles"), "{e}");

        let bad = ascii_cube().replacen("4 0 2 3 1", "4 0 2 3 99", 1);
        let e = parse(Path::new("bad.ply"), bad.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("bad.ply"), "{e}");
        let neg = ascii_cube().replacen("4 0 2 3 1", "4 0 2 3 -1", 1);
        assert!(parse(Path::new("neg.ply"), neg.as_bytes()).is_err());
    }
}
