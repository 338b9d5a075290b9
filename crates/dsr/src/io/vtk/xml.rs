//! VTK XML image data (`.vti`, `<VTKFile type="ImageData">`).
//!
//! Read: `byte_order` (`LittleEndian` or `BigEndian`), `header_type`
//! (`UInt32`, the default, or `UInt64`), `compressor` (none or
//! `vtkZLibDataCompressor`; LZ4 and LZMA are refused), `WholeExtent`,
//! `Origin`, `Spacing`, `Direction`, one `Piece` whose `Extent` is the
//! whole extent, and the chosen `DataArray` of its `PointData` in any of
//! VTK's encodings: `format="ascii"`, `format="binary"` (base64 of the size
//! header and the data, encoded together or apart as VTK does) and
//! `format="appended"` with `<AppendedData encoding="raw">` or `"base64"`
//! at the array's `offset`. Compressed data is VTK's block layout:
//! `[blocks, block size, last block size, compressed sizes...]`, then zlib
//! streams, each inflated through its stated size.

use std::io::Read;
use std::path::Path;

use base64::Engine;

use super::super::{check_volume_size, make_grid, read_native, Endian};
use crate::math::{DAffine3, DMat3, DVec3};
use crate::volume::Samples;
use crate::{Error, Grid, Result};

/// Reads a `.vti` file; `array` names the point-data array (else the first).
///
/// # Errors
/// [`Error::Format`] naming the file and the attribute or array for a
/// malformed or unsupported file, an unknown array (listing the file's),
/// or data shorter than the extent; [`Error::Io`], [`Error::TooLarge`].
pub fn read_file(path: &Path, array: Option<&str>) -> Result<Grid> {
    let bytes = super::read_whole(path)?;
    read(&bytes, path, array)
}

/// The attributes of a file that decide how data is decoded.
struct Layout {
    endian: Endian,
    /// Header word size: 4 (`UInt32`) or 8 (`UInt64`).
    word: usize,
    zlib: bool,
}

/// As [`read_file`], from the file's bytes.
///
/// # Errors
/// As [`read_file`].
pub fn read(bytes: &[u8], path: &Path, array: Option<&str>) -> Result<Grid> {
    let bad = |msg: String| Error::format(path, msg);
    // Raw appended data is not XML text: parse the part before it, with the
    // AppendedData start tag, and keep the bytes after its '_' apart.
    let (xml, appended) = match find(bytes, b"<AppendedData") {
        Some(start) => {
            let open_end = find(&bytes[start..], b">")
                .map(|e| start + e + 1)
                .ok_or_else(|| bad("the AppendedData start tag does not end".into()))?;
            let underscore = find(&bytes[open_end..], b"_")
                .map(|u| open_end + u + 1)
                .ok_or_else(|| bad("AppendedData has no '_' before its data".into()))?;
            let mut text = bytes[..open_end].to_vec();
            text.extend_from_slice(b"</AppendedData></VTKFile>");
            let end = rfind(bytes, b"</AppendedData>").filter(|&e| e >= underscore).unwrap_or(bytes.len());
            (text, Some(&bytes[underscore..end]))
        }
        None => (bytes.to_vec(), None),
    };
    let text = std::str::from_utf8(&xml).map_err(|_| bad("the XML is not UTF-8 text".into()))?;
    let doc = roxmltree::Document::parse(text).map_err(|e| bad(format!("not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "VTKFile" {
        return Err(bad(format!("root element is <{}>, not <VTKFile>", root.tag_name().name())));
    }
    match root.attribute("type") {
        Some("ImageData") => {}
        other => {
            return Err(bad(format!(
                "VTKFile type {:?}: only ImageData (.vti) is supported",
                other.unwrap_or("(none)")
            )))
        }
    }
    let endian = match root.attribute("byte_order").unwrap_or("LittleEndian") {
        "LittleEndian" => Endian::Little,
        "BigEndian" => Endian::Big,
        other => return Err(bad(format!("byte_order {other:?} is not LittleEndian or BigEndian"))),
    };
    let word = match root.attribute("header_type").unwrap_or("UInt32") {
        "UInt32" => 4,
        "UInt64" => 8,
        other => return Err(bad(format!("header_type {other:?} is not UInt32 or UInt64"))),
    };
    let zlib = match root.attribute("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(other) => return Err(bad(format!("compressor {other:?} is not supported (only vtkZLibDataCompressor)"))),
    };
    let layout = Layout { endian, word, zlib };
    let image = child(root, "ImageData").ok_or_else(|| bad("no <ImageData> element".into()))?;
    let extent_text = image.attribute("WholeExtent").ok_or_else(|| bad("ImageData has no WholeExtent".into()))?;
    let extent = super::numbers::<6>(extent_text, path, "WholeExtent")?;
    let mut dims = [0usize; 3];
    for a in 0..3 {
        let (lo, hi) = (extent[2 * a], extent[2 * a + 1]);
        if lo.fract() != 0.0 || hi.fract() != 0.0 || hi < lo || hi - lo >= 1e12 {
            return Err(bad(format!("WholeExtent = {extent_text:?} is not an extent of points")));
        }
        dims[a] = (hi - lo) as usize + 1;
    }
    let origin = image.attribute("Origin").map_or(Ok([0.0; 3]), |t| super::numbers::<3>(t, path, "Origin"))?;
    let spacing = image.attribute("Spacing").map_or(Ok([1.0; 3]), |t| super::numbers::<3>(t, path, "Spacing"))?;
    let d = match image.attribute("Direction") {
        Some(t) => super::numbers::<9>(t, path, "Direction")?,
        None => [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    };
    // Row-major: row r is d[3r..3r+3]; column c of D·diag(S) is S[c] · (d[c], d[3+c], d[6+c]).
    let col = |c: usize| DVec3::new(d[c], d[3 + c], d[6 + c]) * spacing[c];
    let m = DMat3::from_cols(col(0), col(1), col(2));
    let start = DVec3::new(extent[0], extent[2], extent[4]);
    let affine = DAffine3::from_mat3_translation(m, DVec3::from(origin) + m * start);
    crate::volume::validate_affine(&affine).map_err(|e| bad(format!("Direction and Spacing: {e}")))?;

    let pieces: Vec<_> = image.children().filter(|n| n.has_tag_name("Piece")).collect();
    let piece = match pieces.as_slice() {
        [p] => *p,
        [] => return Err(bad("ImageData has no <Piece>".into())),
        many => return Err(bad(format!("ImageData has {} pieces; only one is supported", many.len()))),
    };
    if let Some(e) = piece.attribute("Extent") {
        if super::numbers::<6>(e, path, "Piece Extent")? != extent {
            return Err(bad(format!("Piece Extent {e:?} is not the WholeExtent {extent_text:?}")));
        }
    }
    let arrays: Vec<_> = child(piece, "PointData")
        .map(|pd| pd.children().filter(|n| n.has_tag_name("DataArray")).collect())
        .unwrap_or_default();
    let names: Vec<&str> = arrays.iter().map(|a| a.attribute("Name").unwrap_or("(unnamed)")).collect();
    let chosen = match array {
        Some(name) => arrays.iter().find(|a| a.attribute("Name") == Some(name)).ok_or_else(|| {
            bad(format!(
                "no PointData array named {name:?}; the file has: {}",
                if names.is_empty() { "none".into() } else { names.join(", ") }
            ))
        })?,
        None => arrays.first().ok_or_else(|| bad("no PointData DataArray (cell data is not read)".into()))?,
    };
    let name = chosen.attribute("Name").unwrap_or("(unnamed)");
    let what = format!("DataArray {name:?}");
    let comps = chosen.attribute("NumberOfComponents").unwrap_or("1");
    if comps != "1" {
        return Err(bad(format!("{what} has NumberOfComponents = {comps}; only 1 is supported")));
    }
    let type_name = chosen.attribute("type").unwrap_or("");
    let scalar = super::XML_TYPES.iter().find(|(t, _)| *t == type_name).map(|&(_, s)| s).ok_or_else(|| {
        let known: Vec<&str> = super::XML_TYPES.iter().map(|(t, _)| *t).collect();
        bad(format!("{what}: type {type_name:?} is not supported (supported: {})", known.join(", ")))
    })?;
    let data_bytes = check_volume_size(path, dims, scalar, 1)?;
    let count: usize = dims.iter().product();
    let data = match chosen.attribute("format").unwrap_or("ascii") {
        "ascii" => Samples::F32(super::ascii_samples(chosen.text().unwrap_or(""), count, path, &what)?),
        "binary" => {
            let raw = decode_base64(chosen.text().unwrap_or("").as_bytes(), path, &what)?;
            let bytes = unpack(&raw, &layout, data_bytes, path, &what)?;
            read_native(&mut &bytes[..], count, scalar, endian, path)?
        }
        "appended" => {
            let appended =
                appended.ok_or_else(|| bad(format!("{what} is appended but the file has no AppendedData")))?;
            let offset: usize = chosen.attribute("offset").and_then(|o| o.trim().parse().ok()).ok_or_else(|| {
                bad(format!("{what}: offset {:?} is not a byte offset", chosen.attribute("offset").unwrap_or("")))
            })?;
            if offset > appended.len() {
                return Err(bad(format!(
                    "{what}: offset {offset} is past the appended data ({} bytes)",
                    appended.len()
                )));
            }
            let appended_node = child(root, "AppendedData").ok_or_else(|| bad("no AppendedData".into()))?;
            let bytes = match appended_node.attribute("encoding").unwrap_or("raw") {
                "raw" => unpack(&appended[offset..], &layout, data_bytes, path, &what)?,
                "base64" => {
                    // This array's text runs to the next array's offset.
                    let next = arrays
                        .iter()
                        .filter_map(|a| a.attribute("offset").and_then(|o| o.trim().parse::<usize>().ok()))
                        .filter(|&o| o > offset && o <= appended.len())
                        .min()
                        .unwrap_or(appended.len());
                    let raw = decode_base64(&appended[offset..next], path, &what)?;
                    unpack(&raw, &layout, data_bytes, path, &what)?
                }
                other => return Err(bad(format!("AppendedData encoding {other:?} is not raw or base64"))),
            };
            read_native(&mut &bytes[..], count, scalar, endian, path)?
        }
        other => return Err(bad(format!("{what}: format {other:?} is not ascii, binary or appended"))),
    };
    let mut grid = make_grid(path, dims, data, [1.0; 3], [0.0; 3])?;
    grid.set_physical_from_index(affine).map_err(|e| bad(e.to_string()))?;
    Ok(grid)
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(name))
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn rfind(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).rposition(|w| w == needle)
}

/// Base64 text, whitespace ignored, decoded quartet-run by quartet-run so
/// that separately encoded parts (each with its own `=` padding) and one
/// whole encoding both decode to the same byte stream.
fn decode_base64(text: &[u8], path: &Path, what: &str) -> Result<Vec<u8>> {
    let clean: Vec<u8> = text.iter().copied().filter(|b| !b.is_ascii_whitespace()).collect();
    if !clean.len().is_multiple_of(4) {
        return Err(Error::format(path, format!("{what}: base64 data of {} characters is cut short", clean.len())));
    }
    let mut out = Vec::with_capacity(clean.len() / 4 * 3);
    let mut start = 0;
    for q in (0..clean.len()).step_by(4) {
        let padded = clean[q + 3] == b'=';
        if padded || q + 4 == clean.len() {
            base64::engine::general_purpose::STANDARD
                .decode_vec(&clean[start..q + 4], &mut out)
                .map_err(|e| Error::format(path, format!("{what}: bad base64 data: {e}")))?;
            start = q + 4;
        }
    }
    Ok(out)
}

/// The sample bytes of one array from its stream: the size header and the
/// data, or the block header and the zlib blocks; exactly `expected` bytes.
fn unpack(stream: &[u8], layout: &Layout, expected: u64, path: &Path, what: &str) -> Result<Vec<u8>> {
    let short = || Error::format(path, format!("{what}: the data ends inside its header"));
    let mut at = 0;
    let mut word = || -> Result<u64> {
        let b = stream.get(at..at + layout.word).ok_or_else(short)?;
        at += layout.word;
        Ok(match (layout.word, layout.endian) {
            (4, Endian::Little) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as u64,
            (4, Endian::Big) => u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as u64,
            (_, Endian::Little) => u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
            (_, Endian::Big) => u64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        })
    };
    let wrong = |n: u64| {
        Error::format(path, format!("{what} holds {n} bytes of samples, but the extent and type need {expected}"))
    };
    if !layout.zlib {
        let n = word()?;
        if n != expected {
            return Err(wrong(n));
        }
        let data = stream.get(at..).filter(|d| d.len() as u64 >= n).ok_or_else(|| {
            Error::format(path, format!("{what}: expected {n} bytes of sample data, found {}", stream.len() - at))
        })?;
        return Ok(data[..n as usize].to_vec());
    }
    let blocks = word()?;
    let block = word()?;
    let last = word()?;
    if blocks > stream.len() as u64 {
        return Err(short());
    }
    let mut sizes = Vec::new();
    for _ in 0..blocks {
        sizes.push(word()?);
    }
    let last_size = if last == 0 { block } else { last };
    let total = if blocks == 0 { 0 } else { (blocks - 1).saturating_mul(block).saturating_add(last_size) };
    if total != expected {
        return Err(wrong(total));
    }
    let mut out = Vec::with_capacity(expected as usize);
    for (n, &size) in sizes.iter().enumerate() {
        let chunk = stream
            .get(at..)
            .and_then(|s| s.get(..usize::try_from(size).ok()?))
            .ok_or_else(|| Error::format(path, format!("{what}: compressed block {n} ends past the data")))?;
        at += size as usize;
        let want = if n as u64 + 1 == blocks { last_size } else { block };
        let before = out.len();
        flate2::read::ZlibDecoder::new(chunk)
            .take(want)
            .read_to_end(&mut out)
            .map_err(|e| Error::format(path, format!("{what}: corrupt zlib block {n}: {e}")))?;
        if (out.len() - before) as u64 != want {
            return Err(Error::format(path, format!("{what}: zlib block {n} inflates to fewer than {want} bytes")));
        }
    }
    Ok(out)
}
