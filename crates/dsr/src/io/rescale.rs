//! Rescaled samples (`stored * slope + intercept`: NIfTI's `scl_slope` and
//! `scl_inter`, DICOM's RescaleSlope and RescaleIntercept) in the
//! narrowest stored type that holds them exactly.
//!
//! * Slope 1 and intercept 0: the samples as stored.
//! * Slope 1 and an integer intercept, on integer samples: shifted into
//!   `i16` when every shifted value fits (CT: `u16` or `i16` stored,
//!   intercept -1024); the shift is exact in integers.
//! * Otherwise `f32`, `(stored as f64 * slope + intercept) as f32`, the
//!   values the `f32` readers always gave.
//!
//! Every shifted value is an integer well inside `f32`'s 24 bits, so the
//! `i16` sample converts to the same `f32` the formula gives.

use super::samples::{empty_samples, room_for};
use super::Scalar;
use crate::volume::{with_samples, Sample, Samples};
use crate::Result;
use std::path::Path;

/// The intercept as an integer when the rescale is a pure shift (slope 1,
/// integer intercept).
pub(crate) fn integer_shift(slope: f64, intercept: f64) -> Option<i64> {
    (slope == 1.0 && intercept.fract() == 0.0 && intercept.abs() <= 1.0e9).then_some(intercept as i64)
}

/// `values` plus `shift` as `i16` when every one fits (for 16-bit values
/// the buffer is reused), else `values` back.
fn shifted<T: Copy + Into<i64>>(values: Vec<T>, shift: i64) -> std::result::Result<Vec<i16>, Vec<T>> {
    if values.iter().all(|&v| i16::try_from(v.into() + shift).is_ok()) {
        // the `as` cannot wrap: every value was checked to fit
        Ok(values.into_iter().map(|v| (v.into() + shift) as i16).collect())
    } else {
        Err(values)
    }
}

/// `samples * slope + intercept` as `f32`, computed in `f64`.
fn rescaled_f32(samples: &Samples, slope: f64, intercept: f64) -> Vec<f32> {
    with_samples!(samples, d => d.iter().map(|v| (v.to_f64() * slope + intercept) as f32).collect())
}

/// The samples rescaled, in the narrowest exact type (see the [module docs](self)).
pub(crate) fn rescale(samples: Samples, slope: f64, intercept: f64) -> Samples {
    if slope == 1.0 && intercept == 0.0 {
        return samples;
    }
    let samples = match integer_shift(slope, intercept) {
        None => samples,
        Some(shift) => match samples {
            Samples::U8(v) => match shifted(v, shift) {
                Ok(s) => return Samples::I16(s),
                Err(v) => Samples::U8(v),
            },
            Samples::I16(v) => match shifted(v, shift) {
                Ok(s) => return Samples::I16(s),
                Err(v) => Samples::I16(v),
            },
            Samples::U16(v) => match shifted(v, shift) {
                Ok(s) => return Samples::I16(s),
                Err(v) => Samples::U16(v),
            },
            f @ Samples::F32(_) => f,
        },
    };
    Samples::F32(rescaled_f32(&samples, slope, intercept))
}

/// A volume's samples gathered slice by slice, each slice rescaled by its
/// own slope and intercept: in the slices' common type, or `f32` as soon
/// as two slices differ in type (the samples so far are converted, exactly).
pub(crate) struct Gather {
    samples: Option<Samples>,
    /// Samples of the whole volume, reserved at the first slice.
    total: usize,
}

impl Gather {
    /// An empty volume of `total` samples.
    pub(crate) fn new(total: usize) -> Self {
        Self { samples: None, total }
    }

    /// Appends one slice's stored values, rescaled; `path` names the volume
    /// if the memory cannot be reserved.
    ///
    /// # Errors
    /// [`Error::Format`] if the volume's buffer cannot be allocated.
    pub(crate) fn push(&mut self, slice: Samples, slope: f64, intercept: f64, path: &Path) -> Result<()> {
        let slice = rescale(slice, slope, intercept);
        let all = match self.samples.take() {
            Some(all) => all,
            None => empty_samples(Scalar::from(slice.dtype()), self.total, path)?,
        };
        self.samples = Some(match (all, slice) {
            (Samples::U8(mut a), Samples::U8(s)) => {
                a.extend_from_slice(&s);
                Samples::U8(a)
            }
            (Samples::I16(mut a), Samples::I16(s)) => {
                a.extend_from_slice(&s);
                Samples::I16(a)
            }
            (Samples::U16(mut a), Samples::U16(s)) => {
                a.extend_from_slice(&s);
                Samples::U16(a)
            }
            (all, s) => {
                let mut a = match all {
                    Samples::F32(a) => a,
                    other => {
                        let mut wide = room_for(self.total, path)?;
                        with_samples!(&other, d => wide.extend(d.iter().map(|v| v.to_f32())));
                        wide
                    }
                };
                with_samples!(&s, d => a.extend(d.iter().map(|v| v.to_f32())));
                Samples::F32(a)
            }
        });
        Ok(())
    }

    /// The gathered samples.
    pub(crate) fn finish(self) -> Samples {
        self.samples.unwrap_or(Samples::F32(Vec::new()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::DType;

    #[test]
    fn rescale_keeps_identity_shifts_into_i16_and_falls_back_to_f32() {
        let u = || Samples::U16(vec![0, 1024, 4095]);
        assert_eq!(rescale(u(), 1.0, 0.0).dtype(), DType::U16);
        let s = rescale(u(), 1.0, -1024.0);
        assert_eq!((s.dtype(), &s.to_f32()[..]), (DType::I16, &[-1024.0, 0.0, 3071.0][..]));
        assert_eq!(rescale(Samples::U16(vec![0, 65535]), 1.0, -1024.0).dtype(), DType::F32);
        assert_eq!(rescale(u(), 1.0, -0.5).dtype(), DType::F32);
        assert_eq!(rescale(u(), 2.0, 0.0).to_f32()[..], [0.0, 2048.0, 8190.0]);
        assert_eq!((integer_shift(1.0, f64::NAN), integer_shift(1.0, 3.0)), (None, Some(3)));
    }

    #[test]
    fn gather_keeps_a_common_type_and_widens_exactly_when_slices_differ() {
        let p = Path::new("v");
        let mut g = Gather::new(6);
        g.push(Samples::U16(vec![1, 2]), 1.0, 0.0, p).unwrap();
        g.push(Samples::U16(vec![3, 4]), 1.0, 0.0, p).unwrap();
        let s = g.finish();
        assert_eq!((s.dtype(), &s.to_f32()[..]), (DType::U16, &[1.0, 2.0, 3.0, 4.0][..]));
        let mut g = Gather::new(6);
        g.push(Samples::U16(vec![1, 2]), 1.0, -1024.0, p).unwrap();
        g.push(Samples::U16(vec![3, 4]), 1.0, -1000.0, p).unwrap();
        assert_eq!(g.samples.as_ref().map(Samples::dtype), Some(DType::I16));
        g.push(Samples::U16(vec![65535, 0]), 1.0, -1024.0, p).unwrap();
        let s = g.finish();
        assert_eq!(
            (s.dtype(), &s.to_f32()[..]),
            (DType::F32, &[-1023.0, -1022.0, -997.0, -996.0, 64511.0, -1024.0][..])
        );
    }
}
