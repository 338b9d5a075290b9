//! Object File Format (OFF, Geomview) loading, hand-written.
//!
//! ```text
//! OFF                 # header keyword (also COFF, NOFF, CNOFF, STOFF ...)
//! 8 6 0               # vertex, face and edge counts (may follow the keyword on its line)
//! 0 0 0               # one vertex per line: x y z [extra columns ignored]
//! ...
//! 4 0 2 3 1           # one face per line: n i_0 ... i_(n-1) [colour ignored]
//! ```
//!
//! `#` starts a comment; blank lines are skipped. Faces are triangulated as
//! fans; faces with fewer than three corners are skipped. The binary variant
//! (`OFF BINARY`) and 4D/n-dimensional variants are refused with a clear
//! message. Counts in the header are not trusted for allocation.

use std::path::Path;

use glam::DVec3;

use super::trimesh::{mesh_from_parts, push_fan, TriMesh};
use crate::{Error, Result};

/// Parses an OFF file's bytes; `path` is used in error messages only.
///
/// # Errors
/// [`Error::Format`] naming `path` and the line for a missing header, bad
/// counts, malformed or missing vertex/face lines, out-of-range indices,
/// non-finite coordinates or a file without triangles.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| Error::format(path, format!("OFF must be text (binary OFF is not supported): {e}")))?;
    let err = |line: usize, msg: String| Error::format(path, format!("line {line}: {msg}"));

    // Content lines, comments stripped, with 1-based line numbers.
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());

    // Header keyword, possibly followed by the counts.
    let (line_no, first) = lines.next().ok_or_else(|| Error::format(path, "file is empty"))?;
    let keyword_end = first.find(|c: char| c.is_whitespace() || c.is_ascii_digit()).unwrap_or(first.len());
    let (keyword, rest) = first.split_at(keyword_end);
    if !keyword.ends_with("OFF") {
        return Err(err(line_no, format!("expected the OFF header keyword, found {keyword:?}")));
    }
    if keyword.contains('4') || keyword.contains('n') {
        return Err(err(line_no, format!("{keyword} (4D or n-dimensional OFF) is not supported")));
    }
    let rest = rest.trim();
    if rest.starts_with("BINARY") {
        return Err(err(line_no, "binary OFF is not supported".into()));
    }
    let (counts_line, counts) = if rest.is_empty() {
        lines.next().ok_or_else(|| Error::format(path, "missing vertex/face counts after the OFF header"))?
    } else {
        (line_no, rest)
    };
    let counts: Vec<usize> = counts
        .split_whitespace()
        .take(3)
        .map(str::parse)
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| err(counts_line, format!("bad vertex/face counts {counts:?}: {e}")))?;
    let (nv, nf) = match counts[..] {
        [nv, nf, ..] => (nv, nf),
        _ => return Err(err(counts_line, "expected vertex and face counts".into())),
    };
    // Each vertex or face needs at least a line of text: cap the reservations.
    let cap = bytes.len() / 2;

    // Vertices.
    let mut positions = Vec::with_capacity(nv.min(cap));
    for v in 0..nv {
        let (line_no, line) =
            lines.next().ok_or_else(|| Error::format(path, format!("truncated: expected {nv} vertices, found {v}")))?;
        let mut xyz = [0.0; 3];
        let mut tokens = line.split_whitespace();
        for c in &mut xyz {
            let tok = tokens.next().ok_or_else(|| err(line_no, format!("vertex {v} needs three coordinates")))?;
            *c = tok.parse().map_err(|e| err(line_no, format!("vertex {v}: bad coordinate {tok:?}: {e}")))?;
        }
        positions.push(DVec3::from(xyz));
    }

    // Faces.
    let mut triangles = Vec::with_capacity(nf.min(cap));
    let mut face = Vec::new();
    for f in 0..nf {
        let (line_no, line) =
            lines.next().ok_or_else(|| Error::format(path, format!("truncated: expected {nf} faces, found {f}")))?;
        let mut tokens = line.split_whitespace();
        let n: usize = tokens
            .next()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| err(line_no, format!("face {f}: expected a corner count")))?;
        face.clear();
        for _ in 0..n {
            let tok =
                tokens.next().ok_or_else(|| err(line_no, format!("face {f} declares {n} corners but lists fewer")))?;
            let index = tok
                .parse::<u32>()
                .ok()
                .filter(|&i| (i as usize) < nv)
                .ok_or_else(|| err(line_no, format!("face {f}: index {tok:?} is not in 0..{nv}")))?;
            face.push(index);
        }
        push_fan(&face, &mut triangles);
    }
    mesh_from_parts(path, positions, triangles)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const TETRA: &str = "OFF\n# a tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n\n\
                         3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3 255 0 0\n";

    #[test]
    fn parses_a_tetrahedron() {
        let m = parse(Path::new("tetra.off"), TETRA.as_bytes()).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (4, 4));
        assert!(m.is_closed());
    }

    #[test]
    fn counts_on_the_header_line_and_quads() {
        let text = "OFF 4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let m = parse(Path::new("quad.off"), text.as_bytes()).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn bad_input_is_an_error_naming_the_file() {
        let cases = [
            "",
            "PLY\n",
            "OFF\n",
            "OFF\n4 4\n0 0 0\n",                            // truncated vertices
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",     // truncated face
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",   // index out of range
            "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", // NaN vertex
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",     // no triangles
            "OFF BINARY\n",
            "OFF\n99999999999 1 0\n",
        ];
        for text in cases {
            let e = parse(Path::new("bad.off"), text.as_bytes()).unwrap_err();
            assert!(e.to_string().contains("bad.off"), "{text:?}: {e}");
        }
        let e = parse(Path::new("nan.off"), cases[6].as_bytes()).unwrap_err();
        assert!(e.to_string().contains("vertex 1"), "{e}");
    }
}
