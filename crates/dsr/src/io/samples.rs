//! Samples, from the file's bytes to the grid: the sample types every
//! reader understands ([`Scalar`]), the memory check made before anything
//! large is allocated, chunked decoding (to `f32`, or with
//! [`read_native`] to the stored type the grid keeps: u8, i16, u16, f32),
//! and the grid built with the file named in its errors.

use std::io::Read;
use std::path::Path;

use super::stream::read_full;
use super::{DType, Endian};
use crate::volume::Samples;
use crate::{limits, Error, Grid, Result};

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

    /// Bytes per sample in a grid read by [`read_native`]: the file's
    /// size for the types a grid keeps (u8, i16, u16, f32), 4 (`f32`) for
    /// the others.
    pub(crate) fn stored_bytes(self) -> usize {
        match self {
            Scalar::U8 => 1,
            // i8 widened to i16 (a grid has no i8 storage)
            Scalar::I8 | Scalar::U16 | Scalar::I16 => 2,
            _ => 4,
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
    check_size(path, dims, scalar, 4, copies)
}

/// [`check_volume_size`] for a reader that keeps the file's type
/// ([`read_native`]): `copies` buffers of [`Scalar::stored_bytes`] per sample.
pub(crate) fn check_native_volume_size(path: &Path, dims: [usize; 3], scalar: Scalar, copies: u32) -> Result<u64> {
    check_size(path, dims, scalar, scalar.stored_bytes(), copies)
}

/// The check of [`check_volume_size`] with `stored` bytes per grid sample
/// (for a reader whose grid type is neither `f32` nor the file's own).
pub(crate) fn check_size(path: &Path, dims: [usize; 3], scalar: Scalar, stored: usize, copies: u32) -> Result<u64> {
    let what = format!("{}: a {}x{}x{} volume", path.display(), dims[0], dims[1], dims[2]);
    if dims.contains(&0) {
        return Err(Error::format(path, format!("volume dims {dims:?} contain a zero")));
    }
    let overflow = |_| Error::format(path, format!("volume dims {dims:?} overflow"));
    let file_bytes = limits::checked_bytes(&dims, scalar.size_bytes(), "volume").map_err(overflow)?;
    let grid_bytes = limits::checked_bytes(&dims, stored, "volume").map_err(overflow)?;
    limits::check_allocation(grid_bytes.saturating_mul(copies.into()), &what)?;
    // Guaranteed to fit now (the limit is a u64), but do not rely on it silently.
    u64::try_from(file_bytes).map_err(|_| Error::format(path, format!("volume dims {dims:?} overflow")))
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
    read_chunked(r, count, scalar.size_bytes(), path, |b, out| decode(b, scalar, endian, out))
}

/// [`read_samples`], keeping the file's type where a grid can store it
/// (u8, i16, u16, f32; see [`Samples`]) and converting the others to `f32`.
pub(crate) fn read_native(
    r: &mut impl Read,
    count: usize,
    scalar: Scalar,
    endian: Endian,
    path: &Path,
) -> Result<Samples> {
    fn typed<T, const N: usize>(
        r: &mut impl Read,
        count: usize,
        path: &Path,
        endian: Endian,
        le: fn([u8; N]) -> T,
        be: fn([u8; N]) -> T,
    ) -> Result<Vec<T>> {
        let f = match endian {
            Endian::Little => le,
            Endian::Big => be,
        };
        read_chunked(r, count, N, path, |bytes, out| each::<T, N>(bytes, out, f))
    }
    Ok(match scalar {
        Scalar::U8 => Samples::U8(read_chunked(r, count, 1, path, |b, out| out.extend_from_slice(b))?),
        Scalar::I16 => Samples::I16(typed(r, count, path, endian, i16::from_le_bytes, i16::from_be_bytes)?),
        Scalar::U16 => Samples::U16(typed(r, count, path, endian, u16::from_le_bytes, u16::from_be_bytes)?),
        Scalar::I8 => Samples::I16(read_i8_as_i16(r, count, path)?),
        _ => Samples::F32(read_samples(r, count, scalar, endian, path)?),
    })
}

/// Reads exactly `count` signed bytes, widened to `i16` chunk by chunk (a
/// grid has no `i8` storage; `i16` holds every value exactly in half the
/// bytes of `f32`).
fn read_i8_as_i16(r: &mut impl Read, count: usize, path: &Path) -> Result<Vec<i16>> {
    read_chunked(r, count, 1, path, |b, out| out.extend(b.iter().map(|&v| i16::from(v as i8))))
}

/// An empty vector with room for `count` samples; "cannot allocate N
/// samples", naming `path`, if there is none.
pub(crate) fn room_for<T>(count: usize, path: &Path) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(count).map_err(|_| Error::format(path, format!("cannot allocate {count} samples")))?;
    Ok(v)
}

/// Empty samples with room for `count` of `scalar`: in its own type for
/// u8, i16 and u16, i8 as i16 (as [`Scalar::stored_bytes`] counts it), as
/// `f32` for the others.
pub(crate) fn empty_samples(scalar: Scalar, count: usize, path: &Path) -> Result<Samples> {
    Ok(match scalar {
        Scalar::U8 => Samples::U8(room_for(count, path)?),
        Scalar::I8 | Scalar::I16 => Samples::I16(room_for(count, path)?),
        Scalar::U16 => Samples::U16(room_for(count, path)?),
        _ => Samples::F32(room_for(count, path)?),
    })
}

/// Reads exactly `count` samples of `size` bytes, handing the bytes to
/// `decode` chunk by chunk, which appends the samples to the output.
fn read_chunked<T>(
    r: &mut impl Read,
    count: usize,
    size: usize,
    path: &Path,
    mut decode: impl FnMut(&[u8], &mut Vec<T>),
) -> Result<Vec<T>> {
    const CHUNK_SAMPLES: usize = 1 << 16;
    let expected = count as u128 * size as u128;
    let mut out = room_for(count, path)?;
    let mut buf = vec![0u8; CHUNK_SAMPLES.min(count) * size];
    let mut found: u128 = 0;
    while out.len() < count {
        let want = (count - out.len()).min(CHUNK_SAMPLES) * size;
        let got = read_full(r, &mut buf[..want], path)?;
        found += got as u128;
        if got < want {
            return Err(Error::format(path, format!("expected {expected} bytes of sample data, found {found}")));
        }
        decode(&buf[..want], &mut out);
    }
    Ok(out)
}

/// Appends the samples of `bytes`, `N` bytes each, decoded by `f`.
fn each<T, const N: usize>(bytes: &[u8], out: &mut Vec<T>, f: impl Fn([u8; N]) -> T) {
    debug_assert_eq!(bytes.len() % N, 0);
    out.extend(bytes.chunks_exact(N).map(|c| {
        let mut a = [0u8; N];
        a.copy_from_slice(c);
        f(a)
    }));
}

fn decode(bytes: &[u8], scalar: Scalar, endian: Endian, out: &mut Vec<f32>) {
    macro_rules! conv {
        ($t:ty, $n:literal) => {
            match endian {
                Endian::Little => each::<f32, $n>(bytes, out, |a| <$t>::from_le_bytes(a) as f32),
                Endian::Big => each::<f32, $n>(bytes, out, |a| <$t>::from_be_bytes(a) as f32),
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

/// [`Grid::from_samples`] with its error rewritten to name the file.
pub(crate) fn make_grid(
    path: &Path,
    dims: [usize; 3],
    data: impl Into<Samples>,
    spacing: [f64; 3],
    origin: [f64; 3],
) -> Result<Grid> {
    Grid::from_samples(dims, data, spacing, origin).map_err(|e| match e {
        Error::InvalidInput(msg) => Error::format(path, msg),
        other => other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
