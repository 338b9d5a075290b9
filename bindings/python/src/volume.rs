//! `dsr.Volume` and `dsr.load_volume`.

use std::path::PathBuf;
use std::sync::Arc;

use dsr::io::{DType, Endian, LoadOptions, RawDesc};
use dsr::scene::desc::Orientation;
use dsr::setting::parse_setting;
use numpy::{PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::errors::IntoPyResult as _;

/// A regular 3-D grid of float32 samples with voxel spacing and origin.
///
/// ``array`` has shape ``(nz, ny, nx)``: in C order sample ``(i, j, k)``
/// (x, y, z) is ``array[k, j, i]``, so x varies fastest in memory, as in the
/// renderer. Any integer or floating-point dtype is accepted and converted to
/// float32; Fortran-order, sliced and other non-contiguous arrays are copied
/// into C order first (never read wrongly). Bool, complex and object arrays,
/// arrays that are not 3-D, and infinite samples raise ``ValueError``. NaN
/// means "no data": it is kept and counted (``nan_count``); cells with a NaN
/// corner hold no surface, and rays pass through them.
///
/// ``spacing`` (world units per voxel) and ``origin`` (world position of
/// sample ``(0, 0, 0)``) are given in **(x, y, z)** order, like ``dims`` and
/// every world-space position; ``spacing`` may also be one number.
/// Samples sit at grid points (the cell-corner convention).
///
/// A volume loaded from a u8, i16 or u16 file (raw, NumPy, NIfTI without
/// scaling, NRRD, binary VTK) keeps its samples in that type in memory (a quarter or
/// half of float32); ``to_numpy()`` still returns float32 (the values
/// convert exactly).
///
/// A volume loaded from a file with an orientation (NIfTI sform/qform, NRRD
/// ``space directions``) is placed by the file's whole affine in the RAS+
/// world (see ``world_from_index`` and ``orientation``); ``spacing`` is then
/// the length of each index axis and ``origin`` the affine's translation.
#[pyclass(frozen, eq, module = "dsr", name = "Volume")]
#[derive(PartialEq)]
pub struct Volume {
    pub grid: Arc<dsr::Grid>,
}

#[pymethods]
impl Volume {
    #[new]
    #[pyo3(signature = (array, *, spacing = None, origin = None))]
    fn new(
        array: &Bound<'_, PyAny>,
        spacing: Option<&Bound<'_, PyAny>>,
        origin: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let spacing = spacing.map(convert::spacing).transpose()?.unwrap_or([1.0; 3]);
        let origin = origin.map(|o| convert::vec3(o, "origin")).transpose()?.unwrap_or([0.0; 3]);
        Ok(Self { grid: Arc::new(convert::grid_from_array(array, spacing, origin)?) })
    }

    /// A volume of ``array`` placed by the 4×4 ``world_from_index`` (for
    /// unpickling, ``dsr._pickle``).
    #[staticmethod]
    fn _from_affine(array: &Bound<'_, PyAny>, world_from_index: [[f64; 4]; 4]) -> PyResult<Self> {
        let mut grid = convert::grid_from_array(array, [1.0; 3], [0.0; 3])?;
        let m = world_from_index;
        let affine = dsr::math::DAffine3::from_cols_array(&[
            m[0][0], m[1][0], m[2][0], m[0][1], m[1][1], m[2][1], m[0][2], m[1][2], m[2][2], m[0][3], m[1][3], m[2][3],
        ]);
        grid.set_physical_from_index(affine).py()?;
        Ok(Self { grid: Arc::new(grid) })
    }

    /// The numpy shape ``(nz, ny, nx)``.
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        let [nx, ny, nz] = self.grid.dims();
        (nz, ny, nx)
    }

    /// Samples per axis ``(nx, ny, nz)`` (the reverse of ``shape``).
    #[getter]
    fn dims(&self) -> (usize, usize, usize) {
        let [nx, ny, nz] = self.grid.dims();
        (nx, ny, nz)
    }

    /// World units per voxel along ``(x, y, z)``.
    #[getter]
    fn spacing(&self) -> (f64, f64, f64) {
        self.grid.spacing().into()
    }

    /// World position ``(x, y, z)`` of sample ``(0, 0, 0)``.
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        self.grid.origin().into()
    }

    /// The 4×4 float64 affine (last row ``0 0 0 1``) from index ``(i, j, k, 1)``
    /// to the world ``(x, y, z, 1)``, RAS+: rotation, flips, spacing, shear
    /// and translation.
    #[getter]
    fn world_from_index<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let a = self.grid.physical_from_index();
        let m = a.matrix3;
        let mut rows: Vec<Vec<f64>> =
            (0..3).map(|r| vec![m.x_axis[r], m.y_axis[r], m.z_axis[r], a.translation[r]]).collect();
        rows.push(vec![0.0, 0.0, 0.0, 1.0]);
        Ok(PyArray2::from_vec2(py, &rows)?)
    }

    /// The orientation code in RAS+ terms, as nibabel's ``aff2axcodes``: the
    /// direction each index axis points to, e.g. ``"RAS"``, ``"LAS"``,
    /// ``"LPS"``; ``"oblique"`` if an axis is not along a world axis.
    #[getter]
    fn orientation(&self) -> String {
        self.grid.orientation()
    }

    /// Smallest and largest sample, NaN left out (``(nan, nan)`` if every sample is NaN).
    #[getter]
    fn value_range(&self) -> (f64, f64) {
        let (lo, hi) = self.grid.value_range();
        (lo as f64, hi as f64)
    }

    /// The distinct labels of a label map (segmentation) and their sample
    /// counts, ``{label: count}`` in increasing order (NaN samples left
    /// out); ``ValueError`` naming the first sample that is not an integer.
    fn labels(&self) -> PyResult<std::collections::BTreeMap<i64, u64>> {
        dsr::volume::labels::label_counts(&self.grid).py()
    }

    /// How many samples are NaN ("no data").
    #[getter]
    fn nan_count(&self) -> usize {
        self.grid.nan_count()
    }

    /// World-space axis-aligned box ``((x0, y0, z0), (x1, y1, z1))`` of the
    /// placed samples (for an axis-aligned volume from ``origin`` to
    /// ``origin + spacing * (dims - 1)``).
    #[getter]
    fn world_bounds(&self) -> ((f64, f64, f64), (f64, f64, f64)) {
        let (lo, hi) = self.grid.world_bounds();
        (lo.into(), hi.into())
    }

    /// The samples as a new float32 array of shape ``(nz, ny, nx)``, whatever
    /// type the volume stores them in.
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        convert::grid_to_array(py, &self.grid)
    }

    /// numpy protocol: ``numpy.asarray(volume)`` gives ``to_numpy()``.
    #[pyo3(signature = (dtype = None, copy = None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<&Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if copy == Some(false) {
            return Err(PyValueError::new_err("a Volume cannot be viewed without a copy (it stores its own samples)"));
        }
        let a = convert::grid_to_array(py, &self.grid)?.into_any();
        match dtype {
            Some(d) => a.call_method1("astype", (d,)),
            None => Ok(a),
        }
    }

    /// Writes the volume as float32, choosing the format by extension:
    /// ``.npy`` (shape ``(nz, ny, nx)``), ``.nrrd`` (with spacing and origin),
    /// ``.nii`` / ``.nii.gz``, ``.raw`` / ``.raw.gz`` (little endian, no header).
    /// The file is replaced atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let grid = self.grid.clone();
        py.detach(move || dsr::io::write_volume(&path, &grid)).py()
    }

    fn __repr__(&self) -> String {
        let (lo, hi) = self.grid.value_range();
        format!(
            "Volume(dims={:?}, spacing={:?}, origin={:?}, value_range=({lo}, {hi}))",
            self.dims(),
            self.spacing(),
            self.origin()
        )
    }
}

/// Loads a volume file (or folder), choosing the format by its name and
/// content.
///
/// Self-describing formats: ``.nrrd``, ``.nhdr``, ``.nii``, ``.nii.gz``,
/// ``.npy`` (a 3-D array of shape ``(nz, ny, nx)``), MRC / CCP4 (``.mrc``,
/// ``.map``, ``.ccp4``, ``.rec``, and their ``.gz`` forms), VTK (``.vti``,
/// legacy ``.vtk``; ``array`` names the point-data array, default the
/// first), TIFF stacks (``.tif``, ``.tiff``, ``.ome.tif``, or a pattern
/// ``"folder/*.tif"``), DICOM (a folder of slices, one slice file, or an
/// enhanced multi-frame file; ``series`` chooses a folder's series by
/// SeriesInstanceUID, see :func:`list_series`) and Zarr / OME-Zarr (a
/// ``.zarr`` folder; ``level`` chooses a multiscale level, 0 the finest,
/// see :func:`list_levels`; ``channel`` and ``time`` choose one channel
/// and time point of an image that has those axes). Headerless raw files (``.raw``, ``.raw.gz``,
/// ``.dat``, ``.bin``, ``.vol``, or any other name) need ``dims=(nx, ny,
/// nz)`` (x fastest in the file) and ``dtype`` (``"u8"``, ``"uint16"``,
/// ``numpy.int16``, ...: u8 i8 u16 i16 u32 i32 f32 f64), and may give
/// ``endian`` (``"little"`` or ``"big"``) and ``header_bytes`` to skip; these
/// are ignored for self-describing formats. A format refuses a choice
/// (``series``, ``level``, ``array``, ``channel``, ``time``) it has no use
/// for.
/// ``orientation="ignore"`` drops the file's rotation, flips and shear
/// (axis-aligned, same spacing and origin; the default ``"file"`` keeps
/// them). ``spacing`` and ``origin`` override the file's: the lengths of the
/// index axes (their directions are kept) and the world position of sample
/// ``(0, 0, 0)``. What a reader warns of (a TIFF without a voxel size, a
/// skipped file of a DICOM folder) is issued as a ``UserWarning``.
///
/// Raises ``FileNotFoundError`` / ``OSError`` if the file cannot be read,
/// ``dsr.FormatError`` if it is malformed, ``ValueError`` for bad arguments
/// and ``MemoryError`` if it exceeds the memory limit.
#[pyfunction]
#[pyo3(signature = (path, *, dims = None, dtype = None, endian = "little", header_bytes = 0, spacing = None, origin = None, orientation = "file", series = None, level = None, array = None, channel = None, time = None))]
#[allow(clippy::too_many_arguments)]
pub fn load_volume(
    py: Python<'_>,
    path: PathBuf,
    dims: Option<&Bound<'_, PyAny>>,
    dtype: Option<&Bound<'_, PyAny>>,
    endian: &str,
    header_bytes: i64,
    spacing: Option<&Bound<'_, PyAny>>,
    origin: Option<&Bound<'_, PyAny>>,
    orientation: &str,
    series: Option<String>,
    level: Option<i64>,
    array: Option<String>,
    channel: Option<i64>,
    time: Option<i64>,
) -> PyResult<Volume> {
    let endian: Endian = endian.parse().py()?;
    let orientation: Orientation = parse_setting(orientation, "orientation").py()?;
    if header_bytes < 0 {
        return Err(PyValueError::new_err(format!("header_bytes = {header_bytes} must not be negative")));
    }
    let raw = match (dims, dtype) {
        (Some(d), Some(t)) => {
            Some(RawDesc { dims: raw_dims(d)?, dtype: parse_dtype(t)?, endian, header_bytes: header_bytes as u64 })
        }
        (None, None) => None,
        (Some(_), None) => return Err(PyValueError::new_err("dims needs dtype too (raw files carry neither)")),
        (None, Some(_)) => {
            return Err(PyValueError::new_err("dtype needs dims=(nx, ny, nz) too (raw files carry neither)"))
        }
    };
    let index = |v: Option<i64>, name: &str| match v {
        Some(v) if v < 0 => Err(PyValueError::new_err(format!("{name} = {v} must not be negative"))),
        v => Ok(v.map(|v| v as usize)),
    };
    let (level, channel, time) = (index(level, "level")?, index(channel, "channel")?, index(time, "time")?);
    let spacing = spacing.map(convert::spacing).transpose()?;
    let origin = origin.map(|o| convert::vec3(o, "origin")).transpose()?;
    let options = LoadOptions { raw, series, level, array, channel, time };
    let (mut grid, warnings) = py
        .detach(|| {
            let mut warnings = Vec::new();
            dsr::io::load_volume_with(&path, &options, &mut warnings).map(|g| (g, warnings))
        })
        .py()?;
    for w in warnings {
        PyErr::warn(py, &py.get_type::<pyo3::exceptions::PyUserWarning>(), &std::ffi::CString::new(w)?, 1)?;
    }
    if orientation == Orientation::Ignore {
        grid.axis_aligned();
    }
    if let Some(s) = spacing {
        grid.set_spacing(s).py()?;
    }
    if let Some(o) = origin {
        grid.set_origin(o).py()?;
    }
    Ok(Volume { grid: Arc::new(grid) })
}

/// The DICOM series of a folder (or of the folder of one slice file), one
/// dict per series sorted by UID: ``uid`` (what ``load_volume(...,
/// series=)`` takes), ``description``, ``modality``, ``slices`` (frames of an
/// enhanced file count one each), ``image`` (columns, rows) and ``files``.
///
/// Raises ``OSError`` if the folder cannot be read and ``dsr.FormatError``
/// if it holds no DICOM image slices.
#[pyfunction]
pub fn list_series(py: Python<'_>, path: PathBuf) -> PyResult<Vec<Py<PyDict>>> {
    let series = py.detach(|| dsr::io::dicom::list_series(&path)).py()?;
    series
        .into_iter()
        .map(|s| {
            let d = PyDict::new(py);
            d.set_item("uid", s.uid)?;
            d.set_item("description", s.description)?;
            d.set_item("modality", s.modality)?;
            d.set_item("slices", s.slices)?;
            d.set_item("image", (s.image[0], s.image[1]))?;
            d.set_item("files", s.files)?;
            Ok(d.unbind())
        })
        .collect()
}

/// The levels of a Zarr array or OME-Zarr image, finest first, one dict
/// each: ``level`` (what ``load_volume(..., level=)`` takes), ``path`` (the
/// array in the group), ``dims`` (x, y, z), ``voxel_size``, ``origin``,
/// ``data_type`` and ``shape`` (in the array's own axis order).
///
/// Raises ``OSError`` if the folder cannot be read and ``dsr.FormatError``
/// for what ``load_volume`` refuses (other than the memory limit).
#[pyfunction]
pub fn list_levels(py: Python<'_>, path: PathBuf) -> PyResult<Vec<Py<PyDict>>> {
    let info = py.detach(|| dsr::io::zarr::list_levels(&path)).py()?;
    info.levels
        .into_iter()
        .enumerate()
        .map(|(n, l)| {
            let d = PyDict::new(py);
            d.set_item("level", n)?;
            d.set_item("path", l.path)?;
            d.set_item("dims", (l.dims[0], l.dims[1], l.dims[2]))?;
            d.set_item("voxel_size", (l.voxel_size[0], l.voxel_size[1], l.voxel_size[2]))?;
            d.set_item("origin", (l.origin[0], l.origin[1], l.origin[2]))?;
            d.set_item("data_type", l.data_type)?;
            d.set_item("shape", l.shape)?;
            Ok(d.unbind())
        })
        .collect()
}

fn raw_dims(obj: &Bound<'_, PyAny>) -> PyResult<[usize; 3]> {
    let err = || {
        PyValueError::new_err(format!("dims must be three positive integers (nx, ny, nz), got {}", convert::repr(obj)))
    };
    let v: Vec<i64> = obj.extract().map_err(|_| err())?;
    match v.as_slice() {
        &[x, y, z] if x > 0 && y > 0 && z > 0 => Ok([x as usize, y as usize, z as usize]),
        _ => Err(err()),
    }
}

/// A sample type from a name (``"u8"``, ``"uint8"``) or anything ``numpy.dtype`` accepts.
fn parse_dtype(obj: &Bound<'_, PyAny>) -> PyResult<DType> {
    let name = match obj.extract::<String>() {
        Ok(s) if s.parse::<DType>().is_ok() => s,
        Ok(s) => {
            // numpy spellings such as "<u2" or "f4"
            let np = obj.py().import("numpy")?;
            match np.call_method1("dtype", (s.as_str(),)) {
                Ok(d) => d.getattr("name")?.extract()?,
                Err(_) => s,
            }
        }
        Err(_) => {
            let np = obj.py().import("numpy")?;
            np.call_method1("dtype", (obj,))?.getattr("name")?.extract()?
        }
    };
    name.parse::<DType>().py()
}
