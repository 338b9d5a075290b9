//! Headerless raw volumes (`.raw`, `.dat`, `.bin`, `.vol`) and their gzip
//! form (`.raw.gz`, ...).
//!
//! # Conventions
//! * The file holds `header_bytes` bytes to skip, then exactly
//!   `nx * ny * nz` samples of one [`DType`], x fastest, in the
//!   given byte order. Nothing else: a file (or, for gzip, a decompressed
//!   stream) that is shorter *or longer* is refused with
//!   "expected N bytes, found M", since a wrong size almost always means
//!   wrong dims or type.
//! * Gzip data is read through a limit of the expected size plus one byte, so
//!   a small file that expands without bound is refused without exhausting
//!   memory. Multi-member gzip (as `pigz` writes) is accepted.
//! * A file (or decompressed stream) with no `header_bytes` that starts like
//!   a format with a header (NRRD, NIfTI-1/2, NumPy) is refused saying so, so
//!   that a renamed `.nii` is not rendered with its header read as samples.
//! * The file has no spacing or origin: the grid gets spacing 1 and origin 0,
//!   which the caller overrides.
//! * [`write()`] stores little-endian `f32` with no header.

use std::io::{BufReader, Read};
use std::path::Path;

use flate2::read::MultiGzDecoder;

use super::{check_native_volume_size, expect_end, make_grid, read_native, skip_bytes, DType, Endian, Scalar};
use crate::{limits, Error, Grid, Result};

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

/// The format table's reader: [`read_file`], refusing a missing description.
pub(super) fn load(path: &Path, desc: Option<&RawDesc>, gzip: bool) -> Result<Grid> {
    let desc = desc.ok_or_else(|| {
        Error::format(path, "raw volumes need dims and dtype (they have no header to read them from)")
    })?;
    read_file(path, desc, gzip)
}

/// Reads a headerless raw file, gzip-compressed if `gzip`.
///
/// # Errors
/// [`Error::Format`] naming the file if its (decompressed) size is not
/// `header_bytes + dims * dtype size` or a sample is not finite;
/// [`Error::Io`] if it cannot be read; [`Error::TooLarge`] past the memory limit.
pub fn read_file(path: &Path, desc: &RawDesc, gzip: bool) -> Result<Grid> {
    let data_bytes = data_bytes(path, desc)?;
    if desc.header_bytes == 0 {
        refuse_other_format(path, gzip)?;
    }
    let file = super::open(path)?;
    if gzip {
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        // The memory limit first (its error says how to raise it), then
        // whether the file can hold the header and samples at all.
        check_native_volume_size(path, desc.dims, desc.dtype.into(), 1)?;
        let needed = desc.header_bytes as u128 + data_bytes as u128;
        super::check_gzip_holds(path, len, needed, "the header and samples")?;
        // Limit: the expected size plus one byte, to detect (not read) excess.
        let limit = desc.header_bytes.saturating_add(data_bytes).saturating_add(1);
        read(MultiGzDecoder::new(BufReader::new(file)).take(limit), desc, path)
    } else {
        // The size is known up front: check it before allocating anything.
        let found = file.metadata().map_err(|e| Error::io(path, e))?.len();
        let expected = desc.header_bytes as u128 + data_bytes as u128;
        if found as u128 != expected {
            return Err(Error::format(path, size_message(desc, expected, found)));
        }
        read(BufReader::new(file), desc, path)
    }
}

/// Reads a raw volume from `r`, which starts at the beginning of the
/// (decompressed) file; `path` names it in errors.
///
/// # Errors
/// As [`read_file`]; a short or long stream gives "expected N bytes of sample
/// data, found M" / "found more".
pub fn read(mut r: impl Read, desc: &RawDesc, path: &Path) -> Result<Grid> {
    let data_bytes = data_bytes(path, desc)?;
    check_native_volume_size(path, desc.dims, desc.dtype.into(), 1)?;
    skip_bytes(&mut r, desc.header_bytes, path, "header")?;
    let count = desc.dims.iter().product();
    let data = read_native(&mut r, count, Scalar::from(desc.dtype), desc.endian, path)?;
    expect_end(&mut r, data_bytes, path)?;
    make_grid(path, desc.dims, data, [1.0; 3], [0.0; 3])
}

/// Writes `grid`'s samples as little-endian `f32`, no header, gzip-compressed
/// if `gzip`; atomically.
///
/// # Errors
/// [`Error::Io`] if the file cannot be written.
pub fn write(path: &Path, grid: &Grid, gzip: bool) -> Result<()> {
    crate::output::write_atomic(path, |w| encode(w, path, grid, gzip))
}

/// [`write`]'s bytes, into `w`; `path` names the file in errors.
pub(super) fn encode(w: &mut dyn std::io::Write, path: &Path, grid: &Grid, gzip: bool) -> Result<()> {
    super::write_maybe_gzip(w, gzip, path, |w| super::write_f32_le(w, &grid.data(), path))
}

/// Longest header [`sniff`] looks at: NIfTI-1's 348 bytes.
const SNIFF_BYTES: usize = 348;

/// Refuses a file whose first bytes (decompressed if `gzip`) are another
/// format's magic, naming that format and the extension that reads it.
fn refuse_other_format(path: &Path, gzip: bool) -> Result<()> {
    let mut head = vec![0u8; SNIFF_BYTES];
    let file = super::open(path)?;
    let n = if gzip {
        super::stream::read_full(&mut MultiGzDecoder::new(BufReader::new(file)), &mut head, path)?
    } else {
        super::stream::read_full(&mut BufReader::new(file), &mut head, path)?
    };
    match sniff(&head[..n]) {
        Some((what, ext)) => Err(Error::format(
            path,
            format!(
                "this is {what}, not headerless raw data; name it {ext}{} so that its header is read \
                 (and give no dims or dtype)",
                if gzip { ".gz" } else { "" }
            ),
        )),
        None => Ok(()),
    }
}

/// The format whose magic bytes start `head`, and its extension.
fn sniff(head: &[u8]) -> Option<(&'static str, &'static str)> {
    let i32_at = |at: usize| -> Option<[i32; 2]> {
        let b: [u8; 4] = head.get(at..at + 4)?.try_into().ok()?;
        Some([i32::from_le_bytes(b), i32::from_be_bytes(b)])
    };
    if head.starts_with(b"NRRD000") {
        return Some(("an NRRD file (it starts with \"NRRD000\")", ".nrrd"));
    }
    if head.starts_with(b"\x93NUMPY") {
        return Some(("a NumPy array file (it starts with \"\\x93NUMPY\")", ".npy"));
    }
    if i32_at(0)?.contains(&348) && matches!(head.get(344..348), Some(b"n+1\0") | Some(b"ni1\0")) {
        return Some(("a NIfTI-1 file (its header size is 348 and its magic \"n+1\" or \"ni1\")", ".nii"));
    }
    if i32_at(0)?.contains(&540) && matches!(head.get(4..8), Some(b"n+2\0") | Some(b"ni2\0")) {
        return Some(("a NIfTI-2 file (its header size is 540 and its magic \"n+2\")", ".nii"));
    }
    None
}

/// Bytes of sample data `desc` implies (overflow-safe).
fn data_bytes(path: &Path, desc: &RawDesc) -> Result<u64> {
    if desc.dims.contains(&0) {
        return Err(Error::format(path, format!("raw dims {:?} contain a zero", desc.dims)));
    }
    let overflow = || Error::format(path, format!("raw dims {:?} overflow", desc.dims));
    let n = limits::checked_bytes(&desc.dims, desc.dtype.size_bytes(), "raw volume").map_err(|_| overflow())?;
    u64::try_from(n).map_err(|_| overflow())
}

fn size_message(desc: &RawDesc, expected: u128, found: u64) -> String {
    let [nx, ny, nz] = desc.dims;
    let header = match desc.header_bytes {
        0 => String::new(),
        h => format!("{h} header bytes + "),
    };
    format!(
        "expected {expected} bytes ({header}{nx}x{ny}x{nz} {} samples), found {found}{}",
        desc.dtype,
        if (found as u128) < expected {
            " (truncated file, or wrong dims/dtype?)"
        } else {
            " (wrong dims/dtype or header bytes?)"
        }
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::super::load_volume;
    use super::*;
    use std::io::Write;

    /// Encodes `values` as `dtype` in `endian` order.
    fn encode(values: &[f64], dtype: DType, endian: Endian) -> Vec<u8> {
        let mut out = Vec::new();
        macro_rules! put {
            ($t:ty) => {
                for &v in values {
                    let x = v as $t;
                    out.extend_from_slice(&match endian {
                        Endian::Little => x.to_le_bytes(),
                        Endian::Big => x.to_be_bytes(),
                    });
                }
            };
        }
        match dtype {
            DType::U8 => put!(u8),
            DType::I8 => put!(i8),
            DType::U16 => put!(u16),
            DType::I16 => put!(i16),
            DType::U32 => put!(u32),
            DType::I32 => put!(i32),
            DType::F32 => put!(f32),
            DType::F64 => put!(f64),
        }
        out
    }

    fn values_for(dtype: DType) -> Vec<f64> {
        let signed = matches!(dtype, DType::I8 | DType::I16 | DType::I32 | DType::F32 | DType::F64);
        let big = match dtype {
            DType::U8 => 255.0,
            DType::I8 => 127.0,
            DType::U16 => 65535.0,
            DType::I16 => 32767.0,
            _ => 1.0e6,
        };
        let mut v: Vec<f64> = (0..24).map(|i| i as f64).collect();
        v[1] = big;
        if signed {
            v[2] = -big;
            v[3] = -1.0;
        }
        if matches!(dtype, DType::F32 | DType::F64) {
            v[4] = 0.5;
        }
        v
    }

    #[test]
    fn every_dtype_and_byte_order_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        for dtype in DType::ALL {
            for endian in [Endian::Little, Endian::Big] {
                let values = values_for(dtype);
                let p = dir.path().join(format!("v_{dtype}_{endian}.raw"));
                std::fs::write(&p, encode(&values, dtype, endian)).unwrap();
                let desc = RawDesc { dims: [2, 3, 4], dtype, endian, header_bytes: 0 };
                let g = load_volume(&p, Some(&desc)).unwrap();
                let want: Vec<f32> = values.iter().map(|&v| v as f32).collect();
                assert_eq!(g.data(), &want[..], "{dtype} {endian}");
                // the types a grid keeps, i8 widened to i16, the rest f32
                let stored = match dtype {
                    DType::U8 | DType::U16 | DType::I16 => dtype,
                    DType::I8 => DType::I16,
                    _ => DType::F32,
                };
                assert_eq!(g.dtype(), stored, "{dtype} {endian}");
                assert_eq!(g.dims(), [2, 3, 4]);
                assert_eq!(g.spacing().to_array(), [1.0; 3]);
            }
        }
    }

    #[test]
    fn header_bytes_are_skipped() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("h.raw");
        let mut bytes = b"HEADER".to_vec();
        bytes.extend(encode(&[1.0, 2.0], DType::U16, Endian::Big));
        std::fs::write(&p, bytes).unwrap();
        let desc = RawDesc { dims: [2, 1, 1], dtype: DType::U16, endian: Endian::Big, header_bytes: 6 };
        assert_eq!(&load_volume(&p, Some(&desc)).unwrap().data()[..], &[1.0, 2.0]);
    }

    #[test]
    fn truncated_file_says_expected_and_found() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.raw");
        std::fs::write(&p, [0u8; 15]).unwrap();
        let desc = RawDesc::new([2, 2, 2], DType::U16);
        let e = load_volume(&p, Some(&desc)).unwrap_err().to_string();
        assert!(e.contains("t.raw") && e.contains("expected 16 bytes") && e.contains("found 15"), "{e}");
    }

    #[test]
    fn too_long_file_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("l.raw");
        std::fs::write(&p, [0u8; 17]).unwrap();
        let e = load_volume(&p, Some(&RawDesc::new([2, 2, 2], DType::U16))).unwrap_err().to_string();
        assert!(e.contains("expected 16 bytes") && e.contains("found 17"), "{e}");
    }

    fn gzip(bytes: &[u8]) -> Vec<u8> {
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(bytes).unwrap();
        enc.finish().unwrap()
    }

    #[test]
    fn gzip_raw_reads_and_checks_size() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.raw.gz");
        let values: Vec<f64> = (0..8).map(|i| i as f64 - 4.0).collect();
        std::fs::write(&p, gzip(&encode(&values, DType::I16, Endian::Little))).unwrap();
        let desc = RawDesc::new([2, 2, 2], DType::I16);
        let g = load_volume(&p, Some(&desc)).unwrap();
        assert_eq!(&g.data()[..], &[-4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]);

        std::fs::write(&p, gzip(&[0u8; 15])).unwrap();
        let e = load_volume(&p, Some(&desc)).unwrap_err().to_string();
        assert!(e.contains("v.raw.gz") && e.contains("expected 16 bytes") && e.contains("found 15"), "{e}");

        std::fs::write(&p, gzip(&[0u8; 17])).unwrap();
        let e = load_volume(&p, Some(&desc)).unwrap_err().to_string();
        assert!(e.contains("expected 16 bytes") && e.contains("found more"), "{e}");
    }

    #[test]
    fn gzip_bomb_is_not_read_to_the_end() {
        // 64 MiB of zeros compress to ~64 KiB; the reader must stop after 9 bytes.
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bomb.raw.gz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        let zeros = vec![0u8; 1 << 20];
        for _ in 0..64 {
            enc.write_all(&zeros).unwrap();
        }
        std::fs::write(&p, enc.finish().unwrap()).unwrap();
        let e = load_volume(&p, Some(&RawDesc::new([2, 2, 2], DType::U8))).unwrap_err().to_string();
        assert!(e.contains("found more"), "{e}");
    }

    #[test]
    fn corrupt_gzip_is_a_format_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.raw.gz");
        let mut bytes = gzip(&[1u8; 64]);
        let n = bytes.len();
        bytes[n / 2] ^= 0xff;
        bytes.truncate(n - 4);
        std::fs::write(&p, bytes).unwrap();
        let e = load_volume(&p, Some(&RawDesc::new([4, 4, 4], DType::U8))).unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "{e:?}");
    }

    #[test]
    fn huge_dims_are_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("h.raw.gz");
        std::fs::write(&p, gzip(&[0u8; 8])).unwrap();
        let desc = RawDesc::new([100_000, 100_000, 100_000], DType::F32);
        let e = load_volume(&p, Some(&desc)).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
        assert!(e.to_string().contains("h.raw.gz"), "{e}");
        let desc = RawDesc::new([usize::MAX, usize::MAX, 2], DType::F32);
        assert!(load_volume(&p, Some(&desc)).unwrap_err().to_string().contains("overflow"));
    }

    #[test]
    fn missing_file_is_an_io_error_naming_it() {
        let e = load_volume(Path::new("/nonexistent/v.raw"), Some(&RawDesc::new([1, 1, 1], DType::U8))).unwrap_err();
        assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("/nonexistent/v.raw"), "{e}");
    }

    #[test]
    fn nan_sample_loads_and_infinite_sample_is_refused_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("n.raw");
        std::fs::write(&p, encode(&[1.0, f64::NAN], DType::F32, Endian::Little)).unwrap();
        let g = load_volume(&p, Some(&RawDesc::new([2, 1, 1], DType::F32))).unwrap();
        assert_eq!((g.nan_count(), g.data()[0]), (1, 1.0));
        std::fs::write(&p, encode(&[1.0, f64::NEG_INFINITY], DType::F32, Endian::Little)).unwrap();
        let e = load_volume(&p, Some(&RawDesc::new([2, 1, 1], DType::F32))).unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "{e:?}");
        assert!(e.to_string().contains("n.raw") && e.to_string().contains("(1, 0, 0)"), "{e}");
    }

    #[test]
    fn r14_raw_that_is_really_nifti_nrrd_or_npy_says_so() {
        let dir = tempfile::tempdir().unwrap();
        let mut nifti = vec![0u8; 352];
        nifti[0..4].copy_from_slice(&348i32.to_le_bytes());
        nifti[344..348].copy_from_slice(b"n+1\0");
        nifti.extend([0u8; 8]);
        let mut nifti2 = 540i32.to_be_bytes().to_vec();
        nifti2.extend(b"n+2\0");
        nifti2.extend([0u8; 600]);
        let nrrd = b"NRRD0004\ntype: uchar\n\n12345678".to_vec();
        let npy = b"\x93NUMPY\x01\x00rest of it".to_vec();
        let desc = RawDesc::new([2, 2, 2], DType::U8);
        for (name, bytes, what, ext) in [
            ("n1.raw", &nifti, "NIfTI-1", ".nii"),
            ("n2.dat", &nifti2, "NIfTI-2", ".nii"),
            ("h.raw", &nrrd, "NRRD", ".nrrd"),
            ("a.bin", &npy, "NumPy", ".npy"),
        ] {
            let p = dir.path().join(name);
            std::fs::write(&p, bytes).unwrap();
            let e = load_volume(&p, Some(&desc)).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains(what) && e.contains(&format!("name it {ext} ")), "{e}");
            let pz = dir.path().join(format!("{name}.gz"));
            std::fs::write(&pz, gzip(bytes)).unwrap();
            let e = load_volume(&pz, Some(&desc)).unwrap_err().to_string();
            assert!(e.contains(what) && e.contains(&format!("name it {ext}.gz ")), "{e}");
        }
        // a header skip says the caller knows: the samples after it are read
        let p = dir.path().join("n1.raw");
        let skip = RawDesc { header_bytes: 352, ..desc };
        assert_eq!(&load_volume(&p, Some(&skip)).unwrap().data()[..], &[0.0; 8]);
        // 348 at the start without the magic is just data
        std::fs::write(&p, &nifti[..8]).unwrap();
        assert!(load_volume(&p, Some(&desc)).is_ok());
    }

    #[test]
    fn write_then_load_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::from_fn([3, 4, 5], [1.0; 3], [0.0; 3], |i, j, k| i as f32 * 0.25 - j as f32 + 7.0 * k as f32)
            .unwrap();
        for name in ["g.raw", "g.raw.gz"] {
            let p = dir.path().join(name);
            super::super::write_volume(&p, &g).unwrap();
            let back = load_volume(&p, Some(&RawDesc::new([3, 4, 5], DType::F32))).unwrap();
            assert_eq!(back, g, "{name}");
        }
    }

    #[test]
    fn r15_gzip_header_bytes_are_bounded_by_the_file_length() {
        use std::io::Write as _;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.raw.gz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(&[1u8; 8]).unwrap();
        std::fs::write(&p, enc.finish().unwrap()).unwrap();
        let desc = RawDesc { header_bytes: 1 << 50, ..RawDesc::new([2, 2, 2], DType::U8) };
        let e = read_file(&p, &desc, true).unwrap_err().to_string();
        assert!(e.contains("v.raw.gz") && e.contains("gzip data can hold"), "{e}");
        assert_eq!(read_file(&p, &RawDesc::new([2, 2, 2], DType::U8), true).unwrap().get(1, 1, 1), 1.0);
    }
}
