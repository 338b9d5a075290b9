//! TIFF stacks (`.tif`, `.tiff`, OME-TIFF `.ome.tif`): the pages of one
//! file, or the single-page files a pattern such as `"folder/*.tif"`
//! names, are the z slices. Decoding (strips, tiles, LZW, Deflate,
//! PackBits, predictors) is the `tiff` crate's.
//!
//! # Conventions
//! * Sample (i, j, k) is column i, row j, page k. Row 0 is the first row of
//!   the page (its top as an image viewer shows it), so j counts rows down
//!   the image, as napari and ImageJ index them; with the grid's +y along
//!   j, the top row has the lowest y.
//! * Pages must be one-channel (grayscale) images of 8, 16, 32 or 64-bit
//!   integers (signed or unsigned, `SampleFormat`) or 32/64-bit floats, all
//!   of the same size and type as the first; RGB, palette and images with
//!   alpha are refused (convert them to one channel first). u8, i16 and
//!   u16 pages are kept in their type, page by page, i8 pages as i16, the
//!   others as `f32`.
//! * Voxel size from OME-XML in the first page's `ImageDescription`:
//!   `PhysicalSizeX/Y/Z` of the first `Pixels`, converted to micrometres
//!   from their `PhysicalSize*Unit` (µm when absent; nm, mm, cm, m, Å are
//!   converted, another unit is refused). An OME image with `SizeC` or
//!   `SizeT` above 1 is refused. Or, from an ImageJ (Fiji) description
//!   (`ImageJ=...` lines): `unit=` (micron, nm, mm, ...), x and y as
//!   `unit / XResolution` and `unit / YResolution`, z as `spacing=`; a
//!   hyperstack with `channels=` or `frames=` above 1 is refused. Without
//!   either, or without one of the sizes, that spacing is 1 and a warning
//!   says to set `spacing` in the scene. The origin is 0.
//! * A pattern: only the file name may hold `*` (each matches any run of
//!   characters); the matching files of the folder are read in natural
//!   order (runs of digits compare as numbers, so `slice_2` comes before
//!   `slice_10`; ties by the plain name). Each must hold one page.

use std::cmp::Ordering;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;
use tiff::ColorType;

use super::samples::empty_samples;
use super::{check_native_volume_size, make_grid, Scalar};
use crate::volume::Samples;
use crate::{Error, Grid, Result};

/// One decoded page's layout, to compare pages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct PageKind {
    width: usize,
    height: usize,
    scalar: Scalar,
}

impl std::fmt::Display for PageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{} {}", self.width, self.height, scalar_name(self.scalar))
    }
}

fn scalar_name(s: Scalar) -> &'static str {
    match s {
        Scalar::U8 => "uint8",
        Scalar::I8 => "int8",
        Scalar::U16 => "uint16",
        Scalar::I16 => "int16",
        Scalar::U32 => "uint32",
        Scalar::I32 => "int32",
        Scalar::U64 => "uint64",
        Scalar::I64 => "int64",
        Scalar::F32 => "float32",
        Scalar::F64 => "float64",
    }
}

fn tiff_error(path: &Path, e: tiff::TiffError) -> Error {
    match e {
        tiff::TiffError::IoError(io) if io.kind() != std::io::ErrorKind::UnexpectedEof => Error::io(path, io),
        other => Error::format(path, format!("bad TIFF: {other}")),
    }
}

fn open(path: &Path) -> Result<Decoder<BufReader<std::fs::File>>> {
    let file = BufReader::new(super::open(path)?);
    Decoder::new(file).map_err(|e| tiff_error(path, e))
}

/// The current page's size and sample type.
fn page_kind(d: &mut Decoder<BufReader<std::fs::File>>, path: &Path, page: usize) -> Result<PageKind> {
    let bad = |msg: String| Error::format(path, msg);
    let (w, h) = d.dimensions().map_err(|e| tiff_error(path, e))?;
    let bits = match d.colortype().map_err(|e| tiff_error(path, e))? {
        ColorType::Gray(b) => b,
        other => {
            return Err(bad(format!(
                "page {page} is {other:?}: only one-channel (grayscale) pages are read; \
                 convert RGB, palette or alpha images to one channel first"
            )))
        }
    };
    let format: u16 = d.find_tag_unsigned(Tag::SampleFormat).map_err(|e| tiff_error(path, e))?.unwrap_or(1);
    let scalar = match (format, bits) {
        (1, 8) => Scalar::U8,
        (1, 16) => Scalar::U16,
        (1, 32) => Scalar::U32,
        (1, 64) => Scalar::U64,
        (2, 8) => Scalar::I8,
        (2, 16) => Scalar::I16,
        (2, 32) => Scalar::I32,
        (2, 64) => Scalar::I64,
        (3, 32) => Scalar::F32,
        (3, 64) => Scalar::F64,
        _ => {
            return Err(bad(format!(
                "page {page}: {bits}-bit samples of SampleFormat {format} are not supported \
                 (8/16/32/64-bit integers, 32/64-bit floats)"
            )))
        }
    };
    Ok(PageKind { width: w as usize, height: h as usize, scalar })
}

/// Decodes the current page onto `out`: in its own type where `out` has
/// it (see [`empty_samples`]), else as `f32`.
fn read_page(d: &mut Decoder<BufReader<std::fs::File>>, path: &Path, out: &mut Samples) -> Result<()> {
    let page = d.read_image().map_err(|e| tiff_error(path, e))?;
    match (out, page) {
        (Samples::U8(o), DecodingResult::U8(v)) => o.extend_from_slice(&v),
        (Samples::I16(o), DecodingResult::I16(v)) => o.extend_from_slice(&v),
        (Samples::I16(o), DecodingResult::I8(v)) => o.extend(v.iter().map(|&x| i16::from(x))),
        (Samples::U16(o), DecodingResult::U16(v)) => o.extend_from_slice(&v),
        (Samples::F32(o), page) => extend_f32(o, page),
        // every page was checked to have the first page's type
        (o, _) => return Err(Error::format(path, format!("a page does not decode to {}", o.dtype()))),
    }
    Ok(())
}

/// Appends a decoded page's samples as `f32`.
fn extend_f32(out: &mut Vec<f32>, page: DecodingResult) {
    match page {
        DecodingResult::U8(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::U16(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::U32(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::U64(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::I8(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::I16(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::I32(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::I64(v) => out.extend(v.iter().map(|&x| x as f32)),
        DecodingResult::F32(v) => out.extend_from_slice(&v),
        DecodingResult::F64(v) => out.extend(v.iter().map(|&x| x as f32)),
    }
}

/// Limits for the decoder: one page of `kind` (the whole volume was
/// checked against the memory limit before).
fn limits(kind: PageKind) -> Limits {
    let mut l = Limits::default();
    l.decoding_buffer_size = l.decoding_buffer_size.max(kind.width * kind.height * kind.scalar.size_bytes());
    l.intermediate_buffer_size = l.intermediate_buffer_size.max(l.decoding_buffer_size);
    l
}

/// Reads a multi-page TIFF; a missing voxel size is a warning.
///
/// # Errors
/// [`Error::Format`] naming the file (and the page) for a bad TIFF, an RGB
/// or unsupported page, pages of different sizes or types, or bad OME-XML;
/// [`Error::Io`]; [`Error::TooLarge`] past the memory limit.
pub fn read_file(path: &Path, warnings: &mut Vec<String>) -> Result<Grid> {
    let mut d = open(path)?;
    let kind = page_kind(&mut d, path, 0)?;
    let description = d.get_tag_ascii_string(Tag::ImageDescription).ok();
    let resolution = [Tag::XResolution, Tag::YResolution].map(|t| rational(d.find_tag(t).ok().flatten()));
    // Count the pages (their directories only) before decoding any.
    let mut pages = 1usize;
    while d.more_images() {
        d.next_image().map_err(|e| tiff_error(path, e))?;
        pages += 1;
    }
    let dims = [kind.width, kind.height, pages];
    check_native_volume_size(path, dims, kind.scalar, 1)?;
    let mut d = open(path)?.with_limits(limits(kind));
    let mut data = empty_samples(kind.scalar, dims.iter().product(), path)?;
    for page in 0..pages {
        if page > 0 {
            d.next_image().map_err(|e| tiff_error(path, e))?;
        }
        let this = page_kind(&mut d, path, page)?;
        if this != kind {
            return Err(Error::format(path, format!("page {page} is {this}, but page 0 is {kind}")));
        }
        read_page(&mut d, path, &mut data)?;
    }
    let spacing = voxel_size(path, description.as_deref(), resolution, warnings)?;
    make_grid(path, dims, data, spacing, [0.0; 3])
}

/// A positive finite rational tag value (XResolution, YResolution).
fn rational(v: Option<tiff::decoder::ifd::Value>) -> Option<f64> {
    use tiff::decoder::ifd::Value;
    let r = match v? {
        Value::Rational(n, d) => n as f64 / d as f64,
        Value::RationalBig(n, d) => n as f64 / d as f64,
        Value::List(l) => return rational(l.into_iter().next()),
        _ => return None,
    };
    (r.is_finite() && r > 0.0).then_some(r)
}

/// Micrometres per unit of an ImageJ `unit=` (as Fiji writes it), if dsr
/// converts it.
fn imagej_unit(unit: &str) -> Option<f64> {
    match unit.trim() {
        "micron" | "microns" | "um" | "\u{00B5}m" | "\u{03BC}m" | "\\u00B5m" => Some(1.0),
        "nm" | "nanometer" | "nanometers" => Some(1e-3),
        "mm" | "millimeter" | "millimeters" => Some(1e3),
        "cm" => Some(1e4),
        "m" | "meter" | "meters" => Some(1e6),
        "A" | "\u{00C5}" | "angstrom" => Some(1e-4),
        _ => None,
    }
}

/// The voxel size in µm from an ImageJ `ImageDescription` (`ImageJ=...`
/// lines `unit=`, `spacing=`, `channels=`, `frames=`) and the X/Y
/// resolutions (pixels per unit); `None` per axis where it says nothing.
fn imagej_voxel_size(path: &Path, text: &str, resolution: [Option<f64>; 2]) -> Result<[Option<f64>; 3]> {
    let bad = |msg: String| Error::format(path, msg);
    let value =
        |key: &str| text.lines().find_map(|l| l.strip_prefix(key).and_then(|r| r.strip_prefix('='))).map(str::trim);
    for key in ["channels", "frames"] {
        if let Some(v) = value(key).filter(|v| *v != "1") {
            return Err(bad(format!(
                "ImageJ {key}={v}: a hyperstack of several {key}; only one channel and one time point are read \
                 (save one {} from Fiji first)",
                if key == "channels" { "channel" } else { "frame" }
            )));
        }
    }
    let unit = value("unit").unwrap_or("pixel");
    let Some(scale) = imagej_unit(unit) else {
        if unit == "pixel" || unit.is_empty() {
            return Ok([None; 3]);
        }
        return Err(bad(format!("ImageJ unit={unit} is not a length unit dsr converts")));
    };
    let z = match value("spacing") {
        None => None,
        Some(t) => {
            let v: f64 = t.parse().map_err(|_| bad(format!("ImageJ spacing={t} is not a number")))?;
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(format!("ImageJ spacing={t} is not a voxel size")));
            }
            Some(v * scale)
        }
    };
    Ok([resolution[0].map(|r| scale / r), resolution[1].map(|r| scale / r), z])
}

/// Reads the single-page TIFFs a file-name pattern matches, in natural
/// order (see the [module docs](self)).
///
/// # Errors
/// [`Error::Format`] naming the pattern when nothing matches or the folder
/// part holds `*`, and naming the file for a page of another size or type,
/// a file with more than one page, or a bad TIFF; [`Error::Io`];
/// [`Error::TooLarge`].
pub fn read_pattern(pattern: &Path, warnings: &mut Vec<String>) -> Result<Grid> {
    let files = matching_files(pattern)?;
    let first = &files[0];
    let mut d = open(first)?;
    let kind = page_kind(&mut d, first, 0)?;
    let description = d.get_tag_ascii_string(Tag::ImageDescription).ok();
    let resolution = [Tag::XResolution, Tag::YResolution].map(|t| rational(d.find_tag(t).ok().flatten()));
    let dims = [kind.width, kind.height, files.len()];
    check_native_volume_size(pattern, dims, kind.scalar, 1)?;
    let mut data = empty_samples(kind.scalar, dims.iter().product(), pattern)?;
    for file in &files {
        let mut d = open(file)?.with_limits(limits(kind));
        let this = page_kind(&mut d, file, 0)?;
        if this != kind {
            return Err(Error::format(
                file,
                format!("the page is {this}, but {} (the first of the pattern) is {kind}", first.display()),
            ));
        }
        if d.more_images() {
            return Err(Error::format(file, "holds more than one page; a pattern reads one page per file"));
        }
        read_page(&mut d, file, &mut data)?;
    }
    let spacing = voxel_size(first, description.as_deref(), resolution, warnings)?;
    make_grid(pattern, dims, data, spacing, [0.0; 3])
}

/// The files of the pattern's folder whose names match it, in natural order.
fn matching_files(pattern: &Path) -> Result<Vec<PathBuf>> {
    let name = pattern.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let folder = match pattern.parent() {
        Some(p) if p.as_os_str().is_empty() => Path::new("."),
        Some(p) => p,
        None => Path::new("."),
    };
    if folder.to_string_lossy().contains('*') {
        return Err(Error::format(pattern, "only the file name of a pattern may hold `*`, not its folder"));
    }
    let entries = std::fs::read_dir(folder).map_err(|e| Error::io(folder, e))?;
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(folder, e))?;
        let n = entry.file_name().to_string_lossy().into_owned();
        if wildcard(&name, &n) && entry.path().is_file() {
            names.push(n);
        }
    }
    if names.is_empty() {
        return Err(Error::format(pattern, "no file matches this pattern"));
    }
    names.sort_by(|a, b| natural(a, b).then_with(|| a.cmp(b)));
    Ok(names.into_iter().map(|n| folder.join(n)).collect())
}

/// Whether `name` matches `pattern`, in which `*` matches any run of characters.
fn wildcard(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if parts.len() == 1 {
        return pattern == name;
    }
    if !name.starts_with(first) || !name[first.len()..].ends_with(last) || name.len() < first.len() + last.len() {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for part in &parts[1..parts.len() - 1] {
        match rest.find(part) {
            Some(at) => rest = &rest[at + part.len()..],
            None => return false,
        }
    }
    true
}

/// Natural order: runs of ASCII digits compare by value, the rest by character.
fn natural(a: &str, b: &str) -> Ordering {
    let (mut a, mut b) = (a.as_bytes(), b.as_bytes());
    loop {
        match (a.first(), b.first()) {
            (None, None) => return Ordering::Equal,
            (None, Some(_)) => return Ordering::Less,
            (Some(_), None) => return Ordering::Greater,
            (Some(x), Some(y)) if x.is_ascii_digit() && y.is_ascii_digit() => {
                let run = |s: &[u8]| s.iter().take_while(|c| c.is_ascii_digit()).count();
                let (na, nb) = (run(a), run(b));
                let trim = |s: &[u8]| -> Vec<u8> {
                    let t: Vec<u8> = s.iter().copied().skip_while(|&c| c == b'0').collect();
                    t
                };
                let (da, db) = (trim(&a[..na]), trim(&b[..nb]));
                let ord = da.len().cmp(&db.len()).then_with(|| da.cmp(&db));
                if ord != Ordering::Equal {
                    return ord;
                }
                a = &a[na..];
                b = &b[nb..];
            }
            (Some(x), Some(y)) => {
                if x != y {
                    return x.cmp(y);
                }
                a = &a[1..];
                b = &b[1..];
            }
        }
    }
}

/// The voxel size in µm from OME-XML or ImageJ metadata, 1 (with a
/// warning) where it has none.
fn voxel_size(
    path: &Path,
    description: Option<&str>,
    resolution: [Option<f64>; 2],
    warnings: &mut Vec<String>,
) -> Result<[f64; 3]> {
    let bad = |msg: String| Error::format(path, msg);
    let mut spacing = [None; 3];
    if let Some(text) = description.filter(|t| t.starts_with("ImageJ=")) {
        spacing = imagej_voxel_size(path, text, resolution)?;
    } else if let Some(text) = description.filter(|t| t.contains("<OME")) {
        let doc = roxmltree::Document::parse(text.trim_end_matches('\0'))
            .map_err(|e| bad(format!("ImageDescription: OME-XML is not well-formed: {e}")))?;
        if let Some(pixels) = doc.descendants().find(|n| n.has_tag_name("Pixels")) {
            for key in ["SizeC", "SizeT"] {
                if let Some(v) = pixels.attribute(key) {
                    if v.trim() != "1" {
                        return Err(bad(format!("OME-XML {key} = {v}: only one channel and one time point are read")));
                    }
                }
            }
            for (a, axis) in ["X", "Y", "Z"].into_iter().enumerate() {
                let key = format!("PhysicalSize{axis}");
                let Some(text) = pixels.attribute(key.as_str()) else { continue };
                let v: f64 =
                    text.trim().parse().map_err(|_| bad(format!("OME-XML {key} = {text:?} is not a number")))?;
                if !(v.is_finite() && v > 0.0) {
                    return Err(bad(format!("OME-XML {key} = {text:?} is not a voxel size")));
                }
                let unit = pixels.attribute(format!("{key}Unit").as_str()).unwrap_or("µm");
                let scale = match unit {
                    "µm" | "um" | "\u{3bc}m" | "micron" => 1.0,
                    "nm" => 1e-3,
                    "Å" | "\u{212b}" => 1e-4,
                    "mm" => 1e3,
                    "cm" => 1e4,
                    "m" => 1e6,
                    other => {
                        return Err(bad(format!("OME-XML {key}Unit = {other:?} is not a length unit dsr converts")))
                    }
                };
                spacing[a] = Some(v * scale);
            }
        }
    }
    let missing: Vec<&str> =
        ["x", "y", "z"].into_iter().zip(spacing).filter(|(_, s)| s.is_none()).map(|(n, _)| n).collect();
    if !missing.is_empty() {
        warnings.push(format!(
            "{}: the TIFF has no voxel size along {} (no OME-XML PhysicalSize or ImageJ unit and spacing); spacing 1 is used: \
             set `spacing` in the scene",
            path.display(),
            missing.join(", ")
        ));
    }
    Ok(spacing.map(|s| s.unwrap_or(1.0)))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::io::fixtures::{check_field, fixture};
    use crate::io::{load_volume_with, LoadOptions};

    fn load(p: &Path) -> (crate::Result<Grid>, Vec<String>) {
        let mut w = Vec::new();
        let g = load_volume_with(p, &LoadOptions::default(), &mut w);
        (g, w)
    }

    #[test]
    fn pages_of_every_encoding_from_tifffile_read() {
        let (g, w) = load(&fixture("tiff_u8.tif"));
        check_field(&g.unwrap(), 0.0, 1.0);
        assert!(w.len() == 1 && w[0].contains("tiff_u8.tif") && w[0].contains("set `spacing`"), "{w:?}");
        check_field(&load(&fixture("tiff_f32_tiled.tif")).0.unwrap(), 0.0, 0.5);
        check_field(&load(&fixture("tiff_i16_lzw.tiff")).0.unwrap(), -300.0, 1.0);
        check_field(&load(&fixture("tiff_i32_packbits.tif")).0.unwrap(), -7.0, 1.0);
    }

    #[test]
    fn u8_i16_and_u16_stacks_keep_their_type_with_the_same_values() {
        use crate::io::DType;
        for (name, dtype, offset, scale) in [
            ("tiff_u8.tif", DType::U8, 0.0, 1.0),
            ("tiff_i16_lzw.tiff", DType::I16, -300.0, 1.0),
            ("tiff_ome_u16.ome.tif", DType::U16, 3.0, 1.0),
            ("tiff_imagej_u16.tif", DType::U16, 5.0, 1.0),
            ("tiff_f32_tiled.tif", DType::F32, 0.0, 0.5),
            ("tiff_i32_packbits.tif", DType::F32, -7.0, 1.0),
            ("tiff_slices/slice_*.tif", DType::U8, 0.0, 1.0),
        ] {
            let g = load(&fixture(name)).0.unwrap();
            assert_eq!(g.dtype(), dtype, "{name}");
            check_field(&g, offset, scale);
        }
    }

    /// i8 pages are stored as i16 (what the memory check counts for
    /// them), with their values, negative ones included.
    #[test]
    fn i8_pages_are_kept_as_i16() {
        use tiff::encoder::{colortype::GrayI8, TiffEncoder};
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("i8.tif");
        let (w, h, pages) = (3u32, 2u32, 2usize);
        let value = |i: usize| (i as i8).wrapping_mul(37).wrapping_sub(100);
        {
            let mut enc = TiffEncoder::new(std::fs::File::create(&p).unwrap()).unwrap();
            for k in 0..pages {
                let page: Vec<i8> = (0..(w * h) as usize).map(|i| value(i + k * 6)).collect();
                enc.write_image::<GrayI8>(w, h, &page).unwrap();
            }
        }
        let g = load(&p).0.unwrap();
        assert_eq!((g.dims(), g.dtype()), ([3, 2, 2], crate::io::DType::I16));
        let want: Vec<f32> = (0..12).map(|i| value(i) as f32).collect();
        assert!(want.iter().any(|&v| v < 0.0));
        assert_eq!(g.data().to_vec(), want);
    }

    #[test]
    fn ome_voxel_size_in_micrometres() {
        let (g, w) = load(&fixture("tiff_ome_u16.ome.tif"));
        let g = g.unwrap();
        check_field(&g, 3.0, 1.0);
        assert!(w.is_empty(), "{w:?}");
        let s = g.spacing();
        assert_eq!([s.x, s.y], [0.5, 0.25]);
        assert!((s.z - 2.0e-3).abs() < 1e-15, "{s}"); // 2 nm
    }

    #[test]
    fn imagej_voxel_size_from_resolution_and_spacing() {
        // tifffile's imagej=True, as Fiji writes: unit=um, 2 pixels per
        // micron along x, 4 along y, spacing=2.0
        let (g, w) = load(&fixture("tiff_imagej_u16.tif"));
        let g = g.unwrap();
        check_field(&g, 5.0, 1.0);
        assert!(w.is_empty(), "{w:?}");
        let s = g.spacing();
        assert_eq!([s.x, s.y, s.z], [0.5, 0.25, 2.0]);
        let (g, _) = load(&fixture("tiff_imagej_2ch.tif"));
        let e = g.unwrap_err().to_string();
        assert!(e.contains("tiff_imagej_2ch.tif") && e.contains("channels=2"), "{e}");
        // the units ImageJ writes
        assert_eq!(imagej_unit("micron"), Some(1.0));
        assert_eq!(imagej_unit("\\u00B5m"), Some(1.0));
        assert_eq!(imagej_unit("mm"), Some(1000.0));
        assert_eq!(imagej_unit("furlong"), None);
        let p = Path::new("x.tif");
        let e = imagej_voxel_size(p, "ImageJ=1.54f\nunit=furlong\nspacing=3", [None; 2]).unwrap_err().to_string();
        assert!(e.contains("unit=furlong"), "{e}");
        let e = imagej_voxel_size(p, "ImageJ=1.54f\nunit=nm\nspacing=-1", [None; 2]).unwrap_err().to_string();
        assert!(e.contains("spacing=-1"), "{e}");
        // no unit: pixels, no voxel size
        assert_eq!(imagej_voxel_size(p, "ImageJ=1.54f\nspacing=3", [Some(2.0); 2]).unwrap(), [None; 3]);
    }

    #[test]
    fn a_pattern_reads_single_pages_in_natural_order() {
        let (g, w) = load(&fixture("tiff_slices/slice_*.tif"));
        check_field(&g.unwrap(), 0.0, 1.0);
        assert_eq!(w.len(), 1, "{w:?}");
        let mut names = vec!["s10.tif", "s2.tif", "s1.tif", "s02b.tif"];
        names.sort_by(|a, b| natural(a, b));
        assert_eq!(names, ["s1.tif", "s2.tif", "s02b.tif", "s10.tif"]);
        assert!(wildcard("a*b*.tif", "axxbyy.tif") && !wildcard("a*.tif", "b.tif") && !wildcard("ab*ba", "aba"));
    }

    fn refused(p: &Path, names: &str, want: &str) {
        let e = load(p).0.unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "{e}");
        let e = e.to_string();
        assert!(e.contains(names) && e.contains(want), "{want}: {e}");
    }

    #[test]
    fn rgb_mismatched_pages_and_bad_files_are_refused() {
        refused(&fixture("tiff_rgb.tif"), "tiff_rgb.tif", "only one-channel");
        let dir = tempfile::tempdir().unwrap();
        for (extra, want) in [("tiff_page_u16.tif", "uint16"), ("tiff_page_small.tif", "4x4")] {
            let d = dir.path().join(extra.trim_end_matches(".tif"));
            std::fs::create_dir(&d).unwrap();
            std::fs::copy(fixture("tiff_slices/slice_1.tif"), d.join("a1.tif")).unwrap();
            std::fs::copy(fixture(extra), d.join("a2.tif")).unwrap();
            refused(&d.join("a*.tif"), "a2.tif", want);
        }
        let d = dir.path().join("multi");
        std::fs::create_dir(&d).unwrap();
        std::fs::copy(fixture("tiff_u8.tif"), d.join("a.tif")).unwrap();
        refused(&d.join("*.tif"), "a.tif", "more than one page");
        refused(&dir.path().join("none*.tif"), "none*.tif", "no file matches");
        let bytes = std::fs::read(fixture("tiff_i16_lzw.tiff")).unwrap();
        for n in [0, 4, 8, 100, bytes.len() / 2] {
            let p = dir.path().join("cut.tif");
            std::fs::write(&p, &bytes[..n]).unwrap();
            let e = load(&p).0.unwrap_err();
            assert!(matches!(e, Error::Format { .. }) && e.to_string().contains("cut.tif"), "{n}: {e}");
        }
    }
}
