//! One DICOM file's header: the tags that place its slice and say how to
//! read its pixels, read up to (not including) the pixel data.
//!
//! Positions and directions are in DICOM's patient frame (LPS, millimetres)
//! as the file stores them; [`super::series`] turns them into RAS+.

use std::io::Read;
use std::path::{Path, PathBuf};

use dicom_dictionary_std::tags;
use dicom_object::{DefaultDicomObject, OpenFileOptions, Tag};

use crate::{Error, Result};

/// What dsr reads from one slice file before its pixels.
#[derive(Clone, Debug)]
pub(super) struct SliceHeader {
    pub path: PathBuf,
    /// SeriesInstanceUID.
    pub series: String,
    pub description: String,
    pub modality: String,
    pub rows: usize,
    pub columns: usize,
    /// NumberOfFrames (1 when absent).
    pub frames: usize,
    /// ImageOrientationPatient: row direction (along a row, i.e. as the
    /// column index grows), then column direction.
    pub orientation: [f64; 6],
    /// ImagePositionPatient: the centre of the first pixel.
    pub position: [f64; 3],
    /// PixelSpacing: [between rows (along the column direction), between
    /// columns (along the row direction)].
    pub pixel_spacing: [f64; 2],
    /// SliceThickness or SpacingBetweenSlices, for a one-slice series.
    pub thickness: Option<f64>,
    pub transfer_syntax: String,
    /// RescaleSlope and RescaleIntercept (1 and 0 when absent).
    pub rescale: [f64; 2],
    /// SamplesPerPixel (1 when absent).
    pub samples: usize,
}

/// Whether `path` is a DICOM Part 10 file: `DICM` at byte 128.
pub(super) fn is_dicom_file(path: &Path) -> bool {
    // only regular files are opened: a FIFO or a device would block or
    // stream forever here, before the loader that refuses it could say so
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return false;
    }
    let mut head = [0u8; 132];
    match std::fs::File::open(path) {
        Ok(mut f) => f.read_exact(&mut head).is_ok() && &head[128..] == b"DICM",
        Err(_) => false,
    }
}

/// Opens a whole file (with its pixel data).
pub(super) fn open_full(path: &Path) -> Result<DefaultDicomObject> {
    OpenFileOptions::new()
        .open_file(path)
        .map_err(|e| Error::format(path, format!("not a readable DICOM file: {}", crate::error::first_line(&e))))
}

/// Reads the header of one slice file.
///
/// # Errors
/// [`Error::Format`] naming the file and the tag for a file that is not
/// DICOM, or lacks (or has a malformed) tag that places the slice.
pub(super) fn read(path: &Path) -> Result<SliceHeader> {
    let obj = OpenFileOptions::new()
        .read_until(tags::PIXEL_DATA)
        .open_file(path)
        .map_err(|e| Error::format(path, format!("not a readable DICOM file: {}", crate::error::first_line(&e))))?;
    from_object(path, &obj)
}

/// The header fields of an opened object.
pub(super) fn from_object(path: &Path, obj: &DefaultDicomObject) -> Result<SliceHeader> {
    let text = |tag: Tag| -> Option<String> {
        obj.element_opt(tag)
            .ok()
            .flatten()
            .and_then(|e| e.to_str().ok())
            .map(|s| s.trim().trim_end_matches('\0').to_string())
    };
    let floats = |tag: Tag, name: &str, n: usize| -> Result<Vec<f64>> {
        let e = obj.element_opt(tag).ok().flatten().ok_or_else(|| Error::format(path, format!("{name} is missing")))?;
        let v = e.to_multi_float64().map_err(|_| Error::format(path, format!("{name} is not a list of numbers")))?;
        if v.len() != n || v.iter().any(|x| !x.is_finite()) {
            return Err(Error::format(path, format!("{name} must be {n} finite numbers, not {v:?}")));
        }
        Ok(v)
    };
    let int = |tag: Tag, name: &str| -> Result<Option<usize>> {
        match obj.element_opt(tag).ok().flatten() {
            None => Ok(None),
            Some(e) => e
                .to_int::<i64>()
                .ok()
                .and_then(|v| usize::try_from(v).ok())
                .map(Some)
                .ok_or_else(|| Error::format(path, format!("{name} is not a non-negative integer"))),
        }
    };
    let rescale = |tag: Tag, name: &str, default: f64| -> Result<f64> {
        match text(tag).filter(|t| !t.is_empty()) {
            None => Ok(default),
            Some(t) => t
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Error::format(path, format!("{name} is `{t}`, not a finite number"))),
        }
    };
    let series = text(tags::SERIES_INSTANCE_UID).filter(|s| !s.is_empty());
    let series = series.ok_or_else(|| Error::format(path, "SeriesInstanceUID is missing"))?;
    let rows = int(tags::ROWS, "Rows")?.ok_or_else(|| Error::format(path, "Rows is missing"))?;
    let columns = int(tags::COLUMNS, "Columns")?.ok_or_else(|| Error::format(path, "Columns is missing"))?;
    if rows == 0 || columns == 0 {
        return Err(Error::format(path, format!("the image is {columns}x{rows} (Columns x Rows): empty")));
    }
    let frames = int(tags::NUMBER_OF_FRAMES, "NumberOfFrames")?.unwrap_or(1).max(1);
    let o = floats(tags::IMAGE_ORIENTATION_PATIENT, "ImageOrientationPatient", 6)?;
    let p = floats(tags::IMAGE_POSITION_PATIENT, "ImagePositionPatient", 3)?;
    let s = floats(tags::PIXEL_SPACING, "PixelSpacing", 2)?;
    if s.iter().any(|&v| v <= 0.0) {
        return Err(Error::format(path, format!("PixelSpacing must be positive, not {s:?}")));
    }
    let number = |tag: Tag| text(tag).and_then(|t| t.parse::<f64>().ok()).filter(|v| v.is_finite() && *v > 0.0);
    Ok(SliceHeader {
        path: path.to_path_buf(),
        series,
        description: text(tags::SERIES_DESCRIPTION).unwrap_or_default(),
        modality: text(tags::MODALITY).unwrap_or_default(),
        rows,
        columns,
        frames,
        orientation: [o[0], o[1], o[2], o[3], o[4], o[5]],
        position: [p[0], p[1], p[2]],
        pixel_spacing: [s[0], s[1]],
        thickness: number(tags::SPACING_BETWEEN_SLICES).or_else(|| number(tags::SLICE_THICKNESS)),
        transfer_syntax: obj.meta().transfer_syntax().to_string(),
        rescale: [
            rescale(tags::RESCALE_SLOPE, "RescaleSlope", 1.0)?,
            rescale(tags::RESCALE_INTERCEPT, "RescaleIntercept", 0.0)?,
        ],
        samples: int(tags::SAMPLES_PER_PIXEL, "SamplesPerPixel")?.unwrap_or(1),
    })
}
