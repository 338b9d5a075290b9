//! The `.vti` writer: one `Float32` point-data array named `values`,
//! appended raw, zlib-compressed in 64 KiB blocks (`vtkZLibDataCompressor`,
//! `header_type="UInt64"`, little endian), with `Origin`, `Spacing` (the
//! lengths of the affine's columns) and `Direction` (the columns over
//! their lengths, written row-major), so any affine, shear included, is
//! kept. Numbers are written in Rust's shortest round-trip form.

use std::io::Write;
use std::path::Path;

use crate::{Error, Grid, Result};

/// Uncompressed bytes per zlib block.
const BLOCK: usize = 1 << 16;

/// Writes `grid` as a `.vti` (see the [module docs](self)).
///
/// # Errors
/// [`Error::Io`] if it cannot be written.
pub(crate) fn encode(w: &mut dyn Write, path: &Path, grid: &Grid, _gzip: bool) -> Result<()> {
    let io = |e| Error::io(path, e);
    let mut raw = Vec::with_capacity(grid.samples().len() * 4);
    for v in grid.data().iter() {
        raw.extend_from_slice(&v.to_le_bytes());
    }
    let mut blocks = Vec::new();
    for chunk in raw.chunks(BLOCK) {
        let mut enc = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        enc.write_all(chunk).map_err(io)?;
        blocks.push(enc.finish().map_err(io)?);
    }
    let last = raw.len() % BLOCK;
    let mut header: Vec<u64> = vec![blocks.len() as u64, BLOCK as u64, last as u64];
    header.extend(blocks.iter().map(|b| b.len() as u64));

    let m = grid.physical_from_index().matrix3;
    let cols = [m.x_axis, m.y_axis, m.z_axis];
    let spacing = cols.map(|c| c.length());
    let dir: Vec<String> =
        (0..3).flat_map(|r| (0..3).map(move |c| (r, c))).map(|(r, c)| (cols[c][r] / spacing[c]).to_string()).collect();
    let o = grid.origin();
    let [nx, ny, nz] = grid.dims();
    let extent = format!("0 {} 0 {} 0 {}", nx - 1, ny - 1, nz - 1);
    let (lo, hi) = grid.finite_range().unwrap_or((0.0, 0.0));
    let xml = format!(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" \
         compressor=\"vtkZLibDataCompressor\">\n\
         \x20 <ImageData WholeExtent=\"{extent}\" Origin=\"{} {} {}\" Spacing=\"{} {} {}\" Direction=\"{}\">\n\
         \x20   <Piece Extent=\"{extent}\">\n\
         \x20     <PointData Scalars=\"values\">\n\
         \x20       <DataArray type=\"Float32\" Name=\"values\" format=\"appended\" RangeMin=\"{lo}\" \
         RangeMax=\"{hi}\" offset=\"0\"/>\n\
         \x20     </PointData>\n\
         \x20   </Piece>\n\
         \x20 </ImageData>\n\
         \x20 <AppendedData encoding=\"raw\">\n   _",
        o.x,
        o.y,
        o.z,
        spacing[0],
        spacing[1],
        spacing[2],
        dir.join(" ")
    );
    w.write_all(xml.as_bytes()).map_err(io)?;
    for h in header {
        w.write_all(&h.to_le_bytes()).map_err(io)?;
    }
    for b in &blocks {
        w.write_all(b).map_err(io)?;
    }
    w.write_all(b"\n  </AppendedData>\n</VTKFile>\n").map_err(io)
}
