//! The view the page controls, applied to a scene: its camera, isovalues,
//! opacities, shadows, intersection method and light rotation; and the
//! same view written back as a scene file ("copy scene").

use crate::protocol::{CameraState, Input, SurfaceState};
use dsr::intersect::Method;
use dsr::math::{DMat3, DVec3};
use dsr::scene::{Camera, Light, Projection, ShadowMode};
use dsr::setting::parse_setting;
use dsr::Scene;

/// What the viewer shows: the scene as loaded and its scene-file table.
#[derive(Clone, Debug)]
pub struct Source {
    /// The scene, with the size frames are rendered at.
    pub scene: Scene,
    /// The scene file as a TOML table (paths absolute), or a table that
    /// builds the same scene; "copy scene" patches it with the view.
    pub table: toml::Table,
}

impl Source {
    /// A source for `scene` described by `table`; the camera orbits about
    /// the scene camera's look-at point.
    pub fn new(scene: Scene, table: toml::Table) -> Self {
        Self { scene, table }
    }

    /// A source for `scene`, loaded from the scene file at `path` (read
    /// again for its table, paths made absolute: [`scene_file_table`]).
    ///
    /// # Errors
    /// A sentence naming the file if it cannot be read or parsed.
    pub fn from_scene_file(scene: Scene, path: &std::path::Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let base = path.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
        let table = scene_file_table(&text, &base).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self::new(scene, table))
    }

    /// A source for a quick look (`dsr view VOLUME`): `scene` shows the
    /// volume file at `path` read with `load` (a raw file's layout, the
    /// choice of series, level, channel, time point or array), and its
    /// table is a scene file that builds the same scene (image, render
    /// settings, the volume, its surfaces' isovalues and materials, the
    /// lights); "copy scene" adds the view.
    pub fn for_volume_file(scene: Scene, path: &std::path::Path, load: &dsr::io::LoadOptions) -> Self {
        let mut t = toml::Table::new();
        let mut image = toml::Table::new();
        image.insert("background".into(), array(scene.background.to_array()));
        image.insert("samples".into(), i64::from(scene.samples).into());
        image.insert("antialias".into(), name_of(&scene.antialias).into());
        t.insert("image".into(), image.into());
        let mut render = toml::Table::new();
        render.insert("normals".into(), name_of(&scene.settings.normals).into());
        t.insert("render".into(), render.into());
        let abs = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        let mut vols = toml::Table::new();
        for v in &scene.volumes {
            let mut d = toml::Table::new();
            d.insert("file".into(), abs.to_string_lossy().into_owned().into());
            if let Some(s) = &load.series {
                d.insert("series".into(), s.clone().into());
            }
            if let Some(a) = &load.array {
                d.insert("array".into(), a.clone().into());
            }
            for (key, n) in [("level", load.level), ("channel", load.channel), ("time", load.time)] {
                if let Some(n) = n {
                    d.insert(key.into(), (n as i64).into());
                }
            }
            if let Some(r) = &load.raw {
                d.insert("dims".into(), toml::Value::Array(r.dims.iter().map(|&n| (n as i64).into()).collect()));
                d.insert("dtype".into(), r.dtype.name().into());
                d.insert("endian".into(), r.endian.to_string().into());
                d.insert("header_bytes".into(), (r.header_bytes as i64).into());
            }
            vols.insert(v.name.clone(), d.into());
        }
        t.insert("volumes".into(), vols.into());
        let surfaces = scene
            .surfaces
            .iter()
            .map(|s| {
                let m = &s.material;
                let mut d = toml::Table::new();
                d.insert("volume".into(), scene.volumes[s.volume].name.clone().into());
                d.insert("iso".into(), s.iso.into());
                d.insert("color".into(), array(m.color.to_array()));
                for (k, v) in [
                    ("ambient", m.ambient),
                    ("diffuse", m.diffuse),
                    ("specular", m.specular),
                    ("shininess", m.shininess),
                ] {
                    d.insert(k.into(), v.into());
                }
                toml::Value::Table(d)
            })
            .collect();
        t.insert("surfaces".into(), toml::Value::Array(surfaces));
        let lights = scene
            .lights
            .iter()
            .filter_map(|l| {
                let mut d = toml::Table::new();
                match *l {
                    Light::Directional { direction, color } => {
                        d.insert("type".into(), "directional".into());
                        d.insert("direction".into(), array(direction.to_array()));
                        d.insert("color".into(), array(color.to_array()));
                    }
                    Light::Point { position, color } => {
                        d.insert("type".into(), "point".into());
                        d.insert("position".into(), array(position.to_array()));
                        d.insert("color".into(), array(color.to_array()));
                    }
                    // a quick look has hard lights only
                    Light::Sphere { .. } | Light::Sun { .. } => return None,
                }
                Some(toml::Value::Table(d))
            })
            .collect();
        t.insert("lights".into(), toml::Value::Array(lights));
        Self::new(scene, t)
    }

    /// The view as the scene has it: the page's first input.
    pub fn initial_input(&self) -> Input {
        let s = &self.scene;
        let cam = &s.camera;
        let (fov, ortho_height) = match cam.projection() {
            Projection::Perspective { fov_y_radians } => (fov_y_radians.to_degrees(), None),
            Projection::Orthographic { ortho_height } => (40.0, Some(ortho_height)),
        };
        Input {
            drag: false,
            camera: CameraState {
                eye: cam.eye().to_array(),
                look_at: cam.look_at().to_array(),
                up: cam.up_hint().to_array(),
                fov,
                ortho_height,
            },
            surfaces: s.surfaces.iter().map(|x| SurfaceState { iso: x.iso, opacity: x.opacity }).collect(),
            shadows: s.settings.shadows != ShadowMode::Off,
            intersection: name_of(&s.settings.intersection),
            light_rotation: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        }
    }

    /// The scene the page's `input` asks for, at full size.
    ///
    /// # Errors
    /// A sentence naming the bad field: a camera the scene rules refuse, a
    /// wrong number of surfaces, a non-finite isovalue, an opacity outside
    /// [0, 1], an unknown intersection method, a light rotation that is not
    /// a rotation.
    pub fn scene_for(&self, input: &Input) -> Result<Scene, String> {
        let mut s = self.scene.clone();
        let c = &input.camera;
        let projection = match (self.scene.camera.projection(), c.ortho_height) {
            (Projection::Orthographic { .. }, Some(h)) => Projection::Orthographic { ortho_height: h },
            (Projection::Orthographic { .. }, None) => return Err("camera: ortho_height is missing".into()),
            (Projection::Perspective { .. }, _) => Projection::Perspective { fov_y_radians: c.fov.to_radians() },
        };
        s.camera = Camera::new(DVec3::from(c.eye), DVec3::from(c.look_at), DVec3::from(c.up), projection)
            .map_err(|e| e.to_string())?;
        if input.surfaces.len() != s.surfaces.len() {
            return Err(format!("surfaces: {} given, the scene has {}", input.surfaces.len(), s.surfaces.len()));
        }
        for (i, (surf, st)) in s.surfaces.iter_mut().zip(&input.surfaces).enumerate() {
            if !st.iso.is_finite() {
                return Err(format!("surface {i}: isovalue {} is not finite", st.iso));
            }
            if !(0.0..=1.0).contains(&st.opacity) {
                return Err(format!("surface {i}: opacity {} is not in [0, 1]", st.opacity));
            }
            surf.iso = st.iso;
            surf.opacity = st.opacity;
        }
        s.settings.shadows = self.shadow_mode(input.shadows);
        s.settings.intersection =
            parse_setting::<Method>(&input.intersection, "intersection method").map_err(|e| e.to_string())?;
        let r = rotation(&input.light_rotation)?;
        let centre = self.centre();
        for l in &mut s.lights {
            *l = rotate_light(l, r, centre);
        }
        Ok(s)
    }

    /// The view as a scene file for `dsr render`: the source's table with
    /// the camera, image size, isovalues, opacities, shadows, intersection
    /// and light directions and positions of `input`.
    ///
    /// # Errors
    /// As [`scene_for`](Self::scene_for).
    pub fn toml_for(&self, input: &Input) -> Result<String, String> {
        let s = self.scene_for(input)?;
        let mut t = self.table.clone();
        let image = table_at(&mut t, "image");
        image.insert("width".into(), i64::from(s.width).into());
        image.insert("height".into(), i64::from(s.height).into());
        let cam = dsr::scene::desc::camera_table(&s.camera);
        t.insert("camera".into(), cam.into());
        let render = table_at(&mut t, "render");
        render.insert("shadows".into(), name_of(&s.settings.shadows).into());
        render.insert("intersection".into(), name_of(&s.settings.intersection).into());
        if let Some(toml::Value::Array(surfaces)) = t.get_mut("surfaces") {
            for (desc, st) in surfaces.iter_mut().zip(&input.surfaces) {
                if let Some(d) = desc.as_table_mut() {
                    d.insert("iso".into(), st.iso.into());
                    d.insert("opacity".into(), st.opacity.into());
                }
            }
        }
        if let Some(toml::Value::Array(lights)) = t.get_mut("lights") {
            for (desc, light) in lights.iter_mut().zip(&s.lights) {
                let Some(d) = desc.as_table_mut() else { continue };
                match light {
                    Light::Directional { direction, .. } | Light::Sun { direction, .. } => {
                        d.insert("direction".into(), array(direction.to_array()));
                    }
                    Light::Point { position, .. } | Light::Sphere { position, .. } => {
                        d.insert("position".into(), array(position.to_array()));
                    }
                }
            }
        }
        toml::to_string(&t).map_err(|e| format!("writing the scene: {e}"))
    }

    /// Shadows on: the scene's mode, or `fast` if the scene had them off.
    fn shadow_mode(&self, on: bool) -> ShadowMode {
        match (on, self.scene.settings.shadows) {
            (false, _) => ShadowMode::Off,
            (true, ShadowMode::Off) => ShadowMode::Fast,
            (true, m) => m,
        }
    }

    /// The centre of the scene's volumes: point lights rotate about it.
    pub fn centre(&self) -> DVec3 {
        let (lo, hi) = self.scene.world_bounds();
        0.5 * (lo + hi)
    }
}

/// A scene file's text as a TOML table with its volume `file` and `mesh`
/// paths made absolute against `base` (the scene file's folder), so that
/// "copy scene" gives a file that works from any folder.
///
/// # Errors
/// The TOML parser's message if `text` is not a TOML table.
pub fn scene_file_table(text: &str, base: &std::path::Path) -> Result<toml::Table, String> {
    let mut t: toml::Table = text.parse().map_err(|e: toml::de::Error| e.message().to_owned())?;
    let base = base.canonicalize().unwrap_or_else(|_| base.to_path_buf());
    if let Some(toml::Value::Table(vols)) = t.get_mut("volumes") {
        for (_, v) in vols.iter_mut() {
            let Some(v) = v.as_table_mut() else { continue };
            for key in ["file", "mesh"] {
                if let Some(toml::Value::String(p)) = v.get_mut(key) {
                    if std::path::Path::new(p.as_str()).is_relative() {
                        *p = base.join(p.as_str()).to_string_lossy().into_owned();
                    }
                }
            }
        }
    }
    Ok(t)
}

/// A setting's scene-file name (its serde name).
fn name_of<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
}

fn array(v: [f64; 3]) -> toml::Value {
    toml::Value::Array(v.iter().map(|&x| x.into()).collect())
}

/// The sub-table `key` of `t`, made (or replaced, if not a table) if need be.
fn table_at<'t>(t: &'t mut toml::Table, key: &str) -> &'t mut toml::Table {
    if !t.get(key).is_some_and(toml::Value::is_table) {
        t.insert(key.into(), toml::Table::new().into());
    }
    match t.get_mut(key) {
        Some(toml::Value::Table(x)) => x,
        // just inserted
        _ => unreachable!("{key} is a table"),
    }
}

/// The row-major `m` as a rotation matrix.
///
/// # Errors
/// If it is not finite, orthonormal (within 1e-6) and of determinant +1.
fn rotation(m: &[f64; 9]) -> Result<DMat3, String> {
    let r = DMat3::from_cols_array(m).transpose();
    let err = (r * r.transpose() - DMat3::IDENTITY).to_cols_array().iter().fold(0f64, |a, b| a.max(b.abs()));
    if !m.iter().all(|x| x.is_finite()) || err.is_nan() || err > 1e-6 || (r.determinant() - 1.0).abs() > 1e-6 {
        return Err(format!("light_rotation {m:?} is not a rotation matrix"));
    }
    Ok(r)
}

/// `l` turned by `r`: directions rotated, positions rotated about `centre`.
fn rotate_light(l: &Light, r: DMat3, centre: DVec3) -> Light {
    let dir = |d: DVec3| (r * d).normalize();
    let pos = |p: DVec3| centre + r * (p - centre);
    match *l {
        Light::Point { position, color } => Light::Point { position: pos(position), color },
        Light::Directional { direction, color } => Light::Directional { direction: dir(direction), color },
        Light::Sphere { position, radius, color } => Light::Sphere { position: pos(position), radius, color },
        Light::Sun { direction, cos_half_angle, color } => {
            Light::Sun { direction: dir(direction), cos_half_angle, color }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A ball of radius 10 on a 32³ grid, with a directional light.
    fn ball() -> Source {
        use dsr::scene::{auto_camera, Antialias, RenderSettings, Surface, Transform, Volume};
        let grid = dsr::Grid::from_fn([32; 3], [1.0; 3], [0.0; 3], |i, j, k| {
            (10.0 - (DVec3::new(i as f64, j as f64, k as f64) - DVec3::splat(15.5)).length()) as f32
        })
        .unwrap();
        let volume = Volume::new("ball", std::sync::Arc::new(grid), &Transform::default()).unwrap();
        let (lo, hi) = volume.world_bounds();
        let scene = Scene {
            width: 32,
            height: 24,
            samples: 1,
            antialias: Antialias::Grid,
            background: DVec3::splat(0.1),
            camera: auto_camera(lo, hi).unwrap(),
            lights: vec![Light::Directional { direction: DVec3::new(-1.0, 1.0, -1.0).normalize(), color: DVec3::ONE }],
            settings: RenderSettings::default(),
            volumes: vec![volume],
            surfaces: vec![Surface {
                volume: 0,
                iso: 0.0,
                material: dsr::shade::Material::default(),
                texture: None,
                opacity: 1.0,
            }],
            planes: vec![],
            clips: vec![],
            slices: vec![],
        };
        let table = "[[surfaces]]\nvolume = \"ball\"\niso = 0.0\n\n[[lights]]\ntype = \"directional\"\ndirection = [-1.0, 1.0, -1.0]\n"
            .parse()
            .unwrap();
        Source::new(scene, table)
    }

    #[test]
    fn the_initial_input_gives_back_the_scene() {
        let src = ball();
        let s = src.scene_for(&src.initial_input()).unwrap();
        assert_eq!(s.camera, src.scene.camera);
        assert_eq!(s.surfaces[0].iso, 0.0);
        assert_eq!(s.settings.shadows, src.scene.settings.shadows);
        assert_eq!(s.lights, src.scene.lights);
    }

    #[test]
    fn bad_input_is_refused_naming_the_field() {
        let src = ball();
        let bad = |f: &dyn Fn(&mut Input)| {
            let mut i = src.initial_input();
            f(&mut i);
            src.scene_for(&i).unwrap_err()
        };
        assert!(bad(&|i| i.surfaces.clear()).contains("surfaces: 0 given, the scene has 1"));
        assert!(bad(&|i| i.surfaces[0].opacity = 1.5).contains("opacity 1.5 is not in [0, 1]"));
        assert!(bad(&|i| i.surfaces[0].iso = f64::NAN).contains("isovalue NaN is not finite"));
        assert!(bad(&|i| i.intersection = "cubic".into()).contains("unknown intersection method \"cubic\""));
        assert!(bad(&|i| i.camera.eye = i.camera.look_at).contains("same point"));
        assert!(bad(&|i| i.light_rotation[0] = 3.0).contains("not a rotation matrix"));
    }

    #[test]
    fn copied_scene_carries_the_view() {
        let src = ball();
        let mut i = src.initial_input();
        i.camera.eye = [60.0, -20.0, 15.5];
        i.surfaces[0].iso = 2.5;
        i.shadows = false;
        // 90° about z: the light's direction (-1, 1, -1) turns to (-1, -1, -1)
        i.light_rotation = [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let t: toml::Table = src.toml_for(&i).unwrap().parse().unwrap();
        assert_eq!(
            t["camera"]["eye"].as_array().unwrap().iter().map(|v| v.as_float().unwrap()).collect::<Vec<_>>(),
            [60.0, -20.0, 15.5]
        );
        assert_eq!(t["surfaces"][0]["iso"].as_float(), Some(2.5));
        assert_eq!(t["render"]["shadows"].as_str(), Some("off"));
        assert_eq!(t["image"]["width"].as_integer(), Some(32));
        let d: Vec<f64> =
            t["lights"][0]["direction"].as_array().unwrap().iter().map(|v| v.as_float().unwrap()).collect();
        let want = DVec3::new(-1.0, -1.0, -1.0).normalize();
        assert!((DVec3::from_slice(&d) - want).length() < 1e-12, "{d:?}");
    }

    #[test]
    fn a_copied_quick_look_reads_the_same_channel() {
        use dsr::scene::{load_quick_scene, load_scene, QuickLook};
        let image = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/volumes/zarr/ome05_2ch.zarr");
        let load = dsr::io::LoadOptions { channel: Some(1), ..Default::default() };
        let q = QuickLook { iso: Some(1200.0), load: load.clone(), ..QuickLook::default() };
        let (scene, _) = load_quick_scene(&image, &q, &std::sync::atomic::AtomicBool::new(false)).unwrap();
        let src = Source::for_volume_file(scene, &image, &load);
        let text = src.toml_for(&src.initial_input()).unwrap();
        let t: toml::Table = text.parse().unwrap();
        assert_eq!(t["volumes"]["ome05_2ch.zarr"]["channel"].as_integer(), Some(1), "{text}");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("copied.toml");
        std::fs::write(&path, text).unwrap();
        let copied = load_scene(&path).unwrap();
        assert_eq!(copied.volumes[0].grid().value_range(), src.scene.volumes[0].grid().value_range());
        assert_eq!(copied.volumes[0].grid().value_range(), (1000.0, 1357.0));
    }

    #[test]
    fn rotation_refuses_what_is_not_one() {
        assert!(rotation(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).is_ok());
        assert!(rotation(&[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]).is_ok());
        assert!(rotation(&[2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).is_err());
        assert!(rotation(&[-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).is_err(), "a mirror is not a rotation");
        assert!(rotation(&[f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).is_err());
    }

    #[test]
    fn row_major_rotation_turns_x_into_y() {
        // rows: (0 -1 0), (1 0 0), (0 0 1): 90° about z
        let r = rotation(&[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
        let l = Light::Directional { direction: DVec3::X, color: DVec3::ONE };
        match rotate_light(&l, r, DVec3::ZERO) {
            Light::Directional { direction, .. } => assert!((direction - DVec3::Y).length() < 1e-12),
            other => panic!("{other:?}"),
        }
    }
}
