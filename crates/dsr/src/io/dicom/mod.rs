//! DICOM series: a folder of single-frame slices (CT, MR, PET, ...), or an
//! enhanced multi-frame file with a position per frame, read as one volume
//! with the [`dicom_object`] and [`dicom_pixeldata`] crates.
//!
//! * **What is read.** `path` is a folder or any one slice file in it
//!   (`.dcm` or any name: a file is DICOM if it has `DICM` at byte 128).
//!   Every DICOM file directly in the folder is read (not sub-folders); the
//!   slices of one SeriesInstanceUID make the volume. A folder with several
//!   series needs [`LoadOptions::series`](super::LoadOptions::series) (a
//!   slice file chooses its own series); the refusal lists them
//!   ([`list_series`] gives the same list).
//! * **Placement** (see [`series`]): slices sorted along the normal of
//!   ImageOrientationPatient; PixelSpacing\[0\] is the spacing between rows
//!   (along the column direction), \[1\] between columns; the patient frame
//!   LPS is turned into RAS+ (x and y negated), as for NRRD's LPS.
//! * **Values**: stored values times RescaleSlope plus RescaleIntercept,
//!   per slice. Stored as the file's u8, u16 or i16 when every slice's
//!   rescale is the identity; as `i16` when every slope is 1, every
//!   intercept an integer and every rescaled value fits (typical CT:
//!   intercept -1024), the shift done in integers; else as `f32` (see
//!   `io::rescale`). The values are those of the `f32` formula either way.
//! * **Refused**, naming the files: uneven slice spacing (more than 1% of
//!   the spacing), missing slices, mixed sizes, orientations or pixel
//!   spacings, two slices at one position, colour images, legacy multi-frame
//!   files (no per-frame functional groups) and the transfer syntaxes not in
//!   [`SUPPORTED_TRANSFER_SYNTAXES`] (named in the message).

mod header;
pub mod series;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use dicom_object::DefaultDicomObject;
use dicom_pixeldata::{ConvertOptions, ModalityLutOption, PixelDecoder, PixelRepresentation};

use header::SliceHeader;

use super::rescale::Gather;
use super::{check_volume_size, make_grid, Scalar};
use crate::volume::Samples;
use crate::{Error, Grid, Result};

/// The transfer syntaxes whose pixel data dsr decodes (UID, name): the
/// uncompressed ones, deflate, RLE, JPEG (baseline, extended and lossless,
/// decoded by the pure-Rust `jpeg-decoder`) and JPEG 2000 (lossless and
/// lossy, by `openjp2`, a pure-Rust port of OpenJPEG). JPEG-LS and JPEG XL
/// need C libraries, and High-Throughput JPEG 2000 is not tested here: they
/// are refused by name.
pub const SUPPORTED_TRANSFER_SYNTAXES: &[(&str, &str)] = &[
    ("1.2.840.10008.1.2", "Implicit VR Little Endian"),
    ("1.2.840.10008.1.2.1", "Explicit VR Little Endian"),
    ("1.2.840.10008.1.2.1.99", "Deflated Explicit VR Little Endian"),
    ("1.2.840.10008.1.2.2", "Explicit VR Big Endian"),
    ("1.2.840.10008.1.2.5", "RLE Lossless"),
    ("1.2.840.10008.1.2.4.50", "JPEG Baseline (Process 1)"),
    ("1.2.840.10008.1.2.4.51", "JPEG Extended (Process 2 & 4)"),
    ("1.2.840.10008.1.2.4.57", "JPEG Lossless, Non-Hierarchical (Process 14)"),
    (
        "1.2.840.10008.1.2.4.70",
        "JPEG Lossless, Non-Hierarchical, First-Order Prediction (Process 14 [Selection Value 1])",
    ),
    ("1.2.840.10008.1.2.4.90", "JPEG 2000 Image Compression (Lossless Only)"),
    ("1.2.840.10008.1.2.4.91", "JPEG 2000 Image Compression"),
];

/// Names of transfer syntaxes dsr does not decode, for messages.
const OTHER_TRANSFER_SYNTAXES: &[(&str, &str)] = &[
    ("1.2.840.10008.1.2.4.80", "JPEG-LS Lossless"),
    ("1.2.840.10008.1.2.4.81", "JPEG-LS Near-Lossless"),
    ("1.2.840.10008.1.2.4.201", "High-Throughput JPEG 2000 (Lossless Only)"),
    ("1.2.840.10008.1.2.4.202", "High-Throughput JPEG 2000 with RPCL Options (Lossless Only)"),
    ("1.2.840.10008.1.2.4.203", "High-Throughput JPEG 2000"),
    ("1.2.840.10008.1.2.4.100", "MPEG2 Main Profile / Main Level"),
    ("1.2.840.10008.1.2.4.102", "MPEG-4 AVC/H.264 High Profile / Level 4.1"),
    ("1.2.840.10008.1.2.4.110", "JPEG XL Lossless"),
    ("1.2.840.10008.1.2.4.112", "JPEG XL"),
];

/// One series of a folder, as [`list_series`] gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesInfo {
    /// SeriesInstanceUID (what [`LoadOptions::series`](super::LoadOptions::series) takes).
    pub uid: String,
    /// SeriesDescription (empty when absent).
    pub description: String,
    /// Modality (CT, MR, ...; empty when absent).
    pub modality: String,
    /// The number of slices (frames of a multi-frame file count one each).
    pub slices: usize,
    /// Columns and Rows of the first slice.
    pub image: [usize; 2],
    /// The files, in the folder's (name) order, each once.
    pub files: Vec<PathBuf>,
}

/// Whether `path` is a DICOM Part 10 file (`DICM` at byte 128).
pub fn is_dicom_file(path: &Path) -> bool {
    header::is_dicom_file(path)
}

/// The folder a path names: itself, or a slice file's parent.
///
/// # Errors
/// [`Error::Io`] if `path` does not exist (its folder is not read instead).
fn folder_of(path: &Path) -> Result<PathBuf> {
    std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    Ok(if path.is_dir() {
        path.to_path_buf()
    } else {
        match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        }
    })
}

/// The headers of every DICOM file in `folder`, grouped by series, files
/// in name order; files that are DICOM but not image slices (a DICOMDIR,
/// a report) are skipped with a warning.
fn scan(folder: &Path, warnings: &mut Vec<String>) -> Result<BTreeMap<String, Vec<SliceHeader>>> {
    let entries = std::fs::read_dir(folder).map_err(|e| Error::io(folder, e))?;
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(folder, e))?;
        let path = entry.path();
        if path.is_file() && header::is_dicom_file(&path) {
            files.push(path);
        }
    }
    files.sort();
    let mut by_series: BTreeMap<String, Vec<SliceHeader>> = BTreeMap::new();
    let mut skipped = Vec::new();
    for path in files {
        match header::read(&path) {
            Ok(frames) => {
                for h in frames {
                    by_series.entry(h.series.clone()).or_default().push(h);
                }
            }
            Err(e) => skipped.push(e.to_string()),
        }
    }
    if by_series.is_empty() {
        // every DICOM file was refused: say why, rather than only that none is left
        let why = match skipped.as_slice() {
            [] => String::new(),
            [one] => format!("; the one DICOM file is refused: {one}"),
            [first, rest @ ..] => format!("; {} DICOM files are refused, the first: {first}", rest.len() + 1),
        };
        return Err(Error::format(
            folder,
            format!("no DICOM image slices in this folder (files with `DICM` at byte 128){why}"),
        ));
    }
    warnings.extend(skipped.into_iter().map(|e| format!("skipped {e}")));
    Ok(by_series)
}

fn info(uid: &str, slices: &[SliceHeader]) -> SeriesInfo {
    let first = &slices[0];
    SeriesInfo {
        uid: uid.to_string(),
        description: first.description.clone(),
        modality: first.modality.clone(),
        slices: slices.len(),
        image: [first.columns, first.rows],
        files: {
            let mut files: Vec<PathBuf> = slices.iter().map(|h| h.path.clone()).collect();
            files.dedup();
            files
        },
    }
}

/// The series of the folder `path` names (itself, or a slice file's
/// folder), sorted by UID.
///
/// # Errors
/// [`Error::Io`] if the folder cannot be listed, [`Error::Format`] if it
/// holds no DICOM image slices.
pub fn list_series(path: &Path) -> Result<Vec<SeriesInfo>> {
    let folder = folder_of(path)?;
    Ok(scan(&folder, &mut Vec::new())?.iter().map(|(uid, s)| info(uid, s)).collect())
}

/// A line per series for messages: UID, description, slice count.
fn describe(series: &BTreeMap<String, Vec<SliceHeader>>) -> String {
    series
        .iter()
        .map(|(uid, s)| format!("  {uid} \"{}\" ({} slices)", s[0].description, s.len()))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Reads the DICOM series `path` names (see the [module docs](self));
/// `series` chooses one of a folder's series by SeriesInstanceUID.
///
/// # Errors
/// [`Error::Format`] naming the folder or file for the refusals in the
/// module docs, a missing or malformed tag, an unknown `series`, several
/// series and no `series`; [`Error::TooLarge`] past the memory limit.
pub fn read(path: &Path, series: Option<&str>, warnings: &mut Vec<String>) -> Result<Grid> {
    let folder = folder_of(path)?;
    if path.is_file() && !header::is_dicom_file(path) {
        return Err(Error::format(path, "not a DICOM file (no `DICM` at byte 128)"));
    }
    let mut all = scan(&folder, warnings)?;
    let uid = match series {
        Some(uid) => uid.trim().to_string(),
        None if path.is_file() => header::read(path)?.swap_remove(0).series,
        None if all.len() == 1 => all.keys().next().cloned().unwrap_or_default(),
        None => {
            return Err(Error::format(
                &folder,
                format!(
                    "{} DICOM series in this folder; choose one with `series = \"UID\"`:\n{}",
                    all.len(),
                    describe(&all)
                ),
            ))
        }
    };
    let Some(slices) = all.remove(&uid) else {
        return Err(Error::format(
            &folder,
            format!("no DICOM series {uid} in this folder; it holds:\n{}", describe(&all)),
        ));
    };
    let stack = series::stack(&folder, slices)?;
    warnings.extend(stack.warnings);
    let first = &stack.slices[0];
    let dims = [first.columns, first.rows, stack.slices.len()];
    check_volume_size(&folder, dims, Scalar::F32, 2)?;
    let per_slice = dims[0] * dims[1];
    let mut data = Gather::new(per_slice * dims[2]);
    // a multi-frame file is opened once for all its frames in a row
    let mut open: Option<(&Path, DefaultDicomObject)> = None;
    for h in &stack.slices {
        let obj = match open.take() {
            Some((p, obj)) if p == h.path => obj,
            _ => {
                check_transfer_syntax(h)?;
                header::open_full(&h.path)?
            }
        };
        let (stored, [slope, intercept]) = slice_values(h, &obj, per_slice)?;
        data.push(stored, slope, intercept, &folder)?;
        open = Some((&h.path, obj));
    }
    let mut grid = make_grid(&folder, dims, data.finish(), [1.0; 3], [0.0; 3])?;
    grid.set_physical_from_index(stack.physical_from_index).map_err(|e| Error::format(&folder, e.to_string()))?;
    Ok(grid)
}

/// The transfer syntax's name, if dsr knows it.
fn syntax_name(uid: &str) -> Option<&'static str> {
    SUPPORTED_TRANSFER_SYNTAXES.iter().chain(OTHER_TRANSFER_SYNTAXES).find(|(u, _)| *u == uid).map(|(_, n)| *n)
}

/// Refuses, naming it, a transfer syntax dsr does not decode.
fn check_transfer_syntax(h: &SliceHeader) -> Result<()> {
    let ts = h.transfer_syntax.as_str();
    if SUPPORTED_TRANSFER_SYNTAXES.iter().any(|(u, _)| *u == ts) {
        return Ok(());
    }
    let named = syntax_name(ts).map(|n| format!("{ts} ({n})")).unwrap_or_else(|| ts.to_string());
    let supported: Vec<&str> = SUPPORTED_TRANSFER_SYNTAXES.iter().map(|(_, n)| *n).collect();
    Err(Error::format(
        &h.path,
        format!("transfer syntax {named} is not supported; dsr decodes: {}", supported.join(", ")),
    ))
}

/// One slice's (or frame's) stored pixel values, row by row (x fastest),
/// in their type (u8 for 8 bits allocated, u16 or i16 by
/// PixelRepresentation for 16), with the RescaleSlope and RescaleIntercept
/// still to apply; for another size, the values rescaled as `f32` with
/// slope 1 and intercept 0.
fn slice_values(h: &SliceHeader, obj: &DefaultDicomObject, expected: usize) -> Result<(Samples, [f64; 2])> {
    let cannot = |e: &dyn std::fmt::Display| {
        let what = match h.frame {
            Some(f) => format!("frame {}", f + 1),
            None => "the pixel data".to_string(),
        };
        Error::format(&h.path, format!("cannot decode {what}: {}", crate::error::first_line(&e)))
    };
    let decoded = match h.frame {
        Some(f) => obj.decode_pixel_data_frame(f),
        None => obj.decode_pixel_data(),
    }
    .map_err(|e| cannot(&e))?;
    // the stored values, with no modality LUT
    let options = ConvertOptions::new().with_modality_lut(ModalityLutOption::None);
    let (values, rescale) = match (decoded.bits_allocated(), decoded.pixel_representation()) {
        (8, _) => (Samples::U8(decoded.to_vec_with_options(&options).map_err(|e| cannot(&e))?), h.rescale),
        (16, PixelRepresentation::Unsigned) => {
            (Samples::U16(decoded.to_vec_with_options(&options).map_err(|e| cannot(&e))?), h.rescale)
        }
        (16, PixelRepresentation::Signed) => {
            (Samples::I16(decoded.to_vec_with_options(&options).map_err(|e| cannot(&e))?), h.rescale)
        }
        _ => {
            let raw: Vec<f64> = decoded.to_vec_with_options(&options).map_err(|e| cannot(&e))?;
            let [slope, intercept] = h.rescale;
            (Samples::F32(raw.into_iter().map(|v| (v * slope + intercept) as f32).collect()), [1.0, 0.0])
        }
    };
    if values.len() != expected {
        return Err(Error::format(
            &h.path,
            format!("the pixel data holds {} samples, Columns x Rows is {expected}", values.len()),
        ));
    }
    Ok((values, rescale))
}

#[cfg(test)]
mod tests;
