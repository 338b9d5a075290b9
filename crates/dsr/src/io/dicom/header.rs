//! One DICOM file's header: the tags that place its slice (or, in an
//! enhanced multi-frame file, each frame) and say how to read its pixels,
//! read up to (not including) the pixel data.
//!
//! A frame's tags come from its item of PerFrameFunctionalGroupsSequence,
//! then SharedFunctionalGroupsSequence (the PlanePosition, PlaneOrientation,
//! PixelMeasures and PixelValueTransformation macros), then the top level.
//!
//! Positions and directions are in DICOM's patient frame (LPS, millimetres)
//! as the file stores them; [`super::series`] turns them into RAS+.

use std::io::Read;
use std::path::{Path, PathBuf};

use dicom_dictionary_std::tags;
use dicom_object::mem::InMemElement;
use dicom_object::{DefaultDicomObject, InMemDicomObject, OpenFileOptions, Tag};

use crate::{Error, Result};

/// What dsr reads from one slice file before its pixels.
#[derive(Clone, Debug)]
pub(super) struct SliceHeader {
    pub path: PathBuf,
    /// The frame (from 0) of an enhanced multi-frame file; `None` for a
    /// single-frame slice.
    pub frame: Option<u32>,
    /// SeriesInstanceUID.
    pub series: String,
    pub description: String,
    pub modality: String,
    pub rows: usize,
    pub columns: usize,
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

/// Reads the header of one file: one [`SliceHeader`] for a single-frame
/// slice, one per frame for an enhanced multi-frame file.
///
/// # Errors
/// [`Error::Format`] naming the file (and frame) and the tag for a file
/// that is not DICOM, or lacks (or has a malformed) tag that places a slice.
pub(super) fn read(path: &Path) -> Result<Vec<SliceHeader>> {
    let obj = OpenFileOptions::new()
        .read_until(tags::PIXEL_DATA)
        .open_file(path)
        .map_err(|e| Error::format(path, format!("not a readable DICOM file: {}", crate::error::first_line(&e))))?;
    from_object(path, &obj)
}

/// The first item of the sequence `tag` of `obj`, if any.
fn first_item(obj: &InMemDicomObject, tag: Tag) -> Option<&InMemDicomObject> {
    obj.element_opt(tag).ok().flatten().and_then(|e| e.items()).and_then(|items| items.first())
}

/// Where a frame's tags are looked up: each functional group macro of the
/// frame's own item of PerFrameFunctionalGroupsSequence, then of
/// SharedFunctionalGroupsSequence, then the top level (a single-frame file
/// has only the top level).
struct Lookup<'a> {
    path: &'a Path,
    top: &'a InMemDicomObject,
    groups: Vec<&'a InMemDicomObject>,
    /// The frame (from 0), for messages.
    frame: Option<u32>,
}

impl<'a> Lookup<'a> {
    /// The element `tag`, from the macro sequence `group` of the functional
    /// groups, else from the top level.
    fn element(&self, group: Option<Tag>, tag: Tag) -> Option<&'a InMemElement> {
        group
            .into_iter()
            .flat_map(|g| self.groups.iter().filter_map(move |item| first_item(item, g)))
            .chain(std::iter::once(self.top))
            .find_map(|item| item.element_opt(tag).ok().flatten())
    }

    fn error(&self, message: String) -> Error {
        match self.frame {
            Some(f) => Error::format(self.path, format!("frame {}: {message}", f + 1)),
            None => Error::format(self.path, message),
        }
    }

    fn text(&self, group: Option<Tag>, tag: Tag) -> Option<String> {
        self.element(group, tag).and_then(|e| e.to_str().ok()).map(|s| s.trim().trim_end_matches('\0').to_string())
    }

    fn floats(&self, group: Option<Tag>, tag: Tag, name: &str, n: usize) -> Result<Vec<f64>> {
        let e = self.element(group, tag).ok_or_else(|| self.error(format!("{name} is missing")))?;
        let v = e.to_multi_float64().map_err(|_| self.error(format!("{name} is not a list of numbers")))?;
        if v.len() != n || v.iter().any(|x| !x.is_finite()) {
            return Err(self.error(format!("{name} must be {n} finite numbers, not {v:?}")));
        }
        Ok(v)
    }

    fn int(&self, tag: Tag, name: &str) -> Result<Option<usize>> {
        match self.element(None, tag) {
            None => Ok(None),
            Some(e) => e
                .to_int::<i64>()
                .ok()
                .and_then(|v| usize::try_from(v).ok())
                .map(Some)
                .ok_or_else(|| self.error(format!("{name} is not a non-negative integer"))),
        }
    }

    fn number(&self, group: Option<Tag>, tag: Tag, name: &str, default: f64) -> Result<f64> {
        match self.text(group, tag).filter(|t| !t.is_empty()) {
            None => Ok(default),
            Some(t) => t
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| self.error(format!("{name} is `{t}`, not a finite number"))),
        }
    }

    fn positive(&self, group: Option<Tag>, tag: Tag) -> Option<f64> {
        self.text(group, tag).and_then(|t| t.parse::<f64>().ok()).filter(|v| v.is_finite() && *v > 0.0)
    }
}

/// The header fields of an opened object: one per frame.
pub(super) fn from_object(path: &Path, obj: &DefaultDicomObject) -> Result<Vec<SliceHeader>> {
    let top: &InMemDicomObject = obj;
    let whole = Lookup { path, top, groups: Vec::new(), frame: None };
    let series = whole.text(None, tags::SERIES_INSTANCE_UID).filter(|s| !s.is_empty());
    let series = series.ok_or_else(|| Error::format(path, "SeriesInstanceUID is missing"))?;
    let rows = whole.int(tags::ROWS, "Rows")?.ok_or_else(|| Error::format(path, "Rows is missing"))?;
    let columns = whole.int(tags::COLUMNS, "Columns")?.ok_or_else(|| Error::format(path, "Columns is missing"))?;
    if rows == 0 || columns == 0 {
        return Err(Error::format(path, format!("the image is {columns}x{rows} (Columns x Rows): empty")));
    }
    let frames = whole.int(tags::NUMBER_OF_FRAMES, "NumberOfFrames")?.unwrap_or(1).max(1);
    let per_frame: Option<&[InMemDicomObject]> =
        obj.element_opt(tags::PER_FRAME_FUNCTIONAL_GROUPS_SEQUENCE).ok().flatten().and_then(|e| e.items());
    let shared = first_item(top, tags::SHARED_FUNCTIONAL_GROUPS_SEQUENCE);
    let lookups: Vec<Lookup> = match per_frame {
        None if frames > 1 => {
            return Err(Error::format(
                path,
                format!(
                    "{frames} frames but no PerFrameFunctionalGroupsSequence: only enhanced multi-frame DICOM \
                     (one position per frame) is read, not legacy multi-frame files"
                ),
            ))
        }
        None => vec![Lookup { path, top, groups: shared.into_iter().collect(), frame: None }],
        Some(items) if items.len() != frames => {
            return Err(Error::format(
                path,
                format!("NumberOfFrames is {frames} but PerFrameFunctionalGroupsSequence has {} items", items.len()),
            ))
        }
        Some(items) => (0..frames)
            .map(|f| Lookup {
                path,
                top,
                groups: std::iter::once(&items[f]).chain(shared).collect(),
                frame: Some(f as u32),
            })
            .collect(),
    };
    let description = whole.text(None, tags::SERIES_DESCRIPTION).unwrap_or_default();
    let modality = whole.text(None, tags::MODALITY).unwrap_or_default();
    let samples = whole.int(tags::SAMPLES_PER_PIXEL, "SamplesPerPixel")?.unwrap_or(1);
    let transfer_syntax = obj.meta().transfer_syntax().to_string();
    lookups
        .iter()
        .map(|at| {
            let orientation = Some(tags::PLANE_ORIENTATION_SEQUENCE);
            let position = Some(tags::PLANE_POSITION_SEQUENCE);
            let measures = Some(tags::PIXEL_MEASURES_SEQUENCE);
            let values = Some(tags::PIXEL_VALUE_TRANSFORMATION_SEQUENCE);
            let o = at.floats(orientation, tags::IMAGE_ORIENTATION_PATIENT, "ImageOrientationPatient", 6)?;
            let p = at.floats(position, tags::IMAGE_POSITION_PATIENT, "ImagePositionPatient", 3)?;
            let s = at.floats(measures, tags::PIXEL_SPACING, "PixelSpacing", 2)?;
            if s.iter().any(|&v| v <= 0.0) {
                return Err(at.error(format!("PixelSpacing must be positive, not {s:?}")));
            }
            Ok(SliceHeader {
                path: path.to_path_buf(),
                frame: at.frame,
                series: series.clone(),
                description: description.clone(),
                modality: modality.clone(),
                rows,
                columns,
                orientation: [o[0], o[1], o[2], o[3], o[4], o[5]],
                position: [p[0], p[1], p[2]],
                pixel_spacing: [s[0], s[1]],
                thickness: at
                    .positive(measures, tags::SPACING_BETWEEN_SLICES)
                    .or_else(|| at.positive(measures, tags::SLICE_THICKNESS)),
                transfer_syntax: transfer_syntax.clone(),
                rescale: [
                    at.number(values, tags::RESCALE_SLOPE, "RescaleSlope", 1.0)?,
                    at.number(values, tags::RESCALE_INTERCEPT, "RescaleIntercept", 0.0)?,
                ],
                samples,
            })
        })
        .collect()
}
