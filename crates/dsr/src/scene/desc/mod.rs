//! The TOML scene file.
//!
//! Paths are relative to the scene file's folder. Colours are **linear RGB**
//! in [0, 1] (components above 1, up to 1e6, are accepted and saturate in
//! the PNG). Every table rejects unknown keys, and every error names the
//! file, the line and column, and the key.
//!
//! `file` and `mesh` may name any path the user can read (`../other/v.nrrd`,
//! an absolute path), as is normal for a local tool; they, the scene file and
//! an NRRD's `data file` must be regular files (a FIFO, device or folder is
//! refused naming the path, see [`crate::input`]). A scene file is read up to
//! [`MAX_SCENE_BYTES`](crate::input::MAX_SCENE_BYTES) (16 MiB), a mesh up to
//! [`MAX_MESH_BYTES`](crate::input::MAX_MESH_BYTES) (2 GiB).
//!
//! # Numeric rules
//! Every number is checked; a value out of its range is refused naming the
//! key and the line (the `[image]` and `[render]` keys and syntax errors
//! with the value's line and column; the other tables' keys with the line of
//! their table and the key's path, `planes[0]: normal ...`):
//! * positions (camera `eye`, `look_at`, light `position`, plane `point`,
//!   `transform.translate`, and every corner of a placed volume's box, from
//!   `spacing`, `origin` and `transform`) are finite and within ±1e30
//!   ([`check::WORLD_LIMIT`](crate::scene::check::WORLD_LIMIT));
//! * directions (plane `normal`, light `direction`, camera `up` and the
//!   view direction) are finite and non-zero; one too long or too short to
//!   normalise directly (`[1e308, 1e308, 1e308]`) is scaled first, so it
//!   gives the right unit vector;
//! * a voxel is at least 1e-30 world units wide (`spacing` × `transform.scale`);
//!   `spacing` is positive, `transform.scale` positive, `transform.rotate` finite;
//! * colours (`color`, `background`, `checker.color`) and the material
//!   coefficients `ambient`, `diffuse`, `specular`, `shininess` are finite,
//!   non-negative and at most 1e6; light `intensity` likewise; `reflectivity`
//!   is in [0, 1];
//! * lengths (`size`, `checker.tile`, `ortho_height`) are positive and at
//!   most 1e30; `fov` is in (0, 180) degrees; `iso` and `texture.range` finite;
//! * `width` and `height` are at least 1, `samples` in 1..=64, `max_depth`
//!   at most 100 ([`MAX_DEPTH_LIMIT`](crate::scene::MAX_DEPTH_LIMIT));
//!   `light_samples` and `ambient_occlusion.samples` in 1..=1024,
//!   `ambient_occlusion.distance` positive and at most 1e30;
//! * light `radius` (point lights only) finite, non-negative and at most
//!   1e30; light `angle` (directional lights only) in [0, 180) degrees;
//! * `labels.value` and `labels.values` are integers within ±2^24 (exact in
//!   `f32` samples).
//!
//! Without a `[camera]`, the automatic camera frames every volume; it
//! refuses volumes whose box is smaller than about 1e-10 of its distance
//! from the world origin (no `f64` eye position can frame them).
//!
//! ```toml
//! [image]
//! width = 800                 # pixels (default 512)
//! height = 800                # pixels (default 512)
//! background = [0.1, 0.1, 0.14]
//! samples = 1                 # N: N×N stratified rays per pixel (1..=64)
//! antialias = "grid"          # N×N rays in every pixel (default), or "adaptive": one ray per pixel,
//!                             # then N×N only where a pixel differs from an edge neighbour (by more
//!                             # than 12 of 255 levels in an sRGB channel, or in what it hit first),
//!                             # and checker planes box-filtered by the pixel's footprint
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
//! normals = "central"         # the paper's (default), "trilinear" (exact interpolant gradient) or
//!                             # "smooth" (5³ filtered gradient: for 8-bit data; about 3× the normal's cost)
//! shadows = "fast"            # the paper's test (default), "naive" or "off"
//! max_depth = 10              # mirror bounces (0 turns reflections off; at most 100)
//! skip_empty = true           # empty-space skipping with min/max blocks (default on)
//! shadow_bound = "auto"       # shorten fast shadow rays with a light-space depth bound: "auto" (default), "on", "off"
//!                             # (area lights get none)
//! camera_bound = "auto"       # start camera rays' searches at a per-pixel bound of the surfaces: "auto" (default), "on", "off"
//! light_samples = 16          # shadow rays per area light per shaded point, stratified (1..=1024, default 16)
//! ambient_occlusion = { samples = 16, distance = 10.0 }   # optional (default off): cosine-weighted rays
//!                             # up to distance (world units) scale the ambient term by the light they bring back
//! terminator_offset = true    # start shadow rays off the faceted surface (no streaks at shadow edges)
//!
//! [[lights]]                  # optional: without lights, a point light sits at the eye
//! type = "point"              # or "directional" with direction = [x, y, z]
//! position = [400.0, -300.0, 500.0]
//! color = [1.0, 1.0, 1.0]     # default white
//! intensity = 1.0             # multiplies color (default 1)
//! radius = 0.0                # point lights: a sphere light of this radius, soft shadows (default 0: hard)
//! # angle = 0.53              # directional lights: the disc's angular diameter, degrees, in [0, 180)
//!
//! [volumes.hydrogen]
//! file = "hydrogen.raw"       # .raw, .raw.gz, .nrrd, .nhdr, .nii, .nii.gz, .npy, .mrc, .vti, .vtk, .tif
//! dims = [128, 128, 128]      # raw only
//! dtype = "u8"                # raw only: u8 i8 u16 i16 u32 i32 f32 f64
//! endian = "little"           # raw only (default little)
//! header_bytes = 0            # raw only: bytes to skip
//! spacing = [1.0, 1.0, 1.0]   # overrides the file's spacing (axis lengths; orientation kept)
//! origin = [0.0, 0.0, 0.0]    # overrides the file's origin (world position of sample 0)
//! orientation = "file"        # or "ignore": axis-aligned, dropping the file's rotation and flips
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
//! [volumes.skull]             # the voxels of a label map (segmentation) carrying some labels
//! labels = { volume = "seg", value = 17 }   # or values = [17, 53]; integers; seg: another volume
//! # a field on seg's samples and affine (and transform, unless given): 1 on those voxels, 0
//! # elsewhere, NaN where seg is NaN; its surface is at iso = 0.5. seg must hold integers (or
//! # NaN); a label absent from seg is a warning (an empty surface); a chain of label volumes
//! # that comes back to itself is refused. `dsr info --labels` lists a volume's labels.
//! smooth = true               # the surface follows the cubic B-spline of the samples: no stair steps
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
//! opacity = 1.0               # in [0, 1]; below 1 the surface is translucent (see below)
//!
//! [[planes]]
//! point = [63.5, 63.5, 0.0]
//! normal = [0.0, 0.0, 1.0]
//! size = [400.0, 400.0]       # optional: a finite rectangle centred on point
//! color = [0.8, 0.8, 0.8]
//! checker = { color = [0.2, 0.2, 0.2], tile = 16.0 }   # optional
//! reflectivity = 0.0
//!
//! [[clips]]                   # removes what lies on the side the normal points to
//! point = [63.5, 63.5, 63.5]
//! normal = [0.0, -1.0, 0.0]
//! # box = { min = [0, 0, 0], max = [64, 64, 64] }   # instead of point/normal: keeps the inside
//! volumes = ["hydrogen"]      # default: every volume (planes and slices are never clipped)
//! cap = true                  # draw the cut face inside surfaces (default); false: see into them
//! # cap_texture = { volume = "hydrogen", colormap = "gray", range = [0, 255] }
//!
//! [[slices]]                  # a plane of data through a volume, cut to its box
//! volume = "hydrogen"
//! axis = "z"                  # the grid axis, with index = sample index (fractional allowed);
//! index = 63.5                # or point = [...] and normal = [...] in world space
//! colormap = "gray"           # default gray
//! # range = [0, 255]          # default: the volume's finite range
//! opacity = 1.0               # in [0, 1]
//! lit = false                 # shaded by the lights (default false: shows the data)
//! shadows = false             # casts shadows (default false)
//!
//! [[keyframes]]               # optional, for `dsr animate` (a still render checks and ignores them);
//! time = 0.0                  # seconds, increasing; at least 2 keyframes; every other key optional
//! eye = [300.0, -200.0, 250.0]
//! fov = 40.0
//! surfaces = [{ surface = 0, iso = 90.0, opacity = 1.0 }]   # by index into [[surfaces]]
//!
//! [[keyframes]]               # eye and look_at: Catmull-Rom; up, fov, iso, opacity: linear;
//! time = 2.0                  # a value no keyframe gives stays the scene's
//! eye = [-300.0, -200.0, 250.0]
//! look_at = [63.5, 63.5, 63.5]
//! ```
//!
//! # Seeing inside
//! A surface with `opacity` below 1 is translucent: a camera ray shades
//! every crossing of every surface along it, entering and leaving (a glass
//! shell is seen twice), and composites them front to back,
//! `C += T·α·c`, `T *= 1 − α`, stopping when the transmittance `T` falls
//! below 1e-3; a crossing's colour includes its reflection. A shadow ray
//! keeps `1 − α` of its light at each translucent crossing (and translucent
//! slice with `shadows = true`); an opaque surface, a plane or an opaque
//! slice blocks it.
//!
//! A clip keeps the intersection of its half-spaces (a box is six); several
//! clips keep what all keep. Where a ray enters the kept part of a volume
//! inside a surface, the cap (the cut face) is drawn with the surface's
//! material, coloured by `cap_texture`, else by the surface's texture, else
//! its colour; shadow and reflection rays see the clipped scene, and a cap
//! casts shadows like the solid it closes.
//!
//! [`SceneDesc`] is the file as parsed: this module is the schema and
//! nothing else. [`load_scene`] parses, loads the volumes
//! ([`crate::scene::source`]) and builds and validates a
//! [`Scene`](crate::Scene) ([`crate::scene::build`]).
//!
//! The surface and plane tables share their material keys (`color`,
//! `ambient`, `diffuse`, `specular`, `shininess`, `reflectivity`): both are
//! declared with `material_table!`, which lists those keys once, as
//! [`MaterialDesc`]. (serde's `flatten` would be the obvious tool, but it
//! does not work with `deny_unknown_fields`.)

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use crate::scene::RenderSettings;
use crate::{Error, Result};

mod inside;
mod keyframes;
mod volume;
mod write;

pub use inside::{AxisName, BoxDesc, ClipDesc, SliceDesc};
pub use keyframes::{KeyframeDesc, SurfaceKeyDesc};
pub use volume::{BlobDesc, CsgDesc, CsgOpName, ImplicitDesc, Orientation, TransformDesc, VolumeDesc};

pub use write::{array as toml_array, camera_table};

pub use crate::scene::build::{build_scene, build_scene_preloaded, load_scene, load_scene_with_warnings, Preloaded};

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
    pub render: RenderSettings,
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
    /// `[[clips]]`.
    #[serde(default)]
    pub clips: Vec<Spanned<ClipDesc>>,
    /// `[[slices]]`.
    #[serde(default)]
    pub slices: Vec<Spanned<SliceDesc>>,
    /// `[[keyframes]]` of an animation (`dsr animate`; ignored by a still
    /// render, but checked all the same).
    #[serde(default)]
    pub keyframes: Vec<Spanned<KeyframeDesc>>,
}

/// `[image]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImageDesc {
    /// Pixels (at least 1).
    #[serde(deserialize_with = "image_width")]
    pub width: u32,
    /// Pixels (at least 1).
    #[serde(deserialize_with = "image_height")]
    pub height: u32,
    /// Linear RGB.
    #[serde(deserialize_with = "background_color")]
    pub background: [f64; 3],
    /// N×N rays per pixel, 1..=64.
    #[serde(deserialize_with = "samples_in_range")]
    pub samples: u32,
    /// `grid` (every pixel gets `samples²` rays) or `adaptive` (one ray,
    /// then `samples²` where neighbours differ).
    pub antialias: crate::scene::Antialias,
}

// The `[image]` keys are checked as they are parsed, so that an error
// carries the value's line and column (the table itself has no span).

fn image_width<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    image_size(d, "width")
}

fn image_height<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    image_size(d, "height")
}

fn image_size<'de, D: serde::Deserializer<'de>>(d: D, key: &str) -> std::result::Result<u32, D::Error> {
    match u32::deserialize(d)? {
        0 => Err(serde::de::Error::custom(format!("image size: {key} = 0 must be at least 1"))),
        v => Ok(v),
    }
}

fn background_color<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<[f64; 3], D::Error> {
    let c = <[f64; 3]>::deserialize(d)?;
    crate::scene::check::color("image.background", c.into()).map_err(serde::de::Error::custom)?;
    Ok(c)
}

fn samples_in_range<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    match u32::deserialize(d)? {
        v @ 1..=64 => Ok(v),
        v => Err(serde::de::Error::custom(format!("image.samples = {v} must be in 1..=64"))),
    }
}

impl Default for ImageDesc {
    fn default() -> Self {
        Self { width: 512, height: 512, background: [0.1, 0.1, 0.14], samples: 1, antialias: Default::default() }
    }
}

/// Camera projection names.
#[derive(Debug, Default, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ProjectionName {
    /// Pinhole.
    #[default]
    Perspective,
    /// Parallel.
    Orthographic,
}

/// `[camera]`.
#[derive(Clone, Debug, Deserialize)]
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

/// The default `up` of a camera: +z.
pub fn default_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// The default vertical field of view of a camera, degrees.
pub fn default_fov() -> f64 {
    40.0
}

/// Light kinds: one arm per [`crate::scene::Light`] variant.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    /// Point light.
    Point,
    /// Directional light.
    Directional,
}

/// `[[lights]]`.
#[derive(Clone, Debug, Deserialize)]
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
    /// Point lights: a radius (world units, default 0) makes a sphere
    /// light with soft shadows.
    pub radius: Option<f64>,
    /// Directional lights: the angular diameter of the light's disc in
    /// degrees, in [0, 180) (default 0; the sun is about 0.53), for soft
    /// shadows.
    pub angle: Option<f64>,
}

fn white() -> [f64; 3] {
    [1.0; 3]
}
fn one() -> f64 {
    1.0
}

/// `texture = { ... }` of a surface.
#[derive(Clone, Debug, Deserialize)]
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

/// Declares a table that carries the material keys between its own keys,
/// and its `material()`, those keys as a [`MaterialDesc`]. The material
/// keys are listed here and nowhere else.
macro_rules! material_table {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[$bm:meta])* pub $bf:ident: $bt:ty, )*
        }
        after the material keys {
            $( $(#[$am:meta])* pub $af:ident: $at:ty, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, Default, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $( $(#[$bm])* pub $bf: $bt, )*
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
            /// Mirror reflectivity, in [0, 1].
            pub reflectivity: Option<f64>,
            $( $(#[$am])* pub $af: $at, )*
        }

        impl $name {
            /// The material keys of this table; absent keys take the
            /// defaults of the kind of object (see [`crate::scene::build`]).
            pub fn material(&self) -> MaterialDesc {
                MaterialDesc {
                    color: self.color,
                    ambient: self.ambient,
                    diffuse: self.diffuse,
                    specular: self.specular,
                    shininess: self.shininess,
                    reflectivity: self.reflectivity,
                }
            }
        }
    };
}

material_table! {
    /// The material keys shared by `[[surfaces]]` and `[[planes]]`, each
    /// optional.
    pub struct MaterialDesc {}
    after the material keys {}
}

material_table! {
    /// `[[surfaces]]`.
    pub struct SurfaceDesc {
        /// Volume name.
        pub volume: String,
        /// Isovalue.
        pub iso: f64,
    }
    after the material keys {
        /// Second field mapped onto the surface.
        pub texture: Option<TextureDesc>,
        /// In [0, 1] (default 1, opaque).
        pub opacity: Option<f64>,
    }
}

/// `checker = { ... }` of a plane.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckerDesc {
    /// Second colour.
    pub color: [f64; 3],
    /// Tile edge, world units.
    pub tile: f64,
}

material_table! {
    /// `[[planes]]`.
    pub struct PlaneDesc {
        /// A point on the plane.
        pub point: [f64; 3],
        /// Normal.
        pub normal: [f64; 3],
        /// Optional finite size `[w, h]`.
        pub size: Option<[f64; 2]>,
    }
    after the material keys {
        /// Optional checker pattern.
        pub checker: Option<CheckerDesc>,
    }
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

/// Line and column (from 1) of byte `offset` in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let col = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, col)
}

/// An [`Error::Scene`] for the file at `path`, at `loc` if known.
pub(crate) fn scene_error(path: &Path, loc: Option<(usize, usize)>, msg: impl std::fmt::Display) -> Error {
    let msg = match loc {
        Some((l, c)) => format!("line {l}, column {c}: {msg}"),
        None => msg.to_string(),
    };
    Error::Scene { path: path.to_path_buf(), msg }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The doc example at the top of this module is a valid scene file.
    #[test]
    fn the_module_doc_example_parses() {
        let src = include_str!("mod.rs");
        let start = src.find("//! ```toml\n").unwrap() + "//! ```toml\n".len();
        let end = start + src[start..].find("//! ```\n").unwrap();
        let text: String = src[start..end]
            .lines()
            .map(|l| l.strip_prefix("//!").unwrap().strip_prefix(' ').unwrap_or(""))
            // the commented-out texture line and its placeholder bounds stay comments
            .map(|l| format!("{l}\n"))
            .collect();
        let d = SceneDesc::parse(&text, Path::new("doc.toml")).unwrap();
        assert_eq!((d.image.width, d.image.samples), (800, 1));
        assert_eq!(d.volumes.len(), 6);
        assert_eq!(d.render.max_depth, 10);
        let plane = d.planes[0].get_ref();
        assert_eq!(plane.material().color, Some([0.8, 0.8, 0.8]));
    }

    #[test]
    fn image_keys_are_refused_at_their_line_and_column() {
        let e = |t: &str| SceneDesc::parse(t, Path::new("s.toml")).unwrap_err().to_string();
        assert_eq!(
            e("[image]\nwidth = 8\nsamples = 100\n"),
            "s.toml: line 3, column 11: image.samples = 100 must be in 1..=64"
        );
        assert_eq!(e("[image]\nsamples = 0\n"), "s.toml: line 2, column 11: image.samples = 0 must be in 1..=64");
        assert_eq!(e("[image]\nheight = 0\n"), "s.toml: line 2, column 10: image size: height = 0 must be at least 1");
        let bg = e("[image]\nbackground = [0, -1, 0]\n");
        assert!(bg.starts_with("s.toml: line 2, column 14: image.background [0.0, -1.0, 0.0]"), "{bg}");
        assert!(e("[image]\nbackground = [nan, 0, 0]\n").contains("line 2"));
        assert!(e("[render]\nmax_depth = 4000000000\n").starts_with("s.toml: line 2, column 13: max_depth"));
    }

    #[test]
    fn surfaces_and_planes_take_the_same_material_keys_in_the_old_key_order() {
        let e = SceneDesc::parse("[[surfaces]]\nvolume = \"v\"\niso = 0\ncolour = [1, 1, 1]\n", Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(
                "expected one of `volume`, `iso`, `color`, `ambient`, `diffuse`, `specular`, `shininess`, \
                 `reflectivity`, `texture`"
            ),
            "{e}"
        );
        let e =
            SceneDesc::parse("[[planes]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\ntexture = 3\n", Path::new("s.toml"))
                .unwrap_err()
                .to_string();
        assert!(e.contains("line 4, column 1"), "{e}");
        assert!(
            e.contains(
                "expected one of `point`, `normal`, `size`, `color`, `ambient`, `diffuse`, `specular`, \
                 `shininess`, `reflectivity`, `checker`"
            ),
            "{e}"
        );
        let d = SceneDesc::parse("[[planes]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\nshininess = 3\n", Path::new("s"))
            .unwrap();
        let m = d.planes[0].get_ref().material();
        assert_eq!((m.shininess, m.color), (Some(3.0), None));
    }
}
