//! `dsr._dsr`: the compiled part of the `dsr` Python package.
//!
//! Conversions and error mapping only; the rendering is the `dsr` crate's.
//! The Python package (`python/dsr/__init__.py`) re-exports everything here,
//! with type hints in `_dsr.pyi`.

mod animate;
mod camera;
mod convert;
mod errors;
mod inside;
mod render;
mod scene;
mod view;
mod volume;
mod voxelise;

use pyo3::prelude::*;

/// Sets the process-wide allocation limit in bytes that volume loading and
/// rendering check before large allocations (``MemoryError`` above it);
/// ``None`` restores the default (80% of the memory available when first
/// asked). The budget counts the loaded volumes and the cell classes of
/// running renders together.
#[pyfunction]
#[pyo3(signature = (nbytes))]
fn set_max_memory(nbytes: Option<u64>) -> PyResult<()> {
    if nbytes == Some(0) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "the memory limit must be positive (None restores the default)",
        ));
    }
    dsr::limits::set_max_memory(nbytes.unwrap_or(0));
    Ok(())
}

/// The allocation limit in bytes now in force.
#[pyfunction]
fn max_memory() -> u64 {
    dsr::limits::max_memory()
}

#[pymodule]
fn _dsr(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<volume::Volume>()?;
    m.add_class::<camera::Camera>()?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<render::RenderResult>()?;
    m.add_class::<view::Viewer>()?;
    m.add_class::<animate::FrameWriter>()?;
    m.add_function(wrap_pyfunction!(animate::_orbit, m)?)?;
    m.add_function(wrap_pyfunction!(volume::load_volume, m)?)?;
    m.add_function(wrap_pyfunction!(volume::list_series, m)?)?;
    m.add_function(wrap_pyfunction!(volume::list_levels, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(set_max_memory, m)?)?;
    m.add_function(wrap_pyfunction!(max_memory, m)?)?;
    m.add_function(wrap_pyfunction!(voxelise::voxelise, m)?)?;
    m.add_function(wrap_pyfunction!(view::view, m)?)?;
    m.add("FormatError", py.get_type::<errors::FormatError>())?;
    m.add("SceneError", py.get_type::<errors::SceneError>())?;
    Ok(())
}
