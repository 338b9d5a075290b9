//! `dsr.view` and `dsr.Viewer`: the browser viewer of the `dsr-view` crate,
//! started from Python (the server runs on its own threads; the GIL is not
//! held while it renders).

use std::sync::{Arc, Mutex};

use dsr::scene::desc::ImageDesc;
use dsr::scene::{RenderSettings, SceneParts, Surface, Transform};
use dsr::shade::{Material, NormalMethod};
use dsr_view::{Source, ViewOptions};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

use crate::errors::IntoPyResult as _;
use crate::render::count;
use crate::scene::Scene;
use crate::volume::Volume;

/// A running viewer: a local web server showing a scene in the browser.
///
/// ``url`` is the page's address, token included; ``stop()`` (or leaving a
/// ``with`` block) shuts the server down. In Jupyter the object displays
/// the page in an IFrame.
#[pyclass(frozen, module = "dsr", name = "Viewer")]
pub struct Viewer {
    inner: Mutex<Option<dsr_view::Viewer>>,
    url: String,
    size: (u32, u32),
}

#[pymethods]
impl Viewer {
    /// The page's URL, ``http://HOST:PORT/?token=...``.
    #[getter]
    fn url(&self) -> String {
        self.url.clone()
    }

    /// Whether the server is still running.
    #[getter]
    fn running(&self) -> bool {
        self.inner.lock().is_ok_and(|v| v.is_some())
    }

    /// Stops the server (again: nothing happens).
    fn stop(&self, py: Python<'_>) {
        let v = self.inner.lock().ok().and_then(|mut g| g.take());
        if let Some(v) = v {
            py.detach(move || v.stop());
        }
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&self, py: Python<'_>, _args: &Bound<'_, pyo3::types::PyTuple>) -> bool {
        self.stop(py);
        false
    }

    /// The page in an IFrame (Jupyter).
    fn _repr_html_(&self) -> String {
        let (w, h) = self.size;
        format!(
            "<iframe src=\"{}\" width=\"{}\" height=\"{}\" style=\"border:0\" title=\"dsr view\"></iframe>",
            self.url.replace('"', "%22"),
            w + 360,
            h + 60
        )
    }

    fn __repr__(&self) -> String {
        format!("Viewer('{}', running={})", self.url, if self.running() { "True" } else { "False" })
    }
}

/// Starts the browser viewer (``dsr view``) on ``scene``: a ``dsr.Scene``,
/// or a ``dsr.Volume`` (or 3-D array) with ``iso``, shown with smooth
/// normals, adaptive 3×3 anti-aliasing and a light at the eye, framed as
/// ``dsr view VOLUME`` frames it (the surface's box, the ``iso`` view). ``width`` and ``height`` are the frame size
/// (default: the scene's, or 512² for a volume). The server binds ``host``
/// (default 127.0.0.1: this machine only) on ``port`` (0: a free one);
/// ``open_browser`` opens the page with Python's ``webbrowser``. Returns a
/// ``dsr.Viewer``; display it in Jupyter to show the page inline.
///
/// "copy scene" on the page gives a scene file for a ``dsr.Scene``; for a
/// volume from Python it names no data file (write the volume with
/// ``Volume.save`` and put its path in ``[volumes.volume] file``).
#[pyfunction]
#[pyo3(signature = (scene, iso = None, *, width = None, height = None, host = "127.0.0.1", port = 0, open_browser = true))]
#[allow(clippy::too_many_arguments)]
pub fn view(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    iso: Option<f64>,
    width: Option<i64>,
    height: Option<i64>,
    host: &str,
    port: u16,
    open_browser: bool,
) -> PyResult<Viewer> {
    let mut source = match scene.cast::<Scene>() {
        Ok(s) => {
            if iso.is_some() {
                return Err(PyValueError::new_err("iso is for volumes; a Scene has its surfaces' isovalues"));
            }
            let mut s = s.borrow_mut();
            let built = s.built(py)?.clone();
            Source::new(built, s.table().clone())
        }
        Err(_) => {
            let Some(iso) = iso else {
                return Err(PyValueError::new_err("a volume needs iso= (the isovalue of its surface)"));
            };
            volume_source(scene, iso)?
        }
    };
    if let Some(w) = width {
        source.scene.width = count(w, "width", 1, u32::MAX as i64)?;
    }
    if let Some(h) = height {
        source.scene.height = count(h, "height", 1, u32::MAX as i64)?;
    }
    source.scene.validate().py()?;
    let host: std::net::IpAddr =
        host.parse().map_err(|e| PyValueError::new_err(format!("host {host:?} is not an IP address: {e}")))?;
    if !host.is_loopback() {
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        PyErr::warn(
            py,
            category.as_any(),
            c"the viewer listens beyond this machine: anyone who can reach it and has the URL can drive the renderer",
            1,
        )?;
    }
    let size = (source.scene.width, source.scene.height);
    let v =
        dsr_view::Viewer::start(source, &ViewOptions { host, port }).map_err(|e| PyOSError::new_err(e.to_string()))?;
    let url = v.url().to_owned();
    if open_browser {
        py.import("webbrowser")?.call_method1("open", (url.as_str(),))?;
    }
    Ok(Viewer { inner: Mutex::new(Some(v)), url, size })
}

/// The viewer's scene of one volume at `iso`.
fn volume_source(volume: &Bound<'_, PyAny>, iso: f64) -> PyResult<Source> {
    if !iso.is_finite() {
        return Err(PyValueError::new_err(format!("iso = {iso} must be finite")));
    }
    let grid = match volume.cast::<Volume>() {
        Ok(v) => v.get().grid.clone(),
        Err(_) => Arc::new(crate::convert::grid_from_array(volume, [1.0; 3], [0.0; 3])?),
    };
    let image = ImageDesc {
        width: 512,
        height: 512,
        samples: 3,
        antialias: dsr::scene::Antialias::Adaptive,
        ..ImageDesc::default()
    };
    let settings = RenderSettings { normals: NormalMethod::Smooth, ..RenderSettings::default() };
    let volumes = vec![dsr::scene::Volume::new("volume", grid, &Transform::default()).py()?];
    let surfaces = vec![Surface { volume: 0, iso, material: Material::default(), texture: None, opacity: 1.0 }];
    let scene = SceneParts {
        image,
        camera: None,
        lights: None,
        settings,
        volumes,
        surfaces,
        planes: Vec::new(),
        clips: Vec::new(),
        slices: Vec::new(),
    }
    .into_scene()
    .py()?;
    // framed as a quick look is: the surface's box, from the oblique view,
    // the default light following the camera
    let mut scene = scene;
    let warnings = dsr::scene::change_camera(&mut scene, Some(dsr::scene::View::Iso), &Default::default()).py()?;
    crate::render::warn_all(volume.py(), &warnings)?;
    let text = format!(
        "[image]\nsamples = 3\nantialias = \"adaptive\"\n\n[render]\nnormals = \"smooth\"\n\n[volumes.volume]\n\
         file = \"VOLUME.nrrd (a volume from Python: write it with Volume.save and put its path here)\"\n\n\
         [[surfaces]]\nvolume = \"volume\"\niso = {}\n",
        toml::Value::from(iso)
    );
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| PyValueError::new_err(e.to_string()))?;
    Ok(Source::new(scene, table))
}
