//! Samples, from the file's bytes to the `f32` grid: the sample types every
//! reader understands ([`Scalar`]), the memory check made before anything
//! large is allocated, chunked decoding, and the grid built with the file
//! named in its errors.

use std::io::Read;
use std::path::Path;

use super::stream::read_full;
use super::{DType, Endian};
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
