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
//! * Fields used: `type`, `dimension` (3, or 4 with one non-space axis of
//!   size 1, which is dropped: the axis whose `space directions` entry is
//!   `none`, else the one whose `kinds` entry is not `domain`/`space`, else
//!   the first), `sizes`, `kinds`, `endian`, `encoding` (`raw`, `gzip`/`gz`; other
//!   encodings are refused), `spacings`, `space`, `space dimension`,
//!   `space directions`, `space origin`, `byte skip` (`-1`: the samples are the
//!   last bytes, of the decompressed data for gzip), `line skip`, `data file` (relative to the header's
//!   folder; multi-file forms are refused). Other fields are ignored.
//! * Placement: the grid's affine map from index space to **RAS+** (dsr's
//!   world frame) has column `a` = axis `a`'s `space directions` vector
//!   (rotation, flips and shear kept), else `|spacings[a]|` along world axis
//!   `a`, else 1 along it; translation `space origin`, else 0. With `space:
//!   left-posterior-superior` (`LPS`) x and y of every direction and of the
//!   origin are negated, with `left-anterior-superior` (`LAS`) x;
//!   `right-anterior-superior` (`RAS`), `scanner-xyz`, `3D-*` and no `space`
//!   are taken as they are. A zero-length or degenerate set of directions
//!   is refused.
//! * Without a line or byte skip the data must be exactly the samples (more is
//!   refused with the count of extra bytes); with one, data after the samples
//!   is ignored (a detached header may describe part of a larger file).
//!   Missing data is an error ("expected N bytes, found M"). See `data.rs`.
//! * [`write()`] stores `float`, little endian, gzip encoding, with
//!   `space: right-anterior-superior` and the grid's whole affine in `space
//!   directions` and `space origin`, so a written file loads back in place.

mod data;
mod header;
mod space;
#[cfg(test)]
mod tests;
mod value;
mod write;

use std::io::{BufRead, BufReader, Seek};
use std::path::Path;

pub use header::{parse_header, ByteSkip, Encoding, NrrdHeader};
pub(crate) use write::encode;
pub use write::write;

use crate::io::{check_native_volume_size, make_grid, open};
use crate::{Grid, Result};

/// Reads an NRRD file (`.nrrd` or `.nhdr`).
///
/// # Errors
/// [`Error::Format`](crate::Error::Format) naming the file (and the line, for header errors);
/// [`Error::Io`](crate::Error::Io) if it or its data file cannot be read; [`Error::TooLarge`](crate::Error::TooLarge)
/// past the memory limit.
pub fn read_file(path: &Path) -> Result<Grid> {
    read(BufReader::new(open(path)?), path)
}

/// Reads an NRRD from `r` (positioned at the start of the header); `path`
/// names it in errors and locates a detached data file.
///
/// # Errors
/// As [`read_file`].
pub fn read(mut r: impl BufRead + Seek, path: &Path) -> Result<Grid> {
    let header = parse_header(&mut r, path)?;
    check_native_volume_size(path, header.dims, header.dtype.into(), 1)?;
    let data = match &header.data_file {
        Some(data_path) => {
            // errors name the header the user gave, then its data file
            let in_header = |e: crate::Error| match e {
                crate::Error::Format { msg, .. } => {
                    crate::Error::format(path, format!("data file {}: {msg}", data_path.display()))
                }
                e => e,
            };
            let mut dr = BufReader::new(open(data_path)?);
            data::read_data(&header, &mut dr, data_path).map_err(in_header)?
        }
        None => data::read_data(&header, &mut r, path)?,
    };
    let mut grid = make_grid(path, header.dims, data, [1.0; 3], [0.0; 3])?;
    grid.set_physical_from_index(header.world_from_index)?; // validated by parse_header
    Ok(grid)
}
