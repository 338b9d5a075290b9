//! Where the NRRD header places the samples: per-axis spacing from
//! `space directions` or `spacings`, and the origin from `space origin`.
//!
//! This is the one place the header's geometry becomes the grid's; the grid
//! is axis-aligned, so a rotated or flipped direction matrix keeps only its
//! column lengths (see the [module docs](super)).

use std::path::Path;

use crate::{Error, Result};

/// Spacing per axis: the length of the axis's `space directions` vector,
/// else the absolute `spacings` value (NaN meaning unknown: 1), else 1; and
/// whether a direction was off-axis or negative (the rotation was dropped).
/// Both lists are per axis, with a 4-D file's leading axis already removed.
///
/// # Errors
/// [`Error::Format`] if a spacing is zero or not finite.
pub(super) fn spacing(
    directions: Option<&[Option<[f64; 3]>]>,
    spacings: Option<&[f64]>,
    path: &Path,
) -> Result<([f64; 3], bool)> {
    let mut spacing = [1.0f64; 3];
    let mut rotation_dropped = false;
    for axis in 0..3 {
        let from_direction = directions.and_then(|d| d[axis]);
        let s = match (from_direction, spacings.map(|s| s[axis])) {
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
    Ok((spacing, rotation_dropped))
}

/// The world position of sample (0, 0, 0): `space origin`, else 0.
pub(super) fn origin(space_origin: Option<[f64; 3]>) -> [f64; 3] {
    space_origin.unwrap_or([0.0; 3])
}
