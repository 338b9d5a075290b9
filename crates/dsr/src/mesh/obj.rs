//! Wavefront OBJ loading via `tobj`.
//!
//! All objects and groups of the file are merged into one mesh. Polygons are
//! triangulated as fans by `tobj`. Before `tobj` sees the text:
//! * lines ending in `\` are joined with the next (the OBJ continuation);
//! * points (`p`), polylines (`l`, which `tobj` would read as faces) and
//!   material statements (`mtllib`, `usemtl`: the voxeliser needs geometry
//!   only, so a missing `.mtl` or an empty `usemtl` does not matter) are
//!   dropped;
//! * vertices and faces are checked, so that errors name their line: a
//!   vertex needs three finite numbers, a face's vertex indices must refer to
//!   vertices defined before it. Whatever else `tobj` refuses is located by
//!   parsing ever shorter prefixes, so every error names a line.
//!
//! Faces of fewer than three corners are ignored, so a file holding only
//! points or lines is refused as having no triangles.

use std::io::BufReader;
use std::path::Path;

use glam::DVec3;

use super::trimesh::{mesh_from_parts, TriMesh};
use crate::{Error, Result};

/// Parses OBJ text; `path` is used in error messages only.
///
/// # Errors
/// [`Error::Format`] naming `path` and the line for malformed content,
/// out-of-range indices or non-finite coordinates; naming `path` for a file
/// without triangles.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<TriMesh> {
    let lines = logical_lines(path, bytes)?;
    check_lines(path, &lines)?;
    let models = load_with_tobj(&lines).map_err(|e| locate_tobj_error(path, &lines, e))?;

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

/// One statement: its text (continuations joined) and its first line number (1-based).
struct Line {
    number: usize,
    text: String,
}

/// Statements that do not reach `tobj`.
const DROPPED: [&str; 4] = ["p", "l", "mtllib", "usemtl"];

/// The statements of `bytes`, continuations joined, dropped statements
/// removed, each with the number of its first line.
fn logical_lines(path: &Path, bytes: &[u8]) -> Result<Vec<Line>> {
    let mut lines = Vec::new();
    let mut pending: Option<Line> = None;
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let text = std::str::from_utf8(raw)
            .map_err(|_| Error::format(path, format!("line {}: not UTF-8 text", i + 1)))?
            .trim_end_matches('\r');
        let (body, continued) = match text.trim_end().strip_suffix('\\') {
            Some(body) => (body, true),
            None => (text, false),
        };
        let line = match pending.take() {
            Some(mut l) => {
                l.text.push(' ');
                l.text.push_str(body);
                l
            }
            None => Line { number: i + 1, text: body.to_string() },
        };
        if continued {
            pending = Some(line);
        } else {
            lines.push(line);
        }
    }
    lines.extend(pending);
    lines.retain(|l| !l.text.split_whitespace().next().is_some_and(|k| DROPPED.contains(&k)));
    Ok(lines)
}

/// Checks vertices and face indices, naming the line of the first bad one.
fn check_lines(path: &Path, lines: &[Line]) -> Result<()> {
    let mut vertices: i64 = 0;
    for line in lines {
        let mut words = line.text.split_whitespace();
        let at = |msg: String| Error::format(path, format!("line {}: {msg}", line.number));
        match words.next() {
            Some("v") => {
                let coords: Vec<&str> = words.take(3).collect();
                let finite = coords.iter().filter(|w| w.parse::<f32>().is_ok_and(f32::is_finite)).count();
                if finite < 3 {
                    return Err(at(format!("vertex {:?} needs three finite numbers", line.text.trim())));
                }
                vertices += 1;
            }
            Some("f") => {
                for corner in words {
                    let v = corner.split('/').next().unwrap_or_default();
                    let index: i64 =
                        v.parse().map_err(|_| at(format!("face corner {corner:?} is not a vertex index")))?;
                    let resolved = if index < 0 { vertices + 1 + index } else { index };
                    if index == 0 || resolved < 1 || resolved > vertices {
                        return Err(at(format!(
                            "face refers to vertex {index}, but {vertices} vertices are defined before it"
                        )));
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// `tobj`'s reading of `lines`.
fn load_with_tobj(lines: &[Line]) -> std::result::Result<Vec<tobj::Model>, tobj::LoadError> {
    let options = tobj::LoadOptions { single_index: false, triangulate: true, ignore_points: true, ignore_lines: true };
    let mut text = String::new();
    for l in lines {
        text.push_str(&l.text);
        text.push('\n');
    }
    // No material statement reaches tobj, so the loader is never called.
    let (models, _materials) =
        tobj::load_obj_buf(&mut BufReader::new(text.as_bytes()), &options, |_| Err(tobj::LoadError::OpenFileFailed))?;
    Ok(models)
}

/// `tobj`'s error `e`, with the line it stems from: the first line whose
/// prefix of the file `tobj` refuses (found by bisection).
fn locate_tobj_error(path: &Path, lines: &[Line], e: tobj::LoadError) -> Error {
    // Invariant: lines[..lo] loads, lines[..hi] does not.
    let (mut lo, mut hi) = (0, lines.len());
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if load_with_tobj(&lines[..mid]).is_ok() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    match hi.checked_sub(1).and_then(|i| lines.get(i)) {
        Some(line) => {
            let text: String = line.text.trim().chars().take(80).collect();
            Error::format(path, format!("line {}: not a valid OBJ statement ({e}): {text:?}", line.number))
        }
        None => Error::format(path, format!("not a valid OBJ file: {e}")),
    }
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
    fn r14_materials_are_ignored_and_continuations_joined() {
        // trimesh's wallhole.obj style: an empty usemtl, a missing mtllib, `\` continuations
        let text = "mtllib nowhere.mtl\nusemtl\nv 0 0 0\nv 1 0 \\\n 0\nv 0 1 0\r\nv 0 0 1\n\
                    usemtl  \nf 1 3 2\nf 1 2 \\\n   4\nusemtl red\nf 1 4 3\nf 2 3 4\n";
        let m = parse(Path::new("wallhole.obj"), text.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert!(m.positions.contains(&DVec3::new(1.0, 0.0, 0.0)), "{:?}", m.positions);
        assert_eq!(m.triangles.len(), 4);
        assert!(m.is_closed());
    }

    #[test]
    fn r14_every_error_names_its_line() {
        let cases: [(&str, &str, &str); 8] = [
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "line 4", "vertex 9, but 3 vertices"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "line 4", "vertex -4"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "line 4", "vertex 0"),
            ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "line 2", "three finite numbers"),
            ("v 0 0 0\nv 1 \\\n0\nv 0 1 0\nf 1 2 3\n", "line 2", "three finite numbers"),
            ("# c\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n", "line 5", "\"x\""),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0\nf 1 2 3\n", "line 4", "not a valid OBJ statement"),
            ("v 0 0 0\nv 1 0 0 1 1\nv 0 1 0\nf 1 2 3\n", "line 2", "not a valid OBJ statement"),
        ];
        for (text, line, what) in cases {
            let e = parse(Path::new("bad.obj"), text.as_bytes()).unwrap_err().to_string();
            assert!(e.contains("bad.obj") && e.contains(&format!("{line}:")) && e.contains(what), "{text:?} -> {e}");
        }
        let e = parse(Path::new("bin.obj"), b"v 0 0 0\n\xff\n").unwrap_err().to_string();
        assert!(e.contains("bin.obj: line 2: not UTF-8"), "{e}");
    }
}
