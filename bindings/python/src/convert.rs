//! numpy ↔ core conversions.
//!
//! # Layout
//! A numpy array of shape `(nz, ny, nx)` in C order holds sample `(i, j, k)`
//! at `array[k, j, i]`, exactly the x-fastest order of [`dsr::Grid`]: such an
//! array is read in one pass with no intermediate copy. Any other layout
//! (Fortran order, slices with steps, negative strides, non-native byte
//! order) is first made C-contiguous by numpy, so it is never read wrongly.
//! The grid owns its samples, so one copy (and the conversion to `f32`) is
//! always made.

use numpy::{Element, PyArray1, PyArray3, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt};

use crate::errors::IntoPyResult as _;

/// Builds a grid from an array-like of shape `(nz, ny, nx)`.
pub fn grid_from_array(obj: &Bound<'_, PyAny>, spacing: [f64; 3], origin: [f64; 3]) -> PyResult<dsr::Grid> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let arr = arr.cast_into::<PyUntypedArray>().map_err(|_| PyTypeError::new_err("expected a numpy array"))?;
    if arr.ndim() != 3 {
        return Err(PyValueError::new_err(format!(
            "expected a 3-D array of shape (nz, ny, nx), got a {}-D array of shape {:?}",
            arr.ndim(),
            arr.shape()
        )));
    }
    let dtype = arr.dtype();
    match dtype.kind() {
        b'i' | b'u' | b'f' => {}
        b'b' => {
            return Err(PyValueError::new_err(
                "boolean arrays are not accepted; convert them with array.astype(numpy.float32)",
            ))
        }
        b'c' => {
            return Err(PyValueError::new_err("complex arrays are not accepted; pass the real part or the magnitude"))
        }
        b'O' => {
            return Err(PyValueError::new_err(
                "object arrays are not accepted; expected integer or floating-point samples",
            ))
        }
        k => {
            let name = dtype.str().map(|s| s.to_string()).unwrap_or_else(|_| (k as char).to_string());
            return Err(PyValueError::new_err(format!(
                "arrays of dtype {name} are not accepted; expected integer or floating-point samples"
            )));
        }
    }
    let shape = arr.shape();
    let dims = [shape[2], shape[1], shape[0]];
    // C order and native byte order; a no-op (no copy) when already so
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", dtype.call_method1("newbyteorder", ("=",))?)?;
    let c = np.call_method("ascontiguousarray", (&arr,), Some(&kwargs))?;

    let data = if let Some(d) = samples::<f32>(&c)? {
        d
    } else if let Some(d) = samples_f64(&c)? {
        d
    } else if let Some(d) = samples::<u8>(&c)? {
        d
    } else if let Some(d) = samples::<i8>(&c)? {
        d
    } else if let Some(d) = samples::<u16>(&c)? {
        d
    } else if let Some(d) = samples::<i16>(&c)? {
        d
    } else if let Some(d) = samples::<u32>(&c)? {
        d
    } else if let Some(d) = samples::<i32>(&c)? {
        d
    } else if let Some(d) = samples::<u64>(&c)? {
        d
    } else if let Some(d) = samples::<i64>(&c)? {
        d
    } else {
        // float16, longdouble, ...: let numpy widen to float64 first
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", np.getattr("float64")?)?;
        let wide = np.call_method("ascontiguousarray", (&c,), Some(&kwargs))?;
        samples_f64(&wide)?.ok_or_else(|| PyValueError::new_err("could not convert the array to float32"))?
    };
    refuse_infinity(&data, dims)?;
    dsr::Grid::new(dims, data, spacing, origin).py()
}

/// Scalar types that convert to `f32` with `as` (integers round to nearest).
trait ToF32: Element + Copy {
    fn to_f32(self) -> f32;
}

macro_rules! to_f32 {
    ($($t:ty),*) => {$(impl ToF32 for $t {
        #[inline]
        fn to_f32(self) -> f32 {
            self as f32
        }
    })*};
}
to_f32!(f32, u8, i8, u16, i16, u32, i32, u64, i64);

/// The samples of a C-contiguous array of element type `T`, or `None` for another type.
fn samples<T: ToF32>(c: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f32>>> {
    let Ok(a) = c.cast::<PyArray3<T>>() else {
        return Ok(None);
    };
    let ro = a.try_readonly().map_err(|e| PyValueError::new_err(e.to_string()))?;
    let slice = contiguous(&ro)?;
    Ok(Some(slice.iter().map(|v| v.to_f32()).collect()))
}

/// As [`samples`] for `f64`, refusing finite values outside the `f32` range.
fn samples_f64(c: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f32>>> {
    let Ok(a) = c.cast::<PyArray3<f64>>() else {
        return Ok(None);
    };
    let ro = a.try_readonly().map_err(|e| PyValueError::new_err(e.to_string()))?;
    let slice = contiguous(&ro)?;
    let shape = a.shape();
    let dims = [shape[2], shape[1], shape[0]];
    let mut out = Vec::with_capacity(slice.len());
    for (pos, &v) in slice.iter().enumerate() {
        let f = v as f32;
        if v.is_finite() && !f.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{} = {v} is outside the float32 range the renderer stores samples in",
                numpy_index(pos, dims)
            )));
        }
        out.push(f);
    }
    Ok(Some(out))
}

fn contiguous<'a, T: Element>(ro: &'a numpy::PyReadonlyArray3<'_, T>) -> PyResult<&'a [T]> {
    // as_slice also accepts Fortran order; only C order is x-fastest here
    if !ro.is_c_contiguous() {
        return Err(PyValueError::new_err("internal error: array is not C-contiguous after conversion"));
    }
    ro.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))
}

/// `array[k, j, i]` for the linear x-fastest position `pos`.
fn numpy_index(pos: usize, dims: [usize; 3]) -> String {
    let (i, j, k) = (pos % dims[0], (pos / dims[0]) % dims[1], pos / (dims[0] * dims[1]));
    format!("array[{k}, {j}, {i}]")
}

/// Refuses infinite samples, naming the first in numpy's index order (NaN
/// means "no data" and is kept).
fn refuse_infinity(data: &[f32], dims: [usize; 3]) -> PyResult<()> {
    match data.iter().position(|v| v.is_infinite()) {
        Some(pos) => Err(PyValueError::new_err(format!(
            "{} is {}; infinite samples are not allowed (NaN means no data; replace them, e.g. with numpy.nan_to_num)",
            numpy_index(pos, dims),
            data[pos]
        ))),
        None => Ok(()),
    }
}

/// The grid's samples as a new float32 array of shape `(nz, ny, nx)`.
pub fn grid_to_array<'py>(py: Python<'py>, grid: &dsr::Grid) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let [nx, ny, nz] = grid.dims();
    PyArray1::from_slice(py, &grid.data()).reshape([nz, ny, nx])
}

/// A flat vector as a new array of shape `shape`.
pub fn vec_to_array<'py, T: Element, ID: numpy::ndarray::IntoDimension>(
    py: Python<'py>,
    v: Vec<T>,
    shape: ID,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape(shape)?.into_any())
}

/// Three finite numbers from any iterable (tuple, list, numpy array).
pub fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 3]> {
    let err = || PyValueError::new_err(format!("{what} must be three numbers (x, y, z), got {}", repr(obj)));
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(err());
    }
    let mut out = [0.0; 3];
    let mut n = 0;
    for item in obj.try_iter().map_err(|_| err())? {
        let item = item?;
        if n == 3 {
            return Err(err());
        }
        out[n] = number(&item).map_err(|_| err())?;
        n += 1;
    }
    if n != 3 {
        return Err(err());
    }
    if out.iter().any(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} must be finite, got {out:?}")));
    }
    Ok(out)
}

/// A number (int, float, numpy scalar), not a bool or string.
pub fn number(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err("expected a number, got a bool"));
    }
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return obj.extract::<f64>();
    }
    // numpy scalars and other objects with __float__
    if obj.hasattr("__float__")? && !obj.is_instance_of::<pyo3::types::PyString>() {
        return obj.extract::<f64>();
    }
    Err(PyTypeError::new_err(format!("expected a number, got {}", repr(obj))))
}

/// Spacing: three positive numbers, or one for all axes.
pub fn spacing(obj: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    let s = match number(obj) {
        Ok(v) => [v; 3],
        Err(_) => vec3(obj, "spacing")?,
    };
    if s.iter().any(|v| !(*v > 0.0 && v.is_finite())) {
        return Err(PyValueError::new_err(format!("spacing {s:?} must be finite and positive along every axis")));
    }
    Ok(s)
}

/// A short `repr` for messages.
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    let r = obj.repr().map(|s| s.to_string()).unwrap_or_else(|_| "<object>".into());
    if r.len() > 60 {
        format!("{}...", &r[..r.char_indices().nth(57).map_or(r.len(), |(i, _)| i)])
    } else {
        r
    }
}
