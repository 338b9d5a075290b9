//! The NRRD writer: attached, gzip-encoded `float` data with the grid's
//! spacing and origin.

use std::path::Path;

use crate::{Error, Grid, Result};

/// Writes `grid` as an attached, gzip-encoded `float` NRRD with its spacing
/// and origin; atomically.
///
/// # Errors
/// [`Error::Io`] if the file cannot be written.
pub fn write(path: &Path, grid: &Grid) -> Result<()> {
    let [nx, ny, nz] = grid.dims();
    let s = grid.spacing();
    let o = grid.origin();
    let header = format!(
        "NRRD0004\n\
         # Complete NRRD file format specification at:\n\
         # http://teem.sourceforge.net/nrrd/format.html\n\
         # written by dsr\n\
         type: float\n\
         dimension: 3\n\
         space dimension: 3\n\
         sizes: {nx} {ny} {nz}\n\
         space directions: ({:?},0,0) (0,{:?},0) (0,0,{:?})\n\
         kinds: domain domain domain\n\
         endian: little\n\
         encoding: gzip\n\
         space origin: ({:?},{:?},{:?})\n\n",
        s.x, s.y, s.z, o.x, o.y, o.z
    );
    crate::output::write_atomic(path, |w| {
        w.write_all(header.as_bytes()).map_err(|e| Error::io(path, e))?;
        let mut enc = flate2::write::GzEncoder::new(w, flate2::Compression::default());
        crate::io::write_f32_le(&mut enc, grid.data(), path)?;
        enc.finish().map_err(|e| Error::io(path, e))?;
        Ok(())
    })
}
