//! Legacy VTK files (`.vtk`) holding `DATASET STRUCTURED_POINTS`, `ASCII`
//! or `BINARY` (big endian, as the legacy format requires).
//!
//! Read: `DIMENSIONS`, `SPACING` (or the older `ASPECT_RATIO`; 1 when
//! absent), `ORIGIN` (0 when absent), `POINT_DATA n` (must be the product
//! of the dimensions), then the `SCALARS name type [ncomp]` sections
//! (`ncomp` 1) with their `LOOKUP_TABLE` line, in order; the first, or the
//! one `array` names, is read. Other dataset types (`POLYDATA`,
//! `UNSTRUCTURED_GRID`, `STRUCTURED_GRID`, `RECTILINEAR_GRID`, ...) and
//! attributes other than `SCALARS` before the one chosen (`VECTORS`,
//! `FIELD`, ...) are refused.

use std::path::Path;

use super::super::{check_volume_size, make_grid, read_native, Endian, Scalar};
use crate::volume::Samples;
use crate::{Error, Grid, Result};

const TYPES: [(&str, Scalar); 10] = [
    ("char", Scalar::I8),
    ("unsigned_char", Scalar::U8),
    ("short", Scalar::I16),
    ("unsigned_short", Scalar::U16),
    ("int", Scalar::I32),
    ("unsigned_int", Scalar::U32),
    ("vtktypeint64", Scalar::I64),
    ("vtktypeuint64", Scalar::U64),
    ("float", Scalar::F32),
    ("double", Scalar::F64),
];

/// A cursor over the file's bytes that reads lines and whitespace tokens.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    /// The next line, without its end; `None` at the end.
    fn line(&mut self) -> Option<&'a [u8]> {
        if self.at >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.at..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.at += (end + 1).min(rest.len());
        let line = &rest[..end];
        Some(line.strip_suffix(b"\r").unwrap_or(line))
    }

    /// The next non-blank line, as text.
    fn text_line(&mut self, path: &Path) -> Result<Option<String>> {
        while let Some(line) = self.line() {
            let s = std::str::from_utf8(line)
                .map_err(|_| Error::format(path, "a header line of the VTK file is not text"))?
                .trim();
            if !s.is_empty() {
                return Ok(Some(s.to_string()));
            }
        }
        Ok(None)
    }
}

/// Reads a legacy `.vtk` file (see the [module docs](self)).
///
/// # Errors
/// [`Error::Format`] naming the file and the keyword for another dataset
/// type, a missing or bad `DIMENSIONS`, `POINT_DATA` or `SCALARS`, an
/// unknown array name (with the list), a bad type or too few samples;
/// [`Error::Io`], [`Error::TooLarge`].
pub fn read_file(path: &Path, array: Option<&str>) -> Result<Grid> {
    let bytes = super::read_whole(path)?;
    read(&bytes, path, array)
}

/// As [`read_file`], from the file's bytes.
///
/// # Errors
/// As [`read_file`].
pub fn read(bytes: &[u8], path: &Path, array: Option<&str>) -> Result<Grid> {
    let bad = |msg: String| Error::format(path, msg);
    let mut c = Cursor { bytes, at: 0 };
    let first = c.line().map(String::from_utf8_lossy).unwrap_or_default();
    if !first.trim_start().starts_with("# vtk DataFile") {
        return Err(bad("not a legacy VTK file (no \"# vtk DataFile Version\" first line)".into()));
    }
    c.line(); // title
    let binary = match c.text_line(path)?.map(|s| s.to_ascii_uppercase()).as_deref() {
        Some("ASCII") => false,
        Some("BINARY") => true,
        other => return Err(bad(format!("third line is {:?}, not ASCII or BINARY", other.unwrap_or("")))),
    };
    let dataset = c.text_line(path)?.unwrap_or_default();
    let kind = dataset.split_whitespace().nth(1).unwrap_or("").to_ascii_uppercase();
    if !dataset.to_ascii_uppercase().starts_with("DATASET") || kind != "STRUCTURED_POINTS" {
        return Err(bad(format!(
            "{dataset:?}: only DATASET STRUCTURED_POINTS (image data) is supported, not {}",
            if kind.is_empty() { "this" } else { &kind }
        )));
    }
    let (mut dims, mut spacing, mut origin, mut points) = (None, [1.0; 3], [0.0; 3], None);
    let mut seen = Vec::new();
    loop {
        let Some(line) = c.text_line(path)? else {
            return Err(match (dims, points) {
                (None, _) => bad("no DIMENSIONS line".into()),
                (_, None) => bad("no POINT_DATA section".into()),
                _ => missing(path, array, &seen),
            });
        };
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("").to_ascii_uppercase();
        let rest: Vec<&str> = words.collect();
        match key.as_str() {
            "DIMENSIONS" => {
                let d = super::numbers::<3>(&rest.join(" "), path, "DIMENSIONS")?;
                if d.iter().any(|&v| v < 1.0 || v.fract() != 0.0 || v > 1e12) {
                    return Err(bad(format!("DIMENSIONS {} are not positive sizes", rest.join(" "))));
                }
                dims = Some(d.map(|v| v as usize));
            }
            "SPACING" | "ASPECT_RATIO" => spacing = super::numbers::<3>(&rest.join(" "), path, &key)?,
            "ORIGIN" => origin = super::numbers::<3>(&rest.join(" "), path, "ORIGIN")?,
            "POINT_DATA" => {
                let d = dims.ok_or_else(|| bad("POINT_DATA comes before DIMENSIONS".into()))?;
                let n: usize = rest
                    .first()
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(|| bad(format!("POINT_DATA {} is not a count", rest.join(" "))))?;
                if n as u128 != d.iter().map(|&v| v as u128).product::<u128>() {
                    return Err(bad(format!("POINT_DATA {n} is not the product of DIMENSIONS {d:?}")));
                }
                points = Some(n);
            }
            "SCALARS" => {
                let (Some(d), Some(n)) = (dims, points) else {
                    return Err(bad("SCALARS outside a POINT_DATA section".into()));
                };
                let name = rest.first().copied().unwrap_or("").to_string();
                let type_name = rest.get(1).copied().unwrap_or("");
                let scalar = TYPES.iter().find(|(t, _)| t.eq_ignore_ascii_case(type_name)).map(|&(_, s)| s);
                let Some(scalar) = scalar else {
                    let known: Vec<&str> = TYPES.iter().map(|(t, _)| *t).collect();
                    return Err(bad(format!(
                        "SCALARS {name}: type {type_name:?} is not supported (supported: {})",
                        known.join(", ")
                    )));
                };
                if let Some(nc) = rest.get(2) {
                    if *nc != "1" {
                        return Err(bad(format!("SCALARS {name} has {nc} components; only 1 is supported")));
                    }
                }
                let table = c.text_line(path)?.unwrap_or_default();
                if !table.to_ascii_uppercase().starts_with("LOOKUP_TABLE") {
                    return Err(bad(format!("SCALARS {name} is not followed by a LOOKUP_TABLE line")));
                }
                let wanted = array.is_none_or(|a| a == name);
                let what = format!("SCALARS {name}");
                if wanted {
                    check_volume_size(path, d, scalar, 1)?;
                }
                let data = if binary {
                    let size = n as u128 * scalar.size_bytes() as u128;
                    let left = (bytes.len() - c.at) as u128;
                    if left < size {
                        return Err(bad(format!("{what}: expected {size} bytes of sample data, found {left}")));
                    }
                    let chunk = &bytes[c.at..c.at + size as usize];
                    c.at += size as usize;
                    if !wanted {
                        seen.push(name);
                        continue;
                    }
                    read_native(&mut &chunk[..], n, scalar, Endian::Big, path)?
                } else {
                    let (text, end) = tokens(&bytes[c.at..], n);
                    c.at += end;
                    if !wanted {
                        seen.push(name);
                        continue;
                    }
                    let text = std::str::from_utf8(text).map_err(|_| bad(format!("{what}: samples are not text")))?;
                    Samples::F32(super::ascii_samples(text, n, path, &what)?)
                };
                let mut grid = make_grid(path, d, data, spacing, origin)?;
                if spacing.iter().any(|&s| s <= 0.0) {
                    // Negative spacing flips an axis: keep it as the affine.
                    let m = crate::math::DMat3::from_diagonal(crate::math::DVec3::from(spacing));
                    grid.set_physical_from_index(crate::math::DAffine3::from_mat3_translation(m, origin.into()))
                        .map_err(|e| bad(format!("SPACING: {e}")))?;
                }
                return Ok(grid);
            }
            "CELL_DATA" | "METADATA" | "INFORMATION" | "NAME" | "DATA" => {}
            other if dims.is_some() && points.is_some() => {
                return Err(bad(format!(
                    "{other}: only SCALARS point data is read; {}",
                    match array {
                        Some(a) => format!("no SCALARS named {a:?} before it"),
                        None => "no SCALARS before it".into(),
                    }
                )));
            }
            other => return Err(bad(format!("unexpected line {other:?} in a STRUCTURED_POINTS header"))),
        }
    }
}

/// The first `n` whitespace-separated tokens of `bytes`: their text and
/// the offset just past them.
fn tokens(bytes: &[u8], n: usize) -> (&[u8], usize) {
    let mut count = 0;
    let mut in_token = false;
    for (at, &b) in bytes.iter().enumerate() {
        if b.is_ascii_whitespace() {
            if in_token {
                count += 1;
                in_token = false;
                if count == n {
                    return (&bytes[..at], at);
                }
            }
        } else {
            in_token = true;
        }
    }
    (bytes, bytes.len())
}

fn missing(path: &Path, array: Option<&str>, seen: &[String]) -> Error {
    match array {
        Some(a) => Error::format(
            path,
            format!(
                "no SCALARS point data named {a:?}; the file has: {}",
                if seen.is_empty() { "none".to_string() } else { seen.join(", ") }
            ),
        ),
        None => Error::format(path, "no SCALARS point data"),
    }
}
