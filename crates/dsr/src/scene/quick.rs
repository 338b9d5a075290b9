//! Quick looks: a scene from one volume file without a scene file, and the
//! named views of the world frame that frame a scene's surfaces.
//!
//! [`load_quick_scene`] loads the volume (any format [`crate::io`] reads; a
//! raw file with its [`RawDesc`](crate::io::RawDesc); one volume of a file
//! holding several with [`LoadOptions`]), puts one surface at the given
//! isovalue (by default Otsu's threshold, the isovalue `dsr info` suggests), and
//! adds a directional light from the camera's upper left, smooth normals,
//! adaptive 3×3 anti-aliasing and an 800×800 image, as the examples use.
//! Its camera is a named [`View`] (by default [`View::Iso`]) framing the
//! box around the surface, not the whole volume, so the object fills the
//! image; [`change_camera`] does the same to a scene file's camera.
//!
//! # Conventions
//! The views follow the world frame, which is RAS+ for medical data
//! ([`crate::volume`]: every file's affine is taken into it): world +x
//! points to the subject's **R**ight, +y **A**nterior, +z **S**uperior. A
//! view is named after the side the eye looks *from*: `front` from
//! anterior (+y), `left` from the subject's left (−x). A LAS-stored and a
//! RAS-stored copy of a scan are the same samples in the world, so they
//! give the same image in every view.
//!
//! The surfaces' box ([`surface_bounds`], [`scene_surface_bounds`]) is
//! the box around every sample above a surface's isovalue (inside, the
//! convention of [`crate::classify`]), grown by one cell on every side (the
//! surface lies between an inside sample and its outside neighbours) and
//! mapped to the world. Every view frames the box's bounding sphere
//! ([`view_camera`]), so the object is at the same scale in every view.

use std::fmt;
use std::path::Path;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde::Deserialize;

use crate::io::LoadOptions;
use crate::math::{box_corners, DVec3};
use crate::render::Prepared;
use crate::scene::build::SceneParts;
use crate::scene::camera::frame_box;
use crate::scene::desc::ImageDesc;
use crate::scene::{
    check, volumes_bounds, Antialias, Camera, CameraChange, Light, NormalMethod, Projection, RenderSettings, Scene,
    ShadowMode, Surface, Transform, Volume,
};
use crate::setting::parse_setting;
use crate::shade::Material;
use crate::volume::{with_samples, Sample};
use crate::{Error, Grid, Result};

/// The vertical field of view of a named view when none is given, degrees
/// (as the automatic camera's).
pub const DEFAULT_VIEW_FOV_DEGREES: f64 = 30.0;

/// A named view: the side of the world box the eye looks from (see the
/// [module docs](self) for the RAS+ frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum View {
    /// From anterior: the eye on +y looking toward −y, up +z. The
    /// subject's right (+x) is on the image's left, as when facing them.
    Front,
    /// From posterior: the eye on −y looking toward +y, up +z; the
    /// subject's right on the image's right.
    Back,
    /// From the subject's left: the eye on −x looking toward +x, up +z;
    /// anterior (+y) on the image's left.
    Left,
    /// From the subject's right: the eye on +x looking toward −x, up +z;
    /// anterior (+y) on the image's right.
    Right,
    /// From superior: the eye on +z looking down, anterior (+y) at the top
    /// of the image; the subject's right on the image's right.
    Top,
    /// From inferior: the eye on −z looking up, anterior (+y) at the top of
    /// the image; the subject's right on the image's left (the radiological
    /// convention of axial slices, seen from the feet).
    Bottom,
    /// Oblique, from anterior, right and superior alike: the eye along
    /// (1, 1, 1) from the centre, up +z.
    Iso,
}

impl View {
    /// Every view, in declaration order.
    pub const ALL: [View; 7] = [View::Front, View::Back, View::Left, View::Right, View::Top, View::Bottom, View::Iso];

    /// The unit direction from the centre of what is viewed to the eye.
    pub fn toward_eye(self) -> DVec3 {
        match self {
            View::Front => DVec3::Y,
            View::Back => -DVec3::Y,
            View::Left => -DVec3::X,
            View::Right => DVec3::X,
            View::Top => DVec3::Z,
            View::Bottom => -DVec3::Z,
            View::Iso => DVec3::ONE.normalize(),
        }
    }

    /// The world direction that is up in the image.
    pub fn up(self) -> DVec3 {
        match self {
            View::Top | View::Bottom => DVec3::Y,
            _ => DVec3::Z,
        }
    }

    /// The view's name (as [`FromStr`] reads it).
    pub fn name(self) -> &'static str {
        match self {
            View::Front => "front",
            View::Back => "back",
            View::Left => "left",
            View::Right => "right",
            View::Top => "top",
            View::Bottom => "bottom",
            View::Iso => "iso",
        }
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for View {
    type Err = Error;

    /// A lower-case view name.
    ///
    /// # Errors
    /// [`Error::InvalidInput`]: `unknown view "x"; expected one of: front,
    /// back, left, right, top, bottom, iso`.
    fn from_str(s: &str) -> Result<Self> {
        parse_setting(s, "view")
    }
}

/// A perspective camera for `view` looking at the centre of the world box
/// `[lo, hi]` with a vertical field of view of `fov_degrees`, at the
/// distance where the box's bounding sphere fits the image's height with 5%
/// to spare (the rule of [`crate::scene::auto_camera`]).
///
/// # Errors
/// [`Error::InvalidInput`] for a field of view outside (0, 180) degrees, a
/// box that is not finite or not within the world limit, or one too small
/// to frame at its distance from the world origin (as `auto_camera`).
pub fn view_camera(view: View, lo: DVec3, hi: DVec3, fov_degrees: f64) -> Result<Camera> {
    if !(fov_degrees > 0.0 && fov_degrees < 180.0) {
        return Err(Error::invalid(format!("view {view}: fov {fov_degrees} degrees must be in (0, 180)")));
    }
    frame_box(lo, hi, view.toward_eye(), view.up(), fov_degrees.to_radians(), "the surfaces' box")
        .map_err(|e| Error::invalid(format!("view {view}: {e}; give the camera's eye and look_at instead")))
}

/// A perspective camera on an orbit about the centre of the world box
/// `[lo, hi]`, framed as [`view_camera`] frames it, with z up:
/// `azimuth_degrees` turns the eye about +z from the [`View::Front`]
/// position (0°: on +y) counter-clockwise seen from above, so 90° is
/// [`View::Left`] and −90° [`View::Right`]; `elevation_degrees` raises it
/// toward +z (0° level, up to but not including ±90°). The direction
/// toward the eye is (−sin a cos e, cos a cos e, sin e).
///
/// # Errors
/// [`Error::InvalidInput`] for an angle that is not finite, an elevation
/// of ±90° or beyond, and as [`view_camera`].
pub fn orbit_camera(
    lo: DVec3,
    hi: DVec3,
    azimuth_degrees: f64,
    elevation_degrees: f64,
    fov_degrees: f64,
) -> Result<Camera> {
    let what = format!("orbit (azimuth {azimuth_degrees}, elevation {elevation_degrees})");
    if !azimuth_degrees.is_finite() || elevation_degrees.is_nan() || elevation_degrees.abs() >= 90.0 {
        return Err(Error::invalid(format!(
            "{what}: the azimuth must be finite and the elevation within (-90, 90) degrees (use the top or bottom view)"
        )));
    }
    if !(fov_degrees > 0.0 && fov_degrees < 180.0) {
        return Err(Error::invalid(format!("{what}: fov {fov_degrees} degrees must be in (0, 180)")));
    }
    let (a, e) = (azimuth_degrees.to_radians(), elevation_degrees.to_radians());
    let toward_eye = DVec3::new(-a.sin() * e.cos(), a.cos() * e.cos(), e.sin());
    frame_box(lo, hi, toward_eye, DVec3::Z, fov_degrees.to_radians(), "the surfaces' box")
        .map_err(|e| Error::invalid(format!("{what}: {e}")))
}

/// The world box around the surfaces of a prepared scene that can be seen
/// (those with a transverse cell), as in the [module docs](self): the
/// samples are scanned within each surface's
/// [`walk_box`](Prepared::walk_box) (its non-empty min/max blocks, or the
/// whole grid with blocks off; the box is the same). `None` when no
/// surface can be seen.
pub fn surface_bounds(prep: &Prepared) -> Option<(DVec3, DVec3)> {
    let scene = prep.scene();
    let boxes = scene.surfaces.iter().enumerate().filter_map(|(si, s)| {
        if !prep.classes(si).has_transverse() {
            return None;
        }
        let vol = &scene.volumes[s.volume];
        let [lo, hi] = prep.walk_box(si)?;
        let cells = [lo.x as usize, lo.y as usize, lo.z as usize, hi.x as usize, hi.y as usize, hi.z as usize];
        inside_box(vol.grid(), s.iso, cells).map(|b| world_box(vol, b))
    });
    union(boxes)
}

/// [`surface_bounds`] without a [`Prepared`] (for choosing a camera
/// before preparing): each surface's samples are scanned over the whole
/// grid, and a surface counts as seen when its isovalue lies within its
/// volume's finite range (from the smallest finite sample up to, not
/// including, the largest). `None` when no surface is seen.
pub fn scene_surface_bounds(scene: &Scene) -> Option<(DVec3, DVec3)> {
    surfaces_box(&scene.volumes, &scene.surfaces)
}

/// [`scene_surface_bounds`] of `surfaces` on `volumes`.
fn surfaces_box(volumes: &[Volume], surfaces: &[Surface]) -> Option<(DVec3, DVec3)> {
    let boxes = surfaces.iter().filter_map(|s| {
        let vol = volumes.get(s.volume)?;
        let grid = vol.grid();
        let (lo, hi) = grid.finite_range()?;
        if !(lo as f64 <= s.iso && s.iso < hi as f64) {
            return None;
        }
        let [cx, cy, cz] = grid.cell_dims();
        inside_box(grid, s.iso, [0, 0, 0, cx, cy, cz]).map(|b| world_box(vol, b))
    });
    union(boxes)
}

/// The index-space box (in cells) around the samples above `iso` among the
/// samples of the cells `[x0, y0, z0, x1, y1, z1]` (samples `x0..=x1` and
/// so on), grown by one cell on every side and clamped to the grid; `None`
/// when no sample there is above `iso`.
fn inside_box(grid: &Grid, iso: f64, cells: [usize; 6]) -> Option<[DVec3; 2]> {
    with_samples!(grid.samples(), d => inside_box_in(grid, d, iso, cells))
}

/// [`inside_box`] over `grid`'s samples `data`, in their stored type.
fn inside_box_in<S: Sample>(grid: &Grid, data: &[S], iso: f64, cells: [usize; 6]) -> Option<[DVec3; 2]> {
    let [nx, ny, nz] = grid.dims();
    let end = [cells[3].min(nx - 1), cells[4].min(ny - 1), cells[5].min(nz - 1)];
    let mut lo = [usize::MAX; 3];
    let mut hi = [0usize; 3];
    for k in cells[2]..=end[2] {
        for j in cells[1]..=end[1] {
            let row = &data[grid.index(cells[0], j, k)..=grid.index(end[0], j, k)];
            let inside = |v: &S| v.to_f64() > iso;
            let Some(first) = row.iter().position(inside) else { continue };
            // a first exists, so a last does
            let last = row.iter().rposition(inside).unwrap_or(first);
            let (i0, i1) = (cells[0] + first, cells[0] + last);
            lo = [lo[0].min(i0), lo[1].min(j), lo[2].min(k)];
            hi = [hi[0].max(i1), hi[1].max(j), hi[2].max(k)];
        }
    }
    if lo[0] == usize::MAX {
        return None;
    }
    let cd = grid.cell_dims();
    let grow = |a: usize| (lo[a].saturating_sub(1) as f64, (hi[a] + 1).min(cd[a]) as f64);
    let ((x0, x1), (y0, y1), (z0, z1)) = (grow(0), grow(1), grow(2));
    Some([DVec3::new(x0, y0, z0), DVec3::new(x1, y1, z1)])
}

/// The world box around the index-space box `b` of `vol`.
fn world_box(vol: &Volume, [lo, hi]: [DVec3; 2]) -> (DVec3, DVec3) {
    let m = vol.world_from_index();
    box_corners(lo, hi)
        .iter()
        .map(|&c| m.transform_point3(c))
        .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(a, b), p| (a.min(p), b.max(p)))
}

/// The box around `boxes`; `None` for none.
fn union(boxes: impl Iterator<Item = (DVec3, DVec3)>) -> Option<(DVec3, DVec3)> {
    boxes.reduce(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))
}

/// The box a view frames: the surfaces' ([`scene_surface_bounds`]), else
/// (with a warning) every volume's.
fn framed_box(volumes: &[Volume], surfaces: &[Surface], warnings: &mut Vec<String>) -> (DVec3, DVec3) {
    surfaces_box(volumes, surfaces).unwrap_or_else(|| {
        warnings.push(
            "no surface can be seen (no isovalue within its volume's values): the camera frames the whole volume"
                .into(),
        );
        volumes_bounds(volumes)
    })
}

/// Replaces `scene`'s camera: with the named `view` framing its surfaces
/// ([`scene_surface_bounds`], else every volume), if given, at
/// `change.fov_degrees`, else the camera's own field of view (a
/// perspective one's; [`DEFAULT_VIEW_FOV_DEGREES`] for an orthographic
/// one); then with the parts `change` gives ([`Camera::with_change`]).
/// Lights that follow the camera follow it: a point light at the old eye
/// (the default light of a scene file without `[[lights]]`) moves to the
/// new eye, and the old camera's [`headlight`] (a quick look's light)
/// becomes the new one's. Returns warnings for the caller to show.
///
/// # Errors
/// As [`view_camera`], and [`Error::InvalidInput`] naming the parts of
/// `change` when [`Camera::with_change`] refuses them.
pub fn change_camera(scene: &mut Scene, view: Option<View>, change: &CameraChange) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    let old_eye = scene.camera.eye();
    let mut camera = scene.camera;
    if let Some(view) = view {
        let fov = change.fov_degrees.unwrap_or(match camera.projection() {
            Projection::Perspective { fov_y_radians } => fov_y_radians.to_degrees(),
            Projection::Orthographic { .. } => DEFAULT_VIEW_FOV_DEGREES,
        });
        let (lo, hi) = framed_box(&scene.volumes, &scene.surfaces, &mut warnings);
        camera = view_camera(view, lo, hi, fov)?;
    }
    camera = changed(&camera, change)?;
    let old_headlight = headlight(&scene.camera).ok();
    for light in &mut scene.lights {
        if let Light::Point { position, .. } | Light::Sphere { position, .. } = light {
            if *position == old_eye {
                *position = camera.eye();
            }
        } else if old_headlight.as_ref() == Some(&*light) {
            *light = headlight(&camera)?;
        }
    }
    scene.camera = camera;
    Ok(warnings)
}

/// `camera` with the parts `change` gives; an error names them.
fn changed(camera: &Camera, change: &CameraChange) -> Result<Camera> {
    if change.is_empty() {
        return Ok(*camera);
    }
    camera.with_change(change).map_err(|e| Error::invalid(format!("{change}: {e}")))
}

/// What a quick look may choose; every `None` takes the default of
/// [`load_quick_scene`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QuickLook {
    /// The isovalue (inside is above it); `None`: Otsu's threshold of the
    /// samples ([`crate::volume::stats`]).
    pub iso: Option<f64>,
    /// The surface's colour, linear RGB in [0, 1]; `None`: a light ivory.
    pub color: Option<[f64; 3]>,
    /// The view; `None`: [`View::Iso`].
    pub view: Option<View>,
    /// Parts of the view's camera to replace: its eye, look-at point, up
    /// vector or field of view (default [`DEFAULT_VIEW_FOV_DEGREES`]).
    pub camera: CameraChange,
    /// How to read the file: the layout of a headerless raw file (needed
    /// for one) and the choice of volume in a file holding several (a
    /// DICOM series, an OME-Zarr level, channel or time point, a VTK array).
    pub load: LoadOptions,
}

/// The colour of a quick look's surface when none is given (linear RGB).
pub const QUICK_LOOK_COLOR: [f64; 3] = [0.9, 0.85, 0.75];

/// The image size of a quick look, pixels (as the examples').
pub const QUICK_LOOK_SIZE: u32 = 800;

/// A scene showing the volume file at `path`, as in the [module
/// docs](self): one surface at `q.iso` (default: Otsu's threshold), the
/// camera of `q.view` (default [`View::Iso`]) framing that surface, then
/// `q.camera`'s parts; a white directional light from the camera's upper
/// left; smooth normals, shadows off, 800×800 pixels, adaptive 3×3
/// anti-aliasing. Returns warnings for the caller to show (the isovalue
/// chosen; a camera that frames the whole volume because no surface can
/// be seen).
///
/// # Errors
/// [`Error::Io`] naming the file if it is missing or neither a regular
/// file nor a folder ([`crate::input::open`]), the loader's errors ([`crate::io::load_volume`]:
/// naming the file),
/// [`Error::InvalidInput`] for an isovalue that is not finite, a colour
/// out of range, a volume without a finite sample (and no isovalue given),
/// a camera that cannot be made ([`view_camera`], [`Camera::with_change`]),
/// and [`Error::Cancelled`] when `cancel` is set once the file is read.
pub fn load_quick_scene(path: &Path, q: &QuickLook, cancel: &AtomicBool) -> Result<(Scene, Vec<String>)> {
    // a FIFO or device is refused as such before its name is read; a
    // folder is a volume too (a DICOM series, a Zarr image)
    if !path.is_dir() {
        drop(crate::input::open(path)?);
    }
    let mut warnings = Vec::new();
    let grid = crate::io::load_volume_with(path, &q.load, &mut warnings)?;
    // loading does not look at the flag: a signal during it stops here
    if cancel.load(Ordering::Relaxed) {
        return Err(Error::Cancelled);
    }
    let iso = match q.iso {
        Some(v) if v.is_finite() => v,
        Some(v) => return Err(Error::invalid(format!("iso {v} must be finite"))),
        None => {
            let otsu = crate::volume::stats::stats(&grid, 1).suggested_iso;
            if !otsu.is_finite() {
                return Err(Error::invalid(format!(
                    "{}: no finite sample to choose an isovalue from (every sample is NaN)",
                    path.display()
                )));
            }
            warnings.push(format!("no isovalue given: using {otsu}, Otsu's threshold of the samples"));
            otsu
        }
    };
    let rgb = q.color.unwrap_or(QUICK_LOOK_COLOR);
    for c in rgb {
        check::unit_interval("color", c).map_err(Error::InvalidInput)?;
    }
    let color = DVec3::from(rgb);
    let material = Material { color, ambient: 0.1, diffuse: 0.75, specular: 0.25, shininess: 24.0, reflectivity: 0.0 };
    let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    let volume = Volume::new(name, Arc::new(grid), &Transform::default())?;
    let surfaces = vec![Surface { volume: 0, iso, material, texture: None, opacity: 1.0 }];
    let image = ImageDesc {
        width: QUICK_LOOK_SIZE,
        height: QUICK_LOOK_SIZE,
        samples: 3,
        antialias: Antialias::Adaptive,
        ..ImageDesc::default()
    };
    let settings =
        RenderSettings { normals: NormalMethod::Smooth, shadows: ShadowMode::Off, ..RenderSettings::default() };
    let parts = SceneParts {
        image,
        camera: None,
        lights: Some(Vec::new()),
        settings,
        volumes: vec![volume],
        surfaces,
        planes: Vec::new(),
        clips: Vec::new(),
        slices: Vec::new(),
    };
    let (lo, hi) = framed_box(&parts.volumes, &parts.surfaces, &mut warnings);
    let view = q.view.unwrap_or(View::Iso);
    let fov = q.camera.fov_degrees.unwrap_or(DEFAULT_VIEW_FOV_DEGREES);
    let camera = changed(&view_camera(view, lo, hi, fov)?, &q.camera)?;
    let light = headlight(&camera)?;
    let scene = SceneParts { camera: Some(camera), lights: Some(vec![light]), ..parts }.into_scene()?;
    Ok((scene, warnings))
}

/// A white directional light from the upper left of `camera` (about 35°
/// off its view direction), so that what the camera sees is lit.
///
/// # Errors
/// None in practice (the camera's frame is orthonormal); as
/// [`Light::directional`].
pub fn headlight(camera: &Camera) -> Result<Light> {
    // travelling away from the upper left: toward the lower right
    Light::directional(camera.forward() + 0.5 * camera.right() - 0.5 * camera.up(), DVec3::ONE, 1.0)
        .map_err(|e| Error::invalid(format!("headlight: {}", e.at("light"))))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball of radius `r` (positive inside, iso 0) at `centre` in an
    /// `n`³ grid of unit spacing, as a scene with its surface.
    fn ball_scene(n: usize, centre: DVec3, r: f64, skip_empty: bool) -> Scene {
        let grid = Grid::from_fn([n; 3], [1.0; 3], [0.0; 3], |i, j, k| {
            (r - (DVec3::new(i as f64, j as f64, k as f64) - centre).length()) as f32
        })
        .unwrap();
        let volume = Volume::new("ball", Arc::new(grid), &Transform::default()).unwrap();
        let surface = Surface { volume: 0, iso: 0.0, material: Material::default(), texture: None, opacity: 1.0 };
        SceneParts {
            image: ImageDesc { width: 16, height: 16, ..ImageDesc::default() },
            camera: None,
            lights: None,
            settings: RenderSettings { skip_empty, ..RenderSettings::default() },
            volumes: vec![volume],
            surfaces: vec![surface],
            planes: Vec::new(),
            clips: Vec::new(),
            slices: Vec::new(),
        }
        .into_scene()
        .unwrap()
    }

    #[test]
    fn views_parse_by_lower_case_name_and_a_bad_one_lists_them() {
        for v in View::ALL {
            assert_eq!(v.name().parse::<View>().unwrap(), v);
            assert_eq!(v.to_string(), v.name());
        }
        assert_eq!(
            "Left".parse::<View>().unwrap_err().to_string(),
            "unknown view \"Left\"; expected one of: front, back, left, right, top, bottom, iso"
        );
    }

    /// Each view's eye lies on its side of the centre (RAS+: front on +y,
    /// left on −x, top on +z) and the image is the right way round.
    #[test]
    fn each_view_looks_from_its_side_of_the_world_box() {
        let (lo, hi) = (DVec3::new(-10.0, -20.0, 0.0), DVec3::new(30.0, 20.0, 50.0));
        let c = 0.5 * (lo + hi);
        let side = |v: View| view_camera(v, lo, hi, 30.0).unwrap().eye() - c;
        let d = side(View::Front);
        assert!(d.y > 0.0 && d.x.abs() < 1e-9 && d.z.abs() < 1e-9, "{d:?}");
        assert!(side(View::Back).y < 0.0);
        let d = side(View::Left);
        assert!(d.x < 0.0 && d.y.abs() < 1e-9 && d.z.abs() < 1e-9, "{d:?}");
        assert!(side(View::Right).x > 0.0);
        let d = side(View::Top);
        assert!(d.z > 0.0 && d.x.abs() < 1e-9 && d.y.abs() < 1e-9, "{d:?}");
        assert!(side(View::Bottom).z < 0.0);
        let d = side(View::Iso);
        assert!(d.x > 0.0 && d.y > 0.0 && d.z > 0.0, "{d:?}");
        // the same distance in every view: the bounding sphere decides it
        for v in View::ALL {
            assert!((side(v).length() - d.length()).abs() < 1e-9 * d.length(), "{v}");
            let cam = view_camera(v, lo, hi, 30.0).unwrap();
            assert!((cam.look_at() - c).length() < 1e-12 && (cam.up_hint() - v.up()).length() == 0.0);
        }
        // where a world direction lands in the image: pixel column and row
        // of the point a little way from the centre along it
        let at = |v: View, dir: DVec3| {
            let r = view_camera(v, lo, hi, 30.0).unwrap().footprint(&[c + 10.0 * dir], 100, 100).unwrap();
            (0.5 * (r[0] + r[2]) - 50.0, 0.5 * (r[1] + r[3]) - 50.0)
        };
        assert!(at(View::Front, DVec3::X).0 < -1.0, "front: the subject's right on the image's left");
        assert!(at(View::Back, DVec3::X).0 > 1.0);
        assert!(at(View::Left, DVec3::Y).0 < -1.0, "left: anterior on the image's left");
        assert!(at(View::Right, DVec3::Y).0 > 1.0);
        assert!(at(View::Top, DVec3::Y).1 < -1.0 && at(View::Top, DVec3::X).0 > 1.0, "top: anterior up, right right");
        assert!(at(View::Bottom, DVec3::Y).1 < -1.0 && at(View::Bottom, DVec3::X).0 < -1.0);
        for v in [View::Front, View::Back, View::Left, View::Right, View::Iso] {
            assert!(at(v, DVec3::Z).1 < -1.0, "{v}: superior at the top");
        }
    }

    #[test]
    fn a_view_refuses_a_bad_fov_and_a_box_it_cannot_frame() {
        let e = view_camera(View::Left, DVec3::ZERO, DVec3::ONE, 180.0).unwrap_err().to_string();
        assert_eq!(e, "view left: fov 180 degrees must be in (0, 180)");
        assert!(view_camera(View::Left, DVec3::ZERO, DVec3::ONE, f64::NAN).is_err());
        let e = view_camera(View::Top, DVec3::splat(1000.0), DVec3::splat(1000.0 + 1e-25), 30.0).unwrap_err();
        assert!(e.to_string().starts_with("view top: the surfaces' box (half diagonal"), "{e}");
        let e = view_camera(View::Iso, DVec3::splat(f64::NAN), DVec3::ONE, 30.0).unwrap_err().to_string();
        assert!(e.starts_with("view iso: the box to frame"), "{e}");
    }

    /// The automatic camera goes through the same framing, unchanged.
    #[test]
    fn the_automatic_camera_is_the_framing_rule_seen_from_its_own_direction() {
        let (lo, hi) = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(127.0, 127.0, 127.0));
        let cam = crate::scene::auto_camera(lo, hi).unwrap();
        let c = 0.5 * (lo + hi);
        let r = 0.5 * (hi - lo).length();
        let want = c + DVec3::new(1.0, -1.5, 1.0).normalize() * (r / (0.5 * 30f64.to_radians()).sin() * 1.05);
        assert_eq!(cam.eye(), want);
        assert_eq!(cam.projection(), Projection::Perspective { fov_y_radians: 30f64.to_radians() });
    }

    /// A ball of radius 6 in a 64³ grid: the box is the ball's plus about a
    /// cell, far inside the volume's, with blocks on or off, with a
    /// [`Prepared`] or without.
    #[test]
    fn the_surface_box_of_a_small_ball_in_a_big_grid_is_the_balls() {
        let centre = DVec3::new(20.0, 40.0, 30.0);
        for skip_empty in [true, false] {
            let scene = ball_scene(64, centre, 6.0, skip_empty);
            let prep = Prepared::new(&scene).unwrap();
            let (lo, hi) = surface_bounds(&prep).unwrap();
            assert_eq!(scene_surface_bounds(&scene), Some((lo, hi)));
            // samples nearer than 6 to the centre are inside: 15..=25 on x, grown by one
            assert_eq!((lo, hi), (centre - 6.0, centre + 6.0), "skip_empty {skip_empty}");
            let (vlo, vhi) = scene.world_bounds();
            assert!((hi - lo).max_element() < 0.25 * (vhi - vlo).min_element());
        }
        // an isovalue outside the values: nothing to frame
        let mut scene = ball_scene(16, DVec3::splat(7.5), 3.0, true);
        scene.surfaces[0].iso = 100.0;
        assert_eq!(surface_bounds(&Prepared::new(&scene).unwrap()), None);
        assert_eq!(scene_surface_bounds(&scene), None);
        scene.surfaces[0].iso = -100.0;
        assert_eq!(surface_bounds(&Prepared::new(&scene).unwrap()), None);
        assert_eq!(scene_surface_bounds(&scene), None);
    }

    /// A flipped and rotated placement: the box is mapped to the world.
    #[test]
    fn the_surface_box_is_in_world_space() {
        let mut scene = ball_scene(32, DVec3::new(8.0, 16.0, 16.0), 4.0, true);
        let mut grid = (*scene.volumes[0].grid_arc().clone()).clone();
        let m = crate::math::DMat3::from_cols_array(&[-2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        grid.set_physical_from_index(crate::math::DAffine3::from_mat3_translation(m, DVec3::new(100.0, 0.0, 0.0)))
            .unwrap();
        scene.volumes[0] = Volume::new("ball", Arc::new(grid), &Transform::default()).unwrap();
        let (lo, hi) = scene_surface_bounds(&scene).unwrap();
        // x samples 5..=11 are inside, grown to 4..=12, at 100 - 2·index: 76..=92
        assert_eq!((lo, hi), (DVec3::new(76.0, 12.0, 12.0), DVec3::new(92.0, 20.0, 20.0)));
    }

    #[test]
    fn changing_the_camera_frames_the_surfaces_and_moves_the_default_light() {
        let mut scene = ball_scene(64, DVec3::new(20.0, 40.0, 30.0), 6.0, true);
        assert!(matches!(scene.lights[..], [Light::Point { position, .. }] if position == scene.camera.eye()));
        let w = change_camera(&mut scene, Some(View::Left), &CameraChange::default()).unwrap();
        assert!(w.is_empty());
        let (lo, hi) = scene_surface_bounds(&scene).unwrap();
        // the scene's automatic camera has a 30° field of view
        assert_eq!(scene.camera, view_camera(View::Left, lo, hi, 30f64.to_radians().to_degrees()).unwrap());
        assert!(matches!(scene.lights[..], [Light::Point { position, .. }] if position == scene.camera.eye()));
        let change = CameraChange { eye: Some(DVec3::new(20.0, -100.0, 30.0)), ..CameraChange::default() };
        change_camera(&mut scene, None, &change).unwrap();
        assert_eq!(scene.camera.eye(), DVec3::new(20.0, -100.0, 30.0));
        assert_eq!(scene.camera.look_at(), 0.5 * (lo + hi));
        let e = change_camera(&mut scene, None, &CameraChange { up: Some(DVec3::Y), ..change }).unwrap_err();
        assert_eq!(
            e.to_string(),
            "eye = [20.0, -100.0, 30.0], up = [0.0, 1.0, 0.0]: camera up vector is parallel to the view direction"
        );
    }

    #[test]
    fn a_quick_look_loads_a_file_and_frames_its_surface() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ball.nrrd");
        let scene = ball_scene(48, DVec3::splat(24.0), 8.0, true);
        crate::io::write_volume(&path, scene.volumes[0].grid()).unwrap();
        let cancel = AtomicBool::new(false);
        let q = QuickLook { iso: Some(0.0), view: Some(View::Front), ..QuickLook::default() };
        let (s, w) = load_quick_scene(&path, &q, &cancel).unwrap();
        assert!(w.is_empty(), "{w:?}");
        assert_eq!((s.width, s.height, s.samples, s.antialias), (800, 800, 3, Antialias::Adaptive));
        assert_eq!((s.settings.normals, s.settings.shadows), (NormalMethod::Smooth, ShadowMode::Off));
        assert_eq!(s.surfaces[0].material.color, DVec3::from(QUICK_LOOK_COLOR));
        let (lo, hi) = (DVec3::splat(16.0), DVec3::splat(32.0));
        assert_eq!(s.camera, view_camera(View::Front, lo, hi, DEFAULT_VIEW_FOV_DEGREES).unwrap());
        let Light::Directional { direction, .. } = s.lights[0] else { panic!("{:?}", s.lights) };
        assert!(direction.dot(s.camera.forward()) > 0.7 && direction.dot(s.camera.up()) < 0.0);
        // Otsu's threshold by default, said in a warning
        let (s, w) = load_quick_scene(&path, &QuickLook::default(), &cancel).unwrap();
        let otsu = crate::volume::stats::stats(s.volumes[0].grid(), 1).suggested_iso;
        assert_eq!(s.surfaces[0].iso, otsu);
        assert_eq!(w, [format!("no isovalue given: using {otsu}, Otsu's threshold of the samples")]);
        assert!(((s.camera.eye() - s.camera.look_at()).normalize() - View::Iso.toward_eye()).length() < 1e-12);
        // nothing above the isovalue: the whole volume, with a word why
        let (s, w) = load_quick_scene(&path, &QuickLook { iso: Some(1e6), ..q.clone() }, &cancel).unwrap();
        assert_eq!(s.camera.look_at(), DVec3::splat(23.5));
        assert!(w[0].starts_with("no surface can be seen"), "{w:?}");
        let bad = |q: QuickLook| load_quick_scene(&path, &q, &cancel).unwrap_err().to_string();
        assert_eq!(bad(QuickLook { iso: Some(f64::NAN), ..q.clone() }), "iso NaN must be finite");
        assert_eq!(bad(QuickLook { color: Some([0.5, 1.5, 0.0]), ..q.clone() }), "color 1.5 must be in [0, 1]");
        cancel.store(true, Ordering::Relaxed);
        assert!(matches!(load_quick_scene(&path, &q, &cancel), Err(Error::Cancelled)));
    }

    #[test]
    fn orbit_camera_matches_the_named_views_it_passes() {
        let (lo, hi) = (DVec3::new(-1.0, -2.0, 0.0), DVec3::new(3.0, 2.0, 1.0));
        for (az, view) in [(0.0, View::Front), (90.0, View::Left), (-90.0, View::Right), (180.0, View::Back)] {
            let o = orbit_camera(lo, hi, az, 0.0, 30.0).unwrap();
            let v = view_camera(view, lo, hi, 30.0).unwrap();
            assert!((o.eye() - v.eye()).length() < 1e-9, "{az}: {} vs {}", o.eye(), v.eye());
            assert_eq!(o.look_at(), v.look_at());
        }
        let up = orbit_camera(lo, hi, 30.0, 40.0, 30.0).unwrap();
        let d = (up.eye() - up.look_at()).normalize();
        assert!((d.z - 40f64.to_radians().sin()).abs() < 1e-12, "{d}");
        assert!((d.x + 30f64.to_radians().sin() * 40f64.to_radians().cos()).abs() < 1e-12, "{d}");
        for (az, el) in [(0.0, 90.0), (f64::NAN, 0.0), (0.0, -95.0)] {
            let e = orbit_camera(lo, hi, az, el, 30.0).unwrap_err().to_string();
            assert!(e.contains("elevation within (-90, 90)"), "{e}");
        }
    }
}
