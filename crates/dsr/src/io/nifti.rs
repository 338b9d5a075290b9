//! NIfTI-1 single-file volumes (`.nii`, `.nii.gz`).
//!
//! The 348-byte header is parsed by the `nifti` crate (which also detects the
//! byte order) and validated here before anything large is allocated; the
//! samples are then streamed and converted to `f32` by this crate's reader.
//!
//! # Conventions
//! * `dim[0]` must be 3, or more with every extra axis of size 1 (e.g. a 4-D
//!   file with `dim[4] = 1`); the first axis is x (NIfTI is x fastest, like
//!   [`Grid`]).
//! * Sample types: 8/16/32/64-bit signed and unsigned integers, `float32`,
//!   `float64`. Complex and RGB types are refused.
//! * `scl_slope` / `scl_inter` are applied (`value * slope + inter`, in `f64`)
//!   unless the slope is 0 or not finite, which means "no scaling".
//! * Stored type: unscaled u8, i16 and u16 samples as they are; scaled
//!   integer samples with slope 1 and an integer intercept as `i16` when
//!   every shifted value fits (`io::rescale`); the rest as `f32`. The
//!   values are the same either way.
//! * Placement, in the NIfTI world frame (RAS+, millimetres as stored), in
//!   nibabel's order (`get_best_affine`): the sform (`srow_x/y/z`, any affine,
//!   shear included) when `sform_code > 0`; else the qform when
//!   `qform_code > 0`: rotation from the quaternion `quatern_{b,c,d}` (`a`
//!   filled in as `sqrt(1 - b² - c² - d²)`), times `diag(|pixdim[1..4]|)`
//!   with the z column negated when `qfac = pixdim[0] < 0`, translation
//!   `qoffset_{x,y,z}`; else the standard's method 1, `diag(|pixdim[1..4]|)` at
//!   origin 0 (nibabel instead flips x and centres the box there, the Analyze
//!   convention; dsr keeps the spacing-only map). A singular or non-finite
//!   affine is refused. Units (`xyzt_units`) are not converted.
//! * Header/image pairs (`.hdr`/`.img`, magic `ni1`) and NIfTI-2 are refused.
//! * Gzip input is detected by its magic bytes and read through a limit of
//!   exactly the bytes the header implies; bytes after the samples are ignored.
//! * [`write()`] stores `float32`, little endian, `vox_offset` 352, with the
//!   grid's whole affine in the sform (code 1) and, when the affine is a
//!   rotation times a diagonal (no shear), the same in the qform (code 1;
//!   else qform code 0), with the column lengths in `pixdim`. NIfTI stores
//!   the affine as `f32`.

use std::io::{BufReader, Read};
use std::path::Path;

use flate2::read::MultiGzDecoder;
use nifti::NiftiHeader;

use super::rescale::{integer_shift, rescale};
use super::{
    check_native_volume_size, check_volume_size, make_grid, read_error, read_native, read_samples, skip_bytes, Endian,
    Scalar,
};
use crate::math::{DAffine3, DMat3, DVec3};
use crate::volume::Samples;
use crate::{Error, Grid, Result};
use glam::DQuat;

/// Size of a NIfTI-1 header in bytes.
const HEADER_BYTES: u64 = 348;

/// What the reader needs from a validated header.
#[derive(Clone, Debug, PartialEq)]
pub struct NiftiInfo {
    /// Samples per axis `[nx, ny, nz]`.
    pub dims: [usize; 3],
    /// Byte order of the samples.
    pub endian: Endian,
    /// Index space to the NIfTI world (RAS+): sform, else qform, else spacing.
    pub world_from_index: DAffine3,
    /// `(slope, intercept)` to apply, if any.
    pub scaling: Option<(f64, f64)>,
    /// Byte offset of the first sample in the (decompressed) file.
    pub vox_offset: u64,
    scalar: Scalar,
}

/// Reads a `.nii` or `.nii.gz` file (gzip is recognised by its magic bytes).
///
/// # Errors
/// [`Error::Format`] naming the file for a malformed or unsupported header,
/// missing data or a non-finite sample; [`Error::Io`] if it cannot be read;
/// [`Error::TooLarge`] past the memory limit.
pub fn read_file(path: &Path) -> Result<Grid> {
    let gzip = super::is_gzip(path)?;
    let file = BufReader::new(super::open(path)?);
    if gzip {
        read(MultiGzDecoder::new(file), path)
    } else {
        read(file, path)
    }
}

/// Reads a NIfTI-1 volume from `r` (decompressed, at the start of the
/// header); `path` names it in errors.
///
/// # Errors
/// As [`read_file`].
pub fn read(mut r: impl Read, path: &Path) -> Result<Grid> {
    let header = NiftiHeader::from_reader(&mut r).map_err(|e| header_error(path, e))?;
    let info = validate_header(&header, path)?;
    // unscaled samples keep the file's type; scaled ones are f32, or i16
    // for a shift that fits (see `rescale`), which holds the stored
    // samples beside an f32 copy only when it does not fit
    if info.scaling.is_some() {
        check_volume_size(path, info.dims, info.scalar, 1)?;
    } else {
        check_native_volume_size(path, info.dims, info.scalar, 1)?;
    }
    let count: usize = info.dims.iter().product();
    let data_bytes = count as u64 * info.scalar.size_bytes() as u64;
    let mut r = r.take(info.vox_offset - HEADER_BYTES + data_bytes);
    skip_bytes(&mut r, info.vox_offset - HEADER_BYTES, path, "extension area before vox_offset")?;
    let data = match info.scaling {
        // a shift of integer samples: read as stored, then into i16 if it fits
        Some((slope, inter)) if integer_shift(slope, inter).is_some() && info.scalar.stored_bytes() < 4 => {
            rescale(read_native(&mut r, count, info.scalar, info.endian, path)?, slope, inter)
        }
        Some((slope, inter)) => {
            let mut data = read_samples(&mut r, count, info.scalar, info.endian, path)?;
            for v in &mut data {
                *v = (*v as f64 * slope + inter) as f32;
            }
            Samples::F32(data)
        }
        None => read_native(&mut r, count, info.scalar, info.endian, path)?,
    };
    let mut grid = make_grid(path, info.dims, data, [1.0; 3], [0.0; 3])?;
    grid.set_physical_from_index(info.world_from_index).map_err(|e| Error::format(path, e.to_string()))?;
    Ok(grid)
}

fn header_error(path: &Path, e: nifti::NiftiError) -> Error {
    match e {
        nifti::NiftiError::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            Error::format(path, "file ends inside the 348-byte NIfTI-1 header")
        }
        nifti::NiftiError::Io(io) => read_error(path, io),
        nifti::NiftiError::InvalidFormat => {
            Error::format(path, "not a NIfTI-1 file (bad header size or magic; NIfTI-2 is not supported)")
        }
        other => Error::format(path, format!("bad NIfTI-1 header: {other}")),
    }
}

/// Checks a parsed header and extracts what the reader needs.
///
/// # Errors
/// [`Error::Format`] naming the file and the offending header field.
pub fn validate_header(h: &NiftiHeader, path: &Path) -> Result<NiftiInfo> {
    let bad = |msg: String| Error::format(path, msg);
    if &h.magic == nifti::header::MAGIC_CODE_NI1 {
        return Err(bad("header/image pairs (.hdr/.img, magic \"ni1\") are not supported; use a single .nii".into()));
    }
    let ndim = h.dim[0] as usize;
    if !(3..=7).contains(&ndim) {
        return Err(bad(format!("dim[0] = {}: only 3-D volumes are supported", h.dim[0] as i16)));
    }
    if let Some(axis) = (4..=ndim).find(|&a| h.dim[a] != 1) {
        return Err(bad(format!(
            "dim[{axis}] = {}: only 3-D volumes are supported (extra axes must have size 1)",
            h.dim[axis] as i16
        )));
    }
    let mut dims = [0usize; 3];
    for (a, d) in dims.iter_mut().enumerate() {
        let v = h.dim[a + 1] as i16; // NIfTI-1 dims are signed 16-bit
        if v <= 0 {
            return Err(bad(format!("dim[{}] = {v} is not a positive size", a + 1)));
        }
        *d = v as usize;
    }
    let scalar = match h.datatype {
        2 => Scalar::U8,
        4 => Scalar::I16,
        8 => Scalar::I32,
        16 => Scalar::F32,
        64 => Scalar::F64,
        256 => Scalar::I8,
        512 => Scalar::U16,
        768 => Scalar::U32,
        1024 => Scalar::I64,
        1280 => Scalar::U64,
        code => {
            let name = h.data_type().map(|t| format!("{t:?} ")).unwrap_or_default();
            return Err(bad(format!(
                "datatype {name}(code {code}) is not supported \
                 (supported: uint8, int8, uint16, int16, uint32, int32, uint64, int64, float32, float64)"
            )));
        }
    };
    let world_from_index = placement(h, path)?;
    let (slope, inter) = (h.scl_slope as f64, h.scl_inter as f64);
    let scaling = if slope == 0.0 || !slope.is_finite() || (slope == 1.0 && inter == 0.0) {
        None
    } else if !inter.is_finite() {
        return Err(bad(format!("scl_inter = {inter} is not finite")));
    } else {
        Some((slope, inter))
    };
    let vox = h.vox_offset;
    if !(vox.is_finite() && vox >= HEADER_BYTES as f32 && vox.fract() == 0.0 && vox < 1.0e9) {
        return Err(bad(format!("vox_offset = {vox} is not a byte offset of at least {HEADER_BYTES}")));
    }
    let endian = match h.endianness {
        nifti::Endianness::Little => Endian::Little,
        nifti::Endianness::Big => Endian::Big,
    };
    Ok(NiftiInfo { dims, endian, world_from_index, scaling, vox_offset: vox as u64, scalar })
}

/// Where the header places the samples: the sform when `sform_code > 0`,
/// else the qform when `qform_code > 0`, else `diag(|pixdim[1..4]|)` (see the
/// [module docs](self)).
///
/// # Errors
/// [`Error::Format`] if a `pixdim` that is used is zero or not finite, the
/// quaternion is not a unit one, or the affine is singular or not finite.
fn placement(h: &NiftiHeader, path: &Path) -> Result<DAffine3> {
    let bad = |msg: String| Error::format(path, msg);
    let affine = if h.sform_code > 0 {
        let rows = [h.srow_x, h.srow_y, h.srow_z].map(|r| r.map(f64::from));
        let col = |c: usize| DVec3::new(rows[0][c], rows[1][c], rows[2][c]);
        DAffine3::from_mat3_translation(DMat3::from_cols(col(0), col(1), col(2)), col(3))
    } else {
        let mut spacing = [1.0f64; 3];
        for (a, s) in spacing.iter_mut().enumerate() {
            let p = h.pixdim[a + 1] as f64;
            if !(p.is_finite() && p != 0.0) {
                return Err(bad(format!("pixdim[{}] = {p} is not a usable voxel size", a + 1)));
            }
            *s = p.abs();
        }
        if h.qform_code > 0 {
            let [b, c, d] = [h.quatern_b, h.quatern_c, h.quatern_d].map(f64::from);
            let w2 = 1.0 - (b * b + c * c + d * d);
            if w2.is_nan() || w2 < -1e-6 {
                return Err(bad(format!(
                    "quatern_b, quatern_c, quatern_d = {b}, {c}, {d} are not part of a unit quaternion"
                )));
            }
            let rotation = DMat3::from_quat(DQuat::from_xyzw(b, c, d, w2.max(0.0).sqrt()));
            let qfac = if h.pixdim[0] < 0.0 { -1.0 } else { 1.0 };
            let scale = DMat3::from_diagonal(DVec3::new(spacing[0], spacing[1], spacing[2] * qfac));
            let offset = DVec3::from([h.quatern_x, h.quatern_y, h.quatern_z].map(f64::from));
            DAffine3::from_mat3_translation(rotation * scale, offset)
        } else {
            DAffine3::from_scale(DVec3::from(spacing))
        }
    };
    let form = if h.sform_code > 0 { "sform" } else { "qform" };
    crate::volume::validate_affine(&affine).map_err(|e| bad(format!("{form}: {e}")))?;
    Ok(affine)
}

/// Writes `grid` as a `float32` NIfTI-1 file, gzip-compressed if `gzip`; atomically.
///
/// # Errors
/// [`Error::Format`] if a dimension exceeds NIfTI-1's 32767; [`Error::Io`]
/// if the file cannot be written.
pub fn write(path: &Path, grid: &Grid, gzip: bool) -> Result<()> {
    crate::output::write_atomic(path, |w| encode(w, path, grid, gzip))
}

/// [`write`]'s bytes, into `w`; `path` names the file in errors.
pub(super) fn encode(w: &mut dyn std::io::Write, path: &Path, grid: &Grid, gzip: bool) -> Result<()> {
    let mut dim = [1i16; 8];
    dim[0] = 3;
    for (a, &d) in grid.dims().iter().enumerate() {
        dim[a + 1] = i16::try_from(d)
            .map_err(|_| Error::format(path, format!("dimension {d} exceeds NIfTI-1's limit of 32767")))?;
    }
    let affine = grid.physical_from_index();
    let s = grid.spacing().to_array().map(|v| v as f32);
    let o = grid.origin().to_array().map(|v| v as f32);
    let m = affine.matrix3;
    let srow = [0, 1, 2].map(|r| [m.x_axis[r] as f32, m.y_axis[r] as f32, m.z_axis[r] as f32, o[r]]);
    let (qform_code, qfac, quatern) = match qform_of(&m) {
        Some((qfac, q)) => (1, qfac, q),
        None => (0, 1.0, [0.0; 3]),
    };
    let header = Header {
        dim,
        datatype: 16,
        bitpix: 32,
        pixdim: [qfac, s[0], s[1], s[2], 0.0, 0.0, 0.0, 0.0],
        vox_offset: 352.0,
        scl_slope: 1.0,
        scl_inter: 0.0,
        qform_code,
        sform_code: 1,
        quatern,
        qoffset: o,
        srow,
    };
    let bytes = header.encode(Endian::Little);
    let body = |w: &mut dyn std::io::Write| -> Result<()> {
        w.write_all(&bytes).map_err(|e| Error::io(path, e))?;
        w.write_all(&[0u8; 4]).map_err(|e| Error::io(path, e))?; // no extensions
        super::write_f32_le(w, &grid.data(), path)
    };
    super::write_maybe_gzip(w, gzip, path, body)
}

/// The qform of `m` if it is a rotation, possibly with one flip, times a
/// diagonal (orthogonal columns): `(qfac, [quatern_b, quatern_c, quatern_d])`.
/// `None` for a sheared matrix, which only the sform can hold.
fn qform_of(m: &DMat3) -> Option<(f32, [f32; 3])> {
    let cols = [m.x_axis, m.y_axis, m.z_axis].map(|c| c / c.length());
    let mut r = DMat3::from_cols(cols[0], cols[1], cols[2]);
    let off_identity = (r.transpose() * r - DMat3::IDENTITY).to_cols_array().iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if off_identity > 1e-6 {
        return None;
    }
    let qfac = if r.determinant() < 0.0 {
        r.z_axis = -r.z_axis;
        -1.0
    } else {
        1.0
    };
    let q = DQuat::from_mat3(&r);
    let q = if q.w < 0.0 { -q } else { q }; // NIfTI's a = sqrt(1 - b² - c² - d²) is non-negative
    Some((qfac, [q.x as f32, q.y as f32, q.z as f32]))
}

/// The NIfTI-1 header fields this crate writes (the rest are zero).
#[derive(Clone, Debug)]
struct Header {
    dim: [i16; 8],
    datatype: i16,
    bitpix: i16,
    pixdim: [f32; 8],
    vox_offset: f32,
    scl_slope: f32,
    scl_inter: f32,
    qform_code: i16,
    sform_code: i16,
    quatern: [f32; 3],
    qoffset: [f32; 3],
    srow: [[f32; 4]; 3],
}

impl Header {
    /// The 348 header bytes in `endian` order.
    fn encode(&self, endian: Endian) -> [u8; 348] {
        let mut b = [0u8; 348];
        let mut put = |at: usize, bytes: &[u8]| b[at..at + bytes.len()].copy_from_slice(bytes);
        let i16b = |v: i16| match endian {
            Endian::Little => v.to_le_bytes(),
            Endian::Big => v.to_be_bytes(),
        };
        let i32b = |v: i32| match endian {
            Endian::Little => v.to_le_bytes(),
            Endian::Big => v.to_be_bytes(),
        };
        let f32b = |v: f32| match endian {
            Endian::Little => v.to_le_bytes(),
            Endian::Big => v.to_be_bytes(),
        };
        put(0, &i32b(348));
        put(38, b"r");
        for (i, &d) in self.dim.iter().enumerate() {
            put(40 + 2 * i, &i16b(d));
        }
        put(70, &i16b(self.datatype));
        put(72, &i16b(self.bitpix));
        for (i, &p) in self.pixdim.iter().enumerate() {
            put(76 + 4 * i, &f32b(p));
        }
        put(108, &f32b(self.vox_offset));
        put(112, &f32b(self.scl_slope));
        put(116, &f32b(self.scl_inter));
        put(148, b"written by dsr");
        put(252, &i16b(self.qform_code));
        put(254, &i16b(self.sform_code));
        for (i, &q) in self.quatern.iter().chain(&self.qoffset).enumerate() {
            put(256 + 4 * i, &f32b(q));
        }
        for (r, row) in self.srow.iter().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                put(280 + 16 * r + 4 * c, &f32b(v));
            }
        }
        put(344, b"n+1\0");
        b
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::super::load_volume;
    use super::*;
    use std::io::Write;

    fn header(dims: [i16; 3], datatype: i16, bitpix: i16) -> Header {
        Header {
            dim: [3, dims[0], dims[1], dims[2], 1, 1, 1, 1],
            datatype,
            bitpix,
            pixdim: [1.0, 0.5, 0.75, 2.0, 0.0, 0.0, 0.0, 0.0],
            vox_offset: 352.0,
            scl_slope: 0.0,
            scl_inter: 0.0,
            qform_code: 1,
            sform_code: 0,
            quatern: [0.0; 3],
            qoffset: [10.0, -20.0, 30.5],
            srow: [[0.0; 4]; 3],
        }
    }

    fn file(h: &Header, endian: Endian, data: &[u8]) -> Vec<u8> {
        let mut out = h.encode(endian).to_vec();
        out.resize((h.vox_offset as usize).max(352), 0);
        out.extend_from_slice(data);
        out
    }

    fn write_tmp(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn int16_little_endian_with_pixdim_and_qoffset() {
        let dir = tempfile::tempdir().unwrap();
        let values: Vec<i16> = (0..24).map(|v| v * 100 - 1000).collect();
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let p = write_tmp(dir.path(), "v.nii", &file(&header([2, 3, 4], 4, 16), Endian::Little, &data));
        let g = load_volume(&p, None).unwrap();
        assert_eq!(g.dims(), [2, 3, 4]);
        assert_eq!(g.data(), &values.iter().map(|&v| v as f32).collect::<Vec<_>>()[..]);
        assert_eq!(g.spacing().to_array(), [0.5, 0.75, 2.0]);
        assert_eq!(g.origin().to_array(), [10.0, -20.0, 30.5]);
    }

    #[test]
    fn big_endian_float64_gzip_with_extension_gap() {
        let dir = tempfile::tempdir().unwrap();
        let values: Vec<f64> = (0..8).map(|v| v as f64 * 0.5 - 1.0).collect();
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
        let mut h = header([2, 2, 2], 64, 64);
        h.vox_offset = 400.0;
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(&file(&h, Endian::Big, &data)).unwrap();
        let p = write_tmp(dir.path(), "v.nii.gz", &enc.finish().unwrap());
        let g = load_volume(&p, None).unwrap();
        assert_eq!(g.data(), &values.iter().map(|&v| v as f32).collect::<Vec<_>>()[..]);
    }

    #[test]
    fn scl_slope_and_inter_are_applied() {
        let dir = tempfile::tempdir().unwrap();
        let mut h = header([2, 2, 1], 2, 8);
        h.scl_slope = 0.5;
        h.scl_inter = -10.0;
        let p = write_tmp(dir.path(), "s.nii", &file(&h, Endian::Little, &[0, 2, 4, 255]));
        assert_eq!(&load_volume(&p, None).unwrap().data()[..], &[-10.0, -9.0, -8.0, 117.5]);
        h.scl_slope = 0.0; // slope 0: no scaling
        let p = write_tmp(dir.path(), "s0.nii", &file(&h, Endian::Little, &[0, 2, 4, 255]));
        assert_eq!(&load_volume(&p, None).unwrap().data()[..], &[0.0, 2.0, 4.0, 255.0]);
    }

    #[test]
    fn a_shift_of_integer_samples_is_kept_as_i16_with_the_f32_values() {
        use crate::io::DType;
        let dir = tempfile::tempdir().unwrap();
        let u16s = |v: [u16; 4]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
        let i16s = |v: [i16; 4]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
        /// (datatype, bitpix, stored, values as f64, slope, inter, the grid's type)
        type Case = (i16, i16, Vec<u8>, [f64; 4], f32, f32, DType);
        let cases: [Case; 10] = [
            (512, 16, u16s([0, 1024, 4095, 3000]), [0.0, 1024.0, 4095.0, 3000.0], 1.0, -1024.0, DType::I16),
            (4, 16, i16s([-2000, 0, 3000, 32767]), [-2000.0, 0.0, 3000.0, 32767.0], 1.0, -1024.0, DType::I16),
            (2, 8, vec![0, 2, 4, 255], [0.0, 2.0, 4.0, 255.0], 1.0, -10.0, DType::I16),
            (256, 8, vec![0x80, 0, 1, 127], [-128.0, 0.0, 1.0, 127.0], 1.0, 100.0, DType::I16),
            (4, 16, i16s([-32768, 0, 1, 2]), [-32768.0, 0.0, 1.0, 2.0], 1.0, -1.0, DType::F32),
            (512, 16, u16s([0, 65535, 1, 2]), [0.0, 65535.0, 1.0, 2.0], 1.0, -1024.0, DType::F32),
            (512, 16, u16s([0, 7, 1, 2]), [0.0, 7.0, 1.0, 2.0], 1.0, 0.5, DType::F32),
            (512, 16, u16s([0, 7, 1, 2]), [0.0, 7.0, 1.0, 2.0], 2.0, 0.0, DType::F32),
            (
                768,
                32,
                [5u32, 6, 7, 8].iter().flat_map(|x| x.to_le_bytes()).collect(),
                [5.0, 6.0, 7.0, 8.0],
                1.0,
                -1024.0,
                DType::F32,
            ),
            (
                16,
                32,
                [0.5f32, 6.0, 7.0, 8.0].iter().flat_map(|x| x.to_le_bytes()).collect(),
                [0.5, 6.0, 7.0, 8.0],
                1.0,
                -1024.0,
                DType::F32,
            ),
        ];
        for (n, (datatype, bitpix, data, values, slope, inter, dtype)) in cases.into_iter().enumerate() {
            let mut h = header([2, 2, 1], datatype, bitpix);
            h.scl_slope = slope;
            h.scl_inter = inter;
            let p = write_tmp(dir.path(), "s.nii", &file(&h, Endian::Little, &data));
            let g = load_volume(&p, None).unwrap();
            // what the f32 reader gave: the stored value as f32, rescaled in f64
            let want: Vec<f32> =
                values.iter().map(|&v| ((v as f32) as f64 * slope as f64 + inter as f64) as f32).collect();
            assert_eq!((g.dtype(), &g.data()[..]), (dtype, &want[..]), "case {n}");
        }
    }

    #[test]
    fn every_integer_type_reads() {
        let dir = tempfile::tempdir().unwrap();
        let cases: [(i16, i16, Vec<u8>, f32); 7] = [
            (256, 8, vec![0xff, 1], -1.0),
            (512, 16, [65535u16, 1].iter().flat_map(|v| v.to_le_bytes()).collect(), 65535.0),
            (8, 32, [-7i32, 1].iter().flat_map(|v| v.to_le_bytes()).collect(), -7.0),
            (768, 32, [70000u32, 1].iter().flat_map(|v| v.to_le_bytes()).collect(), 70000.0),
            (1024, 64, [-5i64, 1].iter().flat_map(|v| v.to_le_bytes()).collect(), -5.0),
            (1280, 64, [5u64, 1].iter().flat_map(|v| v.to_le_bytes()).collect(), 5.0),
            (16, 32, [1.5f32, 1.0].iter().flat_map(|v| v.to_le_bytes()).collect(), 1.5),
        ];
        for (datatype, bitpix, data, first) in cases {
            let p = write_tmp(dir.path(), "t.nii", &file(&header([2, 1, 1], datatype, bitpix), Endian::Little, &data));
            let g = load_volume(&p, None).unwrap();
            assert_eq!(&g.data()[..], &[first, 1.0], "datatype {datatype}");
        }
    }

    #[test]
    fn four_d_with_one_volume_is_accepted_and_more_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut h = header([1, 1, 2], 2, 8);
        h.dim[0] = 4;
        let p = write_tmp(dir.path(), "a.nii", &file(&h, Endian::Little, &[3, 4]));
        assert_eq!(&load_volume(&p, None).unwrap().data()[..], &[3.0, 4.0]);
        h.dim[4] = 2;
        let p = write_tmp(dir.path(), "b.nii", &file(&h, Endian::Little, &[3, 4, 5, 6]));
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("b.nii") && e.contains("dim[4] = 2"), "{e}");
    }

    #[test]
    fn bad_headers_are_refused_naming_the_field() {
        let dir = tempfile::tempdir().unwrap();
        let mut cases: Vec<(Header, &str)> = Vec::new();
        let mut h = header([2, 2, 2], 2, 8);
        h.dim[0] = 2;
        cases.push((h, "dim[0] = 2"));
        let mut h = header([2, 2, 2], 2, 8);
        h.dim[2] = -3;
        cases.push((h, "dim[2] = -3"));
        cases.push((header([2, 2, 2], 128, 24), "not supported"));
        let mut h = header([2, 2, 2], 2, 8);
        h.pixdim[3] = 0.0;
        cases.push((h, "pixdim[3]"));
        let mut h = header([2, 2, 2], 2, 8);
        h.vox_offset = 100.0;
        cases.push((h, "vox_offset"));
        for (h, what) in cases {
            let p = write_tmp(dir.path(), "bad.nii", &file(&h, Endian::Little, &[0; 8]));
            let e = load_volume(&p, None).unwrap_err().to_string();
            assert!(e.contains("bad.nii") && e.contains(what), "{what}: {e}");
        }
        let p = write_tmp(dir.path(), "short.nii", &[0u8; 100]);
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("short.nii") && e.contains("header"), "{e}");
        let p = write_tmp(dir.path(), "junk.nii", &[7u8; 400]);
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("junk.nii") && e.contains("not a NIfTI-1"), "{e}");
    }

    #[test]
    fn truncated_data_says_expected_and_found() {
        let dir = tempfile::tempdir().unwrap();
        let p = write_tmp(dir.path(), "t.nii", &file(&header([2, 2, 2], 4, 16), Endian::Little, &[0; 10]));
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("t.nii") && e.contains("expected 16 bytes") && e.contains("found 10"), "{e}");
    }

    #[test]
    fn huge_dims_are_refused_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        let p = write_tmp(dir.path(), "h.nii", &file(&header([32767, 32767, 32767], 64, 64), Endian::Little, &[]));
        let e = load_volume(&p, None).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }) && e.to_string().contains("h.nii"), "{e}");
    }

    #[test]
    fn write_then_load_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::from_fn([3, 2, 4], [0.5, 1.25, 3.0], [-4.0, 2.5, 100.0], |i, j, k| {
            i as f32 - 2.0 * j as f32 + 0.125 * k as f32
        })
        .unwrap();
        for name in ["w.nii", "w.nii.gz"] {
            let p = dir.path().join(name);
            super::super::write_volume(&p, &g).unwrap();
            assert_eq!(load_volume(&p, None).unwrap(), g, "{name}");
        }
    }

    fn columns(g: &Grid) -> [[f64; 4]; 3] {
        let a = g.physical_from_index();
        let m = a.matrix3;
        [0, 1, 2].map(|r| [m.x_axis[r], m.y_axis[r], m.z_axis[r], a.translation[r]])
    }

    #[test]
    fn sform_places_the_grid_when_its_code_is_positive_even_with_a_qform() {
        let dir = tempfile::tempdir().unwrap();
        let mut h = header([2, 2, 2], 2, 8);
        h.sform_code = 2;
        h.srow = [[-2.0, 0.0, 0.0, 10.0], [0.0, 3.0, 0.5, -1.0], [0.0, 0.0, 1.0, 4.0]]; // LAS, with shear
        let p = write_tmp(dir.path(), "s.nii", &file(&h, Endian::Little, &[0; 8]));
        let g = load_volume(&p, None).unwrap();
        assert_eq!(columns(&g), h.srow.map(|r| r.map(f64::from)));
        assert_eq!(g.orientation(), "oblique");
        h.srow[1][2] = 0.0;
        h.qform_code = 0; // sform only
        let p = write_tmp(dir.path(), "s.nii", &file(&h, Endian::Little, &[0; 8]));
        assert_eq!(load_volume(&p, None).unwrap().orientation(), "LAS");
        h.srow[1] = [0.0, 0.0, 0.0, 0.0]; // singular
        let p = write_tmp(dir.path(), "bad.nii", &file(&h, Endian::Little, &[0; 8]));
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("bad.nii") && e.contains("sform") && e.contains("singular"), "{e}");
    }

    #[test]
    fn qform_rotates_by_the_quaternion_and_flips_z_by_qfac() {
        let dir = tempfile::tempdir().unwrap();
        let mut h = header([2, 2, 2], 2, 8);
        h.pixdim[0] = -1.0; // qfac
        h.pixdim[1..4].copy_from_slice(&[2.0, 3.0, 4.0]);
        h.quatern = [0.0, 0.0, std::f32::consts::FRAC_1_SQRT_2]; // 90° about z
        let p = write_tmp(dir.path(), "q.nii", &file(&h, Endian::Little, &[0; 8]));
        let g = load_volume(&p, None).unwrap();
        let want = [[0.0, -3.0, 0.0, 10.0], [2.0, 0.0, 0.0, -20.0], [0.0, 0.0, -4.0, 30.5]];
        for (row, want) in columns(&g).iter().zip(want) {
            for (v, w) in row.iter().zip(want) {
                assert!((v - w).abs() < 1e-6, "{:?}", columns(&g));
            }
        }
        assert_eq!(g.orientation(), "ALI");
        h.quatern = [1.0, 1.0, 0.0];
        let p = write_tmp(dir.path(), "bad.nii", &file(&h, Endian::Little, &[0; 8]));
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("bad.nii") && e.contains("unit quaternion"), "{e}");
    }

    #[test]
    fn no_form_gives_the_spacing_only_map() {
        let dir = tempfile::tempdir().unwrap();
        let mut h = header([2, 2, 2], 2, 8);
        h.qform_code = 0;
        h.pixdim[1] = -0.5;
        let p = write_tmp(dir.path(), "n.nii", &file(&h, Endian::Little, &[0; 8]));
        let g = load_volume(&p, None).unwrap();
        assert_eq!(columns(&g), [[0.5, 0.0, 0.0, 0.0], [0.0, 0.75, 0.0, 0.0], [0.0, 0.0, 2.0, 0.0]]);
    }

    #[test]
    fn write_then_load_keeps_rotations_flips_and_shear() {
        let dir = tempfile::tempdir().unwrap();
        let rotation = DMat3::from_rotation_z(0.5) * DMat3::from_rotation_x(-0.25);
        let flipped = rotation * DMat3::from_diagonal(DVec3::new(-1.5, 2.0, 0.5));
        let mut sheared = flipped;
        sheared.z_axis += 0.3 * flipped.x_axis;
        for (m, qform_code) in [(flipped, 1), (sheared, 0)] {
            let mut g = Grid::from_fn([3, 2, 2], [1.0; 3], [0.0; 3], |i, j, k| (i + j + k) as f32).unwrap();
            g.set_physical_from_index(DAffine3::from_mat3_translation(m, DVec3::new(1.0, -2.0, 3.0))).unwrap();
            let p = dir.path().join("o.nii");
            write(&p, &g, false).unwrap();
            let back = load_volume(&p, None).unwrap();
            for (a, b) in columns(&back).iter().flatten().zip(columns(&g).iter().flatten()) {
                assert!((a - b).abs() < 1e-6, "{a} vs {b}");
            }
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(i16::from_le_bytes([bytes[252], bytes[253]]), qform_code);
            if qform_code == 1 {
                // the qform alone gives the same placement
                let mut only_q = bytes.clone();
                only_q[254..256].copy_from_slice(&0i16.to_le_bytes());
                let p = write_tmp(dir.path(), "q.nii", &only_q);
                let q = load_volume(&p, None).unwrap();
                for (a, b) in columns(&q).iter().flatten().zip(columns(&g).iter().flatten()) {
                    assert!((a - b).abs() < 1e-5, "{a} vs {b}");
                }
            }
        }
    }
}
