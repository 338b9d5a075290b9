//! MRC / CCP4 density maps (`.mrc`, `.map`, `.ccp4`, `.rec`), as the
//! MRC2014 standard describes them (Cheng et al. 2015, *J. Struct. Biol.*
//! 192, and <https://www.ccpem.ac.uk/mrc_format/mrc2014.php>).
//!
//! The 1024-byte header is read and validated first (map ID, byte order,
//! mode, sizes against the file's length and the memory limit); then the
//! samples after the extended header are read into the grid's stored type:
//! `i16` for modes 0 (signed bytes, widened: a grid has no `i8` storage)
//! and 1, `u8` for IMOD's unsigned mode 0, `u16` for mode 6, `f32` for
//! modes 2 and 12 (half floats, converted).
//!
//! # Conventions
//! * Byte order from the machine stamp (`machst`, byte 212): `0x44 0x44` or
//!   `0x44 0x41` little endian, `0x11 0x11` big endian. A file with any other
//!   stamp (old writers left it zero) is read in the one order in which its
//!   `mode` is a known mode and `nx, ny, nz` are positive, with a warning;
//!   if neither or both orders fit it is refused.
//! * The map ID (`map`, byte 208) must be `"MAP "` (`"MAP\0"` is accepted).
//! * Modes: 0 (8-bit integers), 1 (`i16`), 2 (`f32`), 6 (`u16`), 12
//!   (`f16`, IEEE half). Mode 0 is **signed** (`i8`), as MRC2014 says,
//!   unless the file carries IMOD's stamp (`imodStamp` = 1146047817 at byte
//!   152) with bit 0 of `imodFlags` (byte 156) clear: IMOD writes unsigned
//!   bytes that way, and so do the older files it reads. Other modes
//!   (complex 3 and 4, packed 4-bit 101, ...) are refused.
//! * Axes: columns, rows and sections (`nx, ny, nz` in the file's order) run
//!   along the crystallographic axes `mapc, mapr, maps` (1 = X, 2 = Y, 3 =
//!   Z; a permutation of 1, 2, 3). The samples are permuted so that the
//!   grid's i, j, k run along X, Y, Z; the grid's x, y, z are MRC's X, Y, Z
//!   (MRC has no anatomical frame; dsr's world is taken to be it).
//! * Voxel size along X, Y, Z: `cella` (Å) divided by `mx, my, mz`. An axis
//!   with a zero cell length or sampling gets 1, with a warning. Cell angles
//!   (`cellb`) of 90° (or 0, which some writers leave) give an axis-aligned
//!   grid; other angles give the standard crystallographic frame (a along
//!   X, b in the XY plane), a sheared affine.
//! * Placement (ChimeraX's rule): the first sample is at `origin` (Å, in X,
//!   Y, Z) when any of its three numbers is non-zero; else at
//!   `(nxstart, nystart, nzstart)` (in column, row, section order, permuted
//!   like the axes) times the voxel axes. The two are not added.
//! * The extended header (`nsymbt` bytes after the 1024) is skipped. The
//!   file must hold at least `1024 + nsymbt + samples`; bytes after the
//!   samples are ignored with a warning.
//! * The writer (`.mrc` and the other extensions) writes mode 2, little
//!   endian, MRC2014 (`nversion` 20140), `mapc/mapr/maps` 1, 2, 3,
//!   `mx = nx` and so on, `cella` = dims × spacing, `origin` = the grid's
//!   origin and `nxstart`.. 0. MRC cannot hold a rotation or a flip: a grid
//!   whose affine is not a positive diagonal is refused. The header's
//!   numbers are `f32`.

use std::io::{BufReader, Read};
use std::path::Path;

use super::{check_size, make_grid, read_native, read_samples, skip_bytes, Endian, Scalar};
use crate::math::{DAffine3, DMat3, DVec3};
use crate::volume::Samples;
use crate::{Error, Grid, Result};

/// Size of the main header in bytes.
const HEADER_BYTES: usize = 1024;
/// IMOD's `imodStamp`.
const IMOD_STAMP: i32 = 1_146_047_817;
/// The modes read, with their names for messages.
const MODES: [(i32, &str); 5] = [(0, "int8"), (1, "int16"), (2, "float32"), (6, "uint16"), (12, "float16")];

/// What the reader needs from a validated header.
#[derive(Clone, Debug, PartialEq)]
pub struct MrcInfo {
    /// Samples along X, Y, Z (the grid's dims).
    pub dims: [usize; 3],
    /// Samples per column, row and section, as stored.
    pub file_dims: [usize; 3],
    /// The grid axis (0 = X) each file axis (column, row, section) runs along.
    pub axes: [usize; 3],
    /// The mode number.
    pub mode: i32,
    /// Byte order of the header and samples.
    pub endian: Endian,
    /// Bytes of extended header after the main one.
    pub nsymbt: u64,
    /// Index space (i, j, k along X, Y, Z) to Å.
    pub world_from_index: DAffine3,
    scalar: Scalar,
}

/// The header's words, in its byte order.
struct Words<'a> {
    bytes: &'a [u8; HEADER_BYTES],
    endian: Endian,
}

impl Words<'_> {
    fn i32(&self, offset: usize) -> i32 {
        let b = [0, 1, 2, 3].map(|n| self.bytes[offset + n]);
        match self.endian {
            Endian::Little => i32::from_le_bytes(b),
            Endian::Big => i32::from_be_bytes(b),
        }
    }

    fn f32(&self, offset: usize) -> f64 {
        f32::from_bits(self.i32(offset) as u32) as f64
    }

    fn f32x3(&self, offset: usize) -> [f64; 3] {
        [0, 4, 8].map(|d| self.f32(offset + d))
    }
}

/// Reads an MRC / CCP4 file, or its gzip-compressed form (`.mrc.gz`,
/// `.map.gz`, recognised by its magic bytes); warnings (a guessed byte
/// order, a missing voxel size, trailing bytes) are appended to `warnings`.
///
/// # Errors
/// [`Error::Format`] naming the file and the header field for a bad map ID,
/// byte order, mode, size or axis order, or a file too short for its
/// samples; [`Error::Io`] if it cannot be read; [`Error::TooLarge`] past
/// the memory limit.
pub fn read_file(path: &Path, warnings: &mut Vec<String>) -> Result<Grid> {
    let gzip = super::is_gzip(path)?;
    let file = super::open(path)?;
    let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    if gzip {
        read(
            &mut BufReader::new(flate2::read::MultiGzDecoder::new(BufReader::new(file))),
            Size::Gzip(len),
            path,
            warnings,
        )
    } else {
        read(&mut BufReader::new(file), Size::Plain(len), path, warnings)
    }
}

/// What is known of the size of the data behind a reader.
#[derive(Clone, Copy)]
enum Size {
    /// An uncompressed file of this many bytes.
    Plain(u64),
    /// A gzip file of this many (compressed) bytes.
    Gzip(u64),
}

fn read(r: &mut impl Read, size: Size, path: &Path, warnings: &mut Vec<String>) -> Result<Grid> {
    let mut header = [0u8; HEADER_BYTES];
    let got = super::stream::read_full(r, &mut header, path)?;
    if got < HEADER_BYTES {
        return Err(Error::format(path, format!("file ends after {got} bytes, inside the 1024-byte MRC header")));
    }
    let info = parse_header(&header, path, warnings)?;
    let copies = if info.axes == [0, 1, 2] { 1 } else { 2 };
    let bytes = check_size(path, info.dims, info.scalar, stored_bytes(&info), copies)?;
    let needed = HEADER_BYTES as u64 + info.nsymbt + bytes;
    match size {
        Size::Plain(len) if len < needed => {
            return Err(Error::format(
                path,
                format!(
                    "file is {len} bytes, but nx, ny, nz = {:?}, mode {} and nsymbt {} need {needed}",
                    info.file_dims, info.mode, info.nsymbt
                ),
            ))
        }
        Size::Plain(len) if len > needed => {
            warnings.push(format!("{}: {} bytes after the samples are ignored", path.display(), len - needed));
        }
        Size::Plain(_) => {}
        Size::Gzip(len) => super::check_gzip_holds(path, len, needed.into(), "the MRC header and samples")?,
    }
    skip_bytes(r, info.nsymbt, path, "extended header (nsymbt)")?;
    let count = info.file_dims.iter().product();
    let data = match info.scalar {
        _ if info.mode == 12 => {
            let mut data = read_samples(r, count, info.scalar, info.endian, path)?;
            for v in &mut data {
                *v = half::f16::from_bits(*v as u16).to_f32();
            }
            Samples::F32(data)
        }
        // every other mode in its stored type (read_native widens mode 0's
        // signed bytes to i16)
        scalar => read_native(r, count, scalar, info.endian, path)?,
    };
    let data = permute(data, info.file_dims, info.axes);
    let mut grid = make_grid(path, info.dims, data, [1.0; 3], [0.0; 3])?;
    grid.set_physical_from_index(info.world_from_index).map_err(|e| Error::format(path, e.to_string()))?;
    Ok(grid)
}

/// Checks the main header and extracts what the reader needs.
///
/// # Errors
/// [`Error::Format`] naming the file and the offending field.
pub fn parse_header(bytes: &[u8; HEADER_BYTES], path: &Path, warnings: &mut Vec<String>) -> Result<MrcInfo> {
    let bad = |msg: String| Error::format(path, msg);
    let map = &bytes[208..212];
    if map != b"MAP " && map != b"MAP\0" {
        return Err(bad(format!(
            "map ID (bytes 208..212) is {:?}, not \"MAP \": not an MRC2014 / CCP4 file",
            ascii(map)
        )));
    }
    let endian = byte_order(bytes, path, warnings)?;
    let w = Words { bytes, endian };
    let mode = w.i32(12);
    let mut scalar = match mode {
        0 => Scalar::I8,
        1 => Scalar::I16,
        2 => Scalar::F32,
        6 => Scalar::U16,
        12 => Scalar::U16, // half floats, converted after reading
        _ => {
            let known: Vec<String> = MODES.iter().map(|(m, n)| format!("{m} ({n})")).collect();
            return Err(bad(format!("mode {mode} is not supported (supported: {})", known.join(", "))));
        }
    };
    if mode == 0 && w.i32(152) == IMOD_STAMP && w.i32(156) & 1 == 0 {
        scalar = Scalar::U8;
    }
    let mut file_dims = [0usize; 3];
    for (a, name) in ["nx", "ny", "nz"].into_iter().enumerate() {
        let n = w.i32(4 * a);
        if n <= 0 {
            return Err(bad(format!("{name} = {n} is not a positive size")));
        }
        file_dims[a] = n as usize;
    }
    let map_axes = [w.i32(64), w.i32(68), w.i32(72)];
    let mut sorted = map_axes;
    sorted.sort_unstable();
    if sorted != [1, 2, 3] {
        return Err(bad(format!(
            "mapc, mapr, maps = {}, {}, {} is not an order of the axes 1, 2, 3",
            map_axes[0], map_axes[1], map_axes[2]
        )));
    }
    let axes = map_axes.map(|m| m as usize - 1);
    let mut dims = [0usize; 3];
    for f in 0..3 {
        dims[axes[f]] = file_dims[f];
    }
    let nsymbt = w.i32(92);
    if nsymbt < 0 {
        return Err(bad(format!("nsymbt = {nsymbt} is not a byte count")));
    }
    let world_from_index = placement(&w, axes, path, warnings)?;
    Ok(MrcInfo { dims, file_dims, axes, mode, endian, nsymbt: nsymbt as u64, world_from_index, scalar })
}

/// The byte order the machine stamp names, or the one in which the header
/// makes sense (see the [module docs](self)).
fn byte_order(bytes: &[u8; HEADER_BYTES], path: &Path, warnings: &mut Vec<String>) -> Result<Endian> {
    match bytes[212..214] {
        [0x44, 0x44] | [0x44, 0x41] => return Ok(Endian::Little),
        [0x11, 0x11] => return Ok(Endian::Big),
        _ => {}
    }
    let fits = |endian| {
        let w = Words { bytes, endian };
        MODES.iter().any(|&(m, _)| m == w.i32(12)) && (0..3).all(|a| w.i32(4 * a) > 0)
    };
    let stamp = format!("{:#04x} {:#04x}", bytes[212], bytes[213]);
    match (fits(Endian::Little), fits(Endian::Big)) {
        (true, false) | (false, true) => {
            let endian = if fits(Endian::Little) { Endian::Little } else { Endian::Big };
            warnings.push(format!(
                "{}: machine stamp (machst) {stamp} names no byte order; read as {endian} endian, \
                 in which the header's mode and sizes make sense",
                path.display()
            ));
            Ok(endian)
        }
        _ => Err(Error::format(
            path,
            format!("machine stamp (machst) {stamp} names no byte order (0x44 0x44 little, 0x11 0x11 big)"),
        )),
    }
}

/// The map from index space (i, j, k along X, Y, Z) to Å: the cell axes
/// over the sampling, at `origin` or `nstart` (see the [module docs](self)).
fn placement(w: &Words<'_>, axes: [usize; 3], path: &Path, warnings: &mut Vec<String>) -> Result<DAffine3> {
    let bad = |msg: String| Error::format(path, msg);
    let cella = w.f32x3(40);
    let sampling = [w.i32(28), w.i32(32), w.i32(36)];
    let mut step = [1.0f64; 3];
    let mut missing = Vec::new();
    for a in 0..3 {
        let (len, m, name) = (cella[a], sampling[a], ["x", "y", "z"][a]);
        if !len.is_finite() || len < 0.0 || m < 0 {
            return Err(bad(format!("cella.{name} = {len} over m{name} = {m} is not a voxel size")));
        }
        if len == 0.0 || m == 0 {
            missing.push(name);
        } else {
            step[a] = len / m as f64;
        }
    }
    if !missing.is_empty() {
        warnings.push(format!(
            "{}: no voxel size along {} (cella or mx, my, mz is 0); spacing 1 is used there: set `spacing` in the scene",
            path.display(),
            missing.join(", ")
        ));
    }
    let angles = w.f32x3(52);
    let right = |a: f64| a == 0.0 || a == 90.0;
    let m = if angles.iter().all(|&a| right(a)) {
        DMat3::from_diagonal(DVec3::from(step))
    } else {
        let [al, be, ga] = angles.map(f64::to_radians);
        let cy = (al.cos() - be.cos() * ga.cos()) / ga.sin();
        let cz2 = 1.0 - be.cos().powi(2) - cy * cy;
        if !(angles.iter().all(|a| a.is_finite() && *a > 0.0 && *a < 180.0) && cz2 > 0.0) {
            return Err(bad(format!(
                "cellb (alpha, beta, gamma) = {}, {}, {} are not the angles of a cell",
                angles[0], angles[1], angles[2]
            )));
        }
        let a = DVec3::X * step[0];
        let b = DVec3::new(ga.cos(), ga.sin(), 0.0) * step[1];
        let c = DVec3::new(be.cos(), cy, cz2.sqrt()) * step[2];
        DMat3::from_cols(a, b, c)
    };
    let origin = w.f32x3(196);
    if origin.iter().any(|v| !v.is_finite()) {
        return Err(bad(format!("origin = {origin:?} is not finite")));
    }
    let translation = if origin.iter().any(|&v| v != 0.0) {
        DVec3::from(origin)
    } else {
        let mut start = [0.0f64; 3];
        for f in 0..3 {
            start[axes[f]] = w.i32(16 + 4 * f) as f64;
        }
        m * DVec3::from(start)
    };
    let affine = DAffine3::from_mat3_translation(m, translation);
    crate::volume::validate_affine(&affine).map_err(|e| bad(format!("cella, cellb: {e}")))?;
    Ok(affine)
}

/// Bytes per sample of the grid read from `info`: `i16` for mode 0 (signed
/// bytes are widened; unsigned ones stay `u8`), the file's size for modes 1
/// and 6, `f32` for modes 2 and 12.
fn stored_bytes(info: &MrcInfo) -> usize {
    match info.scalar {
        _ if info.mode == 12 => 4,
        s => s.stored_bytes(),
    }
}

/// Samples stored with file axis f along grid axis `axes[f]`, reordered
/// x fastest, in their type.
fn permute(data: Samples, file_dims: [usize; 3], axes: [usize; 3]) -> Samples {
    if axes == [0, 1, 2] {
        return data;
    }
    match data {
        Samples::U8(v) => Samples::U8(permuted(&v, file_dims, axes)),
        Samples::I16(v) => Samples::I16(permuted(&v, file_dims, axes)),
        Samples::U16(v) => Samples::U16(permuted(&v, file_dims, axes)),
        Samples::F32(v) => Samples::F32(permuted(&v, file_dims, axes)),
    }
}

/// [`permute`] of one type's samples.
fn permuted<T: Copy + Default>(data: &[T], file_dims: [usize; 3], axes: [usize; 3]) -> Vec<T> {
    let mut dims = [0usize; 3];
    for f in 0..3 {
        dims[axes[f]] = file_dims[f];
    }
    let stride = [1, dims[0], dims[0] * dims[1]];
    let [sc, sr, ss] = axes.map(|a| stride[a]);
    let mut out = vec![T::default(); data.len()];
    let mut n = 0;
    for s in 0..file_dims[2] {
        for r in 0..file_dims[1] {
            for c in 0..file_dims[0] {
                out[c * sc + r * sr + s * ss] = data[n];
                n += 1;
            }
        }
    }
    out
}

fn ascii(b: &[u8]) -> String {
    b.iter().map(|&c| if c.is_ascii_graphic() || c == b' ' { c as char } else { '.' }).collect()
}

/// Writes `grid` as a mode-2 MRC2014 file (see the [module docs](self)).
///
/// # Errors
/// [`Error::Format`] for a grid with a rotation, flip or shear, or a
/// dimension past `i32`; [`Error::Io`] if it cannot be written.
pub(super) fn encode(w: &mut dyn std::io::Write, path: &Path, grid: &Grid, gzip: bool) -> Result<()> {
    let affine = grid.physical_from_index();
    let m = affine.matrix3;
    let diagonal = [m.x_axis, m.y_axis, m.z_axis]
        .iter()
        .enumerate()
        .all(|(c, col)| (0..3).all(|r| if r == c { col[r] > 0.0 } else { col[r] == 0.0 }));
    if !diagonal {
        return Err(Error::format(
            path,
            format!(
                "MRC cannot store this grid's orientation ({}, a rotation, flip or shear); \
                 write .nrrd, .nii or .vti instead",
                grid.orientation()
            ),
        ));
    }
    let mut h = [0u8; HEADER_BYTES];
    let mut put = |offset: usize, b: [u8; 4]| h[offset..offset + 4].copy_from_slice(&b);
    let dims = grid.dims();
    for (a, &d) in dims.iter().enumerate() {
        let n = i32::try_from(d).map_err(|_| Error::format(path, format!("dimension {d} exceeds MRC's i32")))?;
        put(4 * a, n.to_le_bytes()); // nx, ny, nz
        put(28 + 4 * a, n.to_le_bytes()); // mx, my, mz
        put(64 + 4 * a, (a as i32 + 1).to_le_bytes()); // mapc, mapr, maps
    }
    put(12, 2i32.to_le_bytes());
    let spacing = grid.spacing();
    let origin = grid.origin();
    for a in 0..3 {
        put(40 + 4 * a, ((dims[a] as f64 * spacing[a]) as f32).to_le_bytes());
        put(52 + 4 * a, 90f32.to_le_bytes());
        put(196 + 4 * a, (origin[a] as f32).to_le_bytes());
    }
    let (lo, hi) = grid.finite_range().unwrap_or((0.0, 0.0));
    let data = grid.data();
    let finite = data.iter().filter(|v| v.is_finite());
    let n = data.len() - grid.nan_count();
    let mean = if n > 0 { finite.clone().map(|&v| v as f64).sum::<f64>() / n as f64 } else { 0.0 };
    let rms = if n > 0 { (finite.map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n as f64).sqrt() } else { 0.0 };
    put(76, lo.to_le_bytes());
    put(80, hi.to_le_bytes());
    put(84, (mean as f32).to_le_bytes());
    put(104, *b"    "); // exttyp: none
    put(108, 20140i32.to_le_bytes());
    put(208, *b"MAP ");
    put(212, [0x44, 0x44, 0, 0]);
    put(216, (rms as f32).to_le_bytes());
    put(220, 1i32.to_le_bytes());
    let label = b"written by dsr";
    h[224..224 + label.len()].copy_from_slice(label);
    let body = |w: &mut dyn std::io::Write| -> Result<()> {
        w.write_all(&h).map_err(|e| Error::io(path, e))?;
        super::write_f32_le(w, &data, path)
    };
    super::write_maybe_gzip(w, gzip, path, body)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::io::fixtures::{check_field, fixture};

    fn load(name: &str) -> (Grid, Vec<String>) {
        let mut warnings = Vec::new();
        let g = read_file(&fixture(name), &mut warnings).unwrap();
        (g, warnings)
    }

    fn affine(spacing: [f64; 3], origin: [f64; 3]) -> DAffine3 {
        DAffine3::from_mat3_translation(DMat3::from_diagonal(DVec3::from(spacing)), DVec3::from(origin))
    }

    #[test]
    fn every_mode_from_mrcfile_reads_with_its_placement() {
        let (g, w) = load("mrc_mode0.mrc");
        check_field(&g, -117.0, 1.0);
        assert_eq!(g.physical_from_index(), affine([1.0; 3], [0.0; 3]));
        assert!(w.is_empty(), "{w:?}");
        let (g, _) = load("mrc_mode1.mrc");
        check_field(&g, -1000.0, 1.0);
        assert_eq!(g.physical_from_index(), affine([0.5, 0.75, 1.25], [10.0, 20.0, 30.0]));
        let (g, _) = load("mrc_mode2_big.map");
        check_field(&g, 0.0, 0.5);
        let (g, _) = load("mrc_mode6.ccp4");
        check_field(&g, 1000.0, 1.0);
        // origin 0: the first sample is at nstart (1, 2, 3) voxels of 2.
        assert_eq!(g.physical_from_index(), affine([2.0; 3], [2.0, 4.0, 6.0]));
        let (g, _) = load("mrc_mode12.mrc");
        check_field(&g, 0.0, 0.25);
    }

    #[test]
    fn integer_modes_keep_their_type_with_the_same_values() {
        use crate::io::DType;
        for (name, dtype, offset, scale) in [
            ("mrc_mode0.mrc", DType::I16, -117.0, 1.0), // i8 widened
            ("mrc_mode1.mrc", DType::I16, -1000.0, 1.0),
            ("mrc_mode2_big.map", DType::F32, 0.0, 0.5),
            ("mrc_mode6.ccp4", DType::U16, 1000.0, 1.0),
            ("mrc_mode12.mrc", DType::F32, 0.0, 0.25),
        ] {
            let (g, _) = load(name);
            assert_eq!(g.dtype(), dtype, "{name}");
            check_field(&g, offset, scale);
        }
        // IMOD's unsigned bytes stay u8
        let mut b = std::fs::read(fixture("mrc_mode0.mrc")).unwrap();
        b[152..156].copy_from_slice(&IMOD_STAMP.to_le_bytes());
        b[156..160].copy_from_slice(&0i32.to_le_bytes());
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("imod.mrc");
        std::fs::write(&p, &b).unwrap();
        let g = read_file(&p, &mut Vec::new()).unwrap();
        assert_eq!((g.dtype(), g.get(0, 0, 0), g.get(4, 3, 2)), (DType::U8, 139.0, 117.0));
    }

    /// `fixture`'s float32 samples (in `endian` order) rewritten as mode 1
    /// (`i16`) of `scale` times their value.
    fn as_mode1(fixture_name: &str, endian: Endian, scale: f32) -> Vec<u8> {
        let b = std::fs::read(fixture(fixture_name)).unwrap();
        let (head, data) = b.split_at(HEADER_BYTES);
        let mut out = head.to_vec();
        out[12..16].copy_from_slice(&match endian {
            Endian::Little => 1i32.to_le_bytes(),
            Endian::Big => 1i32.to_be_bytes(),
        });
        for c in data.chunks_exact(4) {
            let c = [c[0], c[1], c[2], c[3]];
            let (v, put): (f32, fn(i16) -> [u8; 2]) = match endian {
                Endian::Little => (f32::from_le_bytes(c), i16::to_le_bytes),
                Endian::Big => (f32::from_be_bytes(c), i16::to_be_bytes),
            };
            out.extend(put((v * scale) as i16));
        }
        out
    }

    #[test]
    fn permuted_and_big_endian_i16_maps_keep_their_type_with_the_same_values() {
        let dir = tempfile::tempdir().unwrap();
        for (name, bytes) in [
            ("yzx_i16.mrc", as_mode1("mrc_axes_yzx.mrc", Endian::Little, 1.0)),
            ("big_i16.map", as_mode1("mrc_mode2_big.map", Endian::Big, 2.0)),
        ] {
            let p = dir.path().join(name);
            std::fs::write(&p, bytes).unwrap();
            let g = read_file(&p, &mut Vec::new()).unwrap();
            assert_eq!(g.dtype(), crate::io::DType::I16, "{name}");
            check_field(&g, 0.0, 1.0);
        }
        let g = read_file(&dir.path().join("yzx_i16.mrc"), &mut Vec::new()).unwrap();
        assert_eq!(g.physical_from_index(), affine([1.0, 2.0, 3.0], [0.0; 3]));
    }

    #[test]
    fn permuted_axes_are_reordered_x_fastest() {
        let (g, _) = load("mrc_axes_yzx.mrc");
        check_field(&g, 0.0, 1.0);
        assert_eq!(g.physical_from_index(), affine([1.0, 2.0, 3.0], [0.0; 3]));
    }

    #[test]
    fn extended_header_is_skipped_and_a_missing_voxel_size_warns() {
        let (g, w) = load("mrc_exthdr.rec");
        check_field(&g, 0.0, 1.0);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("mrc_exthdr.rec") && w[0].contains("no voxel size") && w[0].contains("spacing"));
    }

    /// A little-endian file of 1144 bytes.
    fn little_header() -> Vec<u8> {
        std::fs::read(fixture("mrc_mode1.mrc")).unwrap()
    }

    fn refused(bytes: &[u8]) -> String {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.mrc");
        std::fs::write(&p, bytes).unwrap();
        let e = read_file(&p, &mut Vec::new()).unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "{e}");
        let e = e.to_string();
        assert!(e.contains("bad.mrc"), "{e}");
        e
    }

    fn with(offset: usize, word: [u8; 4]) -> Vec<u8> {
        let mut b = little_header();
        b[offset..offset + 4].copy_from_slice(&word);
        b
    }

    #[test]
    fn bad_headers_are_refused_naming_the_field() {
        let cases: [(Vec<u8>, &str); 9] = [
            (with(12, 4i32.to_le_bytes()), "mode 4 is not supported"),
            (with(12, 101i32.to_le_bytes()), "mode 101"),
            (with(208, *b"PAM "), "map ID"),
            (with(4, 0i32.to_le_bytes()), "ny = 0"),
            (with(8, (-3i32).to_le_bytes()), "nz = -3"),
            (with(64, 2i32.to_le_bytes()), "mapc, mapr, maps = 2, 2, 3"),
            (with(92, 4000i32.to_le_bytes()), "nsymbt 4000"),
            (with(40, (-1f32).to_le_bytes()), "cella.x"),
            (with(52, 200f32.to_le_bytes()), "cellb"),
        ];
        for (bytes, want) in cases {
            let e = refused(&bytes);
            assert!(e.contains(want), "{want}: {e}");
        }
    }

    #[test]
    fn truncated_files_are_refused() {
        let b = little_header();
        for n in [0, 100, 1023, 1024, 1100, b.len() - 1] {
            let e = refused(&b[..n]);
            assert!(e.contains("MRC header") || e.contains("need 1144"), "{n}: {e}");
        }
    }

    #[test]
    fn byte_order_without_a_stamp_is_guessed_with_a_warning() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nostamp.mrc");
        let mut b = std::fs::read(fixture("mrc_mode2_big.map")).unwrap();
        b[212..216].fill(0);
        std::fs::write(&p, &b).unwrap();
        let mut w = Vec::new();
        let g = read_file(&p, &mut w).unwrap();
        check_field(&g, 0.0, 0.5);
        assert!(w.len() == 1 && w[0].contains("big endian"), "{w:?}");
    }

    #[test]
    fn imod_unsigned_bytes_and_trailing_data() {
        let mut b = std::fs::read(fixture("mrc_mode0.mrc")).unwrap();
        b[152..156].copy_from_slice(&IMOD_STAMP.to_le_bytes());
        b[156..160].copy_from_slice(&0i32.to_le_bytes());
        b.push(7);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("imod.mrc");
        std::fs::write(&p, &b).unwrap();
        let mut w = Vec::new();
        let g = read_file(&p, &mut w).unwrap();
        assert_eq!(g.get(0, 0, 0), (256 - 117) as f32); // -117 read as unsigned
        assert_eq!(g.get(4, 3, 2), 234.0 - 117.0);
        assert!(w.len() == 1 && w[0].contains("1 bytes after the samples"), "{w:?}");
    }

    #[test]
    fn write_then_read_gives_the_same_grid() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.mrc");
        let g = Grid::from_fn([3, 4, 2], [0.5, 0.25, 2.0], [-3.0, 1.5, 8.0], |i, j, k| {
            (i * 7 + j * 3 + k) as f32 * 0.5 - 2.0
        })
        .unwrap();
        crate::io::write_volume(&p, &g).unwrap();
        let back = read_file(&p, &mut Vec::new()).unwrap();
        assert_eq!(back, g);
        assert_eq!(back.physical_from_index(), g.physical_from_index());
    }

    #[test]
    fn a_gzip_compressed_map_reads_and_writes_like_the_plain_one() {
        let dir = tempfile::tempdir().unwrap();
        let (plain, _) = load("mrc_mode1.mrc");
        // as EMDB serves its maps: the whole file gzipped
        let gz = dir.path().join("emd_1.map.gz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        std::io::Write::write_all(&mut enc, &std::fs::read(fixture("mrc_mode1.mrc")).unwrap()).unwrap();
        std::fs::write(&gz, enc.finish().unwrap()).unwrap();
        let back = crate::io::load_volume(&gz, None).unwrap();
        assert_eq!(back, plain);
        assert_eq!(back.dtype(), crate::io::DType::I16);
        assert_eq!(back.physical_from_index(), plain.physical_from_index());
        // written as .mrc.gz it is gzip and reads back the same
        let out = dir.path().join("out.mrc.gz");
        crate::io::write_volume(&out, &plain).unwrap();
        assert_eq!(&std::fs::read(&out).unwrap()[..2], &[0x1f, 0x8b]);
        assert_eq!(crate::io::load_volume(&out, None).unwrap(), plain);
        // a truncated gzip map is a format error naming the file
        let bytes = std::fs::read(&gz).unwrap();
        std::fs::write(&gz, &bytes[..bytes.len() / 2]).unwrap();
        let e = crate::io::load_volume(&gz, None).unwrap_err().to_string();
        assert!(e.contains("emd_1.map.gz"), "{e}");
    }

    #[test]
    fn writing_a_rotated_grid_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.mrc");
        let mut g = Grid::from_fn([2, 2, 2], [1.0; 3], [0.0; 3], |i, _, _| i as f32).unwrap();
        g.set_physical_from_index(DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0))).unwrap();
        let e = crate::io::write_volume(&p, &g).unwrap_err().to_string();
        assert!(e.contains("out.mrc") && e.contains("MRC cannot store"), "{e}");
        assert!(!p.exists());
    }
}
