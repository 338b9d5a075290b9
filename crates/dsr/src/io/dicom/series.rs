//! A DICOM series as a volume: its slices (single-frame files, or the
//! frames of enhanced multi-frame files) grouped by SeriesInstanceUID,
//! checked for one size and orientation, sorted along the slice normal and
//! placed by one affine map in RAS+.
//!
//! Slices are ordered by the projection of ImagePositionPatient on the
//! normal `r × c` of ImageOrientationPatient (row direction `r`, column
//! direction `c`), never by file name or InstanceNumber. Index `i` runs
//! along `r` in steps of PixelSpacing\[1\] (the spacing between columns),
//! `j` along `c` in steps of PixelSpacing\[0\] (between rows), `k` from the
//! first slice's position to the last one's in equal steps; the patient
//! frame (LPS) becomes RAS+ by negating x and y.

use std::path::Path;

use super::header::SliceHeader;
use crate::math::{DAffine3, DMat3, DVec3};
use crate::{Error, Result};

/// How far (as a fraction of the slice spacing) a slice may sit from where
/// even spacing puts it, and how far directions may differ between slices.
const SPACING_TOLERANCE: f64 = 0.01;
const DIRECTION_TOLERANCE: f64 = 1e-4;

/// The slices of one series, sorted along the normal, with the map from
/// index (column, row, slice) to RAS+ millimetres.
#[derive(Debug)]
pub(super) struct Stack {
    pub slices: Vec<SliceHeader>,
    pub physical_from_index: DAffine3,
    /// Warnings for the user (a one-slice series with no slice spacing).
    pub warnings: Vec<String>,
}

/// The slice's file name, and its frame in a multi-frame file.
fn name(h: &SliceHeader) -> String {
    let file =
        h.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| h.path.display().to_string());
    match h.frame {
        Some(f) => format!("{file} frame {}", f + 1),
        None => file,
    }
}

/// Checks and sorts the slices of one series (`folder` names it in errors).
///
/// # Errors
/// [`Error::Format`] naming the files for mixed sizes, orientations or pixel
/// spacings, two slices at one position, a missing slice or uneven spacing.
pub(super) fn stack(folder: &Path, mut slices: Vec<SliceHeader>) -> Result<Stack> {
    let first = slices.first().ok_or_else(|| Error::format(folder, "no DICOM slices"))?.clone();
    for h in &slices {
        if h.samples != 1 {
            return Err(Error::format(
                &h.path,
                format!("SamplesPerPixel is {}: colour images are not volumes", h.samples),
            ));
        }
        if (h.rows, h.columns) != (first.rows, first.columns) {
            return Err(Error::format(
                folder,
                format!(
                    "slices of different sizes in series {}: {} is {}x{} but {} is {}x{} (Columns x Rows)",
                    first.series,
                    name(&first),
                    first.columns,
                    first.rows,
                    name(h),
                    h.columns,
                    h.rows
                ),
            ));
        }
        if h.orientation.iter().zip(&first.orientation).any(|(a, b)| (a - b).abs() > DIRECTION_TOLERANCE) {
            return Err(Error::format(
                folder,
                format!(
                    "mixed orientations in series {}: ImageOrientationPatient of {} is {:?} but of {} is {:?}",
                    first.series,
                    name(&first),
                    first.orientation,
                    name(h),
                    h.orientation
                ),
            ));
        }
        let [a, b] = first.pixel_spacing;
        if (h.pixel_spacing[0] - a).abs() > 1e-3 * a || (h.pixel_spacing[1] - b).abs() > 1e-3 * b {
            return Err(Error::format(
                folder,
                format!(
                    "mixed PixelSpacing in series {}: {} has {:?} but {} has {:?}",
                    first.series,
                    name(&first),
                    first.pixel_spacing,
                    name(h),
                    h.pixel_spacing
                ),
            ));
        }
    }
    let o = first.orientation;
    let row = DVec3::new(o[0], o[1], o[2]);
    let col = DVec3::new(o[3], o[4], o[5]);
    let normal = row.cross(col);
    let unit = |v: DVec3| (v.length() - 1.0).abs() < 1e-2;
    if !(unit(row) && unit(col) && row.dot(col).abs() < 1e-2) {
        return Err(Error::format(
            &first.path,
            format!("ImageOrientationPatient {o:?} is not two orthogonal unit vectors"),
        ));
    }
    let normal = normal.normalize();
    let along = |h: &SliceHeader| DVec3::from(h.position).dot(normal);
    slices.sort_by(|a, b| along(a).total_cmp(&along(b)));
    let mut warnings = Vec::new();
    let step = if slices.len() == 1 {
        match first.thickness {
            Some(t) => normal * t,
            None => {
                warnings.push(format!(
                    "{}: one slice and no SliceThickness; slice spacing taken as 1 mm",
                    first.path.display()
                ));
                normal
            }
        }
    } else {
        check_spacing(folder, &slices, along)?;
        let (p0, pn) = (DVec3::from(slices[0].position), DVec3::from(slices[slices.len() - 1].position));
        (pn - p0) / (slices.len() - 1) as f64
    };
    let [row_spacing, column_spacing] = first.pixel_spacing;
    let lps = DAffine3::from_mat3_translation(
        DMat3::from_cols(row * column_spacing, col * row_spacing, step),
        DVec3::from(slices[0].position),
    );
    let flip = DAffine3::from_scale(DVec3::new(-1.0, -1.0, 1.0));
    let ras = flip * lps;
    // `+ 0.0` turns the -0.0 of a negated zero into 0.0
    let ras = DAffine3::from_mat3_translation(
        DMat3::from_cols(
            ras.matrix3.x_axis + DVec3::ZERO,
            ras.matrix3.y_axis + DVec3::ZERO,
            ras.matrix3.z_axis + DVec3::ZERO,
        ),
        ras.translation + DVec3::ZERO,
    );
    crate::volume::validate_affine(&ras).map_err(|e| Error::format(folder, format!("slice geometry: {e}")))?;
    Ok(Stack { slices, physical_from_index: ras, warnings })
}

/// Checks that sorted slices are evenly spaced along the normal and that
/// each sits where even steps from the first to the last put it.
fn check_spacing(folder: &Path, slices: &[SliceHeader], along: impl Fn(&SliceHeader) -> f64) -> Result<()> {
    let gaps: Vec<f64> = slices.windows(2).map(|w| along(&w[1]) - along(&w[0])).collect();
    for (w, &g) in slices.windows(2).zip(&gaps) {
        if g.abs() < 1e-6 {
            return Err(Error::format(
                folder,
                format!("{} and {} are at the same position {:?}", name(&w[0]), name(&w[1]), w[0].position),
            ));
        }
    }
    let spacing = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let tolerance = SPACING_TOLERANCE * spacing;
    for (w, &g) in slices.windows(2).zip(&gaps) {
        if (g - spacing).abs() <= tolerance {
            continue;
        }
        let times = (g / spacing).round();
        if times >= 2.0 && (g - times * spacing).abs() <= tolerance {
            return Err(Error::format(
                folder,
                format!(
                    "missing slices in series {}: {} slice(s) between {} and {} ({g:.4} mm apart, the spacing is {spacing:.4} mm)",
                    w[0].series,
                    times - 1.0,
                    name(&w[0]),
                    name(&w[1])
                ),
            ));
        }
        return Err(Error::format(
            folder,
            format!(
                "uneven slice spacing in series {}: {} and {} are {g:.4} mm apart, other slices {spacing:.4} mm (more than 1% off)",
                w[0].series,
                name(&w[0]),
                name(&w[1])
            ),
        ));
    }
    // in-plane drift: every slice where even steps from the first to the last put it
    let (p0, pn) = (DVec3::from(slices[0].position), DVec3::from(slices[slices.len() - 1].position));
    let step = (pn - p0) / (slices.len() - 1) as f64;
    for (k, h) in slices.iter().enumerate() {
        let off = (DVec3::from(h.position) - (p0 + step * k as f64)).length();
        if off > tolerance {
            return Err(Error::format(
                folder,
                format!(
                    "slices of series {} are not on one line: {} is {off:.4} mm from where even steps put it",
                    h.series,
                    name(h)
                ),
            ));
        }
    }
    Ok(())
}
