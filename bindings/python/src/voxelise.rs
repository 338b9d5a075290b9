//! `dsr.voxelise`: a triangle mesh given as numpy arrays to a signed distance
//! [`Volume`] (positive inside, world units, surface at iso 0), by the core's
//! voxeliser (BVH, generalised winding number).

use crate::errors::IntoPyResult;
use crate::volume::Volume;
use dsr::math::DVec3;
use dsr::mesh::TriMesh;
use dsr::voxelise::VoxeliseOptions;
use numpy::{AllowTypeChange, PyArrayLike2};
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Voxelises a triangle mesh into a signed distance volume.
///
/// ``vertices`` is an (N, 3) array of positions, ``faces`` an (M, 3) array of
/// vertex indices. The result is positive inside and negative outside, in
/// world units, with the surface at iso 0; ``resolution`` samples along the
/// longest axis of the mesh's bounds, ``padding`` voxels of margin, exact
/// distances within ``band`` voxels. An open mesh voxelises with a
/// ``UserWarning``. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (vertices, faces, *, resolution = 128, padding = 2, band = 3.0))]
pub fn voxelise(
    py: Python<'_>,
    vertices: PyArrayLike2<'_, f64, AllowTypeChange>,
    faces: PyArrayLike2<'_, i64, AllowTypeChange>,
    resolution: usize,
    padding: usize,
    band: f64,
) -> PyResult<Volume> {
    let v = vertices.as_array();
    let f = faces.as_array();
    if v.ncols() != 3 {
        return Err(PyValueError::new_err(format!("vertices must have shape (N, 3), not {:?}", v.shape())));
    }
    if f.ncols() != 3 {
        return Err(PyValueError::new_err(format!("faces must have shape (M, 3) (triangles), not {:?}", f.shape())));
    }
    let positions: Vec<DVec3> = v.rows().into_iter().map(|r| DVec3::new(r[0], r[1], r[2])).collect();
    let mut triangles = Vec::with_capacity(f.nrows());
    for (i, r) in f.rows().into_iter().enumerate() {
        let mut t = [0u32; 3];
        for k in 0..3 {
            t[k] = u32::try_from(r[k])
                .map_err(|_| PyValueError::new_err(format!("faces[{i}, {k}] = {} is not a vertex index", r[k])))?;
        }
        triangles.push(t);
    }
    let mesh = TriMesh::new(positions, triangles).py()?;
    let opts = VoxeliseOptions { resolution, padding, band_voxels: band };
    let cancel = AtomicBool::new(false);
    let out = py.detach(|| dsr::voxelise::voxelise(&mesh, &opts, &cancel, &|_, _| {})).py()?;
    let category = py.get_type::<PyUserWarning>();
    for w in &out.warnings {
        let msg = std::ffi::CString::new(w.replace('\0', " ")).map_err(|e| PyValueError::new_err(e.to_string()))?;
        PyErr::warn(py, category.as_any(), &msg, 1)?;
    }
    Ok(Volume { grid: Arc::new(out.grid) })
}
