//! The NRRD header: read line by line (errors name the line), each field
//! parsed, then checked as a whole into an [`NrrdHeader`].

use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};

use super::space;
use super::value::{is_key_value_pair, parse_float, parse_type, parse_vector, preview, split_axes, tokens};
use crate::io::{read_error, DType, Endian};
use crate::math::DAffine3;
use crate::{Error, Result};

/// How the samples are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Uncompressed bytes.
    Raw,
    /// Gzip-compressed bytes.
    Gzip,
}

/// Where the samples start, after any `line skip`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ByteSkip {
    /// Skip this many bytes (of decompressed data for gzip).
    Bytes(u64),
    /// `byte skip: -1`: the samples are the last bytes of the file (for gzip:
    /// of the decompressed stream).
    AtEnd,
}

/// A parsed and validated NRRD header.
#[derive(Clone, Debug, PartialEq)]
pub struct NrrdHeader {
    /// Samples per axis `[nx, ny, nz]` (a 4-D file's non-space axis of size 1 removed).
    pub dims: [usize; 3],
    /// Sample type.
    pub dtype: DType,
    /// Byte order (irrelevant for 8-bit types).
    pub endian: Endian,
    /// Data encoding.
    pub encoding: Encoding,
    /// Index space to RAS+ (see the [module docs](super)): `space directions`
    /// (else `spacings`), `space origin`, with `space`'s flips applied.
    pub world_from_index: DAffine3,
    /// Lines to skip in the data before `byte_skip`.
    pub line_skip: u64,
    /// Bytes to skip before the samples.
    pub byte_skip: ByteSkip,
    /// The detached data file, resolved against the header's folder.
    pub data_file: Option<PathBuf>,
}

/// Longest header line accepted (bytes), so a binary file is not read as one line.
pub(super) const MAX_LINE_BYTES: u64 = 64 << 10;
/// Longest header accepted (lines).
const MAX_HEADER_LINES: usize = 10_000;
/// Longest header accepted (bytes): a text format read through a size limit.
const MAX_HEADER_BYTES: u64 = 4 << 20;

/// Per-axis fields as parsed, before the leading axis of a 4-D file is dropped.
#[derive(Default)]
struct Fields {
    dtype: Option<DType>,
    dimension: Option<usize>,
    sizes: Option<Vec<usize>>,
    endian: Option<Endian>,
    encoding: Option<Encoding>,
    spacings: Option<Vec<f64>>,
    directions: Option<Vec<Option<[f64; 3]>>>,
    kinds: Option<Vec<String>>,
    space: Option<String>,
    origin: Option<[f64; 3]>,
    line_skip: Option<u64>,
    byte_skip: Option<ByteSkip>,
    data_file: Option<String>,
}

/// Parses and validates the header from `r`, leaving `r` at the first byte
/// after it (the attached data, if any). `path` names the file in errors and
/// is the base for a relative `data file`.
///
/// # Errors
/// [`Error::Format`] naming the file and, where one is at fault, the line.
pub fn parse_header(r: &mut impl BufRead, path: &Path) -> Result<NrrdHeader> {
    let mut f = Fields::default();
    let mut seen: Vec<(String, usize)> = Vec::new();
    let mut line_no = 0usize;
    let mut ended_by_blank = false;
    let mut buf = Vec::new();
    let mut header_bytes = 0u64;
    loop {
        buf.clear();
        let n = r.by_ref().take(MAX_LINE_BYTES).read_until(b'\n', &mut buf).map_err(|e| read_error(path, e))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        header_bytes += n as u64;
        let at = |msg: String| Error::format(path, format!("line {line_no}: {msg}"));
        if buf.last() != Some(&b'\n') && n as u64 == MAX_LINE_BYTES {
            return Err(at(format!("header line longer than {MAX_LINE_BYTES} bytes")));
        }
        if header_bytes > MAX_HEADER_BYTES {
            return Err(at(format!("header longer than {MAX_HEADER_BYTES} bytes (missing blank line?)")));
        }
        if line_no > MAX_HEADER_LINES {
            return Err(at(format!("header longer than {MAX_HEADER_LINES} lines (missing blank line?)")));
        }
        let text = std::str::from_utf8(&buf).map_err(|_| {
            if line_no == 1 {
                at("not a NRRD file (expected NRRD0001..NRRD0005)".into())
            } else {
                at("header line is not text".into())
            }
        })?;
        let line = text.trim_end_matches(['\n', '\r']);
        if line_no == 1 {
            let ok =
                line.len() == 8 && line.starts_with("NRRD000") && matches!(line.as_bytes().get(7), Some(b'1'..=b'5'));
            if !ok {
                return Err(at(format!("not a NRRD file (expected NRRD0001..NRRD0005, found {:?})", preview(line))));
            }
            continue;
        }
        if line.trim().is_empty() {
            ended_by_blank = true;
            break;
        }
        if line.starts_with('#') || is_key_value_pair(line) {
            continue;
        }
        let Some((key, value)) = line.split_once(": ").or_else(|| line.strip_suffix(':').map(|k| (k, ""))) else {
            return Err(at(format!("expected \"field: value\", found {:?}", preview(line))));
        };
        let key = key.trim().to_ascii_lowercase();
        let value = value.trim();
        let canonical = match key.as_str() {
            "datafile" => "data file",
            "centerings" => "centers",
            "byteskip" => "byte skip",
            "lineskip" => "line skip",
            k => k,
        }
        .to_string();
        if let Some((_, first)) = seen.iter().find(|(k, _)| *k == canonical) {
            return Err(at(format!("field \"{key}\" given twice (first on line {first})")));
        }
        seen.push((canonical.clone(), line_no));
        parse_field(&mut f, &canonical, value).map_err(|msg| at(format!("{key}: {msg}")))?;
    }
    if line_no == 0 {
        return Err(Error::format(path, "empty file (not a NRRD file)"));
    }
    validate(f, path, ended_by_blank)
}

/// Parses one field into `f`; the error is the message without the location.
fn parse_field(f: &mut Fields, key: &str, value: &str) -> std::result::Result<(), String> {
    let per_axis = |dimension: Option<usize>| dimension.ok_or("must come after \"dimension\"".to_string());
    match key {
        "type" => f.dtype = Some(parse_type(value)?),
        "dimension" => {
            let d: usize = value.parse().map_err(|_| format!("{value:?} is not a positive integer"))?;
            match d {
                3 | 4 => f.dimension = Some(d),
                _ => return Err(format!("{d}: only 3-D volumes are supported (or 4-D with one axis of size 1)")),
            }
        }
        "sizes" => {
            let n = per_axis(f.dimension)?;
            let sizes = split_axes(value, n, |t| {
                t.parse::<usize>().ok().filter(|&s| s > 0).ok_or_else(|| format!("{t:?} is not a positive integer"))
            })?;
            f.sizes = Some(sizes);
        }
        "endian" => {
            f.endian = Some(match value.to_ascii_lowercase().as_str() {
                "little" => Endian::Little,
                "big" => Endian::Big,
                _ => return Err(format!("{value:?} is not one of: little, big")),
            })
        }
        "encoding" => {
            f.encoding = Some(match value.to_ascii_lowercase().as_str() {
                "raw" => Encoding::Raw,
                "gzip" | "gz" => Encoding::Gzip,
                "txt" | "text" | "ascii" | "hex" | "bzip2" | "bz2" => {
                    return Err(format!("encoding {value:?} is not supported (supported: raw, gzip)"))
                }
                _ => return Err(format!("unknown encoding {value:?} (supported: raw, gzip)")),
            })
        }
        "spacings" => {
            let n = per_axis(f.dimension)?;
            f.spacings = Some(split_axes(value, n, parse_float)?);
        }
        "space" => {
            const SPACES: [&str; 10] = [
                "right-anterior-superior",
                "ras",
                "left-anterior-superior",
                "las",
                "left-posterior-superior",
                "lps",
                "scanner-xyz",
                "3d-right-handed",
                "3d-left-handed",
                "3d",
            ];
            let v = value.to_ascii_lowercase();
            if !SPACES.contains(&v.as_str()) {
                return Err(format!(
                    "{value:?} is not a supported 3-D space (supported: RAS, LAS, LPS, their long names, \
                     scanner-xyz, 3D-right-handed, 3D-left-handed)"
                ));
            }
            f.space = Some(v);
        }
        "kinds" => {
            let n = per_axis(f.dimension)?;
            f.kinds = Some(split_axes(value, n, |t| Ok::<_, String>(t.to_ascii_lowercase()))?);
        }
        "space dimension" if value != "3" => return Err(format!("{value}: only 3-D spaces are supported")),
        "space directions" => {
            let n = per_axis(f.dimension)?;
            let tokens = tokens(value)?;
            if tokens.len() != n {
                return Err(format!("expected {n} entries (one per axis), found {}", tokens.len()));
            }
            let dirs = tokens
                .iter()
                .map(|t| if t.eq_ignore_ascii_case("none") { Ok(None) } else { parse_vector(t).map(Some) })
                .collect::<std::result::Result<Vec<_>, _>>()?;
            f.directions = Some(dirs);
        }
        "space origin" => {
            let v = parse_vector(value)?;
            if v.iter().any(|c| !c.is_finite()) {
                return Err(format!("{value} is not finite"));
            }
            f.origin = Some(v);
        }
        "byte skip" => {
            f.byte_skip = Some(match value.parse::<i64>() {
                Ok(-1) => ByteSkip::AtEnd,
                Ok(b) if b >= 0 => ByteSkip::Bytes(b as u64),
                _ => return Err(format!("{value:?} is not -1 or a non-negative integer")),
            })
        }
        "line skip" => {
            f.line_skip = Some(value.parse().map_err(|_| format!("{value:?} is not a non-negative integer"))?)
        }
        "data file" => {
            if value.is_empty() {
                return Err("empty file name".into());
            }
            let words: Vec<&str> = value.split_whitespace().collect();
            if words[0] == "LIST" || (value.contains('%') && words.len() >= 4) {
                return Err("multi-file data (LIST or a format with a range) is not supported".into());
            }
            f.data_file = Some(value.to_string());
        }
        // Known fields with no effect here, and unknown ones, are ignored.
        _ => {}
    }
    Ok(())
}

fn validate(f: Fields, path: &Path, ended_by_blank: bool) -> Result<NrrdHeader> {
    let missing = |field: &str| Error::format(path, format!("header has no \"{field}\" field"));
    let dtype = f.dtype.ok_or_else(|| missing("type"))?;
    let dimension = f.dimension.ok_or_else(|| missing("dimension"))?;
    let mut sizes = f.sizes.ok_or_else(|| missing("sizes"))?;
    let encoding = f.encoding.ok_or_else(|| missing("encoding"))?;
    let endian = match (f.endian, dtype.size_bytes()) {
        (Some(e), _) => e,
        (None, 1) => Endian::Little,
        (None, _) => {
            return Err(Error::format(path, format!("header has no \"endian\" field (required for type {dtype})")))
        }
    };
    let mut spacings = f.spacings;
    let mut directions = f.directions;
    if dimension == 4 {
        let axis = non_space_axis(directions.as_deref(), f.kinds.as_deref());
        if sizes[axis] != 1 {
            return Err(Error::format(
                path,
                format!(
                    "4-D sizes {sizes:?}: the non-space axis ({}) has {} samples; only one volume \
                     (that axis of size 1) is supported",
                    axis + 1,
                    sizes[axis]
                ),
            ));
        }
        sizes.remove(axis);
        if let Some(s) = spacings.as_mut() {
            s.remove(axis);
        }
        if let Some(d) = directions.as_mut() {
            d.remove(axis);
        }
    }
    let dims = [sizes[0], sizes[1], sizes[2]];
    let signs = f.space.as_deref().map_or([1.0; 3], space::ras_signs);
    let world_from_index = space::world_from_index(directions.as_deref(), spacings.as_deref(), f.origin, signs, path)?;

    let byte_skip = f.byte_skip.unwrap_or(ByteSkip::Bytes(0));
    let data_file = f.data_file.map(|name| resolve_data_file(path, &name));
    if data_file.is_none() && !ended_by_blank {
        return Err(Error::format(path, "header has no \"data file\" field and no blank line before attached data"));
    }
    Ok(NrrdHeader {
        dims,
        dtype,
        endian,
        encoding,
        world_from_index,
        line_skip: f.line_skip.unwrap_or(0),
        byte_skip,
        data_file,
    })
}

/// Which axis of a 4-D file is not a space axis (0-based): the one whose
/// `space directions` entry is `none`, else the one whose `kinds` entry is
/// not `domain` or `space`, else (neither says) the first. (Shape is
/// checked by the caller: the axis must have size 1.)
fn non_space_axis(directions: Option<&[Option<[f64; 3]>]>, kinds: Option<&[String]>) -> usize {
    let by_direction = directions.and_then(|d| d.iter().position(Option::is_none));
    let by_kind = || kinds.and_then(|k| k.iter().position(|k| k != "domain" && k != "space"));
    by_direction.or_else(by_kind).unwrap_or(0)
}

/// `name` relative to the folder holding `header_path` (absolute names are kept).
fn resolve_data_file(header_path: &Path, name: &str) -> PathBuf {
    let name = Path::new(name);
    if name.is_absolute() {
        return name.to_path_buf();
    }
    match header_path.parent() {
        Some(dir) => dir.join(name),
        None => name.to_path_buf(),
    }
}
