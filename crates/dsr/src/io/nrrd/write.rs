//! The NRRD writer: attached, gzip-encoded `float` data with the grid's
//! affine (RAS+) as `space directions` and `space origin`.

use std::path::Path;

use crate::math::DVec3;
use crate::{Error, Grid, Result};

/// Writes `grid` as an attached, gzip-encoded `float` NRRD with its affine
/// (`space: right-anterior-superior`, `space directions`, `space origin`);
/// atomically.
///
/// # Errors
/// [`Error::Io`] if the file cannot be written.
pub fn write(path: &Path, grid: &Grid) -> Result<()> {
    crate::output::write_atomic(path, |w| encode(w, path, grid))
}

/// [`write`]'s bytes, into `w`; `path` names the file in errors.
pub(crate) fn encode(w: &mut dyn std::io::Write, path: &Path, grid: &Grid) -> Result<()> {
    let [nx, ny, nz] = grid.dims();
    let a = grid.physical_from_index();
    let v = |c: DVec3| format!("({:?},{:?},{:?})", c.x, c.y, c.z);
    let m = a.matrix3;
    let header = format!(
        "NRRD0004\n\
         # Complete NRRD file format specification at:\n\
         # http://teem.sourceforge.net/nrrd/format.html\n\
         # written by dsr\n\
         type: float\n\
         dimension: 3\n\
         space: right-anterior-superior\n\
         sizes: {nx} {ny} {nz}\n\
         space directions: {} {} {}\n\
         kinds: domain domain domain\n\
         endian: little\n\
         encoding: gzip\n\
         space origin: {}\n\n",
        v(m.x_axis),
        v(m.y_axis),
        v(m.z_axis),
        v(a.translation)
    );
    w.write_all(header.as_bytes()).map_err(|e| Error::io(path, e))?;
    crate::io::write_maybe_gzip(w, true, path, |w| crate::io::write_f32_le(w, &grid.data(), path))
}
