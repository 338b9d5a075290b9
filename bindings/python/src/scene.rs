//! `dsr.Scene`: a scene file loaded and validated, or a scene built from
//! Python objects (`Scene()` and its `add_*` methods).
//!
//! A scene is kept as its scene-file table (the TOML keys, paths made
//! absolute) plus the volumes given as arrays in memory; it is built (the
//! volumes loaded and placed, every key checked by the scene file's own
//! rules) when first rendered, viewed or asked about, and again after a
//! change. An array volume stands for the file its table names
//! (`file = "NAME.nrrd"`) until [`Scene::save`] writes it there, so
//! `to_toml` gives exactly what `Scene.load` reads back.

use std::path::{Path, PathBuf};

use dsr::scene::desc::{camera_table, SceneDesc};
use dsr::scene::Preloaded;
use dsr::setting::parse_setting;
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyString};

use crate::camera::{ambient_occlusion_from_py, Camera};
use crate::convert;
use crate::errors::IntoPyResult as _;
use crate::render::{count, encode_png, render_cached, render_cancellable, warn_all, RenderResult};
use crate::volume::Volume;

/// One frame of an animation: its camera and `(iso, opacity)` per surface.
type FramePlan = (Camera, Vec<(f64, f64)>);

/// Largest side of the preview that ``_repr_png_`` renders.
const PREVIEW_SIDE: u32 = 256;

/// What a scene built in Python is called in messages.
const BUILT_NAME: &str = "<scene built in Python>";

/// A scene: image, camera, render settings, lights, volumes, surfaces,
/// planes, clips and slices, as in a scene file (TOML; see the scene file
/// documentation of the ``dsr`` crate, ``scene/desc/mod.rs``, for the keys).
///
/// ``Scene.load(path)`` and ``Scene.from_toml(text)`` read one;
/// ``Scene()`` starts an empty one for ``add_volume``, ``add_surface``,
/// ``add_light``, ``add_plane``, ``add_clip``, ``add_slice``,
/// ``set_image``, ``set_render`` and ``camera = ...``, whose keyword
/// arguments are the scene file's keys (checked when the scene is next
/// built: on ``render``, ``view`` or a property read).
/// ``to_toml()`` gives the scene file and ``save(path)`` writes it (with
/// the volumes given as arrays beside it), both read back by ``Scene.load``.
#[pyclass(module = "dsr", name = "Scene")]
pub struct Scene {
    /// The scene file's table (paths absolute).
    table: toml::Table,
    /// Volumes given as arrays, by name; each stands for its table's `file`.
    memory: Preloaded,
    /// The scene file, or a placeholder naming where the scene came from.
    path: PathBuf,
    /// The folder relative paths are taken from.
    base: PathBuf,
    /// The scene as last built; `None` after a change.
    built: Option<dsr::Scene>,
    /// The cell classes of the frames rendered so far (`_render_frame`):
    /// the frames of one scene classify once per isovalue.
    cache: dsr::PrepCache,
}

#[pymethods]
impl Scene {
    /// An empty scene to build with the ``add_*`` methods.
    #[new]
    fn py_new() -> Self {
        Self {
            table: toml::Table::new(),
            memory: Preloaded::new(),
            path: PathBuf::from(BUILT_NAME),
            base: PathBuf::from("."),
            built: None,
            cache: dsr::PrepCache::default(),
        }
    }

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
        warn_all(py, &warnings)?;
        let text =
            std::fs::read_to_string(&path).map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let table = dsr_view::scene_file_table(&text, &base).map_err(PyValueError::new_err)?;
        Ok(Self { table, memory: Preloaded::new(), path, base, built: Some(inner), cache: dsr::PrepCache::default() })
    }

    /// A scene from TOML ``text`` (the scene file's keys); data files are
    /// relative to the folder ``base`` (default: the working folder). Raises
    /// as ``Scene.load`` does.
    #[staticmethod]
    #[pyo3(signature = (text, base = None))]
    fn from_toml(py: Python<'_>, text: &str, base: Option<PathBuf>) -> PyResult<Self> {
        let base = base.unwrap_or_else(|| PathBuf::from("."));
        let path = base.join("<text>");
        let (inner, warnings) = py
            .detach(|| {
                let desc = SceneDesc::parse(text, &path)?;
                dsr::scene::build_scene_preloaded(desc, text, &path, &base, &Preloaded::new())
            })
            .py()?;
        warn_all(py, &warnings)?;
        let table = dsr_view::scene_file_table(text, &base).map_err(PyValueError::new_err)?;
        Ok(Self { table, memory: Preloaded::new(), path, base, built: Some(inner), cache: dsr::PrepCache::default() })
    }

    /// Adds volume ``name``: a ``dsr.Volume`` or an array of shape
    /// ``(nz, ny, nx)`` (kept in memory; ``save`` writes it beside the
    /// scene file as ``<scene>.<name>.nrrd``), or the path of a volume file.
    /// ``keys`` are the ``[volumes.NAME]`` keys: ``spacing``, ``origin``,
    /// ``transform``, ``smooth``, for raw files ``dims`` and ``dtype``, ...
    /// Raises ``ValueError`` if a volume of that name exists.
    #[pyo3(signature = (name, volume, **keys))]
    fn add_volume(&mut self, name: &str, volume: &Bound<'_, PyAny>, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        if name.is_empty() {
            return Err(PyValueError::new_err("a volume's name must not be empty"));
        }
        if volume_names(&self.table).iter().any(|n| n == name) {
            return Err(PyValueError::new_err(format!("the scene already has a volume named {name:?}")));
        }
        let mut t = table_from_keys(keys, &format!("volumes.{name}"))?;
        if t.contains_key("file") {
            return Err(PyValueError::new_err(format!(
                "volumes.{name}: give the file as the volume argument, not as file="
            )));
        }
        let memory = if let Ok(v) = volume.cast::<Volume>() {
            Some(v.get().grid.clone())
        } else if volume.is_instance_of::<PyString>() || volume.hasattr("__fspath__")? {
            let p: PathBuf = volume.extract()?;
            let p = if p.is_relative() { std::env::current_dir()?.join(p) } else { p };
            t.insert("file".into(), p.to_string_lossy().into_owned().into());
            None
        } else {
            Some(std::sync::Arc::new(convert::grid_from_array(volume, [1.0; 3], [0.0; 3])?))
        };
        if let Some(grid) = memory {
            t.insert("file".into(), format!("{name}.nrrd").into());
            self.memory.insert(name.to_owned(), grid);
        }
        section(&mut self.table, "volumes")?.insert(name.to_owned(), t.into());
        self.changed();
        Ok(())
    }

    /// Adds an isosurface of volume ``volume`` at ``iso``; ``keys`` are the
    /// ``[[surfaces]]`` keys (``color``, ``opacity``, ``ambient``,
    /// ``diffuse``, ``specular``, ``shininess``, ``reflectivity``,
    /// ``texture``, ...). Raises ``ValueError`` for a volume not in the scene.
    #[pyo3(signature = (volume, iso, **keys))]
    fn add_surface(&mut self, volume: &str, iso: f64, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let names = volume_names(&self.table);
        if !names.iter().any(|n| n == volume) {
            return Err(PyValueError::new_err(format!(
                "surface on volume {volume:?}: no such volume (the scene has: {})",
                if names.is_empty() { "none".to_owned() } else { names.join(", ") }
            )));
        }
        let mut t = table_from_keys(keys, "surface")?;
        t.insert("volume".into(), volume.into());
        t.insert("iso".into(), iso.into());
        self.push("surfaces", t)
    }

    /// Adds a light; ``keys`` are the ``[[lights]]`` keys (``type``,
    /// ``position`` or ``direction``, ``color``, ``intensity``, ``radius``,
    /// ``angle``). A scene without lights has one at the eye.
    #[pyo3(signature = (**keys))]
    fn add_light(&mut self, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let t = table_from_keys(keys, "light")?;
        self.push("lights", t)
    }

    /// Adds a plane; ``keys`` are the ``[[planes]]`` keys (``point``,
    /// ``normal``, ``color``, ``checker``, ``reflectivity``, ...).
    #[pyo3(signature = (**keys))]
    fn add_plane(&mut self, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let t = table_from_keys(keys, "plane")?;
        self.push("planes", t)
    }

    /// Adds a clip; ``keys`` are the ``[[clips]]`` keys.
    #[pyo3(signature = (**keys))]
    fn add_clip(&mut self, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let t = table_from_keys(keys, "clip")?;
        self.push("clips", t)
    }

    /// Adds a slice; ``keys`` are the ``[[slices]]`` keys.
    #[pyo3(signature = (**keys))]
    fn add_slice(&mut self, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let t = table_from_keys(keys, "slice")?;
        self.push("slices", t)
    }

    /// Sets ``[image]`` keys (``width``, ``height``, ``samples``,
    /// ``antialias``, ``background``); others are kept.
    #[pyo3(signature = (**keys))]
    fn set_image(&mut self, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        self.merge("image", keys)
    }

    /// Sets ``[render]`` keys (``shadows``, ``intersection``, ``normals``,
    /// ``light_samples``, ``ambient_occlusion``, ...); others are kept.
    #[pyo3(signature = (**keys))]
    fn set_render(&mut self, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        self.merge("render", keys)
    }

    /// The camera (a ``dsr.Camera``; the automatic one when none was set).
    /// Set it to a ``dsr.Camera`` (say ``dsr.Camera.orbit(scene, 30, 20)``)
    /// or a dict of the camera's keywords.
    #[getter]
    fn get_camera(&mut self, py: Python<'_>) -> PyResult<Camera> {
        Ok(Camera::from_core(self.built(py)?.camera))
    }

    #[setter]
    fn set_camera(&mut self, camera: &Bound<'_, PyAny>) -> PyResult<()> {
        let c = Camera::from_py(camera)?;
        self.table.insert("camera".into(), camera_table(&c.inner).into());
        self.changed();
        Ok(())
    }

    /// The scene file as TOML text, with every path absolute; ``Scene.load``
    /// of it gives this scene. Raises ``ValueError`` while a volume is an
    /// array in memory: ``save`` writes those to files first.
    fn to_toml(&self) -> PyResult<String> {
        if let Some(name) = self.memory.keys().next() {
            return Err(PyValueError::new_err(format!(
                "volume {name:?} is an array in memory, not a file: Scene.save(path) writes it beside the scene file"
            )));
        }
        toml::to_string(&self.table).map_err(|e| PyValueError::new_err(format!("writing the scene: {e}")))
    }

    /// Writes the scene file at ``path`` (``.toml``) and each volume given
    /// as an array beside it as ``<stem>.<name>.nrrd`` (float32, with its
    /// spacing and origin), all or nothing; the scene then refers to those
    /// files. The scene is checked first: nothing is written for a scene
    /// that does not build.
    fn save(&mut self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        self.built(py)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
        let mut written = self.table.clone();
        let mut absolute = self.table.clone();
        let mut out = dsr::output::StagedOutputs::new(None);
        for (name, grid) in &self.memory {
            let file = format!("{stem}.{name}.nrrd");
            let target = dir.join(&file);
            py.detach(|| dsr::io::stage_volume(&mut out, &target, grid)).py()?;
            set_file(&mut written, name, file.into());
            let abs = std::path::absolute(&target).unwrap_or(target);
            set_file(&mut absolute, name, abs.to_string_lossy().into_owned().into());
        }
        let text = toml::to_string(&written).map_err(|e| PyValueError::new_err(format!("writing the scene: {e}")))?;
        out.stage(&path, |w| w.write_all(text.as_bytes()).map_err(|e| dsr::Error::io(&path, e))).py()?;
        out.commit().py()?;
        self.table = absolute;
        self.memory.clear();
        Ok(())
    }

    /// The scene file (``Scene()``: a placeholder; ``from_toml``: ``base / "<text>"``).
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Image width in pixels, from ``[image]``.
    #[getter]
    fn width(&mut self, py: Python<'_>) -> PyResult<u32> {
        Ok(self.built(py)?.width)
    }

    /// Image height in pixels, from ``[image]``.
    #[getter]
    fn height(&mut self, py: Python<'_>) -> PyResult<u32> {
        Ok(self.built(py)?.height)
    }

    /// N: N×N rays per pixel, from ``[image]``.
    #[getter]
    fn samples(&mut self, py: Python<'_>) -> PyResult<u32> {
        Ok(self.built(py)?.samples)
    }

    /// Names of the volumes, in file order.
    #[getter]
    fn volumes(&self) -> Vec<String> {
        volume_names(&self.table)
    }

    /// Renders the scene, optionally overriding the image size, the samples,
    /// the anti-aliasing (``"grid"``, ``"adaptive"``),
    /// the shadow mode (``"fast"``, ``"naive"``, ``"off"``), the
    /// intersection method (``"linear"``, ``"exact"``), the shadow rays per
    /// light (``light_samples``) and the ambient occlusion
    /// (``{"samples": 16, "distance": 10.0}``, or ``False`` for none), as the
    /// CLI's options do. The GIL is released; Ctrl-C raises ``KeyboardInterrupt``.
    #[pyo3(signature = (*, width = None, height = None, samples = None, antialias = None, shadows = None, intersection = None, light_samples = None, ambient_occlusion = None))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &mut self,
        py: Python<'_>,
        width: Option<i64>,
        height: Option<i64>,
        samples: Option<i64>,
        antialias: Option<&str>,
        shadows: Option<&str>,
        intersection: Option<&str>,
        light_samples: Option<i64>,
        ambient_occlusion: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<RenderResult> {
        let mut scene = self.built(py)?.clone();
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
        if let Some(n) = light_samples {
            scene.settings.light_samples = count(n, "light_samples", 1, i64::from(dsr::scene::MAX_LIGHT_SAMPLES))?;
        }
        if let Some(ao) = ambient_occlusion {
            scene.settings.ambient_occlusion = match ao.cast::<PyBool>() {
                Ok(b) if !b.is_true() => None,
                Ok(_) => {
                    return Err(PyValueError::new_err(
                        "ambient_occlusion = True: give {\"distance\": D, \"samples\": N}",
                    ))
                }
                Err(_) => Some(ambient_occlusion_from_py(ao)?),
            };
        }
        scene.validate().py()?;
        RenderResult::new(py, render_cancellable(py, &scene)?)
    }

    /// What a cluster worker needs to make the same scene (``dsr.dask``):
    /// ``(toml, base, path, volumes)``, the scene file's text (paths
    /// absolute), its folder, its name, and the volumes given as arrays
    /// (``{name: Volume}``).
    fn _parts(&self, py: Python<'_>) -> PyResult<(String, PathBuf, PathBuf, Py<PyDict>)> {
        let text =
            toml::to_string(&self.table).map_err(|e| PyValueError::new_err(format!("writing the scene: {e}")))?;
        let volumes = PyDict::new(py);
        for (name, grid) in &self.memory {
            volumes.set_item(name, Volume { grid: grid.clone() })?;
        }
        Ok((text, self.base.clone(), self.path.clone(), volumes.unbind()))
    }

    /// The scene of ``_parts`` (built when first used).
    #[staticmethod]
    fn _from_parts(text: &str, base: PathBuf, path: PathBuf, volumes: &Bound<'_, PyDict>) -> PyResult<Self> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| PyValueError::new_err(e.to_string()))?;
        let mut memory = Preloaded::new();
        for (k, v) in volumes.iter() {
            memory.insert(k.extract()?, v.cast::<Volume>()?.get().grid.clone());
        }
        Ok(Self { table, memory, path, base, built: None, cache: dsr::PrepCache::default() })
    }

    /// The frames of an animation of this scene, from the core's motion
    /// maths (``dsr.frames``): an orbit of ``orbit`` frames (``elevation``
    /// degrees, default the camera's), an isovalue sweep ``(a, b, n)`` of
    /// the first surface, or else the scene's ``[[keyframes]]`` at ``fps``.
    /// Each frame is ``(Camera, [(iso, opacity) per surface])``.
    #[pyo3(signature = (*, orbit = None, elevation = None, iso_sweep = None, fps = 24.0))]
    fn _frames(
        &mut self,
        py: Python<'_>,
        orbit: Option<u32>,
        elevation: Option<f64>,
        iso_sweep: Option<(f64, f64, u32)>,
        fps: f64,
    ) -> PyResult<Vec<FramePlan>> {
        use dsr::scene::animation::{frames, Keyframe, Motion};
        if orbit.is_some() && iso_sweep.is_some() {
            return Err(PyValueError::new_err("give one of orbit and iso_sweep, not both"));
        }
        if elevation.is_some() && orbit.is_none() {
            return Err(PyValueError::new_err("elevation applies to orbit"));
        }
        let motion = match (orbit, iso_sweep) {
            (Some(n), _) => Motion::Orbit { frames: n, elevation_degrees: elevation },
            (None, Some((from, to, frames))) => Motion::IsoSweep { from, to, frames },
            (None, None) => Motion::Keyframes { fps },
        };
        let scene = self.built(py)?.clone();
        // the keyframes were checked when the scene was built
        let keys = match self.table.get("keyframes") {
            Some(k) => {
                let mut t = toml::Table::new();
                t.insert("keyframes".into(), k.clone());
                let text = toml::to_string(&t).map_err(|e| PyValueError::new_err(e.to_string()))?;
                let desc = SceneDesc::parse(&text, &self.path).py()?;
                Keyframe::build_all(&desc.keyframes, &scene, |i, _, m| dsr::Error::Scene {
                    path: self.path.clone(),
                    msg: format!("keyframes[{i}]: {m}"),
                })
                .py()?
            }
            None => Vec::new(),
        };
        if matches!(motion, Motion::Keyframes { .. }) && keys.is_empty() {
            return Err(PyValueError::new_err(
                "the scene has no [[keyframes]]: give orbit=N or iso_sweep=(a, b, n), or cameras",
            ));
        }
        let frames = frames(&scene, &keys, &motion).py()?;
        Ok(frames
            .into_iter()
            .map(|f| (Camera::from_core(f.camera), f.surfaces.iter().map(|s| (s.iso, s.opacity)).collect()))
            .collect())
    }

    /// Renders one frame: the scene with ``camera`` (default its own) and
    /// each surface's ``(iso, opacity)`` from ``surfaces`` (default its own),
    /// only the pixels of ``window = (x0, y0, width, height)`` of the image
    /// if given. Cell classes are kept between calls (one classification
    /// per isovalue for all the frames of a scene).
    #[pyo3(signature = (*, camera = None, surfaces = None, window = None))]
    fn _render_frame(
        &mut self,
        py: Python<'_>,
        camera: Option<&Bound<'_, Camera>>,
        surfaces: Option<Vec<(f64, f64)>>,
        window: Option<(u32, u32, u32, u32)>,
    ) -> PyResult<RenderResult> {
        let mut scene = self.built(py)?.clone();
        if let Some(c) = camera {
            scene.camera = c.get().inner;
        }
        if let Some(v) = surfaces {
            if v.len() != scene.surfaces.len() {
                return Err(PyValueError::new_err(format!(
                    "{} surface settings given, the scene has {} surfaces",
                    v.len(),
                    scene.surfaces.len()
                )));
            }
            for (s, (iso, opacity)) in scene.surfaces.iter_mut().zip(v) {
                s.iso = iso;
                s.opacity = opacity;
            }
        }
        scene.validate().py()?;
        let window = window.map(|(x0, y0, width, height)| dsr::render::Window { x0, y0, width, height });
        RenderResult::new(py, render_cached(py, &scene, &mut self.cache, window)?)
    }

    /// A preview at most 256 pixels on a side, with one ray per pixel, as PNG
    /// bytes (Jupyter displays it).
    fn _repr_png_<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut scene = self.built(py)?.clone();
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
        let names: Vec<String> = volume_names(&self.table).iter().map(|n| format!("'{n}'")).collect();
        let count = |k: &str| self.table.get(k).and_then(toml::Value::as_array).map_or(0, Vec::len);
        let size = match &self.built {
            Some(s) => format!("{}x{}, ", s.width, s.height),
            None => String::new(),
        };
        format!(
            "Scene('{}', {size}volumes=[{}], surfaces={}, planes={}, lights={})",
            self.path.display(),
            names.join(", "),
            count("surfaces"),
            count("planes"),
            count("lights")
        )
    }
}

impl Scene {
    /// The scene, built now if a change (or `Scene()`) left it unbuilt;
    /// warnings of the build are issued as `UserWarning`.
    pub fn built(&mut self, py: Python<'_>) -> PyResult<&dsr::Scene> {
        if self.built.is_none() {
            let text =
                toml::to_string(&self.table).map_err(|e| PyValueError::new_err(format!("writing the scene: {e}")))?;
            let (path, base, memory) = (&self.path, &self.base, &self.memory);
            let (scene, warnings) = py
                .detach(|| {
                    let desc = SceneDesc::parse(&text, path)?;
                    dsr::scene::build_scene_preloaded(desc, &text, path, base, memory)
                })
                .map_err(|e| name_the_key(e, &text))
                .py()?;
            warn_all(py, &warnings)?;
            self.built = Some(scene);
        }
        match &self.built {
            Some(s) => Ok(s),
            None => unreachable!("built above"),
        }
    }

    /// The scene-file table (paths absolute), for the viewer's "copy scene".
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    fn changed(&mut self) {
        self.built = None;
    }

    /// Appends `t` to the array of tables `key`.
    fn push(&mut self, key: &str, t: toml::Table) -> PyResult<()> {
        let v = self.table.entry(key).or_insert_with(|| toml::Value::Array(Vec::new()));
        let toml::Value::Array(items) = v else {
            return Err(PyValueError::new_err(format!("the scene's {key} is not an array of tables")));
        };
        items.push(t.into());
        self.changed();
        Ok(())
    }

    /// Merges `keys` into the table `key`.
    fn merge(&mut self, key: &str, keys: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let t = table_from_keys(keys, key)?;
        section(&mut self.table, key)?.extend(t);
        self.changed();
        Ok(())
    }
}

/// A scene error at a line of the TOML written from a scene's table says
/// which key of which table it is (`surfaces[0]: shininess = "shiny"`),
/// since the user wrote keywords, not that text.
fn name_the_key(e: dsr::Error, text: &str) -> dsr::Error {
    let dsr::Error::Scene { path, msg } = e else { return e };
    let located = msg.strip_prefix("line ").and_then(|rest| {
        let (line, rest) = rest.split_once(", column ")?;
        let (_, what) = rest.split_once(": ")?;
        Some((line.parse::<usize>().ok()?, what))
    });
    let Some((line, what)) = located else { return dsr::Error::Scene { path, msg } };
    let mut table = String::new();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for l in text.lines().take(line) {
        let l = l.trim();
        if let Some(name) = l.strip_prefix("[[").and_then(|x| x.strip_suffix("]]")) {
            let n = counts.entry(name.to_owned()).or_insert(0);
            table = format!("{name}[{n}]");
            *n += 1;
        } else if let Some(name) = l.strip_prefix('[').and_then(|x| x.strip_suffix(']')) {
            table = name.to_owned();
        }
    }
    let key = text.lines().nth(line.saturating_sub(1)).unwrap_or("").trim();
    let at = match (table.is_empty(), key.is_empty() || key.starts_with('[')) {
        (true, _) => key.to_owned(),
        (false, true) => table,
        (false, false) => format!("{table}: {key}"),
    };
    dsr::Error::Scene { path, msg: format!("{at}: {what}") }
}

/// The sub-table `key` of `t`, made if missing.
fn section<'t>(t: &'t mut toml::Table, key: &str) -> PyResult<&'t mut toml::Table> {
    match t.entry(key).or_insert_with(|| toml::Table::new().into()) {
        toml::Value::Table(x) => Ok(x),
        _ => Err(PyValueError::new_err(format!("the scene's {key} is not a table"))),
    }
}

/// Sets `volumes.NAME.file` of `t`.
fn set_file(t: &mut toml::Table, name: &str, file: toml::Value) {
    if let Some(toml::Value::Table(v)) = t.get_mut("volumes").and_then(|v| v.get_mut(name)) {
        v.insert("file".into(), file);
    }
}

/// The volume names of a scene table, in its (sorted) order.
fn volume_names(t: &toml::Table) -> Vec<String> {
    match t.get("volumes") {
        Some(toml::Value::Table(v)) => v.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// Keyword arguments as a TOML table; `what` names them in errors.
fn table_from_keys(keys: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    if let Some(d) = keys {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let value = to_toml(&v, &format!("{what}.{k}"))?;
            t.insert(k, value);
        }
    }
    Ok(t)
}

/// A Python value as a TOML value: booleans, integers, floats (numpy's
/// too), strings and paths, sequences (lists, tuples, arrays) and dicts.
fn to_toml(v: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(b.is_true().into());
    }
    if v.is_instance_of::<PyInt>() {
        let n: i64 = v.extract().map_err(|_| PyValueError::new_err(format!("{what}: integer out of range")))?;
        return Ok(n.into());
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(convert::number(v)?.into());
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(s.to_str()?.into());
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(table_from_keys(Some(d), what)?.into());
    }
    if v.hasattr("__fspath__")? {
        let p: PathBuf = v.extract()?;
        return Ok(p.to_string_lossy().into_owned().into());
    }
    if v.hasattr("tolist")? {
        // numpy arrays and scalars
        return to_toml(&v.call_method0("tolist")?, what);
    }
    if let Ok(items) = v.try_iter() {
        let items =
            items.enumerate().map(|(i, x)| to_toml(&x?, &format!("{what}[{i}]"))).collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: {} cannot be a scene-file value (expected a number, string, bool, sequence or dict)",
        convert::repr(v)
    )))
}
