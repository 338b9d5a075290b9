//! Volume file loaders and writers.
//!
//! One file per format, each with a `read` that first parses and validates
//! the header cheaply (sizes, types, the memory limit) and only then reads
//! the samples:
//!
//! | extension                      | module    | spacing / origin from the file          |
//! |--------------------------------|-----------|------------------------------------------|
//! | `.raw`, `.dat`, `.bin`, `.vol` | [`raw`]   | none (1 and 0; the caller overrides)     |
//! | `.raw.gz` (also `.dat.gz`, ..) | [`raw`]   | none                                      |
//! | `.nrrd`, `.nhdr`               | [`nrrd`]  | `spacings` / `space directions`, `space origin` |
//! | `.nii`, `.nii.gz`              | [`nifti`] | `pixdim[1..4]`, `qoffset` (or the sform translation) |
//! | `.npy`                         | [`npy`]   | none                                      |
//!
//! # Conventions
//! * Samples of every type (8/16/32-bit signed and unsigned integers, `f32`,
//!   `f64`; 64-bit integers for `.npy` and NIfTI) are converted to `f32`, in the
//!   file's byte order. Integers up to 24 bits convert exactly.
//! * Grids are x-fastest (see [`crate::volume`]); a file's first axis is x.
//! * Every error names the file ([`Error::Format`] or [`Error::Io`]); sizes are
//!   checked against [`crate::limits`] before anything large is allocated, and
//!   compressed data is read through a size limit so that a small file cannot
//!   expand without bound.
//! * Writers ([`write_volume`], [`write_npy_f32`]) are atomic
//!   ([`crate::output::write_atomic`]) and store `f32`; what they write loads
//!   back into an identical [`Grid`] (for raw files, given the same dims).

pub mod nifti;
pub mod npy;
pub mod nrrd;
pub mod raw;

use std::fmt;
use std::io::Read;
use std::path::Path;
use std::str::FromStr;

use crate::{limits, Error, Grid, Result};

/// Sample type of a headerless raw file (and the types the other formats may hold).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DType {
    /// Unsigned 8-bit integer.
    U8,
    /// Signed 8-bit integer.
    I8,
    /// Unsigned 16-bit integer.
    U16,
    /// Signed 16-bit integer.
    I16,
    /// Unsigned 32-bit integer.
    U32,
    /// Signed 32-bit integer.
    I32,
    /// IEEE 754 single precision.
    F32,
    /// IEEE 754 double precision.
    F64,
}

impl DType {
    /// Every sample type, in the order of the short names below.
    pub const ALL: [DType; 8] =
        [DType::U8, DType::I8, DType::U16, DType::I16, DType::U32, DType::I32, DType::F32, DType::F64];

    /// Bytes per sample.
    pub fn size_bytes(&self) -> usize {
        match self {
            DType::U8 | DType::I8 => 1,
            DType::U16 | DType::I16 => 2,
            DType::U32 | DType::I32 | DType::F32 => 4,
            DType::F64 => 8,
        }
    }

    /// The short name (`"u8"`, ..., `"f64"`), as printed by `Display`.
    pub fn name(&self) -> &'static str {
        match self {
            DType::U8 => "u8",
            DType::I8 => "i8",
            DType::U16 => "u16",
            DType::I16 => "i16",
            DType::U32 => "u32",
            DType::I32 => "i32",
            DType::F32 => "f32",
            DType::F64 => "f64",
        }
    }

    /// The numpy-style long name (`"uint8"`, ..., `"float64"`).
    fn long_name(&self) -> &'static str {
        match self {
            DType::U8 => "uint8",
            DType::I8 => "int8",
            DType::U16 => "uint16",
            DType::I16 => "int16",
            DType::U32 => "uint32",
            DType::I32 => "int32",
            DType::F32 => "float32",
            DType::F64 => "float64",
        }
    }
}

impl fmt::Display for DType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for DType {
    type Err = Error;

    /// Parses `u8, i8, u16, i16, u32, i32, f32, f64` or the numpy names
    /// `uint8, ..., float32, float64` (case-insensitive).
    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim().to_ascii_lowercase();
        DType::ALL.into_iter().find(|d| d.name() == t || d.long_name() == t).ok_or_else(|| {
            let short: Vec<_> = DType::ALL.iter().map(|d| d.name()).collect();
            let long: Vec<_> = DType::ALL.iter().map(|d| d.long_name()).collect();
            Error::invalid(format!(
                "unknown sample type {s:?}; expected one of: {} (or {})",
                short.join(", "),
                long.join(", ")
            ))
        })
    }
}

/// Byte order of multi-byte samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Endian {
    /// Least significant byte first (x86, ARM; the default).
    #[default]
    Little,
    /// Most significant byte first.
    Big,
}

impl fmt::Display for Endian {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Endian::Little => "little",
            Endian::Big => "big",
        })
    }
}

impl FromStr for Endian {
    type Err = Error;

    /// Parses `little` or `big` (case-insensitive).
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "little" => Ok(Endian::Little),
            "big" => Ok(Endian::Big),
            _ => Err(Error::invalid(format!("unknown byte order {s:?}; expected one of: little, big"))),
        }
    }
}

/// What a headerless raw file cannot say about itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawDesc {
    /// Samples per axis `[nx, ny, nz]`, x fastest in the file.
    pub dims: [usize; 3],
    /// Sample type.
    pub dtype: DType,
    /// Byte order of multi-byte samples.
    pub endian: Endian,
    /// Bytes to skip at the start of the (decompressed) file before the samples.
    pub header_bytes: u64,
}

impl RawDesc {
    /// A little-endian description with no header bytes.
    pub fn new(dims: [usize; 3], dtype: DType) -> Self {
        Self { dims, dtype, endian: Endian::Little, header_bytes: 0 }
    }
}

/// Volume file formats, as told by the file name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VolumeFormat {
    /// Headerless samples (`.raw`, `.dat`, `.bin`, `.vol`).
    Raw,
    /// Gzip-compressed headerless samples (`.raw.gz`, `.dat.gz`, `.bin.gz`, `.vol.gz`).
    RawGz,
    /// NRRD with attached data (`.nrrd`).
    Nrrd,
    /// NRRD header with a detached data file (`.nhdr`).
    Nhdr,
    /// NIfTI-1 single file (`.nii`).
    Nifti,
    /// Gzip-compressed NIfTI-1 (`.nii.gz`).
    NiftiGz,
    /// NumPy array (`.npy`).
    Npy,
}

/// The extensions [`load_volume`] recognises, for messages.
pub const SUPPORTED_EXTENSIONS: &str =
    ".raw, .raw.gz, .dat, .bin, .vol (headerless, need dims and dtype), .nrrd, .nhdr, .nii, .nii.gz, .npy";

const RAW_EXTENSIONS: [&str; 4] = [".raw", ".dat", ".bin", ".vol"];

impl VolumeFormat {
    /// The format implied by `path`'s extension (case-insensitive), if any.
    pub fn from_path(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
        let (stem, gz) = match name.strip_suffix(".gz") {
            Some(s) => (s, true),
            None => (name.as_str(), false),
        };
        let format = if RAW_EXTENSIONS.iter().any(|e| stem.ends_with(e)) {
            if gz {
                VolumeFormat::RawGz
            } else {
                VolumeFormat::Raw
            }
        } else if stem.ends_with(".nii") {
            if gz {
                VolumeFormat::NiftiGz
            } else {
                VolumeFormat::Nifti
            }
        } else if gz {
            return None;
        } else if stem.ends_with(".nrrd") {
            VolumeFormat::Nrrd
        } else if stem.ends_with(".nhdr") {
            VolumeFormat::Nhdr
        } else if stem.ends_with(".npy") {
            VolumeFormat::Npy
        } else {
            return None;
        };
        Some(format)
    }
}

/// Loads a volume, choosing the format by extension (see the [module docs](self)).
///
/// `raw` describes headerless files (`.raw`, `.raw.gz`, ...); it is ignored for
/// self-describing formats. A file with an unknown extension is read as raw
/// (gzip-compressed if it starts with the gzip magic) when `raw` is given.
///
/// The grid carries the file's spacing and origin where the format has them,
/// else spacing 1 and origin 0.
///
/// # Errors
/// [`Error::Format`] naming the file for a missing raw description, an unknown
/// extension, a malformed header, a size mismatch or a bad sample;
/// [`Error::Io`] if it cannot be read; [`Error::TooLarge`] if the volume
/// exceeds the memory limit.
pub fn load_volume(path: &Path, raw: Option<&RawDesc>) -> Result<Grid> {
    let need_raw = || {
        raw.ok_or_else(|| {
            Error::format(path, "raw volumes need dims and dtype (they have no header to read them from)")
        })
    };
    match VolumeFormat::from_path(path) {
        Some(VolumeFormat::Raw) => raw::read_file(path, need_raw()?, false),
        Some(VolumeFormat::RawGz) => raw::read_file(path, need_raw()?, true),
        Some(VolumeFormat::Nrrd | VolumeFormat::Nhdr) => nrrd::read_file(path),
        Some(VolumeFormat::Nifti | VolumeFormat::NiftiGz) => nifti::read_file(path),
        Some(VolumeFormat::Npy) => npy::read_file(path),
        None => match raw {
            Some(desc) => raw::read_file(path, desc, is_gzip(path)?),
            None => {
                Err(Error::format(path, format!("unknown volume file extension; supported: {SUPPORTED_EXTENSIONS}")))
            }
        },
    }
}

/// Writes `grid` as `f32`, choosing the format by extension:
/// `.npy` (shape `(nz, ny, nx)`, C order), `.nrrd` (gzip encoding, with the
/// spacing and origin), `.nii` / `.nii.gz` (with pixdim and qoffset),
/// `.raw` / `.raw.gz` (little endian, no header; also `.dat`, `.bin`, `.vol`).
///
/// # Errors
/// [`Error::Format`] for an unsupported extension, [`Error::Io`] if the file
/// cannot be written (an existing file is then left untouched).
pub fn write_volume(path: &Path, grid: &Grid) -> Result<()> {
    match VolumeFormat::from_path(path) {
        Some(VolumeFormat::Npy) => npy::write(path, grid),
        Some(VolumeFormat::Nrrd) => nrrd::write(path, grid),
        Some(VolumeFormat::Nifti) => nifti::write(path, grid, false),
        Some(VolumeFormat::NiftiGz) => nifti::write(path, grid, true),
        Some(VolumeFormat::Raw) => raw::write(path, grid, false),
        Some(VolumeFormat::RawGz) => raw::write(path, grid, true),
        Some(VolumeFormat::Nhdr) | None => Err(Error::format(
            path,
            "cannot write volumes with this extension; supported: .npy, .nrrd, .nii, .nii.gz, .raw, .raw.gz",
        )),
    }
}

/// Writes a C-order `float32` `.npy` of any `shape` (e.g. a depth buffer
/// `(H, W)` or a normal buffer `(H, W, 3)`), atomically.
///
/// # Errors
/// [`Error::InvalidInput`] if the product of `shape` differs from
/// `data.len()`; [`Error::Io`] if the file cannot be written.
pub fn write_npy_f32(path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    npy::write_f32(path, shape, data)
}

// ---------------------------------------------------------------------------
// Shared helpers for the format modules.

/// Every sample type any reader understands (a superset of [`DType`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scalar {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
}

impl Scalar {
    pub(crate) fn size_bytes(self) -> usize {
        match self {
            Scalar::U8 | Scalar::I8 => 1,
            Scalar::U16 | Scalar::I16 => 2,
            Scalar::U32 | Scalar::I32 | Scalar::F32 => 4,
            Scalar::U64 | Scalar::I64 | Scalar::F64 => 8,
        }
    }
}

impl From<DType> for Scalar {
    fn from(d: DType) -> Self {
        match d {
            DType::U8 => Scalar::U8,
            DType::I8 => Scalar::I8,
            DType::U16 => Scalar::U16,
            DType::I16 => Scalar::I16,
            DType::U32 => Scalar::U32,
            DType::I32 => Scalar::I32,
            DType::F32 => Scalar::F32,
            DType::F64 => Scalar::F64,
        }
    }
}

/// Checks, before anything is allocated, that `dims` samples of `scalar` fit
/// in memory as both the file's bytes (overflow-safe) and the `f32` grid;
/// `copies` is how many `f32` buffers the reader holds at its peak.
/// Returns the number of bytes of sample data the file must hold.
pub(crate) fn check_volume_size(path: &Path, dims: [usize; 3], scalar: Scalar, copies: u32) -> Result<u64> {
    let what = format!("{}: a {}x{}x{} volume", path.display(), dims[0], dims[1], dims[2]);
    if dims.contains(&0) {
        return Err(Error::format(path, format!("volume dims {dims:?} contain a zero")));
    }
    let overflow = |_| Error::format(path, format!("volume dims {dims:?} overflow"));
    let file_bytes = limits::checked_bytes(&dims, scalar.size_bytes(), "volume").map_err(overflow)?;
    let grid_bytes = limits::checked_bytes(&dims, 4, "volume").map_err(overflow)?;
    limits::check_allocation(grid_bytes.saturating_mul(copies.into()), &what)?;
    // Guaranteed to fit now (the limit is a u64), but do not rely on it silently.
    u64::try_from(file_bytes).map_err(|_| Error::format(path, format!("volume dims {dims:?} overflow")))
}

/// Maps an error from reading sample data: malformed compressed data and
/// short reads are format errors, everything else is I/O.
pub(crate) fn read_error(path: &Path, e: std::io::Error) -> Error {
    use std::io::ErrorKind;
    match e.kind() {
        ErrorKind::InvalidData | ErrorKind::InvalidInput | ErrorKind::UnexpectedEof => {
            Error::format(path, format!("corrupt data: {e}"))
        }
        _ => Error::io(path, e),
    }
}

/// Reads up to `buf.len()` bytes, stopping early only at end of input.
fn read_full(r: &mut impl Read, buf: &mut [u8], path: &Path) -> Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match r.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(read_error(path, e)),
        }
    }
    Ok(filled)
}

/// Discards exactly `n` bytes (a header or byte skip).
pub(crate) fn skip_bytes(r: &mut impl Read, n: u64, path: &Path, what: &str) -> Result<()> {
    let skipped = std::io::copy(&mut r.by_ref().take(n), &mut std::io::sink()).map_err(|e| read_error(path, e))?;
    if skipped < n {
        return Err(Error::format(path, format!("file ends after {skipped} bytes, inside the {n}-byte {what}")));
    }
    Ok(())
}

/// Reads exactly `count` samples of `scalar` in `endian` order, converting
/// them to `f32` chunk by chunk (so the file's bytes are never all held).
///
/// A short input gives "expected N bytes of sample data, found M".
pub(crate) fn read_samples(
    r: &mut impl Read,
    count: usize,
    scalar: Scalar,
    endian: Endian,
    path: &Path,
) -> Result<Vec<f32>> {
    const CHUNK_SAMPLES: usize = 1 << 16;
    let size = scalar.size_bytes();
    let expected = count as u128 * size as u128;
    let mut out = Vec::new();
    out.try_reserve_exact(count).map_err(|_| Error::format(path, format!("cannot allocate {count} samples")))?;
    let mut buf = vec![0u8; CHUNK_SAMPLES.min(count) * size];
    let mut found: u128 = 0;
    while out.len() < count {
        let want = (count - out.len()).min(CHUNK_SAMPLES) * size;
        let got = read_full(r, &mut buf[..want], path)?;
        found += got as u128;
        if got < want {
            return Err(Error::format(path, format!("expected {expected} bytes of sample data, found {found}")));
        }
        decode(&buf[..want], scalar, endian, &mut out);
    }
    Ok(out)
}

/// Refuses data after the expected `expected` bytes.
pub(crate) fn expect_end(r: &mut impl Read, expected: u64, path: &Path) -> Result<()> {
    let mut one = [0u8; 1];
    if read_full(r, &mut one, path)? > 0 {
        return Err(Error::format(
            path,
            format!("expected {expected} bytes of sample data, found more (trailing data)"),
        ));
    }
    Ok(())
}

fn decode(bytes: &[u8], scalar: Scalar, endian: Endian, out: &mut Vec<f32>) {
    fn each<const N: usize>(bytes: &[u8], out: &mut Vec<f32>, f: impl Fn([u8; N]) -> f32) {
        debug_assert_eq!(bytes.len() % N, 0);
        out.extend(bytes.chunks_exact(N).map(|c| {
            let mut a = [0u8; N];
            a.copy_from_slice(c);
            f(a)
        }));
    }
    macro_rules! conv {
        ($t:ty, $n:literal) => {
            match endian {
                Endian::Little => each::<$n>(bytes, out, |a| <$t>::from_le_bytes(a) as f32),
                Endian::Big => each::<$n>(bytes, out, |a| <$t>::from_be_bytes(a) as f32),
            }
        };
    }
    match scalar {
        Scalar::U8 => out.extend(bytes.iter().map(|&b| b as f32)),
        Scalar::I8 => out.extend(bytes.iter().map(|&b| b as i8 as f32)),
        Scalar::U16 => conv!(u16, 2),
        Scalar::I16 => conv!(i16, 2),
        Scalar::U32 => conv!(u32, 4),
        Scalar::I32 => conv!(i32, 4),
        Scalar::U64 => conv!(u64, 8),
        Scalar::I64 => conv!(i64, 8),
        Scalar::F32 => conv!(f32, 4),
        Scalar::F64 => conv!(f64, 8),
    }
}

/// [`Grid::new`] with its error rewritten to name the file.
pub(crate) fn make_grid(
    path: &Path,
    dims: [usize; 3],
    data: Vec<f32>,
    spacing: [f64; 3],
    origin: [f64; 3],
) -> Result<Grid> {
    Grid::new(dims, data, spacing, origin).map_err(|e| match e {
        Error::InvalidInput(msg) => Error::format(path, msg),
        other => other,
    })
}

/// Whether the file starts with the gzip magic bytes.
pub(crate) fn is_gzip(path: &Path) -> Result<bool> {
    let mut f = open(path)?;
    let mut magic = [0u8; 2];
    Ok(read_full(&mut f, &mut magic, path)? == 2 && magic == [0x1f, 0x8b])
}

/// Opens `path` for reading, naming it in the error.
pub(crate) fn open(path: &Path) -> Result<std::fs::File> {
    std::fs::File::open(path).map_err(|e| Error::io(path, e))
}

/// Samples of `grid` as little-endian `f32` bytes, written in chunks.
pub(crate) fn write_f32_le(w: &mut dyn std::io::Write, data: &[f32], path: &Path) -> Result<()> {
    let mut buf = Vec::with_capacity(4 << 16);
    for chunk in data.chunks(1 << 16) {
        buf.clear();
        for v in chunk {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        w.write_all(&buf).map_err(|e| Error::io(path, e))?;
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn dtype_parses_short_and_long_names() {
        for d in DType::ALL {
            assert_eq!(d.name().parse::<DType>().unwrap(), d);
            assert_eq!(d.long_name().parse::<DType>().unwrap(), d);
            assert_eq!(d.to_string().parse::<DType>().unwrap(), d);
        }
        assert_eq!("UINT16".parse::<DType>().unwrap(), DType::U16);
        assert_eq!(DType::F64.size_bytes(), 8);
        assert_eq!(DType::I16.size_bytes(), 2);
    }

    #[test]
    fn unknown_dtype_lists_valid_names() {
        let e = "u24".parse::<DType>().unwrap_err().to_string();
        assert!(e.contains("u24") && e.contains("u8, i8, u16") && e.contains("float64"), "{e}");
    }

    #[test]
    fn endian_parses() {
        assert_eq!("little".parse::<Endian>().unwrap(), Endian::Little);
        assert_eq!("Big".parse::<Endian>().unwrap(), Endian::Big);
        assert!("middle".parse::<Endian>().unwrap_err().to_string().contains("little, big"));
    }

    #[test]
    fn format_from_extension() {
        use VolumeFormat::*;
        let cases = [
            ("a.raw", Some(Raw)),
            ("a.RAW.GZ", Some(RawGz)),
            ("dir.x/a.dat", Some(Raw)),
            ("a.vol.gz", Some(RawGz)),
            ("a.bin", Some(Raw)),
            ("a.nrrd", Some(Nrrd)),
            ("a.nhdr", Some(Nhdr)),
            ("a.nii", Some(Nifti)),
            ("a.nii.gz", Some(NiftiGz)),
            ("a.npy", Some(Npy)),
            ("a.npy.gz", None),
            ("a.txt", None),
            ("raw", None),
        ];
        for (p, f) in cases {
            assert_eq!(VolumeFormat::from_path(Path::new(p)), f, "{p}");
        }
    }

    #[test]
    fn raw_without_description_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.raw");
        std::fs::write(&p, [0u8; 8]).unwrap();
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("v.raw") && e.contains("raw volumes need dims and dtype"), "{e}");
    }

    #[test]
    fn unknown_extension_lists_supported_or_reads_raw() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.xyz");
        std::fs::write(&p, [1u8, 2, 3, 4, 5, 6, 7, 8]).unwrap();
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("v.xyz") && e.contains(".nrrd") && e.contains(".npy"), "{e}");
        let g = load_volume(&p, Some(&RawDesc::new([2, 2, 2], DType::U8))).unwrap();
        assert_eq!(g.get(1, 1, 1), 8.0);
    }

    #[test]
    fn unknown_extension_with_gzip_magic_reads_gzip_raw() {
        use std::io::Write;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.xyz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(&[9u8; 8]).unwrap();
        std::fs::write(&p, enc.finish().unwrap()).unwrap();
        let g = load_volume(&p, Some(&RawDesc::new([2, 2, 2], DType::U8))).unwrap();
        assert_eq!(g.data(), &[9.0; 8]);
    }

    #[test]
    fn write_volume_refuses_unknown_extension() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::new([1, 1, 1], vec![1.0], [1.0; 3], [0.0; 3]).unwrap();
        let e = write_volume(&dir.path().join("v.png"), &g).unwrap_err().to_string();
        assert!(e.contains("v.png") && e.contains(".nrrd"), "{e}");
    }

    #[test]
    fn write_npy_f32_checks_shape() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.npy");
        assert!(write_npy_f32(&p, &[2, 3], &[0.0; 5]).is_err());
        write_npy_f32(&p, &[2, 3], &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        assert_eq!(npy.shape(), &[2, 3]);
        assert_eq!(npy.into_vec::<f32>().unwrap(), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn decode_handles_every_scalar_and_order() {
        let mut out = Vec::new();
        decode(&[0xff, 0x80], Scalar::I8, Endian::Little, &mut out);
        decode(&[0x01, 0x00], Scalar::U16, Endian::Big, &mut out);
        decode(&[0xff, 0xff, 0xff, 0xfe], Scalar::I32, Endian::Big, &mut out);
        decode(&(-3i64).to_le_bytes(), Scalar::I64, Endian::Little, &mut out);
        decode(&2.5f64.to_be_bytes(), Scalar::F64, Endian::Big, &mut out);
        assert_eq!(out, vec![-1.0, -128.0, 256.0, -2.0, -3.0, 2.5]);
    }
}
