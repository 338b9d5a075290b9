//! From the scene file's schema ([`crate::scene::desc`]) to a validated
//! [`Scene`]: volumes loaded and placed, surfaces and planes with their
//! materials, the camera, the lights and the settings.
//!
//! The pieces that do not need a file are public and shared with the
//! Python bindings, so that `dsr.render(...)` and a scene file build the
//! same thing the same way: [`MaterialDesc::build`], [`LightDesc::build`],
//! [`CameraDesc::build`] and [`SceneParts::into_scene`] (the automatic
//! camera, the default light at the eye, validation).
//!
//! Errors found here name the file, the line and column of the table, and
//! the key (`surfaces[0].iso must be finite`).

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use toml::Spanned;

use crate::colormap::Colormap;
use crate::math::DVec3;
use crate::scene::animation::Keyframe;
use crate::scene::desc::{
    line_col, scene_error, CameraDesc, ClipDesc, ImageDesc, LightDesc, LightKind, MaterialDesc, PlaneDesc,
    ProjectionName, SceneDesc, SliceDesc, SurfaceDesc, TextureDesc, VolumeDesc,
};
use crate::scene::source::{make_volume, place_volume};
use crate::scene::{
    auto_camera, check, validate_material, volumes_bounds, Camera, Checker, Clip, HalfSpace, Light, Plane, Projection,
    RenderSettings, Scene, Slice, Surface, Texture, Transform, Volume,
};
use crate::shade::Material;
use crate::{Error, Grid, Result};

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
    let (scene, _, warnings) = load_scene_with_keyframes(path, cancel)?;
    Ok((scene, warnings))
}

/// As [`load_scene_with_warnings`], also returning the scene file's
/// `[[keyframes]]`, checked against the scene ([`Keyframe::build_all`]).
///
/// # Errors
/// As [`load_scene_with_warnings`].
pub fn load_scene_with_keyframes(path: &Path, cancel: &AtomicBool) -> Result<(Scene, Vec<Keyframe>, Vec<String>)> {
    let bytes = crate::input::read_limited(path, crate::input::MAX_SCENE_BYTES, "scene file")?;
    let text = String::from_utf8(bytes)
        .map_err(|e| scene_error(path, None, format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to())))?;
    let desc = SceneDesc::parse(&text, path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut warnings = Vec::new();
    let (scene, keys) = build(desc, &File { text: &text, path }, &base, &Preloaded::new(), cancel, &mut warnings)?;
    Ok((scene, keys, warnings))
}

/// Turns a parsed description into a scene, loading volumes relative to `base`.
///
/// # Errors
/// As [`load_scene`].
pub fn build_scene(desc: SceneDesc, text: &str, path: &Path, base: &Path) -> Result<Scene> {
    build_scene_with_keyframes(desc, text, path, base).map(|(s, _)| s)
}

/// As [`build_scene`], also returning the `[[keyframes]]`.
///
/// # Errors
/// As [`load_scene`].
pub fn build_scene_with_keyframes(
    desc: SceneDesc,
    text: &str,
    path: &Path,
    base: &Path,
) -> Result<(Scene, Vec<Keyframe>)> {
    build(desc, &File { text, path }, base, &Preloaded::new(), &AtomicBool::new(false), &mut Vec::new())
}

/// Grids already in memory, by volume name: each stands for the `file` its
/// `[volumes.NAME]` table names (which need not exist yet), and gets the
/// same placement (`orientation`, `spacing`, `origin`, `smooth`,
/// `transform`) a loaded file would.
pub type Preloaded = BTreeMap<String, Arc<Grid>>;

/// As [`build_scene`], with the volumes of `preloaded` taken from memory
/// instead of their files (a scene built in Python from arrays), and the
/// loaders' warnings returned.
///
/// # Errors
/// As [`load_scene`], and [`Error::Scene`] for a preloaded volume whose
/// table has no `file` key.
pub fn build_scene_preloaded(
    desc: SceneDesc,
    text: &str,
    path: &Path,
    base: &Path,
    preloaded: &Preloaded,
) -> Result<(Scene, Vec<String>)> {
    let (scene, _, warnings) = build_scene_preloaded_with_keyframes(desc, text, path, base, preloaded)?;
    Ok((scene, warnings))
}

/// As [`build_scene_preloaded`], also returning the `[[keyframes]]`.
///
/// # Errors
/// As [`build_scene_preloaded`].
pub fn build_scene_preloaded_with_keyframes(
    desc: SceneDesc,
    text: &str,
    path: &Path,
    base: &Path,
    preloaded: &Preloaded,
) -> Result<(Scene, Vec<Keyframe>, Vec<String>)> {
    let mut warnings = Vec::new();
    let (scene, keys) = build(desc, &File { text, path }, base, preloaded, &AtomicBool::new(false), &mut warnings)?;
    Ok((scene, keys, warnings))
}

/// The parts of a scene, before the defaults that depend on the rest are
/// filled in; [`SceneParts::into_scene`] finishes it.
#[derive(Clone, Debug)]
pub struct SceneParts {
    /// Image size, background and samples.
    pub image: ImageDesc,
    /// `None`: [`auto_camera`] framing every volume.
    pub camera: Option<Camera>,
    /// `None`: one white point light at the eye (`Some(vec![])` is ambient
    /// light only).
    pub lights: Option<Vec<Light>>,
    /// Render settings.
    pub settings: RenderSettings,
    /// Placed volumes.
    pub volumes: Vec<Volume>,
    /// Isosurfaces of the volumes.
    pub surfaces: Vec<Surface>,
    /// Planes.
    pub planes: Vec<Plane>,
    /// Clips.
    pub clips: Vec<Clip>,
    /// Slices.
    pub slices: Vec<Slice>,
}

impl SceneParts {
    /// The scene, with the automatic camera and the default light where
    /// none is given, validated.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a background out of range, an automatic
    /// camera that cannot frame the volumes ([`auto_camera`]), and as
    /// [`Scene::validate`].
    pub fn into_scene(self) -> Result<Scene> {
        let background =
            check::color("image.background", DVec3::from(self.image.background)).map_err(Error::InvalidInput)?;
        let camera = match self.camera {
            Some(c) => c,
            None => {
                let (lo, hi) = volumes_bounds(&self.volumes);
                auto_camera(lo, hi)?
            }
        };
        let lights = match self.lights {
            Some(l) => l,
            None => vec![Light::Point { position: camera.eye(), color: DVec3::ONE }],
        };
        let scene = Scene {
            width: self.image.width,
            height: self.image.height,
            samples: self.image.samples,
            antialias: self.image.antialias,
            background,
            camera,
            lights,
            settings: self.settings,
            volumes: self.volumes,
            surfaces: self.surfaces,
            planes: self.planes,
            clips: self.clips,
            slices: self.slices,
        };
        scene.validate()?;
        Ok(scene)
    }
}

impl MaterialDesc {
    /// The material, with `defaults` for absent keys, validated.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the key out of range (see
    /// [`validate_material`]).
    pub fn build(&self, defaults: &Material) -> Result<Material> {
        let m = Material {
            color: self.color.map_or(defaults.color, DVec3::from),
            ambient: self.ambient.unwrap_or(defaults.ambient),
            diffuse: self.diffuse.unwrap_or(defaults.diffuse),
            specular: self.specular.unwrap_or(defaults.specular),
            shininess: self.shininess.unwrap_or(defaults.shininess),
            reflectivity: self.reflectivity.unwrap_or(defaults.reflectivity),
        };
        validate_material(&m).map_err(Error::InvalidInput)?;
        Ok(m)
    }
}

/// The material defaults of a plane: a light grey without highlights.
pub fn plane_material_defaults() -> Material {
    Material { color: DVec3::splat(0.8), specular: 0.0, ..Material::default() }
}

impl LightDesc {
    /// The light, through its validating constructor; `what` names it in
    /// messages (`lights[0]`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a missing position or direction, and the
    /// constructors' refusals ([`crate::scene::LightError`]).
    pub fn build(&self, what: &str) -> Result<Light> {
        let (color, intensity) = (DVec3::from(self.color), self.intensity);
        let light = match self.kind {
            LightKind::Point => {
                let p = self
                    .position
                    .ok_or_else(|| Error::invalid(format!("{what}: a point light needs position = [x, y, z]")))?;
                if self.angle.is_some() {
                    return Err(Error::invalid(format!(
                        "{what}.angle is for directional lights; a point light takes radius"
                    )));
                }
                Light::sphere(DVec3::from(p), self.radius.unwrap_or(0.0), color, intensity)
            }
            LightKind::Directional => {
                let d = self.direction.ok_or_else(|| {
                    Error::invalid(format!("{what}: a directional light needs direction = [x, y, z]"))
                })?;
                if self.radius.is_some() {
                    return Err(Error::invalid(format!(
                        "{what}.radius is for point lights; a directional light takes angle (degrees)"
                    )));
                }
                Light::sun(DVec3::from(d), self.angle.unwrap_or(0.0), color, intensity)
            }
        };
        light.map_err(|e| Error::invalid(e.at(what)))
    }
}

impl CameraDesc {
    /// The camera.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an orthographic camera without
    /// `ortho_height`, and as [`Camera::new`].
    pub fn build(&self) -> Result<Camera> {
        let projection = match self.projection {
            ProjectionName::Perspective => Projection::Perspective { fov_y_radians: self.fov.to_radians() },
            ProjectionName::Orthographic => Projection::Orthographic {
                ortho_height: self
                    .ortho_height
                    .ok_or_else(|| Error::invalid("camera.ortho_height is required for an orthographic camera"))?,
            },
        };
        Camera::new(DVec3::from(self.eye), DVec3::from(self.look_at), DVec3::from(self.up), projection)
    }
}

/// The scene file being built: where its errors point.
struct File<'a> {
    text: &'a str,
    path: &'a Path,
}

impl File<'_> {
    /// An error at the table spanning `span`.
    fn at(&self, span: &Range<usize>, msg: impl std::fmt::Display) -> Error {
        scene_error(self.path, Some(line_col(self.text, span.start)), msg)
    }

    /// `e` at the table spanning `span` if it is a bad-input error (its
    /// message passed through `msg`); other errors (I/O, formats) name
    /// their own file and are kept.
    fn locate(&self, span: &Range<usize>, e: Error, msg: impl FnOnce(String) -> String) -> Error {
        match e {
            Error::InvalidInput(m) => self.at(span, msg(m)),
            other => other,
        }
    }
}

fn build(
    desc: SceneDesc,
    file: &File<'_>,
    base: &Path,
    preloaded: &Preloaded,
    cancel: &AtomicBool,
    warnings: &mut Vec<String>,
) -> Result<(Scene, Vec<Keyframe>)> {
    let volumes = volumes(&desc.volumes, file, base, preloaded, cancel, warnings)?;
    let names: Vec<&str> = volumes.iter().map(|v| v.name.as_str()).collect();
    let surfaces =
        desc.surfaces.iter().enumerate().map(|(i, s)| surface(i, s, &names, &volumes, file)).collect::<Result<_>>()?;
    let planes = desc.planes.iter().enumerate().map(|(i, p)| plane(i, p, file)).collect::<Result<_>>()?;
    let clips =
        desc.clips.iter().enumerate().map(|(i, c)| clip(i, c, &names, &volumes, file)).collect::<Result<_>>()?;
    let slices =
        desc.slices.iter().enumerate().map(|(i, c)| slice(i, c, &names, &volumes, file)).collect::<Result<_>>()?;
    let camera = match &desc.camera {
        Some(c) => Some(c.get_ref().build().map_err(|e| file.at(&c.span(), e))?),
        None => None,
    };
    let mut lights = Vec::new();
    for (i, l) in desc.lights.iter().enumerate() {
        lights.push(l.get_ref().build(&format!("lights[{i}]")).map_err(|e| file.locate(&l.span(), e, |m| m))?);
    }
    let parts = SceneParts {
        image: desc.image,
        camera,
        lights: if desc.lights.is_empty() { None } else { Some(lights) },
        settings: desc.render,
        volumes,
        surfaces,
        planes,
        clips,
        slices,
    };
    let scene = parts.into_scene().map_err(|e| scene_error(file.path, None, e))?;
    let keys = Keyframe::build_all(&desc.keyframes, &scene, |_, span, m| file.at(span, m))?;
    Ok((scene, keys))
}

/// The order volumes are made in: plain sources in name order, then CSG
/// volumes, then label volumes, each after the volume it reads (a label
/// volume may read another). A chain of label volumes that comes back to
/// itself is refused, naming the first key of the cycle.
fn volume_order<'d>(
    descs: &'d BTreeMap<String, Spanned<VolumeDesc>>,
    file: &File<'_>,
) -> Result<Vec<(&'d String, &'d Spanned<VolumeDesc>)>> {
    let mut order: Vec<_> =
        descs.iter().filter(|(_, v)| v.get_ref().csg.is_none() && v.get_ref().labels.is_none()).collect();
    order.extend(descs.iter().filter(|(_, v)| v.get_ref().csg.is_some()));
    let mut pending: Vec<_> = descs.iter().filter(|(_, v)| v.get_ref().labels.is_some()).collect();
    while !pending.is_empty() {
        let placed = |n: &str| order.iter().any(|(o, _)| o.as_str() == n) || !descs.contains_key(n);
        let before = pending.len();
        let (ready, rest): (Vec<_>, Vec<_>) =
            pending.into_iter().partition(|(_, v)| v.get_ref().labels.as_ref().is_some_and(|l| placed(&l.volume)));
        order.extend(ready);
        pending = rest;
        if pending.len() == before {
            let (name, v) = pending[0];
            let to = v.get_ref().labels.as_ref().map_or("", |l| l.volume.as_str());
            return Err(file.at(
                &v.span(),
                format!("volumes.{name}.labels.volume = {to:?}: a cycle of label volumes (each reads the next)"),
            ));
        }
    }
    Ok(order)
}

/// Loads every volume (in [`volume_order`]) and places it.
fn volumes(
    descs: &BTreeMap<String, Spanned<VolumeDesc>>,
    file: &File<'_>,
    base: &Path,
    preloaded: &Preloaded,
    cancel: &AtomicBool,
    warnings: &mut Vec<String>,
) -> Result<Vec<Volume>> {
    let mut volumes = Vec::new();
    let mut grids: BTreeMap<String, Arc<Grid>> = BTreeMap::new();
    let mut transforms: BTreeMap<&str, Transform> = BTreeMap::new();
    for (name, v) in volume_order(descs, file)? {
        let (span, d) = (v.span(), v.get_ref());
        let warned = warnings.len();
        let made = match preloaded.get(name.as_str()) {
            Some(g) if d.file.is_some() => d.source().and_then(|_| place_volume(d, Grid::clone(g))),
            Some(_) => Err(Error::invalid("a volume given in memory needs a `file` key (where it is saved)")),
            None => make_volume(d, base, &grids, cancel, warnings),
        };
        if d.labels.is_some() {
            for w in &mut warnings[warned..] {
                *w = format!("{}: volumes.{name}: {w}", file.path.display());
            }
        }
        let grid = made.map_err(|e| match e {
            // a grid the scene asks to sample: the key that sized it
            Error::TooLarge { what, bytes, limit } if d.file.is_none() && d.csg.is_none() => {
                let key = match d.resolution {
                    Some(r) => format!("volumes.{name}.resolution = {r}"),
                    None => format!("volumes.{name} (the default resolution)"),
                };
                let (l, c) = line_col(file.text, span.start);
                Error::TooLarge {
                    what: format!("{}: line {l}, column {c}: {key}: {what}", file.path.display()),
                    bytes,
                    limit,
                }
            }
            e => file.locate(&span, e, |m| format!("volumes.{name}: {m}")),
        })?;
        let grid = Arc::new(grid);
        grids.insert(name.clone(), grid.clone());
        let transform = match &d.transform {
            Some(t) => Transform {
                translate: DVec3::from(t.translate),
                rotate_degrees: DVec3::from(t.rotate),
                scale: t.scale.unwrap_or(1.0),
            },
            // a label volume sits on its label map unless placed itself
            None => match &d.labels {
                Some(l) => transforms.get(l.volume.as_str()).copied().unwrap_or_default(),
                None => Transform::default(),
            },
        };
        transforms.insert(name.as_str(), transform);
        let vol =
            Volume::new(name.clone(), grid, &transform).map_err(|e| file.at(&span, format!("volumes.{name}: {e}")))?;
        volumes.push(vol);
    }
    Ok(volumes)
}

/// `[[surfaces]]` number `i`; `names` are the volumes' names, in the order of `volumes`.
fn surface(i: usize, s: &Spanned<SurfaceDesc>, names: &[&str], volumes: &[Volume], file: &File<'_>) -> Result<Surface> {
    let (span, d) = (s.span(), s.get_ref());
    let volume = find_volume(&format!("surfaces[{i}].volume"), &d.volume, names).map_err(|m| file.at(&span, m))?;
    let material = d
        .material()
        .build(&Material::default())
        .map_err(|e| file.locate(&span, e, |m| format!("surfaces[{i}]: {m}")))?;
    if !d.iso.is_finite() {
        return Err(file.at(&span, format!("surfaces[{i}].iso must be finite")));
    }
    let texture = match &d.texture {
        Some(t) => Some(texture(&format!("surfaces[{i}].texture"), t, names, volumes).map_err(|m| file.at(&span, m))?),
        None => None,
    };
    let opacity = check::unit_interval(&format!("surfaces[{i}].opacity"), d.opacity.unwrap_or(1.0))
        .map_err(|m| file.at(&span, m))?;
    Ok(Surface { volume, iso: d.iso, material, texture, opacity })
}

/// The index of the volume called `name`, or a message naming `key` and
/// the volumes there are.
fn find_volume(key: &str, name: &str, names: &[&str]) -> std::result::Result<usize, String> {
    names.iter().position(|x| *x == name).ok_or_else(|| {
        let known = if names.is_empty() { "none".to_string() } else { names.join(", ") };
        format!("{key}: unknown volume {name:?}; defined: {known}")
    })
}

/// A `texture = { ... }` table (of a surface, or a clip's `cap_texture`)
/// at `key`.
fn texture(key: &str, t: &TextureDesc, names: &[&str], volumes: &[Volume]) -> std::result::Result<Texture, String> {
    let tv = find_volume(&format!("{key}.volume"), &t.volume, names)?;
    let colormap = Colormap::from_name(&t.colormap).map_err(|e| format!("{key}.colormap: {e}"))?;
    let range = value_range(key, t.range, &volumes[tv])?;
    Ok(Texture { volume: tv, colormap, range })
}

/// A colour map's `range` at `key`: two different finite numbers, by
/// default `volume`'s range of values.
fn value_range(key: &str, range: Option<[f64; 2]>, volume: &Volume) -> std::result::Result<(f64, f64), String> {
    match range {
        Some([lo, hi]) if lo.is_finite() && hi.is_finite() && lo != hi => Ok((lo, hi)),
        Some(r) => Err(format!("{key}.range {r:?} must be two different finite numbers")),
        None => {
            let (lo, hi) = volume.grid().value_range();
            Ok((lo as f64, hi as f64))
        }
    }
}

/// `[[clips]]` number `i`.
fn clip(i: usize, c: &Spanned<ClipDesc>, names: &[&str], volumes: &[Volume], file: &File<'_>) -> Result<Clip> {
    ClipDesc::build(c.get_ref(), &format!("clips[{i}]"), names, volumes).map_err(|m| file.at(&c.span(), m))
}

/// `[[slices]]` number `i`.
fn slice(i: usize, s: &Spanned<SliceDesc>, names: &[&str], volumes: &[Volume], file: &File<'_>) -> Result<Slice> {
    SliceDesc::build(s.get_ref(), &format!("slices[{i}]"), names, volumes).map_err(|m| file.at(&s.span(), m))
}

impl ClipDesc {
    /// The clip, its volumes named among `names` (the names of `volumes`);
    /// `key` names it in messages (`clips[0]`).
    ///
    /// # Errors
    /// A message naming the key: neither or both of a plane and a box, an
    /// empty box, a bad point or normal, an unknown volume or colour map.
    pub fn build(&self, key: &str, names: &[&str], volumes: &[Volume]) -> std::result::Result<Clip, String> {
        let keep = match (self.point, self.normal, self.keep_box) {
            (Some(p), Some(n), None) => vec![HalfSpace::new(key, DVec3::from(p), DVec3::from(n))?],
            (None, None, Some(b)) => {
                let lo = check::position(&format!("{key}.box.min"), DVec3::from(b.min))?;
                let hi = check::position(&format!("{key}.box.max"), DVec3::from(b.max))?;
                if !(lo.cmplt(hi).all()) {
                    return Err(format!("{key}.box: min {:?} must be below max {:?} on every axis", b.min, b.max));
                }
                Clip::box_keep(lo, hi)
            }
            _ => return Err(format!("{key}: give either point and normal, or box = {{ min, max }}")),
        };
        let volumes_cut = match &self.volumes {
            Some(vs) => Some(
                vs.iter()
                    .map(|n| find_volume(&format!("{key}.volumes"), n, names))
                    .collect::<std::result::Result<Vec<_>, _>>()?,
            ),
            None => None,
        };
        let cap_texture = match &self.cap_texture {
            Some(t) => Some(texture(&format!("{key}.cap_texture"), t, names, volumes)?),
            None => None,
        };
        Ok(Clip { keep, volumes: volumes_cut, cap: self.cap, cap_texture })
    }
}

impl SliceDesc {
    /// The slice, its volume named among `names` (the names of `volumes`);
    /// `key` names it in messages (`slices[0]`).
    ///
    /// # Errors
    /// A message naming the key: neither or both of an axis index and a
    /// plane, an index outside the grid, a bad point or normal, an unknown
    /// volume or colour map, a bad range or opacity.
    pub fn build(&self, key: &str, names: &[&str], volumes: &[Volume]) -> std::result::Result<Slice, String> {
        let vi = find_volume(&format!("{key}.volume"), &self.volume, names)?;
        let vol = &volumes[vi];
        let (point, normal) = match (self.axis, self.index, self.point, self.normal) {
            (Some(axis), Some(index), None, None) => {
                let a = axis.index();
                let last = (vol.grid().dims()[a] - 1) as f64;
                if !(0.0..=last).contains(&index) {
                    return Err(format!("{key}.index {index} must be in [0, {last}] (the samples along {axis:?})"));
                }
                Slice::axis_plane(vol, a, index)
            }
            (None, None, Some(p), Some(n)) => (
                check::position(&format!("{key}.point"), DVec3::from(p))?,
                check::direction(&format!("{key}.normal"), DVec3::from(n))?,
            ),
            _ => return Err(format!("{key}: give either axis and index, or point and normal")),
        };
        let colormap = Colormap::from_name(&self.colormap).map_err(|e| format!("{key}.colormap: {e}"))?;
        let range = value_range(key, self.range, vol)?;
        let opacity = check::unit_interval(&format!("{key}.opacity"), self.opacity)?;
        Ok(Slice { volume: vi, point, normal, colormap, range, opacity, lit: self.lit, shadows: self.shadows })
    }
}

/// `[[planes]]` number `i`.
fn plane(i: usize, p: &Spanned<PlaneDesc>, file: &File<'_>) -> Result<Plane> {
    let (span, d) = (p.span(), p.get_ref());
    let m = d
        .material()
        .build(&plane_material_defaults())
        .map_err(|e| file.locate(&span, e, |m| format!("planes[{i}]: {m}")))?;
    let checker = d.checker.as_ref().map(|c| Checker { color: DVec3::from(c.color), tile: c.tile });
    Plane::new(DVec3::from(d.point), DVec3::from(d.normal), d.size.map(|[w, h]| (w, h)), m, checker)
        .map_err(|e| file.at(&span, format!("planes[{i}]: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn build_text(text: &str) -> Result<Scene> {
        let path = Path::new("s.toml");
        build_scene(SceneDesc::parse(text, path)?, text, path, Path::new("."))
    }

    #[test]
    fn a_light_direction_too_large_to_normalise_directly_is_scaled_and_a_zero_one_refused() {
        let text = "[image]\nwidth = 8\n\n[[lights]]\ntype = \"directional\"\ndirection = [1e308, 1e308, 1e308]\n";
        let s = build_text(text).unwrap();
        let Light::Directional { direction, .. } = s.lights[0] else { panic!("not directional") };
        assert!((direction - DVec3::ONE.normalize()).length() < 1e-15, "{direction:?}");
        let e = build_text(&text.replace("1e308, 1e308, 1e308", "0, 0, 0")).unwrap_err().to_string();
        assert_eq!(e, "s.toml: line 4, column 1: lights[0].direction must be a finite, non-zero vector");
        let e = build_text(&text.replace("direction = [1e308, 1e308, 1e308]", "direction = [0, 0, 1]\nintensity = -1"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "s.toml: line 4, column 1: lights[0]: color and intensity must be finite, non-negative and at most 1e6"
        );
    }

    #[test]
    fn every_vector_and_scalar_key_is_checked_naming_the_key_and_the_line() {
        let vol = "[volumes.s]\nimplicit = { type = \"sphere\", center = [0, 0, 0], radius = 1.0 }\n\
                   bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 8\n";
        let cases: &[(&str, &str)] = &[
            ("transform = { rotate = [nan, 0, 0] }\n", "line 1, column 1: volumes.s: transform.rotate [NaN, 0.0, 0.0]"),
            ("transform = { translate = [0, inf, 0] }\n", "volumes.s: transform.translate"),
            ("transform = { scale = 1e308 }\n", "volumes.s: transform places the volume's box"),
            ("spacing = [1e307, 1, 1]\n", "volumes.s: spacing and origin place the volume's box"),
            ("origin = [1e308, 0, 0]\n", "volumes.s: spacing and origin place"),
            ("spacing = [1e-310, 1, 1]\n", "volumes.s: a voxel of "),
        ];
        for (extra, want) in cases {
            let e = build_text(&format!("{vol}{extra}")).unwrap_err().to_string();
            assert!(e.starts_with("s.toml: line 1, column 1: ") && e.contains(want), "{extra}: {e}");
        }
        let with_vol = |t: &str| build_text(&format!("{vol}{t}")).unwrap_err().to_string();
        let e = with_vol("[camera]\neye = [1e300, 0, 0]\nlook_at = [0, 0, 0]\n");
        assert!(e.starts_with("s.toml: line 5, column 1: camera eye [1e300, 0.0, 0.0] must be finite"), "{e}");
        let e = with_vol(
            "[[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\nchecker = { color = [nan, 0, 0], tile = 1 }\n",
        );
        assert!(e.starts_with("s.toml: line 5, column 1: planes[0]: checker.color [NaN"), "{e}");
        let e = with_vol("[[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\nambient = 1e300\n");
        assert!(e.contains("planes[0]: ambient 1e300 must be finite, non-negative and at most 1e6"), "{e}");
        let e = with_vol("[[lights]]\ntype = \"point\"\nposition = [0, 0, 1e31]\n");
        assert_eq!(e, "s.toml: line 5, column 1: lights[0].position must be finite and within ±1e30");
        let light = "[[lights]]\ntype = \"point\"\nposition = [0, 0, 9]\n";
        let sun = "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\n";
        for (extra, want) in [
            (format!("{light}radius = -1\n"), "lights[0].radius must be finite, non-negative and at most 1e30"),
            (format!("{light}radius = nan\n"), "lights[0].radius must be finite, non-negative and at most 1e30"),
            (format!("{light}radius = 1e31\n"), "lights[0].radius must be finite, non-negative and at most 1e30"),
            (format!("{light}angle = 1\n"), "lights[0].angle is for directional lights; a point light takes radius"),
            (format!("{sun}angle = 180\n"), "lights[0].angle must be in [0, 180) degrees"),
            (format!("{sun}angle = -0.5\n"), "lights[0].angle must be in [0, 180) degrees"),
            (format!("{sun}angle = inf\n"), "lights[0].angle must be in [0, 180) degrees"),
            (
                format!("{sun}radius = 1\n"),
                "lights[0].radius is for point lights; a directional light takes angle (degrees)",
            ),
        ] {
            assert_eq!(with_vol(&extra), format!("s.toml: line 5, column 1: {want}"), "{extra}");
        }
        // a plane normal of 1e308 in every component is the unit diagonal, not zero or NaN
        let s = build_text(&format!("{vol}[[planes]]\npoint = [0, 0, -2]\nnormal = [1e308, 1e308, 1e308]\n")).unwrap();
        assert!((s.planes[0].normal - DVec3::ONE.normalize()).length() < 1e-15);
    }

    /// Class 9 of issue 15: an implicit volume too large to sample names
    /// the scene file, the line and the key, and stays a `TooLarge` error
    /// (front ends add how to raise the limit).
    #[test]
    fn a_too_large_implicit_resolution_names_the_scene_file_and_the_key() {
        let text =
            "[image]\nwidth = 8\n\n[volumes.s]\nimplicit = { type = \"sphere\", center = [0, 0, 0], radius = 1.0 }\n\
                    bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 100000\n";
        let e = build_text(text).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
        let e = e.to_string();
        assert!(e.starts_with("s.toml: line 4, column 1: volumes.s.resolution = 100000: a 100000x"), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }

    #[test]
    fn lights_are_built_by_their_constructors_and_default_to_one_at_the_eye() {
        let s = build_text("[[lights]]\ntype = \"directional\"\ndirection = [0, 0, -2]\nintensity = 0.5\n").unwrap();
        assert_eq!(s.lights, [Light::directional(-DVec3::Z, DVec3::ONE, 0.5).unwrap()]);
        let s = build_text("[image]\nwidth = 8\n").unwrap();
        assert_eq!(s.lights, [Light::Point { position: s.camera.eye(), color: DVec3::ONE }]);
        let s = build_text("[[lights]]\ntype = \"point\"\nposition = [1, 2, 3]\nradius = 0.5\n").unwrap();
        assert_eq!(s.lights, [Light::Sphere { position: DVec3::new(1.0, 2.0, 3.0), radius: 0.5, color: DVec3::ONE }]);
        let s = build_text("[[lights]]\ntype = \"point\"\nposition = [1, 2, 3]\nradius = 0\n").unwrap();
        assert_eq!(s.lights, [Light::point(DVec3::new(1.0, 2.0, 3.0), DVec3::ONE, 1.0).unwrap()]);
        let s = build_text("[[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nangle = 0\n").unwrap();
        assert_eq!(s.lights, [Light::directional(-DVec3::Z, DVec3::ONE, 1.0).unwrap()]);
        let s = build_text("[[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nangle = 2\n").unwrap();
        assert!(s.lights[0].is_area());
    }

    #[test]
    fn surfaces_and_planes_share_the_material_keys_with_their_own_defaults() {
        let keys = MaterialDesc { shininess: Some(4.0), ..MaterialDesc::default() };
        let surface = keys.build(&Material::default()).unwrap();
        assert_eq!(surface, Material { shininess: 4.0, ..Material::default() });
        let plane = keys.build(&plane_material_defaults()).unwrap();
        assert_eq!((plane.color, plane.specular, plane.shininess), (DVec3::splat(0.8), 0.0, 4.0));
        let bad = MaterialDesc { reflectivity: Some(1.5), ..MaterialDesc::default() };
        assert_eq!(bad.build(&Material::default()).unwrap_err().to_string(), "reflectivity 1.5 must be in [0, 1]");
        let s = build_text("[[planes]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\nspecular = 0.5\n").unwrap();
        assert_eq!(s.planes[0].material, Material { specular: 0.5, ..plane_material_defaults() });
        let e = build_text("[[planes]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\ndiffuse = -1\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.toml: line 1, column 1: planes[0]: diffuse -1 must be finite, non-negative and at most 1e6"
        );
    }

    #[test]
    fn opacity_clips_and_slices_are_read_and_checked_naming_the_key_and_the_line() {
        let vol = "[volumes.s]\nimplicit = { type = \"sphere\", center = [0, 0, 0], radius = 1.0 }\n\
                   bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 9\n\n\
                   [[surfaces]]\nvolume = \"s\"\niso = 0.0\nopacity = 0.25\n";
        let s = build_text(&format!(
            "{vol}[[clips]]\npoint = [0, 0, 0]\nnormal = [0, -2, 0]\ncap_texture = {{ volume = \"s\", colormap = \"gray\" }}\n\
             [[clips]]\nbox = {{ min = [-1, -1, -1], max = [1, 1, 1] }}\nvolumes = [\"s\"]\ncap = false\n\
             [[slices]]\nvolume = \"s\"\naxis = \"z\"\nindex = 4\nopacity = 0.5\n\
             [[slices]]\nvolume = \"s\"\npoint = [0, 0, 0.5]\nnormal = [0, 0, 3]\nlit = true\nshadows = true\n"
        ))
        .unwrap();
        assert_eq!(s.surfaces[0].opacity, 0.25);
        assert!(s.has_translucency());
        assert_eq!(s.clips[0].keep, [HalfSpace { normal: -DVec3::Y, offset: 0.0 }]);
        assert!(s.clips[0].cap && s.clips[0].volumes.is_none());
        let tex = s.clips[0].cap_texture.as_ref().unwrap();
        assert_eq!((tex.volume, tex.colormap.name()), (0, "gray"));
        assert_eq!((s.clips[1].keep.len(), s.clips[1].cap, s.clips[1].volumes.clone()), (6, false, Some(vec![0])));
        // z index 4 of 9 samples over [-1.5, 1.5] is z = 0
        assert!(s.slices[0].point.z.abs() < 1e-12 && s.slices[0].normal == DVec3::Z, "{:?}", s.slices[0]);
        assert_eq!((s.slices[0].opacity, s.slices[0].lit, s.slices[0].colormap.name()), (0.5, false, "gray"));
        assert_eq!((s.slices[1].normal, s.slices[1].lit, s.slices[1].shadows), (DVec3::Z, true, true));
        let e = |extra: &str| build_text(&format!("{vol}{extra}")).unwrap_err().to_string();
        assert_eq!(
            e("[[clips]]\npoint = [0, 0, 0]\n"),
            "s.toml: line 10, column 1: clips[0]: give either point and normal, or box = { min, max }"
        );
        assert_eq!(
            e("[[clips]]\nbox = { min = [0, 0, 0], max = [1, 0, 1] }\n"),
            "s.toml: line 10, column 1: clips[0].box: min [0.0, 0.0, 0.0] must be below max [1.0, 0.0, 1.0] on every axis"
        );
        assert_eq!(
            e("[[clips]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\nvolumes = [\"t\"]\n"),
            "s.toml: line 10, column 1: clips[0].volumes: unknown volume \"t\"; defined: s"
        );
        assert!(e("[[clips]]\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n").starts_with(
            "s.toml: line 10, column 1: clips[0].normal [0.0, 0.0, 0.0] must be a finite, non-zero vector"
        ));
        assert_eq!(
            e("[[slices]]\nvolume = \"s\"\naxis = \"x\"\nindex = 9\n"),
            "s.toml: line 10, column 1: slices[0].index 9 must be in [0, 8] (the samples along X)"
        );
        assert_eq!(
            e("[[slices]]\nvolume = \"s\"\naxis = \"x\"\n"),
            "s.toml: line 10, column 1: slices[0]: give either axis and index, or point and normal"
        );
        assert!(e("[[slices]]\nvolume = \"s\"\naxis = \"w\"\nindex = 1\n").contains("line 12"));
        assert_eq!(
            e("[[slices]]\nvolume = \"s\"\naxis = \"x\"\nindex = 1\nopacity = 2\n"),
            "s.toml: line 10, column 1: slices[0].opacity 2 must be in [0, 1]"
        );
        let e = build_text(&vol.replace("opacity = 0.25", "opacity = -0.5")).unwrap_err().to_string();
        assert_eq!(e, "s.toml: line 6, column 1: surfaces[0].opacity -0.5 must be in [0, 1]");
    }

    #[test]
    fn the_render_table_is_the_settings() {
        let s = build_text("[render]\nshadows = \"naive\"\nmax_depth = 0\n").unwrap();
        assert_eq!(
            s.settings,
            RenderSettings { shadows: crate::scene::ShadowMode::Naive, max_depth: 0, ..Default::default() }
        );
        let e = build_text("[render]\nnormals = \"sobel\"\n").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("sobel") && e.contains("central"), "{e}");
    }
}
