//! A grid's samples in the file's own type ([`Samples`]: u8, i16, u16 or
//! f32), the [`Sample`] trait the hot paths are generic over, and
//! `with_samples!`, which matches once on the type
//! and runs a generic body on the typed slice (one match per pass, per hit
//! or per cell test, never per sample).
//!
//! Every stored type converts to `f32` exactly (integers of at most 24
//! bits), and from there to `f64` exactly, so a value interpolated from
//! integer samples is bit for bit the one interpolated from the same
//! samples given as `f32`.

use std::borrow::Cow;

use crate::io::DType;

/// The sample vector of a grid, x fastest, in one of the stored types.
#[derive(Clone, Debug)]
pub enum Samples {
    /// Unsigned 8-bit samples.
    U8(Vec<u8>),
    /// Signed 16-bit samples.
    I16(Vec<i16>),
    /// Unsigned 16-bit samples.
    U16(Vec<u16>),
    /// Single-precision samples (every other file type converts to these).
    F32(Vec<f32>),
}

/// Runs `$body` with `$d` bound to the typed slice (`&[u8]`, `&[i16]`,
/// `&[u16]` or `&[f32]`) of `$samples` (a `&Samples`): the body is compiled
/// once per type.
macro_rules! with_samples {
    ($samples:expr, $d:ident => $body:expr) => {
        match $samples {
            $crate::volume::Samples::U8(v) => {
                let $d: &[u8] = v;
                $body
            }
            $crate::volume::Samples::I16(v) => {
                let $d: &[i16] = v;
                $body
            }
            $crate::volume::Samples::U16(v) => {
                let $d: &[u16] = v;
                $body
            }
            $crate::volume::Samples::F32(v) => {
                let $d: &[f32] = v;
                $body
            }
        }
    };
}

pub(crate) use with_samples;

mod sealed {
    pub trait Sealed {}
    impl Sealed for u8 {}
    impl Sealed for i16 {}
    impl Sealed for u16 {}
    impl Sealed for f32 {}
}

/// A stored sample type: converts exactly to `f32` and `f64`.
pub trait Sample: Copy + Send + Sync + PartialOrd + std::fmt::Debug + 'static + sealed::Sealed {
    /// The type's name in files and scenes.
    const DTYPE: DType;
    /// The value as `f32` (exact).
    fn to_f32(self) -> f32;
    /// The value as `f64` (exact; the same as `self.to_f32() as f64`).
    fn to_f64(self) -> f64;
    /// Whether the sample is NaN ("no data"; never for an integer).
    fn is_nan(self) -> bool;
    /// `self.to_f64() - other.to_f64()`, bit for bit (for integers the
    /// difference is taken in `i32`, exact, and converted once).
    fn minus(self, other: Self) -> f64;
    /// The greatest value of the type at most `iso` (finite), so that
    /// `v > t` exactly when `v.to_f64() > iso`; `None` when every value is
    /// above `iso`. For `f32`, `-inf` below every finite value.
    fn at_most(iso: f64) -> Option<Self>;
}

macro_rules! integer_sample {
    ($t:ty, $d:ident) => {
        // an integer is above `iso` exactly when it is above `floor(iso)`
        impl Sample for $t {
            const DTYPE: DType = DType::$d;
            #[inline(always)]
            fn to_f32(self) -> f32 {
                f32::from(self)
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                f64::from(self)
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                false
            }
            #[inline(always)]
            fn minus(self, other: Self) -> f64 {
                f64::from(i32::from(self) - i32::from(other))
            }
            fn at_most(iso: f64) -> Option<Self> {
                let t = iso.floor();
                // in range, `t` converts exactly; past the top, the top
                (t >= f64::from(<$t>::MIN)).then(|| t.min(f64::from(<$t>::MAX)) as $t)
            }
        }
    };
}

integer_sample!(u8, U8);
integer_sample!(i16, I16);
integer_sample!(u16, U16);

impl Sample for f32 {
    const DTYPE: DType = DType::F32;
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
    #[inline(always)]
    fn minus(self, other: Self) -> f64 {
        f64::from(self) - f64::from(other)
    }
    fn at_most(iso: f64) -> Option<Self> {
        // the next f32 up is above `iso`; NaN is neither
        let t = iso as f32;
        Some(if f64::from(t) > iso { t.next_down() } else { t })
    }
}

impl Samples {
    /// The stored type.
    pub fn dtype(&self) -> DType {
        match self {
            Samples::U8(_) => DType::U8,
            Samples::I16(_) => DType::I16,
            Samples::U16(_) => DType::U16,
            Samples::F32(_) => DType::F32,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        with_samples!(self, d => d.len())
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes of the allocated buffer.
    pub fn memory_bytes(&self) -> usize {
        match self {
            Samples::U8(v) => v.capacity(),
            Samples::I16(v) => v.capacity() * 2,
            Samples::U16(v) => v.capacity() * 2,
            Samples::F32(v) => v.capacity() * 4,
        }
    }

    /// Sample `n` as `f32`.
    #[inline]
    pub fn get(&self, n: usize) -> f32 {
        with_samples!(self, d => d[n].to_f32())
    }

    /// The samples as `f32`: borrowed for `f32` samples, converted (a copy)
    /// otherwise.
    pub fn to_f32(&self) -> Cow<'_, [f32]> {
        match self {
            Samples::F32(v) => Cow::Borrowed(v),
            other => Cow::Owned(with_samples!(other, d => d.iter().map(|v| v.to_f32()).collect())),
        }
    }

    /// The samples as an `f32` vector (no copy for `f32` samples).
    pub fn into_f32(self) -> Vec<f32> {
        match self {
            Samples::F32(v) => v,
            other => other.to_f32().into_owned(),
        }
    }
}

impl From<Vec<u8>> for Samples {
    fn from(v: Vec<u8>) -> Self {
        Samples::U8(v)
    }
}

impl From<Vec<i16>> for Samples {
    fn from(v: Vec<i16>) -> Self {
        Samples::I16(v)
    }
}

impl From<Vec<u16>> for Samples {
    fn from(v: Vec<u16>) -> Self {
        Samples::U16(v)
    }
}

impl From<Vec<f32>> for Samples {
    fn from(v: Vec<f32>) -> Self {
        Samples::F32(v)
    }
}

impl PartialEq for Samples {
    /// Equal when the values are, whatever the stored types (compared as `f32`).
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len()
            && with_samples!(self, a => with_samples!(other, b => {
                a.iter().zip(b).all(|(x, y)| x.to_f32() == y.to_f32())
            }))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn conversions_are_exact_and_equality_is_by_value() {
        let a = Samples::from(vec![0u16, 65535, 7]);
        let b = Samples::from(vec![0.0f32, 65535.0, 7.0]);
        assert_eq!(a, b);
        assert_eq!((a.dtype(), b.dtype()), (DType::U16, DType::F32));
        assert_eq!(a.get(1), 65535.0);
        assert_eq!(Samples::from(vec![-32768i16]).to_f32()[0], -32768.0);
        assert!(matches!(b.to_f32(), Cow::Borrowed(_)));
        assert_eq!(a.memory_bytes(), 6);
        assert_ne!(a, Samples::from(vec![0u8, 255, 7]));
        assert_eq!((0u16.minus(65535), (-32768i16).minus(32767), 3u8.minus(200)), (-65535.0, -65535.0, -197.0));
    }

    /// `v > at_most(iso)` (all true for `None`) is `v.to_f64() > iso`.
    fn check_at_most<S: Sample>(values: &[S]) {
        let isos =
            [-1e9, -40000.0, -32768.5, -32768.0, -1.0, -0.5, 0.0, 0.25, 1.0, 20.0, 254.5, 255.0, 255.5, 65535.0, 1e9];
        for iso in isos {
            for &v in values {
                let above = S::at_most(iso).is_none_or(|t| v > t);
                assert_eq!(above, v.to_f64() > iso, "{v:?} against {iso}");
            }
        }
    }

    #[test]
    fn at_most_gives_the_f64_verdict() {
        check_at_most(&[0u8, 1, 20, 21, 254, 255]);
        check_at_most(&[i16::MIN, -32767, -1, 0, 1, 20, 255, 256, i16::MAX]);
        check_at_most(&[0u16, 1, 255, 256, 65534, 65535]);
        check_at_most(&[f32::MIN, -1.0, -0.0, 0.0, 0.25, 0.2500001, 20.0, 255.0, 65535.0, f32::MAX, f32::NAN]);
    }
}
