//! `dsr.orbit`'s cameras and the frame writer of `dsr.animate` (the core's
//! [`dsr::scene::animation`] and [`dsr::video`]; the pure-Python helpers
//! are in `python/dsr/_animate.py` and `python/dsr/dask.py`).

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::camera::Camera;
use crate::errors::IntoPyResult as _;
use crate::render::RenderResult;

/// The ``frames`` cameras of one full turn of ``camera``'s eye about its
/// up axis through its look-at point (frame 0 is ``camera``'s position,
/// or at ``elevation`` degrees above the plane normal to up), as ``dsr
/// animate --orbit`` makes them.
#[pyfunction]
#[pyo3(signature = (camera, frames, elevation = None))]
pub fn _orbit(camera: &Bound<'_, Camera>, frames: u32, elevation: Option<f64>) -> PyResult<Vec<Camera>> {
    let cams = dsr::scene::animation::orbit(&camera.get().inner, frames, elevation).py()?;
    Ok(cams.into_iter().map(Camera::from_core).collect())
}

/// Writes an animation's frames to ``path``: a PNG sequence
/// (``frames/%04d.png``), a GIF or an MP4 (through the ``ffmpeg``
/// executable given), as ``dsr animate`` writes them.
#[pyclass(module = "dsr", name = "_FrameWriter")]
pub struct FrameWriter {
    inner: Option<dsr::video::FrameWriter>,
}

#[pymethods]
impl FrameWriter {
    #[new]
    #[pyo3(signature = (path, width, height, fps, ffmpeg = None))]
    fn new(path: PathBuf, width: u32, height: u32, fps: f64, ffmpeg: Option<PathBuf>) -> PyResult<Self> {
        let first = match dsr::video::VideoFormat::of(&path).py()? {
            dsr::video::VideoFormat::PngSequence => dsr::video::frame_path(&path, 0).py()?,
            _ => path.clone(),
        };
        let ext = first.extension().map(|e| format!(".{}", e.to_string_lossy().to_ascii_lowercase()));
        dsr::output::check_output(&first, &[ext.as_deref().unwrap_or("")], &[]).py()?;
        let inner = dsr::video::FrameWriter::create(&path, width, height, fps, ffmpeg.as_deref()).py()?;
        Ok(Self { inner: Some(inner) })
    }

    /// Adds frame ``k`` (the next).
    fn add(&mut self, py: Python<'_>, k: usize, frame: &Bound<'_, RenderResult>) -> PyResult<()> {
        let w = self.inner.as_mut().ok_or_else(|| PyValueError::new_err("the writer is finished"))?;
        let image = frame.get().linear_image();
        py.detach(|| w.add(k, image)).py()
    }

    /// Finishes the file (a GIF or MP4 appears only now).
    fn finish(&mut self, py: Python<'_>) -> PyResult<()> {
        let w = self.inner.take().ok_or_else(|| PyValueError::new_err("the writer is finished"))?;
        py.detach(|| w.finish()).py()
    }

    /// Drops an unfinished file (nothing is left behind).
    fn abort(&mut self) {
        self.inner = None;
    }
}
