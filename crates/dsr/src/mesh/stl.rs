//! STL loading (binary and ASCII) via `stl_io`.
//!
//! The encoding is decided from the bytes, not trusted from the first word:
//! a file whose size is exactly `84 + 50 * count` (the binary layout for the
//! triangle count in its header) is binary even if its 80-byte header starts
//! with `solid`, as many exporters write; otherwise a file starting with
//! `solid` is ASCII. `stl_io` welds bit-identical vertices, so a watertight
//! STL gives a closed [`TriMesh`]. Stored facet normals are ignored.

use std::io::Cursor;
use std::path::Path;

use glam::DVec3;

use super::trimesh::{mesh_from_parts, TriMesh};
use crate::{Error, Result};

/// Bytes before the first triangle of a binary STL: header and count.
const BINARY_HEADER: usize = 84;
/// Bytes per triangle of a binary STL.
const BINARY_TRIANGLE: u64 = 50;

/// Parses an STL file's bytes; `path` is used in error messages only.
///
/// # Errors
/// [`Error::Format`] naming `path` for malformed ASCII, truncated binary data,
/// non-finite coordinates or a file without triangles.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let declared = binary_count(bytes);
    let needed = declared.map(|n| BINARY_HEADER as u64 + BINARY_TRIANGLE * u64::from(n));
    let trimmed = trim_leading_whitespace(bytes);
    let looks_ascii = trimmed.starts_with(b"solid");

    let mesh = if looks_ascii && needed != Some(bytes.len() as u64) {
        match read_ascii(trimmed) {
            Ok(m) => m,
            // Some binary files start with `solid` and carry trailing bytes.
            Err(_) if needed.is_some_and(|n| n <= bytes.len() as u64) => {
                read_binary(bytes).map_err(|e| Error::format(path, format!("not a valid STL file: {e}")))?
            }
            Err(e) => return Err(Error::format(path, format!("not a valid ASCII STL file: {e}"))),
        }
    } else {
        // Binary. Check the size here for a clear message.
        let (Some(n), Some(needed)) = (declared, needed) else {
            return Err(Error::format(
                path,
                format!(
                    "not an ASCII STL (no leading `solid`) and too short for a binary STL \
                     ({} bytes, a binary STL needs at least {BINARY_HEADER})",
                    bytes.len()
                ),
            ));
        };
        if needed > bytes.len() as u64 {
            return Err(Error::format(
                path,
                format!(
                    "truncated binary STL: the header declares {n} triangles ({needed} bytes) \
                     but the file has {} bytes",
                    bytes.len()
                ),
            ));
        }
        read_binary(bytes).map_err(|e| Error::format(path, format!("not a valid binary STL file: {e}")))?
    };

    let positions =
        mesh.vertices.iter().map(|v| DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))).collect();
    let mut triangles = Vec::with_capacity(mesh.faces.len());
    for f in &mesh.faces {
        let [a, b, c] = f.vertices;
        match (u32::try_from(a), u32::try_from(b), u32::try_from(c)) {
            (Ok(a), Ok(b), Ok(c)) => triangles.push([a, b, c]),
            _ => return Err(Error::format(path, "more than 2^32 vertices")),
        }
    }
    mesh_from_parts(path, positions, triangles)
}

/// Reads binary STL, hiding a leading `solid` from `stl_io`'s ASCII probe.
fn read_binary(bytes: &[u8]) -> std::io::Result<stl_io::IndexedMesh> {
    let mut data = bytes.to_vec();
    if data.starts_with(b"solid") {
        data[..5].copy_from_slice(b"SOLID");
    }
    stl_io::read_stl(&mut Cursor::new(data))
}

/// Reads ASCII STL that starts with `solid`; `stl_io` wants `"solid "` with a
/// space, which files without a solid name lack.
fn read_ascii(text: &[u8]) -> std::io::Result<stl_io::IndexedMesh> {
    let mut data = Vec::with_capacity(text.len() + 1);
    data.extend_from_slice(b"solid ");
    data.extend_from_slice(text.get(5..).unwrap_or_default());
    stl_io::read_stl(&mut Cursor::new(data))
}

/// The triangle count of a binary header, if the file is long enough to have one.
fn binary_count(bytes: &[u8]) -> Option<u32> {
    let count: [u8; 4] = bytes.get(80..BINARY_HEADER)?.try_into().ok()?;
    Some(u32::from_le_bytes(count))
}

fn trim_leading_whitespace(bytes: &[u8]) -> &[u8] {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    &bytes[start..]
}

/// Writes triangles as binary STL (for tests across the crate).
#[cfg(test)]
pub(crate) fn to_binary(mesh: &TriMesh, header: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..header.len()].copy_from_slice(header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in 0..mesh.triangles.len() {
        out.extend_from_slice(&[0u8; 12]);
        for p in mesh.corners(t) {
            for c in [p.x, p.y, p.z] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// Writes triangles as ASCII STL (for tests across the crate).
#[cfg(test)]
pub(crate) fn to_ascii(mesh: &TriMesh) -> String {
    let mut s = String::from("solid test\n");
    for t in 0..mesh.triangles.len() {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for p in mesh.corners(t) {
            s.push_str(&format!("      vertex {} {} {}\n", p.x, p.y, p.z));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid test\n");
    s
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::mesh::unit_cube;

    #[test]
    fn binary_cube_parses_and_welds() {
        let bytes = to_binary(&unit_cube(), b"binary cube");
        let m = parse(Path::new("cube.stl"), &bytes).unwrap();
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.positions.len(), 8);
        assert!(m.is_closed());
    }

    #[test]
    fn binary_with_solid_header_is_still_binary() {
        let bytes = to_binary(&unit_cube(), b"solid exported by some CAD tool");
        let m = parse(Path::new("cube.stl"), &bytes).unwrap();
        assert_eq!(m.triangles.len(), 12);
    }

    #[test]
    fn ascii_cube_parses() {
        let text = to_ascii(&unit_cube());
        let m = parse(Path::new("cube.stl"), text.as_bytes()).unwrap();
        assert_eq!(m.triangles.len(), 12);
        assert!(m.is_closed());
        // Also without a solid name.
        let bare = text.replacen("solid test", "solid", 1);
        assert_eq!(parse(Path::new("cube.stl"), bare.as_bytes()).unwrap().triangles.len(), 12);
    }

    #[test]
    fn truncated_binary_is_an_error_naming_the_file() {
        let bytes = to_binary(&unit_cube(), b"");
        for len in [0, 10, 83, 84 + 50 * 5 + 7, bytes.len() - 1] {
            let e = parse(Path::new("cut.stl"), &bytes[..len]).unwrap_err();
            assert!(e.to_string().contains("cut.stl"), "{len}: {e}");
        }
    }

    #[test]
    fn zero_triangles_is_an_error() {
        let bytes = to_binary(&TriMesh { positions: vec![], triangles: vec![] }, b"");
        let e = parse(Path::new("empty.stl"), &bytes).unwrap_err();
        assert!(e.to_string().contains("no triangles"), "{e}");
    }

    #[test]
    fn nan_vertex_is_an_error() {
        let mut bytes = to_binary(&unit_cube(), b"");
        bytes[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = parse(Path::new("nan.stl"), &bytes).unwrap_err();
        assert!(e.to_string().contains("nan.stl") && e.to_string().contains("vertex"), "{e}");
    }

    #[test]
    fn malformed_ascii_is_an_error() {
        let e = parse(Path::new("bad.stl"), b"solid x\nfacet normal 0 0\n").unwrap_err();
        assert!(e.to_string().contains("bad.stl"), "{e}");
    }
}
