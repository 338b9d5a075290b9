//! Where the NRRD header places the samples: the affine map from index
//! space to RAS+ built from `space directions` (or `spacings`), `space
//! origin` and `space`.
//!
//! This is the one place the header's geometry becomes the grid's (see the
//! [module docs](super)).

use std::path::Path;

use crate::math::{DAffine3, DMat3, DVec3};
use crate::{Error, Result};

/// The sign per world axis that turns coordinates in the NRRD `space`
/// (lower-case, as validated by the header parser) into RAS+: `LPS` negates
/// x and y, `LAS` x; `RAS` and the spaces with no anatomical meaning
/// (`scanner-xyz`, `3D-*`) are taken as they are.
pub(super) fn ras_signs(space: &str) -> [f64; 3] {
    match space.trim_end_matches("-time") {
        "left-posterior-superior" | "lps" => [-1.0, -1.0, 1.0],
        "left-anterior-superior" | "las" => [-1.0, 1.0, 1.0],
        _ => [1.0; 3],
    }
}

/// Index space to RAS+: column `a` is axis `a`'s `space directions` vector,
/// else `|spacings[a]|` along world axis `a` (NaN meaning unknown: 1), else
/// 1 along it; the translation is `space origin` (else 0); then every row is
/// multiplied by `signs` (see [`ras_signs`]). Both lists are per axis, with
/// a 4-D file's non-space axis already removed.
///
/// # Errors
/// [`Error::Format`] if an axis has zero or non-finite length, or the axes
/// do not span 3-D space.
pub(super) fn world_from_index(
    directions: Option<&[Option<[f64; 3]>]>,
    spacings: Option<&[f64]>,
    origin: Option<[f64; 3]>,
    signs: [f64; 3],
    path: &Path,
) -> Result<DAffine3> {
    let mut cols = [DVec3::ZERO; 3];
    for (axis, col) in cols.iter_mut().enumerate() {
        let from_direction = directions.and_then(|d| d[axis]);
        *col = match (from_direction, spacings.map(|s| s[axis])) {
            (Some(v), _) => DVec3::from(v),
            (None, Some(s)) if s.is_nan() => DVec3::AXES[axis],
            (None, Some(s)) => DVec3::AXES[axis] * s.abs(),
            (None, None) => DVec3::AXES[axis],
        };
        let s = col.length();
        if !(s.is_finite() && s > 0.0) {
            let name = ["x", "y", "z"][axis];
            return Err(Error::format(path, format!("spacing along {name} is {s} (must be finite and positive)")));
        }
    }
    // `+ 0.0` turns the -0.0 of a negated zero into 0.0
    let to_ras = |v: DVec3| v * DVec3::from(signs) + DVec3::ZERO;
    let matrix = DMat3::from_cols(to_ras(cols[0]), to_ras(cols[1]), to_ras(cols[2]));
    let affine = DAffine3::from_mat3_translation(matrix, to_ras(DVec3::from(origin.unwrap_or([0.0; 3]))));
    crate::volume::validate_affine(&affine).map_err(|e| Error::format(path, format!("space directions: {e}")))?;
    Ok(affine)
}
