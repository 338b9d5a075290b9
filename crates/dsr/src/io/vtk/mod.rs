//! VTK image data: XML `.vti` (read and written) and legacy `.vtk`
//! `STRUCTURED_POINTS` (read).
//!
//! # Conventions
//! * One scalar array of point data is read: the first, or the one named
//!   by `array` ([`LoadOptions::array`](super::LoadOptions)); a missing
//!   name is refused with the list of the file's arrays. Arrays with more
//!   than one component, cell data only, and bit arrays are refused.
//! * Placement, as VTK defines it: the sample at structured index
//!   (i, j, k) of the extent is at `Origin + Direction · diag(Spacing) ·
//!   (i, j, k)`; `Direction` is 9 numbers, row-major (as VTK writes it;
//!   identity when absent). An extent that does not start at 0 moves the
//!   first sample accordingly. Legacy files have no direction.
//! * Sample types: `Int8` .. `UInt64`, `Float32`, `Float64` (legacy:
//!   `char`, `unsigned_char`, `short`, `unsigned_short`, `int`,
//!   `unsigned_int`, `vtktypeint64`, `vtktypeuint64`, `float`, `double`;
//!   `long`, whose size depends on the writer's platform, is refused).
//! * Files are read whole into memory (after the memory check: the file's
//!   bytes and the grid must fit together).
//!
//! See [`xml`] and [`legacy`] for what each form accepts.

pub mod legacy;
mod write;
pub mod xml;

pub(super) use write::encode;

use std::path::Path;

use super::Scalar;
use crate::{limits, Error, Result};

/// Reads a whole file after checking that it and a grid of `grid_bytes`
/// fit in memory.
fn read_whole(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    let mut f = super::open(path)?;
    let len = f.metadata().map_err(|e| Error::io(path, e))?.len();
    limits::check_allocation(len as u128, &format!("{}: a {len}-byte VTK file", path.display()))?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).map_err(|e| Error::io(path, e))?;
    Ok(bytes)
}

/// The XML type names and their scalars.
const XML_TYPES: [(&str, Scalar); 10] = [
    ("Int8", Scalar::I8),
    ("UInt8", Scalar::U8),
    ("Int16", Scalar::I16),
    ("UInt16", Scalar::U16),
    ("Int32", Scalar::I32),
    ("UInt32", Scalar::U32),
    ("Int64", Scalar::I64),
    ("UInt64", Scalar::U64),
    ("Float32", Scalar::F32),
    ("Float64", Scalar::F64),
];

/// Parses `n` whitespace-separated numbers of a field.
fn numbers<const N: usize>(text: &str, path: &Path, field: &str) -> Result<[f64; N]> {
    let v: Vec<f64> = text
        .split_whitespace()
        .map(str::parse)
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| Error::format(path, format!("{field} = {text:?} is not {N} numbers")))?;
    let arr: [f64; N] =
        v.try_into().map_err(|_| Error::format(path, format!("{field} = {text:?} is not {N} numbers")))?;
    if arr.iter().any(|x| !x.is_finite()) {
        return Err(Error::format(path, format!("{field} = {text:?} is not finite")));
    }
    Ok(arr)
}

/// Samples as text: exactly `count` numbers.
fn ascii_samples(text: &str, count: usize, path: &Path, what: &str) -> Result<Vec<f32>> {
    let mut out = Vec::new();
    out.try_reserve_exact(count).map_err(|_| Error::format(path, format!("cannot allocate {count} samples")))?;
    for token in text.split_whitespace() {
        if out.len() == count {
            return Err(Error::format(path, format!("{what} has more than the {count} samples expected")));
        }
        let v: f64 = token.parse().map_err(|_| Error::format(path, format!("{what}: {token:?} is not a number")))?;
        out.push(v as f32);
    }
    if out.len() < count {
        return Err(Error::format(path, format!("{what} has {} samples, expected {count}", out.len())));
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
