//! `dsr.Scene`: a TOML scene file, loaded and validated.

use std::path::PathBuf;

use dsr::setting::parse_setting;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::errors::IntoPyResult as _;
use crate::render::{count, encode_png, render_cancellable, RenderResult};

/// Largest side of the preview that ``_repr_png_`` renders.
const PREVIEW_SIDE: u32 = 256;

/// A scene file (TOML: image, camera, render settings, lights, volumes,
/// surfaces, planes), loaded with its volumes and validated. See the scene
/// file documentation of the ``dsr`` crate (``scene/desc/mod.rs``) for the keys.
#[pyclass(frozen, module = "dsr", name = "Scene")]
pub struct Scene {
    pub inner: dsr::Scene,
    path: PathBuf,
    /// The scene file's table (paths absolute), for the viewer's "copy scene".
    pub table: toml::Table,
}

#[pymethods]
impl Scene {
    /// Loads and validates the scene at ``path``; data files are relative to
    /// its folder.
    ///
    /// Raises ``FileNotFoundError`` / ``OSError`` if a file cannot be read,
    /// ``dsr.SceneError`` (with line and column) for a bad scene, and
    /// ``dsr.FormatError`` for a malformed volume file. Warnings of
    /// voxelisation (an open mesh, say) are issued as ``UserWarning``.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let cancel = std::sync::atomic::AtomicBool::new(false);
        let (inner, warnings) = py.detach(|| dsr::scene::desc::load_scene_with_warnings(&path, &cancel)).py()?;
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        for w in &warnings {
            let msg = std::ffi::CString::new(w.replace('\0', " "))
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
            PyErr::warn(py, category.as_any(), &msg, 1)?;
        }
        let text =
            std::fs::read_to_string(&path).map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
        let base = path.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
        let table = dsr_view::scene_file_table(&text, &base).map_err(PyValueError::new_err)?;
        Ok(Self { inner, path, table })
    }

    /// A scene from TOML ``text`` (the scene file's keys); data files are
    /// relative to the folder ``base`` (default: the working folder). Raises
    /// as ``Scene.load`` does.
    #[staticmethod]
    #[pyo3(signature = (text, base = None))]
    fn from_toml(py: Python<'_>, text: &str, base: Option<PathBuf>) -> PyResult<Self> {
        let base = base.unwrap_or_else(|| PathBuf::from("."));
        let path = base.join("<text>");
        let inner = py
            .detach(|| {
                let desc = dsr::scene::desc::SceneDesc::parse(text, &path)?;
                dsr::scene::build_scene(desc, text, &path, &base)
            })
            .py()?;
        let table = dsr_view::scene_file_table(text, &base).map_err(PyValueError::new_err)?;
        Ok(Self { inner, path, table })
    }

    /// The scene file (for ``from_toml``, ``base / "<text>"``).
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Image width in pixels, from ``[image]``.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.width
    }

    /// Image height in pixels, from ``[image]``.
    #[getter]
    fn height(&self) -> u32 {
        self.inner.height
    }

    /// N: N×N rays per pixel, from ``[image]``.
    #[getter]
    fn samples(&self) -> u32 {
        self.inner.samples
    }

    /// Names of the volumes, in file order.
    #[getter]
    fn volumes(&self) -> Vec<String> {
        self.inner.volumes.iter().map(|v| v.name.clone()).collect()
    }

    /// Renders the scene, optionally overriding the image size, the samples,
    /// the anti-aliasing (``"grid"``, ``"adaptive"``),
    /// the shadow mode (``"fast"``, ``"naive"``, ``"off"``) and the
    /// intersection method (``"linear"``, ``"exact"``), as the CLI's options
    /// do. The GIL is released; Ctrl-C raises ``KeyboardInterrupt``.
    #[pyo3(signature = (*, width = None, height = None, samples = None, antialias = None, shadows = None, intersection = None))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        width: Option<i64>,
        height: Option<i64>,
        samples: Option<i64>,
        antialias: Option<&str>,
        shadows: Option<&str>,
        intersection: Option<&str>,
    ) -> PyResult<RenderResult> {
        let mut scene = self.inner.clone();
        if let Some(w) = width {
            scene.width = count(w, "width", 1, u32::MAX as i64)?;
        }
        if let Some(h) = height {
            scene.height = count(h, "height", 1, u32::MAX as i64)?;
        }
        if let Some(s) = samples {
            scene.samples = count(s, "samples", 1, 64)?;
        }
        if let Some(a) = antialias {
            scene.antialias = parse_setting(a, "antialias mode").py()?;
        }
        if let Some(s) = shadows {
            scene.settings.shadows = parse_setting(s, "shadow mode").py()?;
        }
        if let Some(m) = intersection {
            scene.settings.intersection = parse_setting(m, "intersection method").py()?;
        }
        RenderResult::new(py, render_cancellable(py, &scene)?)
    }

    /// A preview at most 256 pixels on a side, with one ray per pixel, as PNG
    /// bytes (Jupyter displays it).
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut scene = self.inner.clone();
        let side = scene.width.max(scene.height);
        if side > PREVIEW_SIDE {
            let f = PREVIEW_SIDE as f64 / side as f64;
            scene.width = ((scene.width as f64 * f).round() as u32).max(1);
            scene.height = ((scene.height as f64 * f).round() as u32).max(1);
        }
        scene.samples = 1;
        let r = render_cancellable(py, &scene)?;
        Ok(PyBytes::new(py, &encode_png(&r.out.image)?))
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        let names: Vec<String> = s.volumes.iter().map(|v| format!("'{}'", v.name)).collect();
        format!(
            "Scene('{}', {}x{}, volumes=[{}], surfaces={}, planes={}, lights={})",
            self.path.display(),
            s.width,
            s.height,
            names.join(", "),
            s.surfaces.len(),
            s.planes.len(),
            s.lights.len()
        )
    }
}
