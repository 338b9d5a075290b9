//! `dsr.Camera`, and cameras and lights given as dicts.

use dsr::math::DVec3;
use dsr::scene::desc::{default_fov, default_up, CameraDesc, LightDesc, LightKind, ProjectionName};
use dsr::scene::{
    auto_camera, orbit_camera, scene_surface_bounds, view_camera, AmbientOcclusion, Light, Projection, View,
};
use dsr::setting::parse_setting;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::convert::{self, number, vec3};
use crate::errors::IntoPyResult as _;
use crate::scene::Scene;
use crate::volume::Volume;

/// A pinhole (``projection="perspective"``, vertical ``fov`` in degrees) or
/// parallel (``projection="orthographic"``, ``ortho_height`` in world units)
/// camera at ``eye`` looking at ``look_at``, with ``up`` roughly upwards.
/// All positions are world-space ``(x, y, z)``.
///
/// Raises ``ValueError`` if ``eye == look_at``, ``up`` is zero or parallel to
/// the view direction, or ``fov`` is not in (0, 180).
#[pyclass(frozen, module = "dsr", name = "Camera")]
#[derive(Clone)]
pub struct Camera {
    pub inner: dsr::scene::Camera,
    eye: [f64; 3],
    look_at: [f64; 3],
    up: [f64; 3],
}

const CAMERA_KEYS: [&str; 6] = ["eye", "look_at", "up", "fov", "projection", "ortho_height"];

#[pymethods]
impl Camera {
    #[new]
    #[pyo3(signature = (eye, look_at, *, up = None, fov = 40.0, projection = "perspective", ortho_height = None))]
    fn py_new(
        eye: &Bound<'_, PyAny>,
        look_at: &Bound<'_, PyAny>,
        up: Option<&Bound<'_, PyAny>>,
        fov: f64,
        projection: &str,
        ortho_height: Option<f64>,
    ) -> PyResult<Self> {
        let up = up.map(|u| vec3(u, "camera up")).transpose()?.unwrap_or_else(default_up);
        Self::build(vec3(eye, "camera eye")?, vec3(look_at, "camera look_at")?, up, fov, projection, ortho_height)
    }

    /// The camera that ``render`` uses by default: it looks at the centre of
    /// the volume's box from the direction ``(1, -1.5, 1)``, z up, with a 30°
    /// field of view and the whole box in view.
    #[staticmethod]
    fn framing(volume: &Volume) -> PyResult<Self> {
        let (lo, hi) = volume.grid.world_bounds();
        Self::auto(lo, hi)
    }

    /// A camera on an orbit about the centre of ``scene``'s surfaces (the
    /// box of the cells they cross; the volumes' box when none is seen),
    /// framed so that box fits the view: ``azimuth`` degrees about the
    /// world's +z from the front view (0: the eye on +y, anterior for
    /// medical data; 90: from the left, i.e. -x; -90: from the right),
    /// ``elevation`` degrees above the horizontal (within (-90, 90)), z up.
    #[staticmethod]
    #[pyo3(signature = (scene, azimuth = 30.0, elevation = 20.0, *, fov = 30.0))]
    fn orbit(py: Python<'_>, scene: &Bound<'_, Scene>, azimuth: f64, elevation: f64, fov: f64) -> PyResult<Self> {
        let (lo, hi) = framed_box(py, scene)?;
        Ok(Self::from_core(orbit_camera(lo, hi, azimuth, elevation, fov).py()?))
    }

    /// The camera of a named view of ``scene``'s surfaces, as ``dsr render
    /// --view``: ``"front"`` (from anterior, +y), ``"back"``, ``"left"``
    /// (from the subject's left, -x), ``"right"``, ``"top"``, ``"bottom"``
    /// or ``"iso"``, in the world's RAS+ frame, framed as ``orbit`` frames.
    #[staticmethod]
    #[pyo3(signature = (name, scene, *, fov = 30.0))]
    fn view(py: Python<'_>, name: &str, scene: &Bound<'_, Scene>, fov: f64) -> PyResult<Self> {
        let view: View = name.parse().py()?;
        let (lo, hi) = framed_box(py, scene)?;
        Ok(Self::from_core(view_camera(view, lo, hi, fov).py()?))
    }

    /// What pickling needs to make the same camera (``dsr._pickle``):
    /// ``(eye, look_at, up, "perspective", fov_radians)`` or ``(..., "orthographic", ortho_height)``.
    fn _parts(&self) -> ([f64; 3], [f64; 3], [f64; 3], &'static str, f64) {
        let (kind, v) = match self.inner.projection() {
            Projection::Perspective { fov_y_radians } => ("perspective", fov_y_radians),
            Projection::Orthographic { ortho_height } => ("orthographic", ortho_height),
        };
        (self.eye, self.look_at, self.up, kind, v)
    }

    /// The camera of ``_parts`` (bit for bit the same).
    #[staticmethod]
    fn _from_parts(eye: [f64; 3], look_at: [f64; 3], up: [f64; 3], kind: &str, value: f64) -> PyResult<Self> {
        let projection = match kind {
            "perspective" => Projection::Perspective { fov_y_radians: value },
            "orthographic" => Projection::Orthographic { ortho_height: value },
            _ => return Err(PyValueError::new_err(format!("unknown projection {kind:?}"))),
        };
        let inner = dsr::scene::Camera::new(eye.into(), look_at.into(), up.into(), projection).py()?;
        Ok(Self { inner, eye, look_at, up })
    }

    /// Eye position.
    #[getter]
    fn eye(&self) -> (f64, f64, f64) {
        self.eye.into()
    }

    /// The point looked at.
    #[getter]
    fn look_at(&self) -> (f64, f64, f64) {
        self.look_at.into()
    }

    /// The up hint.
    #[getter]
    fn up(&self) -> (f64, f64, f64) {
        self.up.into()
    }

    /// Unit view direction.
    #[getter]
    fn forward(&self) -> (f64, f64, f64) {
        self.inner.forward().into()
    }

    /// ``"perspective"`` or ``"orthographic"``.
    #[getter]
    fn projection(&self) -> &'static str {
        match self.inner.projection() {
            Projection::Perspective { .. } => "perspective",
            Projection::Orthographic { .. } => "orthographic",
        }
    }

    /// Vertical field of view in degrees (``None`` for an orthographic camera).
    #[getter]
    fn fov(&self) -> Option<f64> {
        match self.inner.projection() {
            Projection::Perspective { fov_y_radians } => Some(fov_y_radians.to_degrees()),
            Projection::Orthographic { .. } => None,
        }
    }

    /// View height in world units (``None`` for a perspective camera).
    #[getter]
    fn ortho_height(&self) -> Option<f64> {
        match self.inner.projection() {
            Projection::Perspective { .. } => None,
            Projection::Orthographic { ortho_height } => Some(ortho_height),
        }
    }

    fn __repr__(&self) -> String {
        let p = match self.inner.projection() {
            Projection::Perspective { fov_y_radians } => format!("fov={}", fov_y_radians.to_degrees()),
            Projection::Orthographic { ortho_height } => {
                format!("projection='orthographic', ortho_height={ortho_height}")
            }
        };
        format!("Camera(eye={:?}, look_at={:?}, up={:?}, {p})", self.eye(), self.look_at(), self.up())
    }
}

impl Camera {
    fn build(
        eye: [f64; 3],
        look_at: [f64; 3],
        up: [f64; 3],
        fov: f64,
        projection: &str,
        ortho_height: Option<f64>,
    ) -> PyResult<Self> {
        let projection = parse_setting::<ProjectionName>(projection, "camera projection").py()?;
        let inner = CameraDesc { projection, eye, look_at, up, fov, ortho_height }.build().py()?;
        Ok(Self { inner, eye, look_at, up })
    }

    /// The Python camera of a core camera.
    pub fn from_core(inner: dsr::scene::Camera) -> Self {
        Self { inner, eye: inner.eye().to_array(), look_at: inner.look_at().to_array(), up: inner.up_hint().to_array() }
    }

    /// The core's automatic camera for the box `[lo, hi]`.
    pub fn auto(lo: DVec3, hi: DVec3) -> PyResult<Self> {
        let inner = auto_camera(lo, hi).py()?;
        // auto_camera looks at the box centre with z up (see its docs)
        Ok(Self { inner, eye: inner.eye().to_array(), look_at: (0.5 * (lo + hi)).to_array(), up: [0.0, 0.0, 1.0] })
    }

    /// A camera from a `Camera`, or a dict with the constructor's keywords.
    pub fn from_py(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(c) = obj.cast::<Camera>() {
            return Ok(c.get().clone());
        }
        let Ok(d) = obj.cast::<PyDict>() else {
            return Err(PyTypeError::new_err(format!(
                "camera must be a dsr.Camera or a dict with keys {}, got {}",
                CAMERA_KEYS.join(", "),
                convert::repr(obj)
            )));
        };
        check_keys(d, &CAMERA_KEYS, "camera")?;
        let need = |k: &str| -> PyResult<[f64; 3]> {
            let v = d.get_item(k)?.ok_or_else(|| PyValueError::new_err(format!("camera needs {k:?} = (x, y, z)")))?;
            vec3(&v, &format!("camera {k}"))
        };
        let up = match d.get_item("up")? {
            Some(u) => vec3(&u, "camera up")?,
            None => default_up(),
        };
        let fov = d.get_item("fov")?.map(|f| number(&f)).transpose()?.unwrap_or_else(default_fov);
        let projection: String =
            d.get_item("projection")?.map(|p| p.extract()).transpose()?.unwrap_or_else(|| "perspective".into());
        let ortho_height = d.get_item("ortho_height")?.map(|h| number(&h)).transpose()?;
        Self::build(need("eye")?, need("look_at")?, up, fov, &projection, ortho_height)
    }
}

/// The box a camera of `scene` frames: its surfaces', else its volumes'.
fn framed_box(py: Python<'_>, scene: &Bound<'_, Scene>) -> PyResult<(DVec3, DVec3)> {
    let mut s = scene.borrow_mut();
    let built = s.built(py)?;
    Ok(scene_surface_bounds(built).unwrap_or_else(|| built.world_bounds()))
}

const LIGHT_KEYS: [&str; 7] = ["type", "position", "direction", "color", "intensity", "radius", "angle"];

/// Lights from a list (or tuple) of dicts
/// `{"type": "point", "position": ..., "color": ..., "intensity": ...}` or
/// `{"type": "directional", "direction": ..., ...}`, built as the scene
/// file's `[[lights]]` are.
pub fn lights_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Light>> {
    let items: Vec<Bound<'_, PyAny>> = if let Ok(l) = obj.cast::<PyList>() {
        l.iter().collect()
    } else if let Ok(t) = obj.cast::<PyTuple>() {
        t.iter().collect()
    } else if obj.is_instance_of::<PyDict>() {
        vec![obj.clone()]
    } else {
        return Err(PyTypeError::new_err(format!("lights must be a list of dicts, got {}", convert::repr(obj))));
    };
    items.iter().enumerate().map(|(i, l)| light_from_py(l, i)).collect()
}

/// One light dict as the scene file's [`LightDesc`]; without `"type"`, a
/// dict with a `"direction"` is a directional light, any other a point light.
fn light_from_py(obj: &Bound<'_, PyAny>, i: usize) -> PyResult<Light> {
    let d = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "lights[{i}] must be a dict with keys {}, got {}",
            LIGHT_KEYS.join(", "),
            convert::repr(obj)
        ))
    })?;
    let what = format!("lights[{i}]");
    check_keys(d, &LIGHT_KEYS, &what)?;
    let kind = match d.get_item("type")? {
        Some(t) => parse_setting::<LightKind>(&t.extract::<String>()?, "light type")
            .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?,
        None if d.contains("direction")? => LightKind::Directional,
        None => LightKind::Point,
    };
    let point = |k: &str| -> PyResult<Option<[f64; 3]>> {
        d.get_item(k)?.map(|v| vec3(&v, &format!("{what}.{k}"))).transpose()
    };
    let desc = LightDesc {
        kind,
        position: point("position")?,
        direction: point("direction")?,
        color: point("color")?.unwrap_or([1.0; 3]),
        intensity: d.get_item("intensity")?.map(|v| number(&v)).transpose()?.unwrap_or(1.0),
        radius: d.get_item("radius")?.map(|v| number(&v)).transpose()?,
        angle: d.get_item("angle")?.map(|v| number(&v)).transpose()?,
    };
    desc.build(&what).py()
}

const AO_KEYS: [&str; 2] = ["samples", "distance"];

/// `ambient_occlusion = {"samples": 16, "distance": 10.0}` as the scene
/// file's `[render] ambient_occlusion` (`samples` optional, default 16).
pub fn ambient_occlusion_from_py(obj: &Bound<'_, PyAny>) -> PyResult<AmbientOcclusion> {
    let what = "ambient_occlusion";
    let d = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a dict with keys {}, got {}",
            AO_KEYS.join(", "),
            convert::repr(obj)
        ))
    })?;
    check_keys(d, &AO_KEYS, what)?;
    let samples = match d.get_item("samples")? {
        Some(v) => {
            let n: i64 = v.extract().map_err(|_| PyTypeError::new_err(format!("{what}.samples must be an integer")))?;
            u32::try_from(n).map_err(|_| {
                PyValueError::new_err(format!("{what}.samples = {n} must be in 1..={}", dsr::scene::MAX_LIGHT_SAMPLES))
            })?
        }
        None => 16,
    };
    let distance = match d.get_item("distance")? {
        Some(v) => number(&v)?,
        None => return Err(PyValueError::new_err(format!("{what} needs distance (world units)"))),
    };
    let ao = AmbientOcclusion { samples, distance };
    ao.check().py()?;
    Ok(ao)
}

fn check_keys(d: &Bound<'_, PyDict>, allowed: &[&str], what: &str) -> PyResult<()> {
    for k in d.keys() {
        let name: String = k.extract().map_err(|_| PyTypeError::new_err(format!("{what} keys must be strings")))?;
        if !allowed.contains(&name.as_str()) {
            return Err(PyValueError::new_err(format!(
                "{what}: unknown key {name:?}; expected one of: {}",
                allowed.join(", ")
            )));
        }
    }
    Ok(())
}
