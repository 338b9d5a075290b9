//! `dsr.render`, `dsr.RenderResult`, and the cancellable render shared with
//! `dsr.Scene.render`.
//!
//! # GIL and Ctrl-C
//! The render runs on a scoped worker thread with the GIL released; the
//! calling thread waits for it and, every [`POLL`], briefly re-attaches to
//! run `PyErr_CheckSignals`. A pending `KeyboardInterrupt` (or any exception
//! a signal handler raises) sets the core's cancel flag, the render stops
//! after the tiles in flight, and the exception is raised.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use dsr::scene::desc::{ImageDesc, MaterialDesc};
use dsr::scene::{RenderSettings, Scene, SceneParts, Surface, Transform};
use dsr::setting::parse_setting;
use dsr::shade::Material;
use numpy::PyUntypedArrayMethods as _;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::camera::{lights_from_py, Camera};
use crate::convert::{self, vec3};
use crate::errors::{to_py, IntoPyResult as _};
use crate::volume::Volume;

/// How often the waiting thread checks for signals.
pub const POLL: Duration = Duration::from_millis(50);

/// What the worker thread returns.
pub struct Rendered {
    pub out: dsr::RenderOutput,
    preprocess_s: f64,
    render_s: f64,
    transverse_cells: u64,
    interior_cells: u64,
}

/// Classifies and renders `scene` with the GIL released, stopping on Ctrl-C;
/// the render's warnings (an isovalue outside the volume's finite range, no
/// camera ray hitting anything) are issued as ``UserWarning``.
pub fn render_cancellable(py: Python<'_>, scene: &Scene) -> PyResult<Rendered> {
    let rendered = render_quietly(py, scene)?;
    warn_all(py, &rendered.out.warnings)?;
    Ok(rendered)
}

/// Issues each of `warnings` as a ``UserWarning`` (an error where the
/// warning filters say so).
pub fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for w in warnings {
        let msg = std::ffi::CString::new(w.replace('\0', " ")).map_err(|e| PyValueError::new_err(e.to_string()))?;
        PyErr::warn(py, category.as_any(), &msg, 1)?;
    }
    Ok(())
}

fn render_quietly(py: Python<'_>, scene: &Scene) -> PyResult<Rendered> {
    run_cancellable(py, |cancel| work(scene, &mut dsr::PrepCache::default(), None, cancel))
}

/// As [`render_cancellable`], reusing the cell classes in `cache` (from
/// earlier renders of clones of this scene) and rendering only `window`
/// of the image if given ([`dsr::render::render_window`]).
pub fn render_cached(
    py: Python<'_>,
    scene: &Scene,
    cache: &mut dsr::PrepCache,
    window: Option<dsr::render::Window>,
) -> PyResult<Rendered> {
    let rendered = run_cancellable(py, |cancel| work(scene, cache, window, cancel))?;
    warn_all(py, &rendered.out.warnings)?;
    Ok(rendered)
}

/// Runs `job` on a worker thread with the GIL released, setting its cancel
/// flag on Ctrl-C (see the module docs).
fn run_cancellable<T: Send>(py: Python<'_>, job: impl FnOnce(&AtomicBool) -> dsr::Result<T> + Send) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let outcome = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel::<()>();
            let cancel = &cancel;
            let worker = s.spawn(move || {
                let r = job(cancel);
                // the receiver outlives the worker, so this cannot fail
                let _ = tx.send(());
                r
            });
            let mut interrupt: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                }
                if interrupt.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        cancel.store(true, Ordering::Relaxed);
                        interrupt = Some(e);
                    }
                }
            }
            let joined = worker.join();
            (joined, interrupt)
        })
    });
    match outcome {
        (_, Some(interrupt)) => Err(interrupt),
        (Ok(result), None) => result.map_err(to_py),
        (Err(panic), None) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(PyRuntimeError::new_err(format!("internal error: the render thread panicked: {msg}")))
        }
    }
}

fn work(
    scene: &Scene,
    cache: &mut dsr::PrepCache,
    window: Option<dsr::render::Window>,
    cancel: &AtomicBool,
) -> dsr::Result<Rendered> {
    let t0 = Instant::now();
    let prep = dsr::Prepared::with_cache(scene, cache)?;
    let preprocess_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let control = dsr::Control { cancel: Some(cancel), progress: None, first_pass: None };
    let window = window.unwrap_or(dsr::render::Window { x0: 0, y0: 0, width: scene.width, height: scene.height });
    let out = dsr::render::render_window(&prep, window, &control)?;
    let render_s = t1.elapsed().as_secs_f64();
    let (transverse_cells, interior_cells) =
        (0..scene.surfaces.len()).map(|s| prep.classes(s).counts()).fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    Ok(Rendered { out, preprocess_s, render_s, transverse_cells, interior_cells })
}

/// The images of one render.
///
/// ``image``: ``(H, W, 3)`` uint8 sRGB; ``linear``: ``(H, W, 3)`` float32
/// linear RGB (before encoding); ``depth``: ``(H, W)`` float32 distance along
/// each pixel-centre ray to the first hit (``inf`` on a miss); ``normals``:
/// ``(H, W, 3)`` float32 world-space unit normals facing the camera (zero on
/// a miss); ``stats``: work counters and timings.
#[pyclass(frozen, module = "dsr", name = "RenderResult")]
pub struct RenderResult {
    /// ``(H, W, 3)`` uint8 sRGB image.
    #[pyo3(get)]
    image: Py<PyAny>,
    /// ``(H, W, 3)`` float32 linear-RGB image.
    #[pyo3(get)]
    linear: Py<PyAny>,
    /// ``(H, W)`` float32 depth, ``inf`` where the ray misses.
    #[pyo3(get)]
    depth: Py<PyAny>,
    /// ``(H, W, 3)`` float32 world-space normals.
    #[pyo3(get)]
    normals: Py<PyAny>,
    /// Work counters and timings.
    #[pyo3(get)]
    stats: Py<PyDict>,
    png_source: dsr::Image,
}

#[pymethods]
impl RenderResult {
    /// Image width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.png_source.width
    }

    /// Image height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.png_source.height
    }

    /// Writes the image as an 8-bit sRGB PNG (atomically).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let img = &self.png_source;
        py.detach(|| img.write_png(&path)).py()
    }

    /// The image as PNG bytes (Jupyter displays it).
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &encode_png(&self.png_source)?))
    }

    /// The arrays pickling keeps (``dsr._pickle``): image, linear, depth,
    /// normals and stats.
    #[allow(clippy::type_complexity)]
    fn _parts(&self, py: Python<'_>) -> (Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyDict>) {
        (
            self.image.clone_ref(py),
            self.linear.clone_ref(py),
            self.depth.clone_ref(py),
            self.normals.clone_ref(py),
            self.stats.clone_ref(py),
        )
    }

    /// The result of ``_parts`` (for unpickling).
    #[staticmethod]
    fn _from_parts<'py>(
        image: Py<PyAny>,
        linear: numpy::PyReadonlyArray3<'py, f32>,
        depth: Py<PyAny>,
        normals: Py<PyAny>,
        stats: Py<PyDict>,
    ) -> PyResult<Self> {
        let shape = linear.shape().to_vec();
        let (h, w) = (shape[0], shape[1]);
        let flat = linear.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?;
        if shape[2] != 3 || flat.len() != w * h * 3 {
            return Err(PyValueError::new_err("linear must be a contiguous (H, W, 3) float32 array"));
        }
        let pixels = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let png_source = dsr::Image { width: w as u32, height: h as u32, pixels };
        Ok(Self { image, linear: linear.as_any().clone().unbind(), depth, normals, stats, png_source })
    }

    fn __repr__(&self) -> String {
        format!("RenderResult({}x{})", self.png_source.width, self.png_source.height)
    }
}

impl RenderResult {
    pub fn new(py: Python<'_>, r: Rendered) -> PyResult<Self> {
        let Rendered { out, preprocess_s, render_s, transverse_cells, interior_cells } = r;
        let (w, h) = (out.image.width as usize, out.image.height as usize);
        let image = convert::vec_to_array(py, out.image.to_srgb8(), [h, w, 3])?.unbind();
        let linear =
            convert::vec_to_array(py, out.image.pixels.iter().flatten().copied().collect(), [h, w, 3])?.unbind();
        let depth = convert::vec_to_array(py, out.depth, [h, w])?.unbind();
        let normals = convert::vec_to_array(py, out.normals.into_iter().flatten().collect(), [h, w, 3])?.unbind();
        let stats = PyDict::new(py);
        let counters = serde_json::to_value(out.stats).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        if let Some(m) = counters.as_object() {
            for (k, v) in m {
                stats.set_item(k, v.as_u64())?;
            }
        }
        stats.set_item("transverse_cells", transverse_cells)?;
        stats.set_item("interior_cells", interior_cells)?;
        stats.set_item("preprocess_s", preprocess_s)?;
        stats.set_item("render_s", render_s)?;
        stats.set_item("width", w)?;
        stats.set_item("height", h)?;
        Ok(Self { image, linear, depth, normals, stats: stats.unbind(), png_source: out.image })
    }

    /// The linear image the PNG is encoded from.
    pub fn linear_image(&self) -> &dsr::Image {
        &self.png_source
    }

    /// The uint8 image array.
    pub fn image(&self, py: Python<'_>) -> Py<PyAny> {
        self.image.clone_ref(py)
    }
}

/// An 8-bit sRGB PNG in memory.
pub fn encode_png(img: &dsr::Image) -> PyResult<Vec<u8>> {
    let bytes = img.to_srgb8();
    let mut buf = Vec::new();
    let err = |e: png::EncodingError| PyRuntimeError::new_err(format!("PNG encoding failed: {e}"));
    {
        let mut enc = png::Encoder::new(&mut buf, img.width, img.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut wr = enc.write_header().map_err(err)?;
        wr.write_image_data(&bytes).map_err(err)?;
        wr.finish().map_err(err)?;
    }
    Ok(buf)
}

/// An image size or count from a Python int, as `u32` in `min..=max`.
pub fn count(v: i64, what: &str, min: i64, max: i64) -> PyResult<u32> {
    if v < min || v > max {
        return Err(PyValueError::new_err(format!("{what} = {v} must be in {min}..={max}")));
    }
    Ok(v as u32)
}

/// `obj`, one number or a sequence of them (at least one); `what` names it.
fn numbers(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(v) = convert::number(obj) {
        return Ok(vec![v]);
    }
    let err = || {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{what} must be a number or a list of numbers, got {}",
            convert::repr(obj)
        ))
    };
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(err());
    }
    let v: Vec<f64> =
        obj.try_iter().map_err(|_| err())?.map(|i| convert::number(&i?).map_err(|_| err())).collect::<PyResult<_>>()?;
    if v.is_empty() {
        return Err(PyValueError::new_err(format!("{what} must not be an empty list")));
    }
    Ok(v)
}

/// `v` for `n` surfaces: one value for all, or one per surface.
fn per_surface(v: Vec<f64>, n: usize, what: &str) -> PyResult<Vec<f64>> {
    match v.len() {
        1 => Ok(vec![v[0]; n]),
        l if l == n => Ok(v),
        l => Err(PyValueError::new_err(format!(
            "{what} has {l} values for {n} isovalues: give one, or one per isovalue"
        ))),
    }
}

/// Renders the isosurface ``iso`` of ``volume`` and returns the image as an
/// ``(height, width, 3)`` uint8 sRGB array (or a ``RenderResult`` with depth,
/// normals and stats when ``return_result=True``).
///
/// ``volume`` is a ``dsr.Volume`` or a 3-D array of shape ``(nz, ny, nx)``.
/// Values above ``iso`` are inside the surface. ``camera`` is a
/// ``dsr.Camera``, a dict with its keywords (``eye``, ``look_at``, ``up``,
/// ``fov`` in degrees, ``projection``, ``ortho_height``), or ``None`` to
/// frame the volume (``Camera.framing``). ``lights`` is a list of dicts
/// ``{"type": "point", "position": (x, y, z), "color": (r, g, b), "intensity": 1.0}``
/// or ``{"type": "directional", "direction": ...}`` (without ``"type"``, a dict
/// with a ``"direction"`` is directional), checked as a scene file's
/// ``[[lights]]`` are (finite colours and intensities in [0, 1e6]; positions
/// within ±1e30; finite, non-zero directions); ``None`` puts one white
/// point light at the eye (as scene files without lights do), ``[]`` gives
/// ambient light only. A point light's ``"radius"`` makes it a sphere
/// light and a directional light's ``"angle"`` (degrees, in [0, 180)) gives
/// it a disc: both cast soft shadows, with ``light_samples`` shadow rays
/// (1 to 1024) per shaded point. ``ambient_occlusion`` is ``None`` (off) or
/// ``{"samples": 16, "distance": d}``: cosine-weighted rays up to ``d`` world
/// units scale the ambient term. ``shadows`` is ``"fast"`` (the paper's test),
/// ``"naive"`` or ``"off"``; ``intersection`` ``"exact"`` (the default) or
/// ``"linear"`` (the paper's); ``normals`` ``"central"``, ``"trilinear"`` or ``"smooth"`` (for 8-bit data); ``samples=N``
/// casts N×N rays per pixel, in every pixel (``antialias="grid"``) or, with
/// ``antialias="adaptive"``, one ray per pixel and N×N only where a pixel
/// differs from a neighbour (checker floors are then filtered). Colours are linear RGB in [0, 1]; ``ambient``,
/// ``diffuse``, ``specular``, ``shininess`` and ``reflectivity`` are the
/// Phong material. ``max_depth`` (mirror bounces) is at most 100. The GIL is released while rendering; Ctrl-C stops the
/// render and raises ``KeyboardInterrupt``.
///
/// Several surfaces: ``iso`` may be a list of isovalues; then ``opacity``
/// (each in [0, 1], default 1: below 1 the surface is translucent, every
/// crossing composited front to back) and ``color`` may be one value for
/// all or a list with one per isovalue. ``clip`` is a dict with the keys of
/// a scene file's ``[[clips]]`` (``point`` and ``normal``, or ``box`` =
/// ``{"min": ..., "max": ...}``; ``cap``; ``cap_texture`` = ``{"colormap":
/// ..., "range": ...}``, of this volume) or a list of them; ``slices`` a
/// dict or list of dicts with the keys of ``[[slices]]`` (``axis`` and
/// ``index``, or ``point`` and ``normal``; ``colormap``, ``range``,
/// ``opacity``, ``lit``, ``shadows``). World coordinates are the volume's
/// (index times spacing plus origin).
#[pyfunction]
#[pyo3(signature = (
    volume, *, iso, width = 512, height = 512, camera = None, lights = None, shadows = "fast",
    max_depth = 10, intersection = "exact", normals = "central", samples = 1, antialias = "grid",
    light_samples = 16, ambient_occlusion = None, color = None, background = None, ambient = None, diffuse = None, specular = None,
    shininess = None, reflectivity = None, opacity = None, clip = None, slices = None,
    return_result = false
))]
#[allow(clippy::too_many_arguments)]
pub fn render<'py>(
    py: Python<'py>,
    volume: &Bound<'py, PyAny>,
    iso: &Bound<'py, PyAny>,
    width: i64,
    height: i64,
    camera: Option<&Bound<'py, PyAny>>,
    lights: Option<&Bound<'py, PyAny>>,
    shadows: &str,
    max_depth: i64,
    intersection: &str,
    normals: &str,
    samples: i64,
    antialias: &str,
    light_samples: i64,
    ambient_occlusion: Option<&Bound<'py, PyAny>>,
    color: Option<&Bound<'py, PyAny>>,
    background: Option<&Bound<'py, PyAny>>,
    ambient: Option<f64>,
    diffuse: Option<f64>,
    specular: Option<f64>,
    shininess: Option<f64>,
    reflectivity: Option<f64>,
    opacity: Option<&Bound<'py, PyAny>>,
    clip: Option<&Bound<'py, PyAny>>,
    slices: Option<&Bound<'py, PyAny>>,
    return_result: bool,
) -> PyResult<Py<PyAny>> {
    let grid = match volume.cast::<Volume>() {
        Ok(v) => v.get().grid.clone(),
        Err(_) => Arc::new(convert::grid_from_array(volume, [1.0; 3], [0.0; 3])?),
    };
    let isos = numbers(iso, "iso")?;
    if let Some(bad) = isos.iter().find(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("iso = {bad} must be finite")));
    }
    let n = isos.len();
    let opacities = match opacity {
        Some(o) => per_surface(numbers(o, "opacity")?, n, "opacity")?,
        None => vec![1.0; n],
    };
    let colors: Vec<Option<[f64; 3]>> = match color {
        Some(c) => match vec3(c, "color") {
            Ok(one) => vec![Some(one); n],
            Err(_) if c.len().is_ok_and(|l| l == n) && n > 1 => c
                .try_iter()?
                .enumerate()
                .map(|(i, item)| vec3(&item?, &format!("color[{i}]")).map(Some))
                .collect::<PyResult<_>>()?,
            Err(e) => return Err(e),
        },
        None => vec![None; n],
    };
    let mut surfaces = Vec::with_capacity(n);
    for (i, (&iso, color)) in isos.iter().zip(colors).enumerate() {
        let material = MaterialDesc { color, ambient, diffuse, specular, shininess, reflectivity }
            .build(&Material::default())
            .py()?;
        let opacity = dsr::scene::check::unit_interval("opacity", opacities[i]).map_err(PyValueError::new_err)?;
        surfaces.push(Surface { volume: 0, iso, material, texture: None, opacity });
    }
    let mut image = ImageDesc {
        width: count(width, "width", 1, u32::MAX as i64)?,
        height: count(height, "height", 1, u32::MAX as i64)?,
        samples: count(samples, "samples", 1, 64)?,
        antialias: parse_setting(antialias, "antialias mode").py()?,
        ..ImageDesc::default()
    };
    if let Some(c) = background {
        image.background = vec3(c, "background")?;
    }
    let settings = RenderSettings {
        intersection: parse_setting(intersection, "intersection method").py()?,
        normals: parse_setting(normals, "normal method").py()?,
        shadows: parse_setting(shadows, "shadow mode").py()?,
        max_depth: count(max_depth, "max_depth", 0, dsr::scene::MAX_DEPTH_LIMIT as i64)?,
        light_samples: count(light_samples, "light_samples", 1, dsr::scene::MAX_LIGHT_SAMPLES as i64)?,
        ambient_occlusion: ambient_occlusion.map(crate::camera::ambient_occlusion_from_py).transpose()?,
        ..RenderSettings::default()
    };
    let placed = vec![dsr::scene::Volume::new("volume", grid, &Transform::default()).py()?];
    let clips = crate::inside::clips_from_py(clip, &placed)?;
    let slices = crate::inside::slices_from_py(slices, &placed)?;
    let camera = camera.map(|c| Camera::from_py(c).map(|c| c.inner)).transpose()?;
    let lights = lights.map(lights_from_py).transpose()?;
    let scene =
        SceneParts { image, camera, lights, settings, volumes: placed, surfaces, planes: Vec::new(), clips, slices }
            .into_scene()
            .py()?;
    let result = RenderResult::new(py, render_cancellable(py, &scene)?)?;
    if return_result {
        Ok(Py::new(py, result)?.into_any())
    } else {
        Ok(result.image(py))
    }
}
