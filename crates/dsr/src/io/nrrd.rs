//! NRRD volumes: `.nrrd` (header and data in one file) and `.nhdr` (header
//! only, with a `data file:` field naming the data).
//!
//! A small hand-written parser of the [NRRD format](https://teem.sourceforge.net/nrrd/format.html):
//! the header is read and validated first (line by line, errors name the line
//! number), the memory limit is checked, then the data is read.
//!
//! # Conventions
//! * Line 1 is `NRRD0001` .. `NRRD0005`; then `field: value` lines, `#`
//!   comments and `key:=value` pairs (ignored); a blank line ends the header of
//!   an attached file (a detached header may also just end).
//! * Fields used: `type`, `dimension` (3, or 4 with a leading axis of size 1,
//!   which is dropped), `sizes`, `endian`, `encoding` (`raw`, `gzip`/`gz`; other
//!   encodings are refused), `spacings`, `space`, `space dimension`,
//!   `space directions`, `space origin`, `byte skip` (`-1`, "data at the end",
//!   only for raw encoding), `line skip`, `data file` (relative to the header's
//!   folder; multi-file forms are refused). Other fields are ignored.
//! * Spacing per axis is the *length* of its `space directions` vector, else
//!   the absolute `spacings` value, else 1. A non-diagonal direction matrix
//!   (a rotated or flipped grid) keeps only those lengths: the rotation is
//!   dropped and [`NrrdHeader::rotation_dropped`] says so. Coordinates are
//!   taken as they are in the file's `space` (no RAS/LPS conversion).
//! * The origin is `space origin`, else 0.
//! * Data after the samples is ignored (a detached header may describe part of
//!   a larger file); missing data is an error ("expected N bytes, found M").
//!   Gzip data is read through a limit of exactly the bytes needed.
//! * [`write()`] stores `float`, little endian, gzip encoding, with
//!   `space directions` (the diagonal spacing) and `space origin`.

use std::io::{BufRead, BufReader, Read, Seek};
use std::path::{Path, PathBuf};

use flate2::read::MultiGzDecoder;

use super::{check_volume_size, make_grid, read_error, read_samples, skip_bytes, DType, Endian, Scalar};
use crate::{Error, Grid, Result};

/// Longest header line accepted (bytes), so a binary file is not read as one line.
const MAX_LINE_BYTES: u64 = 64 << 10;
/// Longest header accepted (lines).
const MAX_HEADER_LINES: usize = 10_000;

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
    /// `byte skip: -1`: the samples are the last bytes of the file (raw encoding only).
    AtEnd,
}

/// A parsed and validated NRRD header.
#[derive(Clone, Debug, PartialEq)]
pub struct NrrdHeader {
    /// Samples per axis `[nx, ny, nz]` (a leading 4-D axis of size 1 removed).
    pub dims: [usize; 3],
    /// Sample type.
    pub dtype: DType,
    /// Byte order (irrelevant for 8-bit types).
    pub endian: Endian,
    /// Data encoding.
    pub encoding: Encoding,
    /// World units per voxel along x, y, z.
    pub spacing: [f64; 3],
    /// World position of sample (0, 0, 0).
    pub origin: [f64; 3],
    /// True if `space directions` were not axis-aligned and only their lengths were kept.
    pub rotation_dropped: bool,
    /// Lines to skip in the data before `byte_skip`.
    pub line_skip: u64,
    /// Bytes to skip before the samples.
    pub byte_skip: ByteSkip,
    /// The detached data file, resolved against the header's folder.
    pub data_file: Option<PathBuf>,
}

/// Reads an NRRD file (`.nrrd` or `.nhdr`).
///
/// # Errors
/// [`Error::Format`] naming the file (and the line, for header errors);
/// [`Error::Io`] if it or its data file cannot be read; [`Error::TooLarge`]
/// past the memory limit.
pub fn read_file(path: &Path) -> Result<Grid> {
    read(BufReader::new(super::open(path)?), path)
}

/// Reads an NRRD from `r` (positioned at the start of the header); `path`
/// names it in errors and locates a detached data file.
///
/// # Errors
/// As [`read_file`].
pub fn read(mut r: impl BufRead + Seek, path: &Path) -> Result<Grid> {
    let header = parse_header(&mut r, path)?;
    check_volume_size(path, header.dims, header.dtype.into(), 1)?;
    let data = match &header.data_file {
        Some(data_path) => {
            let mut dr = BufReader::new(super::open(data_path)?);
            read_data(&header, &mut dr, data_path)?
        }
        None => read_data(&header, &mut r, path)?,
    };
    make_grid(path, header.dims, data, header.spacing, header.origin)
}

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
    loop {
        buf.clear();
        let n = r.by_ref().take(MAX_LINE_BYTES).read_until(b'\n', &mut buf).map_err(|e| read_error(path, e))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let at = |msg: String| Error::format(path, format!("line {line_no}: {msg}"));
        if buf.last() != Some(&b'\n') && n as u64 == MAX_LINE_BYTES {
            return Err(at(format!("header line longer than {MAX_LINE_BYTES} bytes")));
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
                _ => return Err(format!("{d}: only 3-D volumes are supported (or 4-D with a leading axis of size 1)")),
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
        if sizes[0] != 1 {
            return Err(Error::format(
                path,
                format!("4-D sizes {sizes:?}: only a leading axis of size 1 is supported (a 3-D volume)"),
            ));
        }
        sizes.remove(0);
        if let Some(s) = spacings.as_mut() {
            s.remove(0);
        }
        if let Some(d) = directions.as_mut() {
            d.remove(0);
        }
    }
    let dims = [sizes[0], sizes[1], sizes[2]];

    let mut spacing = [1.0f64; 3];
    let mut rotation_dropped = false;
    for axis in 0..3 {
        let from_direction = directions.as_ref().and_then(|d| d[axis]);
        let s = match (from_direction, spacings.as_ref().map(|s| s[axis])) {
            (Some(v), _) => {
                let off_axis = (0..3).any(|c| c != axis && v[c] != 0.0);
                rotation_dropped |= off_axis || v[axis] < 0.0;
                if off_axis {
                    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
                } else {
                    v[axis].abs()
                }
            }
            (None, Some(s)) if s.is_nan() => 1.0,
            (None, Some(s)) => s.abs(),
            (None, None) => 1.0,
        };
        if !(s.is_finite() && s > 0.0) {
            let name = ["x", "y", "z"][axis];
            return Err(Error::format(path, format!("spacing along {name} is {s} (must be finite and positive)")));
        }
        spacing[axis] = s;
    }

    let byte_skip = f.byte_skip.unwrap_or(ByteSkip::Bytes(0));
    if byte_skip == ByteSkip::AtEnd && encoding != Encoding::Raw {
        return Err(Error::format(path, "byte skip -1 is only allowed with raw encoding"));
    }
    let data_file = f.data_file.map(|name| resolve_data_file(path, &name));
    if data_file.is_none() && !ended_by_blank {
        return Err(Error::format(path, "header has no \"data file\" field and no blank line before attached data"));
    }
    Ok(NrrdHeader {
        dims,
        dtype,
        endian,
        encoding,
        spacing,
        origin: f.origin.unwrap_or([0.0; 3]),
        rotation_dropped,
        line_skip: f.line_skip.unwrap_or(0),
        byte_skip,
        data_file,
    })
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

/// Reads the samples described by `h` from `r` (the data file, or the attached
/// data just after the header); `path` names it in errors.
fn read_data(h: &NrrdHeader, r: &mut (impl BufRead + Seek), path: &Path) -> Result<Vec<f32>> {
    let count: usize = h.dims.iter().product();
    let scalar = Scalar::from(h.dtype);
    let data_bytes = count as u64 * scalar.size_bytes() as u64;
    for line in 0..h.line_skip {
        let mut sink = Vec::new();
        let n = r.by_ref().take(MAX_LINE_BYTES).read_until(b'\n', &mut sink).map_err(|e| read_error(path, e))?;
        if n == 0 {
            return Err(Error::format(path, format!("data ends after {line} of the {} lines to skip", h.line_skip)));
        }
    }
    match h.encoding {
        Encoding::Raw => {
            match h.byte_skip {
                ByteSkip::Bytes(n) => skip_bytes(r, n, path, "byte skip")?,
                ByteSkip::AtEnd => {
                    let pos = r.stream_position().map_err(|e| Error::io(path, e))?;
                    let end = r.seek(std::io::SeekFrom::End(0)).map_err(|e| Error::io(path, e))?;
                    let available = end.saturating_sub(pos);
                    if available < data_bytes {
                        return Err(Error::format(
                            path,
                            format!("expected {data_bytes} bytes of sample data, found {available}"),
                        ));
                    }
                    r.seek(std::io::SeekFrom::End(-(data_bytes as i64))).map_err(|e| Error::io(path, e))?;
                }
            }
            read_samples(r, count, scalar, h.endian, path)
        }
        Encoding::Gzip => {
            let skip = match h.byte_skip {
                ByteSkip::Bytes(n) => n,
                ByteSkip::AtEnd => 0, // refused by `validate`
            };
            let mut gz = MultiGzDecoder::new(r).take(skip.saturating_add(data_bytes));
            skip_bytes(&mut gz, skip, path, "byte skip")?;
            read_samples(&mut gz, count, scalar, h.endian, path)
        }
    }
}

/// Writes `grid` as an attached, gzip-encoded `float` NRRD with its spacing
/// and origin; atomically.
///
/// # Errors
/// [`Error::Io`] if the file cannot be written.
pub fn write(path: &Path, grid: &Grid) -> Result<()> {
    let [nx, ny, nz] = grid.dims();
    let s = grid.spacing();
    let o = grid.origin();
    let header = format!(
        "NRRD0004\n\
         # Complete NRRD file format specification at:\n\
         # http://teem.sourceforge.net/nrrd/format.html\n\
         # written by dsr\n\
         type: float\n\
         dimension: 3\n\
         space dimension: 3\n\
         sizes: {nx} {ny} {nz}\n\
         space directions: ({:?},0,0) (0,{:?},0) (0,0,{:?})\n\
         kinds: domain domain domain\n\
         endian: little\n\
         encoding: gzip\n\
         space origin: ({:?},{:?},{:?})\n\n",
        s.x, s.y, s.z, o.x, o.y, o.z
    );
    crate::output::write_atomic(path, |w| {
        w.write_all(header.as_bytes()).map_err(|e| Error::io(path, e))?;
        let mut enc = flate2::write::GzEncoder::new(w, flate2::Compression::default());
        super::write_f32_le(&mut enc, grid.data(), path)?;
        enc.finish().map_err(|e| Error::io(path, e))?;
        Ok(())
    })
}

fn parse_type(value: &str) -> std::result::Result<DType, String> {
    let v = value.to_ascii_lowercase();
    Ok(match v.as_str() {
        "signed char" | "int8" | "int8_t" => DType::I8,
        "uchar" | "unsigned char" | "uint8" | "uint8_t" => DType::U8,
        "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => DType::I16,
        "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => DType::U16,
        "int" | "signed int" | "int32" | "int32_t" => DType::I32,
        "uint" | "unsigned int" | "uint32" | "uint32_t" => DType::U32,
        "float" => DType::F32,
        "double" => DType::F64,
        "longlong"
        | "long long"
        | "long long int"
        | "signed long long"
        | "signed long long int"
        | "int64"
        | "int64_t"
        | "ulonglong"
        | "unsigned long long"
        | "unsigned long long int"
        | "uint64"
        | "uint64_t" => return Err(format!("64-bit integer type {value:?} is not supported")),
        "block" => return Err("type \"block\" is not supported".into()),
        _ => {
            return Err(format!(
                "unknown type {value:?} (supported: int8, uint8, int16, uint16, int32, uint32, float, double)"
            ))
        }
    })
}

fn parse_float(t: &str) -> std::result::Result<f64, String> {
    t.parse::<f64>().map_err(|_| format!("{t:?} is not a number"))
}

/// Splits `value` into exactly `n` whitespace-separated items parsed by `parse`.
fn split_axes<T>(
    value: &str,
    n: usize,
    parse: impl Fn(&str) -> std::result::Result<T, String>,
) -> std::result::Result<Vec<T>, String> {
    let items: Vec<&str> = value.split_whitespace().collect();
    if items.len() != n {
        return Err(format!("expected {n} values (one per axis), found {}", items.len()));
    }
    items.into_iter().map(parse).collect()
}

/// Splits a list of `(a,b,c)` vectors and words, allowing spaces inside parentheses.
fn tokens(value: &str) -> std::result::Result<Vec<&str>, String> {
    let mut out = Vec::new();
    let mut rest = value.trim_start();
    while !rest.is_empty() {
        let end = if rest.starts_with('(') {
            rest.find(')').map(|i| i + 1).ok_or_else(|| format!("unclosed \"(\" in {value:?}"))?
        } else {
            rest.find(char::is_whitespace).unwrap_or(rest.len())
        };
        out.push(&rest[..end]);
        rest = rest[end..].trim_start();
    }
    Ok(out)
}

/// Parses `(a,b,c)`.
fn parse_vector(t: &str) -> std::result::Result<[f64; 3], String> {
    let inner = t
        .trim()
        .strip_prefix('(')
        .and_then(|s| s.strip_suffix(')'))
        .ok_or_else(|| format!("{t:?} is not a vector \"(a,b,c)\""))?;
    let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("{t:?} has {} components; only 3-D spaces are supported", parts.len()));
    }
    let mut v = [0.0; 3];
    for (c, p) in v.iter_mut().zip(parts) {
        *c = parse_float(p)?;
        if !c.is_finite() {
            return Err(format!("{t:?} is not finite"));
        }
    }
    Ok(v)
}

/// Whether `line` is a `key:=value` pair (its first separator is `:=`, not `: `).
fn is_key_value_pair(line: &str) -> bool {
    match (line.find(":="), line.find(": ")) {
        (Some(kv), Some(field)) => kv < field,
        (Some(_), None) => true,
        (None, _) => false,
    }
}

/// The start of a line, for messages.
fn preview(line: &str) -> String {
    line.chars().take(40).collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::super::load_volume;
    use super::*;
    use std::io::{Cursor, Write};

    fn gzip(bytes: &[u8]) -> Vec<u8> {
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(bytes).unwrap();
        enc.finish().unwrap()
    }

    fn u16_be(values: &[u16]) -> Vec<u8> {
        values.iter().flat_map(|v| v.to_be_bytes()).collect()
    }

    fn write_file(dir: &Path, name: &str, header: &str, data: &[u8]) -> PathBuf {
        let p = dir.join(name);
        let mut bytes = header.as_bytes().to_vec();
        bytes.extend_from_slice(data);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    fn parse(header: &str) -> Result<NrrdHeader> {
        parse_header(&mut Cursor::new(header.as_bytes()), Path::new("/d/h.nrrd"))
    }

    const BASE: &str = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 3 2\nendian: big\n";

    #[test]
    fn attached_raw_reads_with_spacings() {
        let dir = tempfile::tempdir().unwrap();
        let values: Vec<u16> = (0..12).map(|v| v * 1000).collect();
        let header = format!("{BASE}# a comment\nkey:=value: x\ncontent: a:=b\nencoding: raw\nspacings: 0.5 2 nan\n\n");
        let p = write_file(dir.path(), "a.nrrd", &header, &u16_be(&values));
        let g = load_volume(&p, None).unwrap();
        assert_eq!(g.dims(), [2, 3, 2]);
        assert_eq!(g.get(1, 2, 1), 11000.0);
        assert_eq!(g.spacing().to_array(), [0.5, 2.0, 1.0]);
        assert_eq!(g.origin().to_array(), [0.0; 3]);
    }

    #[test]
    fn attached_gzip_reads_with_space_directions_and_origin() {
        let dir = tempfile::tempdir().unwrap();
        let data: Vec<u8> = (0..12u8).collect();
        let header = "NRRD0005\r\ntype: uchar\r\ndimension: 3\r\nspace: left-posterior-superior\r\nsizes: 3 2 2\r\n\
                      space directions: (0.5,0,0) (0, 0.25, 0) (0,0,-3)\r\nspace origin: (1,-2,3.5)\r\nencoding: gzip\r\n\r\n";
        let p = write_file(dir.path(), "g.nrrd", header, &gzip(&data));
        let g = load_volume(&p, None).unwrap();
        assert_eq!(g.data(), &data.iter().map(|&v| v as f32).collect::<Vec<_>>()[..]);
        assert_eq!(g.spacing().to_array(), [0.5, 0.25, 3.0]);
        assert_eq!(g.origin().to_array(), [1.0, -2.0, 3.5]);
    }

    #[test]
    fn non_diagonal_directions_keep_their_lengths() {
        let h = parse(
            "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\
             space dimension: 3\nspace directions: (0,3,4) (1,0,0) (0,0,2)\n\n",
        )
        .unwrap();
        assert_eq!(h.spacing, [5.0, 1.0, 2.0]);
        assert!(h.rotation_dropped);
    }

    #[test]
    fn detached_header_reads_data_file_relative_to_header() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let values: Vec<u16> = (0..12).collect();
        let mut data = b"skip me\nand me\nXY".to_vec();
        data.extend(u16_be(&values));
        std::fs::write(dir.path().join("sub/data.bin"), &data).unwrap();
        let header = format!("{BASE}encoding: raw\ndata file: data.bin\nline skip: 2\nbyte skip: 2\n");
        let p = write_file(&dir.path().join("sub"), "h.nhdr", &header, b"");
        let g = load_volume(&p, None).unwrap();
        assert_eq!(g.data(), &values.iter().map(|&v| v as f32).collect::<Vec<_>>()[..]);

        // byte skip -1: the samples are the last bytes of the data file.
        let header = format!("{BASE}encoding: raw\ndatafile: data.bin\nbyte skip: -1\n");
        let p = write_file(&dir.path().join("sub"), "end.nhdr", &header, b"");
        assert_eq!(load_volume(&p, None).unwrap().get(1, 2, 1), 11.0);

        let header = format!("{BASE}encoding: raw\ndata file: missing.raw\n");
        let p = write_file(dir.path(), "m.nhdr", &header, b"");
        let e = load_volume(&p, None).unwrap_err();
        assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("missing.raw"), "{e}");
    }

    #[test]
    fn detached_gzip_data() {
        let dir = tempfile::tempdir().unwrap();
        let values: Vec<u16> = (100..112).collect();
        std::fs::write(dir.path().join("d.raw.gz"), gzip(&u16_be(&values))).unwrap();
        let header = format!("{BASE}encoding: gz\ndata file: d.raw.gz\n");
        let p = write_file(dir.path(), "h.nhdr", &header, b"");
        assert_eq!(load_volume(&p, None).unwrap().get(0, 0, 0), 100.0);
    }

    #[test]
    fn four_d_with_leading_unit_axis_is_accepted() {
        let h = parse(
            "NRRD0004\ntype: double\ndimension: 4\nsizes: 1 4 5 6\nendian: little\nencoding: raw\n\
             space directions: none (2,0,0) (0,2,0) (0,0,2)\n\n",
        )
        .unwrap();
        assert_eq!(h.dims, [4, 5, 6]);
        assert_eq!(h.spacing, [2.0; 3]);
        let e = parse("NRRD0004\ntype: double\ndimension: 4\nsizes: 3 4 5 6\nendian: little\nencoding: raw\n\n");
        assert!(e.unwrap_err().to_string().contains("leading axis of size 1"));
    }

    #[test]
    fn bad_header_lines_name_the_line() {
        let cases = [
            ("NRRD0004\ntype: ushort\ndimension: 3\nsizes 2 3 2\n\n", "line 4", "field: value"),
            ("NRRD0004\ntype: half\n\n", "line 2", "unknown type"),
            ("NRRD0004\ntype: int64\n\n", "line 2", "64-bit"),
            ("NRRD0004\ndimension: 2\n\n", "line 2", "only 3-D"),
            ("NRRD0004\nsizes: 1 2 3\n\n", "line 2", "after \"dimension\""),
            ("NRRD0004\ndimension: 3\nsizes: 1 2\n\n", "line 3", "expected 3 values"),
            ("NRRD0004\ndimension: 3\nsizes: 1 0 2\n\n", "line 3", "positive integer"),
            ("NRRD0004\ndimension: 3\nsizes: 1 99999999999999999999999 2\n\n", "line 3", "positive integer"),
            ("NRRD0004\nencoding: bzip2\n\n", "line 2", "not supported"),
            ("NRRD0004\nendian: middle\n\n", "line 2", "little, big"),
            ("NRRD0004\ndimension: 3\nspacings: 1 x 1\n\n", "line 3", "not a number"),
            ("NRRD0004\ndimension: 3\nspace directions: (1,0) (0,1,0) (0,0,1)\n\n", "line 3", "2 components"),
            ("NRRD0004\ndimension: 3\nspace directions: (1,0,0) (0,1,0\n\n", "line 3", "unclosed"),
            ("NRRD0004\nspace origin: (1,2,nan)\n\n", "line 2", "not finite"),
            ("NRRD0004\nspace: RAST\n\n", "line 2", "3-D space"),
            ("NRRD0004\nbyte skip: -2\n\n", "line 2", "byte skip"),
            ("NRRD0004\ntype: float\n# c\ntype: float\n\n", "line 4", "twice (first on line 2)"),
            ("NRRD0004\ndata file: LIST\n\n", "line 2", "multi-file"),
            ("NRRD0009\n", "line 1", "not a NRRD file"),
            ("P6\n", "line 1", "not a NRRD file"),
        ];
        for (header, line, what) in cases {
            let e = parse(header).unwrap_err().to_string();
            assert!(e.contains("/d/h.nrrd") && e.contains(line) && e.contains(what), "{header:?} -> {e}");
        }
    }

    #[test]
    fn missing_fields_are_named() {
        let cases = [
            ("NRRD0004\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\n", "\"type\""),
            ("NRRD0004\ntype: float\ndimension: 3\nencoding: raw\n\n", "\"sizes\""),
            ("NRRD0004\ntype: float\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\n", "\"endian\""),
            ("NRRD0004\ntype: float\ndimension: 3\nsizes: 1 1 1\nendian: big\n\n", "\"encoding\""),
            ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n", "blank line"),
            ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: gzip\nbyte skip: -1\n\n", "-1"),
            ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\nspacings: 1 0 1\n\n", "along y"),
            ("", "empty file"),
        ];
        for (header, what) in cases {
            let e = parse(header).unwrap_err().to_string();
            assert!(e.contains(what), "{header:?} -> {e}");
        }
    }

    #[test]
    fn huge_sizes_are_refused_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        let header = "NRRD0004\ntype: float\ndimension: 3\nsizes: 10000 10000 10000\nendian: little\nencoding: raw\n\n";
        let p = write_file(dir.path(), "huge.nrrd", header, &[0u8; 16]);
        let e = load_volume(&p, None).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
        assert!(e.to_string().contains("huge.nrrd"), "{e}");
        let header = format!(
            "NRRD0004\ntype: double\ndimension: 3\nsizes: {m} {m} {m}\nendian: little\nencoding: gzip\n\n",
            m = usize::MAX
        );
        let p = write_file(dir.path(), "overflow.nrrd", &header, &[0u8; 16]);
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("overflow.nrrd") && e.contains("overflow"), "{e}");
    }

    #[test]
    fn truncated_data_says_expected_and_found() {
        let dir = tempfile::tempdir().unwrap();
        let p = write_file(dir.path(), "t.nrrd", &format!("{BASE}encoding: raw\n\n"), &[0u8; 20]);
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("t.nrrd") && e.contains("expected 24 bytes") && e.contains("found 20"), "{e}");
        let p = write_file(dir.path(), "t2.nrrd", &format!("{BASE}encoding: gzip\n\n"), &gzip(&[0u8; 20]));
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("expected 24 bytes") && e.contains("found 20"), "{e}");
    }

    #[test]
    fn binary_garbage_is_refused_cleanly() {
        let dir = tempfile::tempdir().unwrap();
        let junk: Vec<u8> = (0..200_000u32).map(|i| (i * 7 % 251) as u8).collect();
        let p = write_file(dir.path(), "junk.nrrd", "", &junk);
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("junk.nrrd") && e.contains("line 1"), "{e}");
        let mut long = b"NRRD0004\n".to_vec();
        long.extend(std::iter::repeat(b'a').take(100_000));
        let p = write_file(dir.path(), "long.nrrd", "", &long);
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("longer than"), "{e}");
    }

    #[test]
    fn write_then_load_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::from_fn([4, 3, 5], [0.1, 2.5, 1e-7], [-1.25, 0.0, 1e10], |i, j, k| {
            (i as f32).sin() * 100.0 + j as f32 - 0.3 * k as f32
        })
        .unwrap();
        let p = dir.path().join("out.nrrd");
        super::super::write_volume(&p, &g).unwrap();
        let back = load_volume(&p, None).unwrap();
        assert_eq!(back, g);
        let h = parse_header(&mut BufReader::new(std::fs::File::open(&p).unwrap()), &p).unwrap();
        assert_eq!(h.encoding, Encoding::Gzip);
        assert!(!h.rotation_dropped);
    }
}
