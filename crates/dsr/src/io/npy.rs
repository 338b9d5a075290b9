//! NumPy `.npy` volumes, and the generic `float32` `.npy` writer used for
//! depth and normal buffers.
//!
//! The header is parsed by `npyz` and validated here (dtype, shape, memory
//! limit) before the samples are streamed and converted to `f32`.
//!
//! # Conventions
//! * A volume is a 3-D array of shape `(nz, ny, nx)`: in C order its last
//!   axis is fastest, so it maps onto a [`Grid`] of dims `[nx, ny, nz]` with
//!   no reordering (`grid.get(i, j, k) == a[k, j, i]`).
//! * Fortran-order arrays are transposed to that layout (same `a[k, j, i]`
//!   semantics), which briefly needs twice the memory.
//! * 1-D, 2-D and 4-D or higher arrays are refused, as are `bool`, `float16`,
//!   complex, string, object and structured dtypes. Integer types of 8 to 64
//!   bits, `float32` and `float64`, in either byte order, are accepted.
//! * The file has no spacing or origin: the grid gets spacing 1 and origin 0.
//! * Writers store little-endian `float32` in C order; a volume is written
//!   with shape `(nz, ny, nx)`.

use std::io::{BufReader, Read};
use std::path::Path;

use npyz::{NpyHeader, Order, TypeChar, WriterBuilder};

use super::{check_native_volume_size, make_grid, read_error, read_native, Endian, Scalar};
use crate::volume::{with_samples, Samples};
use crate::{Error, Grid, Result};

/// What the reader needs from a validated `.npy` header.
#[derive(Clone, Debug, PartialEq)]
pub struct NpyInfo {
    /// Samples per axis `[nx, ny, nz]` (the reversed shape).
    pub dims: [usize; 3],
    /// Byte order of the samples.
    pub endian: Endian,
    /// Whether the data is in Fortran (first axis fastest) order.
    pub fortran_order: bool,
    scalar: Scalar,
}

/// Reads a `.npy` file holding a 3-D numeric array.
///
/// # Errors
/// [`Error::Format`] naming the file for a malformed header, an unsupported
/// dtype or shape, missing data or a non-finite sample; [`Error::Io`] if it
/// cannot be read; [`Error::TooLarge`] past the memory limit.
pub fn read_file(path: &Path) -> Result<Grid> {
    read(BufReader::new(super::open(path)?), path)
}

/// Reads a `.npy` volume from `r` (at the start of the file); `path` names
/// it in errors.
///
/// # Errors
/// As [`read_file`].
pub fn read(mut r: impl Read, path: &Path) -> Result<Grid> {
    let header = NpyHeader::from_reader(&mut r).map_err(|e| match e.kind() {
        std::io::ErrorKind::InvalidData | std::io::ErrorKind::UnexpectedEof => {
            Error::format(path, format!("not a valid .npy file: {}", crate::error::first_line(&e)))
        }
        _ => read_error(path, e),
    })?;
    let info = validate_header(&header, path)?;
    check_native_volume_size(path, info.dims, info.scalar, if info.fortran_order { 2 } else { 1 })?;
    let count: usize = info.dims.iter().product();
    let data = read_native(&mut r, count, info.scalar, info.endian, path)?;
    let data =
        if info.fortran_order { with_samples!(&data, d => Samples::from(from_fortran(d, info.dims))) } else { data };
    make_grid(path, info.dims, data, [1.0; 3], [0.0; 3])
}

/// Checks a parsed header and extracts what the reader needs.
///
/// # Errors
/// [`Error::Format`] naming the file, for an unsupported dtype or shape.
pub fn validate_header(h: &NpyHeader, path: &Path) -> Result<NpyInfo> {
    let bad = |msg: String| Error::format(path, msg);
    let shape = h.shape();
    if shape.len() != 3 {
        return Err(bad(format!(
            "a {}-D array of shape {shape:?}; volumes must be 3-D arrays of shape (nz, ny, nx)",
            shape.len()
        )));
    }
    let npyz::DType::Plain(ts) = h.dtype() else {
        return Err(bad("structured or sub-array dtypes are not supported".into()));
    };
    let size = ts.size_field();
    let scalar = match (ts.type_char(), size) {
        (TypeChar::Uint, 1) => Scalar::U8,
        (TypeChar::Int, 1) => Scalar::I8,
        (TypeChar::Uint, 2) => Scalar::U16,
        (TypeChar::Int, 2) => Scalar::I16,
        (TypeChar::Uint, 4) => Scalar::U32,
        (TypeChar::Int, 4) => Scalar::I32,
        (TypeChar::Uint, 8) => Scalar::U64,
        (TypeChar::Int, 8) => Scalar::I64,
        (TypeChar::Float, 4) => Scalar::F32,
        (TypeChar::Float, 8) => Scalar::F64,
        (TypeChar::Bool, _) => {
            return Err(bad("bool arrays are not supported; convert to uint8 (a.astype(np.uint8))".into()))
        }
        _ => {
            return Err(bad(format!(
                "dtype {ts} is not supported (supported: int8..int64, uint8..uint64, float32, float64)"
            )))
        }
    };
    let endian = match ts.endianness() {
        npyz::Endianness::Big => Endian::Big,
        npyz::Endianness::Little | npyz::Endianness::Irrelevant => Endian::Little,
    };
    let mut dims = [0usize; 3];
    for (d, &s) in dims.iter_mut().zip(shape.iter().rev()) {
        *d = usize::try_from(s).map_err(|_| bad(format!("shape {shape:?} is too large")))?;
    }
    Ok(NpyInfo { dims, endian, fortran_order: h.order() == Order::Fortran, scalar })
}

/// Reorders samples of a Fortran-order array of shape `(nz, ny, nx)` (z
/// fastest) into the grid's x-fastest layout.
fn from_fortran<T: Copy>(data: &[T], [nx, ny, nz]: [usize; 3]) -> Vec<T> {
    let mut out = Vec::with_capacity(data.len());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                out.push(data[k + nz * (j + ny * i)]);
            }
        }
    }
    out
}

/// Writes `grid` as a `float32` array of shape `(nz, ny, nx)`; atomically.
///
/// # Errors
/// [`Error::Io`] if the file cannot be written.
pub fn write(path: &Path, grid: &Grid) -> Result<()> {
    crate::output::write_atomic(path, |w| encode(w, path, grid))
}

/// [`write`]'s bytes, into `w`; `path` names the file in errors.
pub(super) fn encode(w: &mut dyn std::io::Write, path: &Path, grid: &Grid) -> Result<()> {
    let [nx, ny, nz] = grid.dims();
    encode_f32(w, path, &[nz as u64, ny as u64, nx as u64], &grid.data())
}

/// Writes a C-order little-endian `float32` array of any `shape`; atomically.
///
/// # Errors
/// [`Error::InvalidInput`] if the product of `shape` differs from
/// `data.len()`; [`Error::Io`] if the file cannot be written.
pub fn write_f32(path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    check_shape(path, shape, data)?;
    crate::output::write_atomic(path, |w| encode_f32(w, path, shape, data))
}

/// Refuses a `shape` whose product is not `data.len()`.
pub(super) fn check_shape(path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    let n = shape.iter().try_fold(1u64, |n, &s| n.checked_mul(s));
    if n != Some(data.len() as u64) {
        return Err(Error::invalid(format!(
            "{}: shape {shape:?} does not match {} values",
            path.display(),
            data.len()
        )));
    }
    Ok(())
}

/// [`write_f32`]'s bytes, into `w`; `path` names the file in errors.
pub(super) fn encode_f32(w: &mut dyn std::io::Write, path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    check_shape(path, shape, data)?;
    let io = |e| Error::io(path, e);
    let ts: npyz::TypeStr = "<f4".parse().map_err(|e| Error::invalid(format!("internal: bad npy type string: {e}")))?;
    let mut writer =
        npyz::WriteOptions::<f32>::new().dtype(npyz::DType::Plain(ts)).shape(shape).writer(w).begin_nd().map_err(io)?;
    writer.extend(data.iter().copied()).map_err(io)?;
    writer.finish().map_err(io)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::super::load_volume;
    use super::*;

    fn npy_bytes<T: npyz::Serialize + Copy>(type_str: &str, shape: &[u64], order: Order, values: &[T]) -> Vec<u8> {
        let mut out = Vec::new();
        let ts: npyz::TypeStr = type_str.parse().unwrap();
        let mut w = npyz::WriteOptions::<T>::new()
            .dtype(npyz::DType::Plain(ts))
            .shape(shape)
            .order(order)
            .writer(&mut out)
            .begin_nd()
            .unwrap();
        w.extend(values.iter().copied()).unwrap();
        w.finish().unwrap();
        out
    }

    fn load(dir: &Path, name: &str, bytes: &[u8]) -> Result<Grid> {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        load_volume(&p, None)
    }

    #[test]
    fn a_header_that_is_not_a_literal_is_one_line() {
        let dir = tempfile::tempdir().unwrap();
        let dict = b"{'descr': '<f4', 'fortran_order': False, 'shape': (2*3, 4, 4), }";
        let mut header = dict.to_vec();
        header.resize(117, b' ');
        header.push(b'\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend((header.len() as u16).to_le_bytes());
        bytes.extend(&header);
        bytes.extend(vec![0u8; 6 * 16 * 4]);
        let p = dir.path().join("expr.npy");
        std::fs::write(&p, bytes).unwrap();
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("expr.npy: not a valid .npy file: ") && e.lines().count() == 1, "{e}");
    }

    #[test]
    fn c_order_shape_maps_to_x_fastest_dims() {
        let dir = tempfile::tempdir().unwrap();
        // shape (nz, ny, nx) = (4, 3, 2); a[k, j, i] = 100k + 10j + i
        let values: Vec<f32> =
            (0..4).flat_map(|k| (0..3).flat_map(move |j| (0..2).map(move |i| (100 * k + 10 * j + i) as f32))).collect();
        let g = load(dir.path(), "c.npy", &npy_bytes("<f4", &[4, 3, 2], Order::C, &values)).unwrap();
        assert_eq!(g.dims(), [2, 3, 4]);
        assert_eq!(g.get(1, 2, 3), 321.0);
        assert_eq!(g.data(), &values[..]);
    }

    #[test]
    fn fortran_order_is_transposed() {
        let dir = tempfile::tempdir().unwrap();
        let (nx, ny, nz) = (2, 3, 4);
        let mut values = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    values.push((100 * k + 10 * j + i) as f64); // first axis (k) fastest
                }
            }
        }
        let g = load(dir.path(), "f.npy", &npy_bytes("<f8", &[4, 3, 2], Order::Fortran, &values)).unwrap();
        assert_eq!(g.dims(), [2, 3, 4]);
        for (i, j, k) in [(0, 0, 0), (1, 2, 3), (1, 0, 2), (0, 1, 1)] {
            assert_eq!(g.get(i, j, k), (100 * k + 10 * j + i) as f32);
        }
    }

    #[test]
    fn several_dtypes_and_byte_orders() {
        let dir = tempfile::tempdir().unwrap();
        let s = [2, 1, 1];
        let cases: Vec<(&str, Vec<u8>, [f32; 2])> = vec![
            ("|u1", npy_bytes("|u1", &s, Order::C, &[255u8, 1]), [255.0, 1.0]),
            ("|i1", npy_bytes("|i1", &s, Order::C, &[-128i8, 1]), [-128.0, 1.0]),
            (">u2", npy_bytes(">u2", &s, Order::C, &[65535u16, 1]), [65535.0, 1.0]),
            ("<i2", npy_bytes("<i2", &s, Order::C, &[-300i16, 1]), [-300.0, 1.0]),
            (">i4", npy_bytes(">i4", &s, Order::C, &[-70000i32, 1]), [-70000.0, 1.0]),
            ("<u4", npy_bytes("<u4", &s, Order::C, &[70000u32, 1]), [70000.0, 1.0]),
            ("<i8", npy_bytes("<i8", &s, Order::C, &[-9i64, 1]), [-9.0, 1.0]),
            (">u8", npy_bytes(">u8", &s, Order::C, &[9u64, 1]), [9.0, 1.0]),
            (">f4", npy_bytes(">f4", &s, Order::C, &[0.25f32, 1.0]), [0.25, 1.0]),
            (">f8", npy_bytes(">f8", &s, Order::C, &[-0.5f64, 1.0]), [-0.5, 1.0]),
        ];
        for (name, bytes, want) in cases {
            let g = load(dir.path(), "t.npy", &bytes).unwrap();
            assert_eq!(&g.data()[..], &want, "{name}");
        }
    }

    #[test]
    fn wrong_rank_and_bool_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = load(dir.path(), "a.npy", &npy_bytes("<f4", &[2, 2], Order::C, &[0f32; 4])).unwrap_err().to_string();
        assert!(e.contains("a.npy") && e.contains("2-D") && e.contains("(nz, ny, nx)"), "{e}");
        let e = load(dir.path(), "b.npy", &npy_bytes("<f4", &[4], Order::C, &[0f32; 4])).unwrap_err().to_string();
        assert!(e.contains("1-D"), "{e}");
        let e =
            load(dir.path(), "c.npy", &npy_bytes("|b1", &[1, 1, 2], Order::C, &[true, false])).unwrap_err().to_string();
        assert!(e.contains("c.npy") && e.contains("bool"), "{e}");
    }

    #[test]
    fn truncated_and_junk_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut bytes = npy_bytes("<f4", &[2, 2, 2], Order::C, &[1f32; 8]);
        bytes.truncate(bytes.len() - 3);
        let e = load(dir.path(), "t.npy", &bytes).unwrap_err().to_string();
        assert!(e.contains("t.npy") && e.contains("expected 32 bytes") && e.contains("found 29"), "{e}");
        let e = load(dir.path(), "j.npy", b"not numpy at all").unwrap_err();
        assert!(matches!(e, Error::Format { .. }) && e.to_string().contains("j.npy"), "{e:?}");
    }

    #[test]
    fn huge_shape_is_refused_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        // A hand-written header (npyz's writer would insist on the data).
        let dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (100000, 100000, 100000), }";
        let mut text = format!("{dict:<117}\n").into_bytes();
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend((text.len() as u16).to_le_bytes());
        bytes.append(&mut text);
        let e = load(dir.path(), "h.npy", &bytes).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }) && e.to_string().contains("h.npy"), "{e}");
    }

    #[test]
    fn write_then_load_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::from_fn([5, 3, 2], [1.0; 3], [0.0; 3], |i, j, k| i as f32 * 1.5 - j as f32 + 1e-3 * k as f32)
            .unwrap();
        let p = dir.path().join("g.npy");
        super::super::write_volume(&p, &g).unwrap();
        let back = load_volume(&p, None).unwrap();
        assert_eq!(back, g);
        let bytes = std::fs::read(&p).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        assert_eq!(npy.shape(), &[2, 3, 5]);
        assert_eq!(npy.order(), Order::C);
    }
}
