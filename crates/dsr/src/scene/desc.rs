//! The TOML scene file.
//!
//! Paths are relative to the scene file's folder. Colours are **linear RGB**
//! in [0, 1]. Every table rejects unknown keys, and every error names the
//! file, the line and column, and the key.
//!
//! ```toml
//! [image]
//! width = 800                 # pixels (default 512)
//! height = 800                # pixels (default 512)
//! background = [0.1, 0.1, 0.14]
//! samples = 1                 # N: N×N stratified rays per pixel (1..=64)
//!
//! [camera]                    # optional: without it the camera frames every volume
//! projection = "perspective"  # or "orthographic" (then ortho_height = world units)
//! eye = [300.0, -200.0, 250.0]
//! look_at = [63.5, 63.5, 63.5]
//! up = [0.0, 0.0, 1.0]        # default +z
//! fov = 40.0                  # vertical, degrees (default 40)
//!
//! [render]
//! intersection = "exact"      # cubic root isolation (default) or "linear" (the paper's)
//! normals = "central"         # the paper's (default) or "trilinear" (exact interpolant gradient)
//! shadows = "fast"            # the paper's test (default), "naive" or "off"
//! max_depth = 10              # mirror bounces (0 turns reflections off)
//! skip_empty = true           # empty-space skipping with min/max blocks (default on)
//! shadow_bound = "auto"       # shorten fast shadow rays with a light-space depth bound: "auto" (default), "on", "off"
//!
//! [[lights]]                  # optional: without lights, a point light sits at the eye
//! type = "point"              # or "directional" with direction = [x, y, z]
//! position = [400.0, -300.0, 500.0]
//! color = [1.0, 1.0, 1.0]     # default white
//! intensity = 1.0             # multiplies color (default 1)
//!
//! [volumes.hydrogen]
//! file = "hydrogen.raw"       # .raw, .raw.gz, .nrrd, .nhdr, .nii, .nii.gz, .npy
//! dims = [128, 128, 128]      # raw only
//! dtype = "u8"                # raw only: u8 i8 u16 i16 u32 i32 f32 f64
//! endian = "little"           # raw only (default little)
//! header_bytes = 0            # raw only: bytes to skip
//! spacing = [1.0, 1.0, 1.0]   # overrides the file's spacing
//! origin = [0.0, 0.0, 0.0]    # overrides the file's origin
//! transform = { translate = [0, 0, 0], rotate = [0, 0, 0], scale = 1.0 }
//!
//! # instead of `file`, a volume can be made by voxelisation (Jones 1996):
//! [volumes.queen]
//! mesh = "queen.stl"          # .obj .stl .ply .off: signed distance, positive inside, iso 0
//! resolution = 256            # samples along the longest axis (default 128)
//! padding = 2                 # voxels of margin (default 2)
//! band = 3.0                  # exact distances within this many voxels (default 3)
//!
//! [volumes.blobs]             # soft objects (Wyvill, McPheeters & Wyvill 1986)
//! blobs = [{ center = [0, 0, 0], radius = 1.0, strength = 1.0 }]
//! threshold = 0.5             # level of the summed field that is the surface (default 0.5)
//! bounds = [[-2, -2, -2], [2, 2, 2]]
//! resolution = 96
//!
//! [volumes.ring]              # analytic implicits: sphere, torus (about z), gyroid
//! implicit = { type = "torus", center = [0, 0, 0], major = 1.0, minor = 0.3 }
//! bounds = [[-1.5, -1.5, -0.5], [1.5, 1.5, 0.5]]
//!
//! [volumes.cut]               # CSG of two other volumes: union, intersection, difference
//! csg = { op = "difference", a = "queen", b = "ring" }   # b is resampled onto a's grid
//!
//! [[surfaces]]
//! volume = "hydrogen"
//! iso = 20.0
//! color = [0.9, 0.72, 0.35]
//! ambient = 0.1
//! diffuse = 0.7
//! specular = 0.3
//! shininess = 32.0
//! reflectivity = 0.0          # in [0, 1]
//! # texture = { volume = "temperature", colormap = "viridis", range = [lo, hi] }
//!
//! [[planes]]
//! point = [63.5, 63.5, 0.0]
//! normal = [0.0, 0.0, 1.0]
//! size = [400.0, 400.0]       # optional: a finite rectangle centred on point
//! color = [0.8, 0.8, 0.8]
//! checker = { color = [0.2, 0.2, 0.2], tile = 16.0 }   # optional
//! reflectivity = 0.0
//! ```
//!
//! [`SceneDesc`] is the file as parsed; [`load_scene`] parses, loads the
//! volumes and validates, giving a [`Scene`].

use super::{
    auto_camera, Camera, Checker, Light, NormalMethod, Plane, Projection, RenderSettings, Scene, ShadowBound,
    ShadowMode, Surface, Texture, Transform, Volume,
};
use crate::colormap::Colormap;
use crate::intersect::Method;
use crate::io::{self, DType, Endian, RawDesc};
use crate::math::DVec3;
use crate::shade::Material;
use crate::voxelize::{csg, resample_onto, voxelize_implicit, Blob, CsgOp, Implicit, VoxelizeOptions};
use crate::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use toml::Spanned;

/// The scene file as parsed, before volumes are loaded.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDesc {
    /// `[image]`.
    #[serde(default)]
    pub image: ImageDesc,
    /// `[camera]`; absent: frame every volume.
    pub camera: Option<Spanned<CameraDesc>>,
    /// `[render]`.
    #[serde(default)]
    pub render: RenderDesc,
    /// `[[lights]]`.
    #[serde(default)]
    pub lights: Vec<Spanned<LightDesc>>,
    /// `[volumes.NAME]`.
    #[serde(default)]
    pub volumes: BTreeMap<String, Spanned<VolumeDesc>>,
    /// `[[surfaces]]`.
    #[serde(default)]
    pub surfaces: Vec<Spanned<SurfaceDesc>>,
    /// `[[planes]]`.
    #[serde(default)]
    pub planes: Vec<Spanned<PlaneDesc>>,
}

/// `[image]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImageDesc {
    /// Pixels.
    pub width: u32,
    /// Pixels.
    pub height: u32,
    /// Linear RGB.
    pub background: [f64; 3],
    /// N×N rays per pixel.
    pub samples: u32,
}

impl Default for ImageDesc {
    fn default() -> Self {
        Self { width: 512, height: 512, background: [0.1, 0.1, 0.14], samples: 1 }
    }
}

/// Camera projection names.
#[derive(Debug, Default, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub enum ProjectionName {
    /// Pinhole.
    #[default]
    Perspective,
    /// Parallel.
    Orthographic,
}

/// `[camera]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// Projection.
    #[serde(default)]
    pub projection: ProjectionName,
    /// Eye position.
    pub eye: [f64; 3],
    /// Point looked at.
    pub look_at: [f64; 3],
    /// Up hint.
    #[serde(default = "default_up")]
    pub up: [f64; 3],
    /// Vertical field of view, degrees.
    #[serde(default = "default_fov")]
    pub fov: f64,
    /// Orthographic view height, world units.
    pub ortho_height: Option<f64>,
}

fn default_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}
fn default_fov() -> f64 {
    40.0
}

/// `[render]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderDesc {
    /// Cell intersection method.
    pub intersection: Method,
    /// Normal estimate.
    pub normals: NormalMethod,
    /// Shadow algorithm.
    pub shadows: ShadowMode,
    /// Mirror bounces.
    pub max_depth: u32,
    /// Empty-space skipping.
    pub skip_empty: bool,
    /// Light-space depth bound for fast shadow rays.
    pub shadow_bound: ShadowBound,
}

impl Default for RenderDesc {
    fn default() -> Self {
        let s = RenderSettings::default();
        Self {
            intersection: s.intersection,
            normals: s.normals,
            shadows: s.shadows,
            max_depth: s.max_depth,
            skip_empty: s.skip_empty,
            shadow_bound: s.shadow_bound,
        }
    }
}

/// Light kinds.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    /// Point light.
    Point,
    /// Directional light.
    Directional,
}

/// `[[lights]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    /// `type = "point" | "directional"`.
    #[serde(rename = "type")]
    pub kind: LightKind,
    /// Point lights: position.
    pub position: Option<[f64; 3]>,
    /// Directional lights: direction of travel.
    pub direction: Option<[f64; 3]>,
    /// Linear RGB.
    #[serde(default = "white")]
    pub color: [f64; 3],
    /// Multiplies `color`.
    #[serde(default = "one")]
    pub intensity: f64,
}

fn white() -> [f64; 3] {
    [1.0; 3]
}
fn one() -> f64 {
    1.0
}

/// `transform = { ... }` of a volume.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct TransformDesc {
    /// World-space translation.
    pub translate: [f64; 3],
    /// Degrees about x, then y, then z.
    pub rotate: [f64; 3],
    /// Uniform scale (default 1).
    pub scale: Option<f64>,
}

/// `[volumes.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VolumeDesc {
    /// Data file, relative to the scene file.
    pub file: Option<PathBuf>,
    /// Raw files: samples along x, y, z.
    pub dims: Option<[usize; 3]>,
    /// Raw files: sample type.
    pub dtype: Option<String>,
    /// Raw files: byte order.
    pub endian: Option<String>,
    /// Raw files: bytes to skip.
    pub header_bytes: Option<u64>,
    /// Voxel spacing (overrides the file's).
    pub spacing: Option<[f64; 3]>,
    /// Position of sample (0, 0, 0) (overrides the file's).
    pub origin: Option<[f64; 3]>,
    /// Placement on top of spacing and origin.
    pub transform: Option<TransformDesc>,
    /// A triangle mesh to voxelise.
    pub mesh: Option<PathBuf>,
    /// Samples along the longest axis (mesh and implicit volumes).
    pub resolution: Option<usize>,
    /// Voxels of margin (mesh volumes).
    pub padding: Option<usize>,
    /// Band of exact distances, voxels (mesh volumes).
    pub band: Option<f64>,
    /// Soft-object blobs.
    pub blobs: Option<Vec<BlobDesc>>,
    /// Level of the summed blob field that becomes the surface.
    pub threshold: Option<f64>,
    /// An analytic implicit model.
    pub implicit: Option<ImplicitDesc>,
    /// World box of a blob or implicit volume: `[[lo], [hi]]`.
    pub bounds: Option<[[f64; 3]; 2]>,
    /// CSG of two other volumes.
    pub csg: Option<CsgDesc>,
}

/// One blob of a soft-object volume.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlobDesc {
    /// Centre.
    pub center: [f64; 3],
    /// Radius of influence.
    pub radius: f64,
    /// Strength (default 1).
    #[serde(default = "one")]
    pub strength: f64,
}

/// `implicit = { type = ..., ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "type", rename_all = "lowercase")]
pub enum ImplicitDesc {
    /// A ball.
    Sphere {
        /// Centre.
        center: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// A torus about the z axis.
    Torus {
        /// Centre.
        center: [f64; 3],
        /// Ring radius.
        major: f64,
        /// Tube radius.
        minor: f64,
    },
    /// A gyroid sheet.
    Gyroid {
        /// Period, world units.
        scale: f64,
        /// Sheet thickness, world units.
        thickness: f64,
    },
}

/// CSG operation names.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub enum CsgOpName {
    /// max(a, b).
    Union,
    /// min(a, b).
    Intersection,
    /// min(a, -b).
    Difference,
}

/// `csg = { op, a, b }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsgDesc {
    /// The operation.
    pub op: CsgOpName,
    /// First operand (its grid is the result's grid).
    pub a: String,
    /// Second operand, resampled onto `a`'s grid.
    pub b: String,
}

/// `texture = { ... }` of a surface.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextureDesc {
    /// Name of the volume sampled at the hit.
    pub volume: String,
    /// Colour map name.
    #[serde(default = "default_colormap")]
    pub colormap: String,
    /// Values mapped to the ends of the map (default: the volume's range).
    pub range: Option<[f64; 2]>,
}

fn default_colormap() -> String {
    "viridis".into()
}

/// Material keys shared by surfaces and planes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceDesc {
    /// Volume name.
    pub volume: String,
    /// Isovalue.
    pub iso: f64,
    /// Linear RGB.
    pub color: Option<[f64; 3]>,
    /// Ambient coefficient.
    pub ambient: Option<f64>,
    /// Diffuse coefficient.
    pub diffuse: Option<f64>,
    /// Specular coefficient.
    pub specular: Option<f64>,
    /// Phong exponent.
    pub shininess: Option<f64>,
    /// Mirror reflectivity.
    pub reflectivity: Option<f64>,
    /// Second field mapped onto the surface.
    pub texture: Option<TextureDesc>,
}

/// `checker = { ... }` of a plane.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckerDesc {
    /// Second colour.
    pub color: [f64; 3],
    /// Tile edge, world units.
    pub tile: f64,
}

/// `[[planes]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneDesc {
    /// A point on the plane.
    pub point: [f64; 3],
    /// Normal.
    pub normal: [f64; 3],
    /// Optional finite size `[w, h]`.
    pub size: Option<[f64; 2]>,
    /// Linear RGB.
    pub color: Option<[f64; 3]>,
    /// Ambient coefficient.
    pub ambient: Option<f64>,
    /// Diffuse coefficient.
    pub diffuse: Option<f64>,
    /// Specular coefficient.
    pub specular: Option<f64>,
    /// Phong exponent.
    pub shininess: Option<f64>,
    /// Mirror reflectivity.
    pub reflectivity: Option<f64>,
    /// Optional checker pattern.
    pub checker: Option<CheckerDesc>,
}

impl SceneDesc {
    /// Parses scene text; `path` is only used in messages.
    ///
    /// # Errors
    /// [`Error::Scene`] with line, column and message.
    ///
    /// ```
    /// let d = dsr::scene::desc::SceneDesc::parse("[image]\nwidth = 64\n", "inline.toml".as_ref()).unwrap();
    /// assert_eq!(d.image.width, 64);
    /// assert!(dsr::scene::desc::SceneDesc::parse("[image]\nwidht = 64\n", "x.toml".as_ref()).is_err());
    /// ```
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        toml::from_str(text).map_err(|e| {
            let loc = e.span().map(|s| line_col(text, s.start));
            scene_error(path, loc, e.message().trim())
        })
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let col = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, col)
}

fn scene_error(path: &Path, loc: Option<(usize, usize)>, msg: impl std::fmt::Display) -> Error {
    let msg = match loc {
        Some((l, c)) => format!("line {l}, column {c}: {msg}"),
        None => msg.to_string(),
    };
    Error::Scene { path: path.to_path_buf(), msg }
}

/// Reads, loads and validates the scene at `path`.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read, [`Error::Scene`] for a bad scene
/// (with line and column), and the loaders' errors (naming the data file).
pub fn load_scene(path: &Path) -> Result<Scene> {
    load_scene_with_warnings(path, &AtomicBool::new(false)).map(|(s, _)| s)
}

/// As [`load_scene`], also returning the warnings of voxelisation (an open
/// mesh, say) for the caller to show; `cancel` stops a long voxelisation.
///
/// # Errors
/// As [`load_scene`], and [`Error::Cancelled`].
pub fn load_scene_with_warnings(path: &Path, cancel: &AtomicBool) -> Result<(Scene, Vec<String>)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let text = String::from_utf8(bytes)
        .map_err(|e| scene_error(path, None, format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to())))?;
    let desc = SceneDesc::parse(&text, path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut warnings = Vec::new();
    let scene = build_scene_with(desc, &text, path, &base, cancel, &mut warnings)?;
    Ok((scene, warnings))
}

/// Turns a parsed description into a scene, loading volumes relative to `base`.
///
/// # Errors
/// As [`load_scene`].
pub fn build_scene(desc: SceneDesc, text: &str, path: &Path, base: &Path) -> Result<Scene> {
    build_scene_with(desc, text, path, base, &AtomicBool::new(false), &mut Vec::new())
}

fn build_scene_with(
    desc: SceneDesc,
    text: &str,
    path: &Path,
    base: &Path,
    cancel: &AtomicBool,
    warnings: &mut Vec<String>,
) -> Result<Scene> {
    let err = |span: std::ops::Range<usize>, msg: String| scene_error(path, Some(line_col(text, span.start)), msg);

    let mut volumes = Vec::new();
    let mut names = Vec::new();
    let mut grids: BTreeMap<String, Arc<crate::Grid>> = BTreeMap::new();
    // CSG volumes last, so that their operands are loaded
    let order: Vec<(&String, &Spanned<VolumeDesc>)> = desc
        .volumes
        .iter()
        .filter(|(_, v)| v.get_ref().csg.is_none())
        .chain(desc.volumes.iter().filter(|(_, v)| v.get_ref().csg.is_some()))
        .collect();
    for (name, v) in order {
        let span = v.span();
        let grid = make_volume(name, v.get_ref(), base, &grids, cancel, warnings).map_err(|e| match e {
            Error::InvalidInput(m) => err(span.clone(), format!("volumes.{name}: {m}")),
            other => other,
        })?;
        let grid = Arc::new(grid);
        grids.insert(name.clone(), grid.clone());
        let transform = match &v.get_ref().transform {
            Some(t) => Transform {
                translate: DVec3::from(t.translate),
                rotate_degrees: DVec3::from(t.rotate),
                scale: t.scale.unwrap_or(1.0),
            },
            None => Transform::default(),
        };
        let vol = Volume::new(name.clone(), grid, &transform)
            .map_err(|e| err(span.clone(), format!("volumes.{name}: {e}")))?;
        volumes.push(vol);
        names.push(name.clone());
    }
    let find = |n: &str| names.iter().position(|x| x == n);
    let known = || if names.is_empty() { "none".to_string() } else { names.join(", ") };

    let mut surfaces = Vec::new();
    for (i, s) in desc.surfaces.iter().enumerate() {
        let span = s.span();
        let d = s.get_ref();
        let volume = find(&d.volume).ok_or_else(|| {
            err(span.clone(), format!("surfaces[{i}].volume: unknown volume {:?}; defined: {}", d.volume, known()))
        })?;
        let material = material(d.color, d.ambient, d.diffuse, d.specular, d.shininess, d.reflectivity);
        super::validate_material(&material).map_err(|m| err(span.clone(), format!("surfaces[{i}]: {m}")))?;
        if !d.iso.is_finite() {
            return Err(err(span, format!("surfaces[{i}].iso must be finite")));
        }
        let texture = match &d.texture {
            Some(t) => {
                let tv = find(&t.volume).ok_or_else(|| {
                    err(
                        span.clone(),
                        format!("surfaces[{i}].texture.volume: unknown volume {:?}; defined: {}", t.volume, known()),
                    )
                })?;
                let colormap = Colormap::from_name(&t.colormap)
                    .map_err(|e| err(span.clone(), format!("surfaces[{i}].texture.colormap: {e}")))?;
                let range = match t.range {
                    Some([lo, hi]) if lo.is_finite() && hi.is_finite() && lo != hi => (lo, hi),
                    Some(r) => {
                        return Err(err(
                            span,
                            format!("surfaces[{i}].texture.range {r:?} must be two different finite numbers"),
                        ))
                    }
                    None => {
                        let (lo, hi) = volumes[tv].grid().value_range();
                        (lo as f64, hi as f64)
                    }
                };
                Some(Texture { volume: tv, colormap, range })
            }
            None => None,
        };
        surfaces.push(Surface { volume, iso: d.iso, material, texture });
    }

    let mut planes = Vec::new();
    for (i, p) in desc.planes.iter().enumerate() {
        let span = p.span();
        let d = p.get_ref();
        let mut m = material(d.color, d.ambient, d.diffuse, d.specular, d.shininess, d.reflectivity);
        if d.color.is_none() {
            m.color = DVec3::splat(0.8);
        }
        if d.specular.is_none() {
            m.specular = 0.0;
        }
        super::validate_material(&m).map_err(|msg| err(span.clone(), format!("planes[{i}]: {msg}")))?;
        let checker = d.checker.as_ref().map(|c| Checker { color: DVec3::from(c.color), tile: c.tile });
        let plane = Plane::new(DVec3::from(d.point), DVec3::from(d.normal), d.size.map(|[w, h]| (w, h)), m, checker)
            .map_err(|e| err(span.clone(), format!("planes[{i}]: {e}")))?;
        planes.push(plane);
    }

    let image = &desc.image;
    let mut scene = Scene {
        width: image.width,
        height: image.height,
        samples: image.samples,
        background: DVec3::from(image.background),
        camera: auto_camera(DVec3::ZERO, DVec3::ONE),
        lights: Vec::new(),
        settings: RenderSettings {
            intersection: desc.render.intersection,
            normals: desc.render.normals,
            shadows: desc.render.shadows,
            max_depth: desc.render.max_depth,
            skip_empty: desc.render.skip_empty,
            shadow_bound: desc.render.shadow_bound,
        },
        volumes,
        surfaces,
        planes,
    };
    if !scene.background.is_finite() {
        return Err(scene_error(path, None, "image.background must be finite"));
    }
    scene.camera = match &desc.camera {
        Some(c) => {
            let span = c.span();
            let d = c.get_ref();
            let projection = match d.projection {
                ProjectionName::Perspective => Projection::Perspective { fov_y_radians: d.fov.to_radians() },
                ProjectionName::Orthographic => Projection::Orthographic {
                    ortho_height: d.ortho_height.ok_or_else(|| {
                        err(span.clone(), "camera.ortho_height is required for an orthographic camera".into())
                    })?,
                },
            };
            Camera::new(DVec3::from(d.eye), DVec3::from(d.look_at), DVec3::from(d.up), projection)
                .map_err(|e| err(span, format!("{e}")))?
        }
        None => {
            let (lo, hi) = scene.world_bounds();
            auto_camera(lo, hi)
        }
    };
    for (i, l) in desc.lights.iter().enumerate() {
        let span = l.span();
        let d = l.get_ref();
        if !(d.intensity >= 0.0 && d.intensity.is_finite()) || d.color.iter().any(|c| !(*c >= 0.0 && c.is_finite())) {
            return Err(err(span, format!("lights[{i}]: color and intensity must be finite and non-negative")));
        }
        let color = DVec3::from(d.color) * d.intensity;
        let light = match d.kind {
            LightKind::Point => {
                let p = d.position.ok_or_else(|| {
                    err(span.clone(), format!("lights[{i}]: a point light needs position = [x, y, z]"))
                })?;
                Light::Point { position: DVec3::from(p), color }
            }
            LightKind::Directional => {
                let dir = DVec3::from(d.direction.ok_or_else(|| {
                    err(span.clone(), format!("lights[{i}]: a directional light needs direction = [x, y, z]"))
                })?);
                if !(dir.is_finite() && dir.length() > 0.0) {
                    return Err(err(span, format!("lights[{i}].direction must be a finite, non-zero vector")));
                }
                Light::Directional { direction: dir.normalize(), color }
            }
        };
        scene.lights.push(light);
    }
    if desc.lights.is_empty() {
        scene.lights.push(Light::Point { position: scene.camera.eye(), color: DVec3::ONE });
    }
    scene.validate().map_err(|e| scene_error(path, None, e))?;
    Ok(scene)
}

fn material(
    color: Option<[f64; 3]>,
    ambient: Option<f64>,
    diffuse: Option<f64>,
    specular: Option<f64>,
    shininess: Option<f64>,
    reflectivity: Option<f64>,
) -> Material {
    let d = Material::default();
    Material {
        color: color.map(DVec3::from).unwrap_or(d.color),
        ambient: ambient.unwrap_or(d.ambient),
        diffuse: diffuse.unwrap_or(d.diffuse),
        specular: specular.unwrap_or(d.specular),
        shininess: shininess.unwrap_or(d.shininess),
        reflectivity: reflectivity.unwrap_or(d.reflectivity),
    }
}

/// Loads, voxelises or combines one volume.
fn make_volume(
    name: &str,
    d: &VolumeDesc,
    base: &Path,
    done: &BTreeMap<String, Arc<crate::Grid>>,
    cancel: &AtomicBool,
    warnings: &mut Vec<String>,
) -> Result<crate::Grid> {
    let sources = [d.file.is_some(), d.mesh.is_some(), d.blobs.is_some(), d.implicit.is_some(), d.csg.is_some()]
        .iter()
        .filter(|x| **x)
        .count();
    if sources != 1 {
        return Err(Error::invalid("needs exactly one of file, mesh, blobs, implicit or csg".to_string()));
    }
    let mut grid = if let Some(mesh) = &d.mesh {
        let mesh_path = base.join(mesh);
        let m = crate::mesh::load_mesh(&mesh_path)?;
        let defaults = VoxelizeOptions::default();
        let opts = VoxelizeOptions {
            resolution: d.resolution.unwrap_or(defaults.resolution),
            padding: d.padding.unwrap_or(defaults.padding),
            band_voxels: d.band.unwrap_or(defaults.band_voxels),
        };
        let v = crate::voxelize::voxelize(&m, &opts, cancel, &|_, _| {})?;
        warnings.extend(v.warnings.into_iter().map(|w| format!("{}: {w}", mesh_path.display())));
        v.grid
    } else if let Some(blobs) = &d.blobs {
        let blobs = blobs
            .iter()
            .map(|b| Blob { center: DVec3::from(b.center), radius: b.radius, strength: b.strength })
            .collect();
        implicit_grid(&Implicit::Blobs { blobs, threshold: d.threshold.unwrap_or(0.5) }, d)?
    } else if let Some(imp) = &d.implicit {
        let model = match *imp {
            ImplicitDesc::Sphere { center, radius } => Implicit::Sphere { center: DVec3::from(center), radius },
            ImplicitDesc::Torus { center, major, minor } => {
                Implicit::Torus { center: DVec3::from(center), major, minor }
            }
            ImplicitDesc::Gyroid { scale, thickness } => Implicit::Gyroid { scale, thickness },
        };
        implicit_grid(&model, d)?
    } else if let Some(c) = &d.csg {
        let get = |n: &str| {
            done.get(n)
                .cloned()
                .ok_or_else(|| Error::invalid(format!("csg operand {n:?} is not a non-CSG volume of this scene")))
        };
        let (a, b) = (get(&c.a)?, get(&c.b)?);
        let b_on_a = resample_onto(&b, &a);
        let op = match c.op {
            CsgOpName::Union => CsgOp::Union,
            CsgOpName::Intersection => CsgOp::Intersection,
            CsgOpName::Difference => CsgOp::Difference,
        };
        csg(op, &a, &b_on_a)?
    } else {
        load_volume(name, d, base)?
    };
    if d.file.is_none() && (d.dims.is_some() || d.dtype.is_some()) {
        return Err(Error::invalid("dims and dtype only apply to raw files".to_string()));
    }
    if let Some(sp) = d.spacing.filter(|_| d.file.is_none()) {
        grid.set_spacing(sp)?;
    }
    if let Some(o) = d.origin.filter(|_| d.file.is_none()) {
        grid.set_origin(o)?;
    }
    Ok(grid)
}

fn implicit_grid(model: &Implicit, d: &VolumeDesc) -> Result<crate::Grid> {
    let [lo, hi] = d.bounds.ok_or_else(|| {
        Error::invalid("blob and implicit volumes need bounds = [[x0, y0, z0], [x1, y1, z1]]".to_string())
    })?;
    voxelize_implicit(model, (DVec3::from(lo), DVec3::from(hi)), d.resolution.unwrap_or(128))
}

fn load_volume(name: &str, d: &VolumeDesc, base: &Path) -> Result<crate::Grid> {
    let file = d.file.as_ref().ok_or_else(|| Error::invalid(format!("volume {name:?} needs file = \"...\"")))?;
    let path = base.join(file);
    let raw = match (d.dims, &d.dtype) {
        (Some(dims), Some(dt)) => Some(RawDesc {
            dims,
            dtype: dt.parse::<DType>()?,
            endian: d.endian.as_deref().unwrap_or("little").parse::<Endian>()?,
            header_bytes: d.header_bytes.unwrap_or(0),
        }),
        (None, None) => None,
        _ => return Err(Error::invalid("raw volumes need both dims and dtype")),
    };
    let mut grid = io::load_volume(&path, raw.as_ref())?;
    if let Some(s) = d.spacing {
        grid.set_spacing(s)?;
    }
    if let Some(o) = d.origin {
        grid.set_origin(o)?;
    }
    Ok(grid)
}
