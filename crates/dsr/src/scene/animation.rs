//! Animations: the camera and surface values of every frame, the one source
//! of truth for `dsr animate` and Python's `dsr.orbit` / `dsr.render_frames`
//! (so their frames are the same bit for bit).
//!
//! A [`Motion`] is one of
//! * [`Motion::Orbit`]: `frames` frames of one full turn of the eye about
//!   the camera's up axis (`up` as given, normalised) through the look-at
//!   point, at the eye's distance; frame `k` is turned by `360° · k /
//!   frames` (counter-clockwise seen from the up axis' tip), so frame
//!   `frames` would be frame 0 again. The eye keeps its elevation above the
//!   plane through `look_at` normal to `up`, or takes `elevation_degrees`;
//! * [`Motion::IsoSweep`]: the first surface's isovalue from `from` to `to`
//!   in `frames` frames, both ends included;
//! * [`Motion::Keyframes`]: the scene's `[[keyframes]]` sampled at `fps`
//!   from the first keyframe's time to the last's (frame `k` at
//!   `t0 + k / fps`). Each value (`eye`, `look_at`, `up`, `fov`, and a
//!   surface's `iso` and `opacity`) is a track of the keyframes that give
//!   it: positions (`eye`, `look_at`) follow a Catmull–Rom spline through
//!   their keys (a cubic Hermite curve whose tangent at a key is the chord
//!   from the previous key to the next divided by their time apart; one-sided
//!   at the ends), the rest are interpolated linearly; a track is held at
//!   its first value before its first key and at its last after its last,
//!   and a value no keyframe gives keeps the scene's. Every track passes
//!   exactly through its keys.
//!
//! A [`Frame`] is the camera and each surface's isovalue and opacity;
//! [`Frame::apply`] puts them into a scene. The cameras are made with
//! [`Camera::new`] from the eye, look-at point, up vector and projection, as
//! `dsr render --eye .. --look-at .. --up .. [--fov ..]` makes them, so a
//! frame renders the same as that command.

use std::ops::Range;

use crate::math::DVec3;
use crate::scene::desc::KeyframeDesc;
use crate::scene::{check, Camera, Projection, Scene};
use crate::{Error, Result};

/// The most frames one animation may have.
pub const MAX_FRAMES: u64 = 1_000_000;

/// A validated `[[keyframes]]` table (see [`Keyframe::build_all`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// Seconds.
    pub time: f64,
    /// Camera eye position.
    pub eye: Option<DVec3>,
    /// Point looked at.
    pub look_at: Option<DVec3>,
    /// Up vector.
    pub up: Option<DVec3>,
    /// Vertical field of view, degrees.
    pub fov_degrees: Option<f64>,
    /// `(surface index, iso, opacity)`.
    pub surfaces: Vec<(usize, Option<f64>, Option<f64>)>,
}

impl Keyframe {
    /// Checks the keyframes of a scene file against the scene built from
    /// it; `at` places a message at a keyframe's table (its index and
    /// span).
    ///
    /// # Errors
    /// The message of `at` for: a single keyframe (an animation needs at
    /// least 2), a time that is not finite or not after the previous
    /// keyframe's, a position, direction, field of view, isovalue or opacity
    /// out of its range (as the scene file's rules, [`check`]), a `fov` with
    /// an orthographic camera, a surface index the scene does not have or
    /// given twice. Each message names the key, `keyframes[2].time`.
    pub fn build_all(
        descs: &[toml::Spanned<KeyframeDesc>],
        scene: &Scene,
        at: impl Fn(usize, &Range<usize>, String) -> Error,
    ) -> Result<Vec<Keyframe>> {
        if descs.len() == 1 {
            return Err(at(0, &descs[0].span(), "keyframes: one keyframe given; an animation needs at least 2".into()));
        }
        let mut out: Vec<Keyframe> = Vec::with_capacity(descs.len());
        for (i, d) in descs.iter().enumerate() {
            let k = Keyframe::build(i, d.get_ref(), scene).map_err(|m| at(i, &d.span(), m))?;
            if let Some(prev) = out.last() {
                if k.time <= prev.time {
                    let m = format!(
                        "keyframes[{i}].time = {} must be after keyframes[{}].time = {} (times increase)",
                        k.time,
                        i - 1,
                        prev.time
                    );
                    return Err(at(i, &d.span(), m));
                }
            }
            out.push(k);
        }
        Ok(out)
    }

    /// Keyframe `i`, checked (not against the others).
    fn build(i: usize, d: &KeyframeDesc, scene: &Scene) -> std::result::Result<Keyframe, String> {
        let key = |k: &str| format!("keyframes[{i}].{k}");
        if !d.time.is_finite() {
            return Err(format!("{} = {} must be finite", key("time"), d.time));
        }
        let eye = d.eye.map(|p| check::position(&key("eye"), p.into())).transpose()?;
        let look_at = d.look_at.map(|p| check::position(&key("look_at"), p.into())).transpose()?;
        let up = match d.up {
            Some(u) => {
                check::direction(&key("up"), u.into())?;
                Some(DVec3::from(u))
            }
            None => None,
        };
        if let Some(f) = d.fov {
            if !(f > 0.0 && f < 180.0) {
                return Err(format!("{} = {f} degrees must be in (0, 180)", key("fov")));
            }
            if matches!(scene.camera.projection(), Projection::Orthographic { .. }) {
                return Err(format!("{}: the camera is orthographic (it has no field of view)", key("fov")));
            }
        }
        let mut surfaces = Vec::with_capacity(d.surfaces.len());
        for (j, s) in d.surfaces.iter().enumerate() {
            let key = |k: &str| format!("keyframes[{i}].surfaces[{j}].{k}");
            if s.surface >= scene.surfaces.len() {
                return Err(format!(
                    "{} = {}: the scene has {} surface{} (indices from 0)",
                    key("surface"),
                    s.surface,
                    scene.surfaces.len(),
                    if scene.surfaces.len() == 1 { "" } else { "s" }
                ));
            }
            if surfaces.iter().any(|&(si, _, _)| si == s.surface) {
                return Err(format!("{} = {} is given twice in keyframes[{i}]", key("surface"), s.surface));
            }
            if let Some(v) = s.iso.filter(|v| !v.is_finite()) {
                return Err(format!("{} = {v} must be finite", key("iso")));
            }
            let opacity = s.opacity.map(|o| check::unit_interval(&key("opacity"), o)).transpose()?;
            surfaces.push((s.surface, s.iso, opacity));
        }
        Ok(Keyframe { time: d.time, eye, look_at, up, fov_degrees: d.fov, surfaces })
    }
}

/// What changes from frame to frame (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// One full turn of the eye about the up axis through the look-at point.
    Orbit {
        /// Frames in the turn (at least 1).
        frames: u32,
        /// The eye's elevation above the plane normal to up, degrees in
        /// (−90, 90); `None` keeps the camera's.
        elevation_degrees: Option<f64>,
    },
    /// The first surface's isovalue from `from` to `to`, both included.
    IsoSweep {
        /// The first frame's isovalue.
        from: f64,
        /// The last frame's isovalue.
        to: f64,
        /// Frames (at least 1; with 1, only `from`).
        frames: u32,
    },
    /// The scene's `[[keyframes]]` at `fps` frames per second.
    Keyframes {
        /// Frames per second, positive.
        fps: f64,
    },
}

/// One surface's values in a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceState {
    /// Isovalue.
    pub iso: f64,
    /// Opacity in [0, 1].
    pub opacity: f64,
}

/// The camera and surface values of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The camera.
    pub camera: Camera,
    /// Per surface of the scene, in order.
    pub surfaces: Vec<SurfaceState>,
}

impl Frame {
    /// The frame of `scene` as it is (its camera and surfaces).
    pub fn of(scene: &Scene) -> Frame {
        let surfaces = scene.surfaces.iter().map(|s| SurfaceState { iso: s.iso, opacity: s.opacity }).collect();
        Frame { camera: scene.camera, surfaces }
    }

    /// Puts this frame's camera and surface values into `scene` (a scene
    /// with as many surfaces; extra values are ignored).
    pub fn apply(&self, scene: &mut Scene) {
        scene.camera = self.camera;
        for (s, v) in scene.surfaces.iter_mut().zip(&self.surfaces) {
            s.iso = v.iso;
            s.opacity = v.opacity;
        }
    }
}

/// The frames of `motion` for `scene` (with the `keyframes` of its file,
/// for [`Motion::Keyframes`]).
///
/// # Errors
/// [`Error::InvalidInput`] for zero frames, more than [`MAX_FRAMES`], an
/// elevation outside (−90, 90), a non-finite isovalue or fps, an iso sweep
/// of a scene without surfaces, keyframes asked for where the scene has
/// none, and a frame whose camera [`Camera::new`] refuses (an up vector
/// along the view direction, say), naming the frame.
pub fn frames(scene: &Scene, keyframes: &[Keyframe], motion: &Motion) -> Result<Vec<Frame>> {
    let base = Frame::of(scene);
    match *motion {
        Motion::Orbit { frames, elevation_degrees } => Ok(orbit(&scene.camera, frames, elevation_degrees)?
            .into_iter()
            .map(|camera| Frame { camera, surfaces: base.surfaces.clone() })
            .collect()),
        Motion::IsoSweep { from, to, frames } => {
            count_ok(u64::from(frames))?;
            if !from.is_finite() || !to.is_finite() {
                return Err(Error::invalid(format!("iso sweep {from}:{to}: the isovalues must be finite")));
            }
            if scene.surfaces.is_empty() {
                return Err(Error::invalid("iso sweep: the scene has no surface"));
            }
            Ok((0..frames)
                .map(|k| {
                    let mut f = base.clone();
                    f.surfaces[0].iso = sweep(from, to, k, frames);
                    f
                })
                .collect())
        }
        Motion::Keyframes { fps } => keyframe_frames(scene, keyframes, fps),
    }
}

/// Value `k` of `n` evenly spaced from `a` to `b`, both ends exact.
fn sweep(a: f64, b: f64, k: u32, n: u32) -> f64 {
    if k == 0 || n < 2 {
        a
    } else if k == n - 1 {
        b
    } else {
        a + (b - a) * (k as f64 / (n - 1) as f64)
    }
}

fn count_ok(n: u64) -> Result<()> {
    if n == 0 {
        return Err(Error::invalid("an animation needs at least 1 frame"));
    }
    if n > MAX_FRAMES {
        return Err(Error::invalid(format!("{n} frames is more than the {MAX_FRAMES} an animation may have")));
    }
    Ok(())
}

/// The `frames` cameras of an orbit of `camera` (see [`Motion::Orbit`]).
///
/// # Errors
/// As [`frames`].
pub fn orbit(camera: &Camera, frames: u32, elevation_degrees: Option<f64>) -> Result<Vec<Camera>> {
    count_ok(u64::from(frames))?;
    if let Some(e) = elevation_degrees {
        if !(e > -90.0 && e < 90.0) {
            return Err(Error::invalid(format!("orbit elevation {e} degrees must be in (-90, 90)")));
        }
    }
    // the camera is valid: up is a non-zero finite vector not along the view
    let up = check::unit(camera.up_hint()).ok_or_else(|| Error::invalid("orbit: the camera's up vector is zero"))?;
    let (look_at, offset) = (camera.look_at(), camera.eye() - camera.look_at());
    let radius = offset.length();
    let level = offset - up * up.dot(offset);
    let h0 = check::unit(level)
        .filter(|_| level.length() > 1e-9 * radius)
        .ok_or_else(|| Error::invalid("orbit: the eye is on the up axis through look_at (no circle to turn on)"))?;
    let h1 = up.cross(h0);
    let elevation = match elevation_degrees {
        Some(e) => e.to_radians(),
        None => up.dot(offset).atan2(level.length()),
    };
    let (sin_e, cos_e) = elevation.sin_cos();
    (0..frames)
        .map(|k| {
            let a = std::f64::consts::TAU * (k as f64 / frames as f64);
            let (sin_a, cos_a) = a.sin_cos();
            let dir = (h0 * cos_a + h1 * sin_a) * cos_e + up * sin_e;
            Camera::new(look_at + dir * radius, look_at, camera.up_hint(), camera.projection())
                .map_err(|e| Error::invalid(format!("orbit frame {k}: {e}")))
        })
        .collect()
}

/// The frames of the keyframes at `fps` (see [`Motion::Keyframes`]).
fn keyframe_frames(scene: &Scene, keys: &[Keyframe], fps: f64) -> Result<Vec<Frame>> {
    if !(fps > 0.0 && fps.is_finite()) {
        return Err(Error::invalid(format!("fps = {fps} must be positive and finite")));
    }
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return Err(Error::invalid("the scene has no [[keyframes]] table to animate"));
    };
    if keys.len() < 2 {
        return Err(Error::invalid("keyframes: one keyframe given; an animation needs at least 2"));
    }
    let n = ((last.time - first.time) * fps * (1.0 + 1e-12)).floor() + 1.0;
    if n > MAX_FRAMES as f64 {
        return Err(Error::invalid(format!(
            "{n} frames ({} s at {fps} fps) is more than the {MAX_FRAMES} an animation may have",
            last.time - first.time
        )));
    }
    let tracks = Tracks::new(scene, keys);
    (0..n as u64)
        .map(|k| {
            let t = (first.time + k as f64 / fps).min(last.time);
            tracks.at(scene, t).map_err(|e| Error::invalid(format!("frame {k} (time {t} s): {e}")))
        })
        .collect()
}

/// The keyframes' values as one track per value.
struct Tracks {
    eye: Vec<(f64, DVec3)>,
    look_at: Vec<(f64, DVec3)>,
    up: Vec<(f64, DVec3)>,
    fov: Vec<(f64, f64)>,
    iso: Vec<Vec<(f64, f64)>>,
    opacity: Vec<Vec<(f64, f64)>>,
}

impl Tracks {
    fn new(scene: &Scene, keys: &[Keyframe]) -> Tracks {
        let track = |f: &dyn Fn(&Keyframe) -> Option<DVec3>| -> Vec<(f64, DVec3)> {
            keys.iter().filter_map(|k| f(k).map(|v| (k.time, v))).collect()
        };
        let surface = |si: usize, which: usize| -> Vec<(f64, f64)> {
            keys.iter()
                .filter_map(|k| {
                    let s = k.surfaces.iter().find(|s| s.0 == si)?;
                    let v = if which == 0 { s.1 } else { s.2 };
                    v.map(|v| (k.time, v))
                })
                .collect()
        };
        let n = scene.surfaces.len();
        Tracks {
            eye: track(&|k| k.eye),
            look_at: track(&|k| k.look_at),
            up: track(&|k| k.up),
            fov: keys.iter().filter_map(|k| k.fov_degrees.map(|f| (k.time, f))).collect(),
            iso: (0..n).map(|si| surface(si, 0)).collect(),
            opacity: (0..n).map(|si| surface(si, 1)).collect(),
        }
    }

    /// The frame at time `t`.
    fn at(&self, scene: &Scene, t: f64) -> Result<Frame> {
        let cam = &scene.camera;
        let eye = catmull_rom(&self.eye, t).unwrap_or(cam.eye());
        let look_at = catmull_rom(&self.look_at, t).unwrap_or(cam.look_at());
        let up = linear(&self.up, t, |a, b, s| a + (b - a) * s).unwrap_or(cam.up_hint());
        let projection = match linear(&self.fov, t, |a, b, s| a + (b - a) * s) {
            Some(fov) => Projection::Perspective { fov_y_radians: fov.to_radians() },
            None => cam.projection(),
        };
        let camera = Camera::new(eye, look_at, up, projection)?;
        let mut frame = Frame::of(scene);
        frame.camera = camera;
        for (si, s) in frame.surfaces.iter_mut().enumerate() {
            let lerp = |a: f64, b: f64, s: f64| a + (b - a) * s;
            s.iso = linear(&self.iso[si], t, lerp).unwrap_or(s.iso);
            s.opacity = linear(&self.opacity[si], t, lerp).unwrap_or(s.opacity).clamp(0.0, 1.0);
        }
        Ok(frame)
    }
}

/// The segment of `keys` (sorted by time) that holds `t`: `Err(value)`
/// where `t` is at or outside a key (exactly that key's value), else
/// `Ok((i, s))` for `t` between key `i` and `i + 1` at fraction `s` in (0, 1).
fn segment<T: Copy>(keys: &[(f64, T)], t: f64) -> Option<std::result::Result<(usize, f64), T>> {
    let (first, last) = (keys.first()?, keys.last()?);
    if t <= first.0 {
        return Some(Err(first.1));
    }
    if t >= last.0 {
        return Some(Err(last.1));
    }
    // keys[i].0 <= t < keys[i + 1].0
    let i = keys.partition_point(|k| k.0 <= t) - 1;
    if keys[i].0 == t {
        return Some(Err(keys[i].1));
    }
    Some(Ok((i, (t - keys[i].0) / (keys[i + 1].0 - keys[i].0))))
}

/// Linear interpolation of a track (`None` for an empty one).
fn linear<T: Copy>(keys: &[(f64, T)], t: f64, lerp: impl Fn(T, T, f64) -> T) -> Option<T> {
    Some(match segment(keys, t)? {
        Err(v) => v,
        Ok((i, s)) => lerp(keys[i].1, keys[i + 1].1, s),
    })
}

/// The Catmull–Rom spline of a track of positions (see the module docs;
/// `None` for an empty track).
fn catmull_rom(keys: &[(f64, DVec3)], t: f64) -> Option<DVec3> {
    let (i, s) = match segment(keys, t)? {
        Err(v) => return Some(v),
        Ok(seg) => seg,
    };
    let (t0, p0) = keys[i];
    let (t1, p1) = keys[i + 1];
    // tangents (per second): the chord across each key
    let tangent = |j: usize| -> DVec3 {
        let a = keys[j.saturating_sub(1)];
        let b = keys[(j + 1).min(keys.len() - 1)];
        (b.1 - a.1) / (b.0 - a.0)
    };
    let dt = t1 - t0;
    let (m0, m1) = (tangent(i) * dt, tangent(i + 1) * dt);
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    Some(p0 * h00 + m0 * h10 + p1 * h01 + m1 * h11)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::desc::SceneDesc;
    use std::path::Path;

    fn scene_text(extra: &str) -> String {
        format!(
            "[image]\nwidth = 8\nheight = 8\n[camera]\neye = [40, -30, 20]\nlook_at = [8, 8, 8]\nup = [0, 0, 1]\nfov = 30\n\
             [volumes.v]\nimplicit = {{ type = \"sphere\", center = [8, 8, 8], radius = 5 }}\nresolution = 17\nbounds = [[0, 0, 0], [16, 16, 16]]\n\
             [[surfaces]]\nvolume = \"v\"\niso = 0\n{extra}"
        )
    }

    fn load(extra: &str) -> Result<(Scene, Vec<Keyframe>)> {
        let text = scene_text(extra);
        let desc = SceneDesc::parse(&text, Path::new("k.toml"))?;
        crate::scene::build::build_scene_with_keyframes(desc, &text, Path::new("k.toml"), Path::new("."))
    }

    #[test]
    fn orbit_starts_at_the_eye_and_has_period_n() {
        let (scene, _) = load("").unwrap();
        let cams = orbit(&scene.camera, 12, None).unwrap();
        assert_eq!(cams.len(), 12);
        assert!((cams[0].eye() - scene.camera.eye()).length() < 1e-9);
        let look = scene.camera.look_at();
        for c in &cams {
            assert_eq!(c.look_at(), look);
            assert!(((c.eye() - look).length() - (scene.camera.eye() - look).length()).abs() < 1e-9);
            // same height above look_at along up (z)
            assert!((c.eye().z - scene.camera.eye().z).abs() < 1e-9);
        }
        // a quarter turn counter-clockwise about +z
        let (d0, d3) = (cams[0].eye() - look, cams[3].eye() - look);
        assert!((DVec3::new(-d0.y, d0.x, d0.z) - d3).length() < 1e-9);
        // period N: 24 frames of the same turn give every other frame of 12
        let cams24 = orbit(&scene.camera, 24, None).unwrap();
        for k in 0..12 {
            assert!((cams24[2 * k].eye() - cams[k].eye()).length() < 1e-9);
        }
        // an elevation given: the height follows it; the scene's own one keeps frame 0
        let r = (scene.camera.eye() - look).length();
        let level = orbit(&scene.camera, 4, Some(0.0)).unwrap();
        assert!((level[1].eye().z - look.z).abs() < 1e-9);
        let e0 = ((scene.camera.eye() - look).z / r).asin().to_degrees();
        let same = orbit(&scene.camera, 4, Some(e0)).unwrap();
        assert!((same[0].eye() - scene.camera.eye()).length() < 1e-9);
        assert!(orbit(&scene.camera, 4, Some(90.0)).is_err());
        assert!(orbit(&scene.camera, 0, None).is_err());
    }

    #[test]
    fn iso_sweep_hits_both_ends() {
        let (scene, _) = load("").unwrap();
        let f = frames(&scene, &[], &Motion::IsoSweep { from: -1.0, to: 2.0, frames: 4 }).unwrap();
        let isos: Vec<f64> = f.iter().map(|f| f.surfaces[0].iso).collect();
        assert_eq!(isos, [-1.0, 0.0, 1.0, 2.0]);
        assert!(f.iter().all(|f| f.camera == scene.camera));
    }

    #[test]
    fn keyframes_hit_their_keys_exactly_and_interpolate_between() {
        let keys = "[[keyframes]]\ntime = 0\neye = [40, -30, 20]\nfov = 30\nsurfaces = [{ surface = 0, iso = 0.0 }]\n\
                    [[keyframes]]\ntime = 1\neye = [30, 40, 20]\n\
                    [[keyframes]]\ntime = 2.5\neye = [-30, 10, 30]\nfov = 45\nsurfaces = [{ surface = 0, iso = 3.0, opacity = 0.5 }]\n";
        let (scene, kf) = load(keys).unwrap();
        assert_eq!(kf.len(), 3);
        let f = frames(&scene, &kf, &Motion::Keyframes { fps: 2.0 }).unwrap();
        assert_eq!(f.len(), 6); // t = 0, 0.5, 1, 1.5, 2, 2.5
        assert_eq!(f[0].camera.eye(), DVec3::new(40.0, -30.0, 20.0));
        assert_eq!(f[2].camera.eye(), DVec3::new(30.0, 40.0, 20.0));
        assert_eq!(f[5].camera.eye(), DVec3::new(-30.0, 10.0, 30.0));
        let fov = |f: &Frame| match f.camera.projection() {
            Projection::Perspective { fov_y_radians } => fov_y_radians.to_degrees(),
            _ => unreachable!(),
        };
        assert!((fov(&f[0]) - 30.0).abs() < 1e-9 && (fov(&f[5]) - 45.0).abs() < 1e-9);
        // linear over the keys that give it: fov at t = 1 is 30 + 15 / 2.5
        assert!((fov(&f[2]) - 36.0).abs() < 1e-9);
        assert_eq!((f[0].surfaces[0].iso, f[5].surfaces[0].iso), (0.0, 3.0));
        assert!((f[2].surfaces[0].iso - 1.2).abs() < 1e-12);
        // opacity given once: held at that value throughout
        assert!(f.iter().all(|f| f.surfaces[0].opacity == 0.5));
        // look_at and up not keyed: the scene's
        assert!(f.iter().all(|f| f.camera.look_at() == scene.camera.look_at()));
        // Catmull-Rom: between keys, not on the chord
        let mid = f[1].camera.eye();
        let chord = (DVec3::new(40.0, -30.0, 20.0) + DVec3::new(30.0, 40.0, 20.0)) / 2.0;
        assert!((mid - chord).length() > 1e-3, "{mid:?}");
    }

    #[test]
    fn bad_keyframes_are_refused_by_key() {
        let e = |extra: &str| load(extra).unwrap_err().to_string();
        let one = e("[[keyframes]]\ntime = 0\n");
        assert!(one.contains("an animation needs at least 2"), "{one}");
        let unsorted = e("[[keyframes]]\ntime = 1\n[[keyframes]]\ntime = 0.5\n");
        assert!(unsorted.contains("keyframes[1].time = 0.5 must be after keyframes[0].time = 1"), "{unsorted}");
        assert!(unsorted.starts_with("k.toml: line "), "{unsorted}");
        let surface = e("[[keyframes]]\ntime = 0\n[[keyframes]]\ntime = 1\nsurfaces = [{ surface = 3, iso = 1 }]\n");
        assert!(surface.contains("keyframes[1].surfaces[0].surface = 3: the scene has 1 surface"), "{surface}");
        let unknown = e("[[keyframes]]\ntime = 0\nzoom = 2\n[[keyframes]]\ntime = 1\n");
        assert!(unknown.contains("unknown field `zoom`"), "{unknown}");
        let fov = e("[[keyframes]]\ntime = 0\nfov = 200\n[[keyframes]]\ntime = 1\n");
        assert!(fov.contains("keyframes[0].fov = 200 degrees must be in (0, 180)"), "{fov}");
        let opacity =
            e("[[keyframes]]\ntime = 0\nsurfaces = [{ surface = 0, opacity = 2 }]\n[[keyframes]]\ntime = 1\n");
        assert!(opacity.contains("keyframes[0].surfaces[0].opacity 2 must be in [0, 1]"), "{opacity}");
        let eye = e("[[keyframes]]\ntime = 0\neye = [1e31, 0, 0]\n[[keyframes]]\ntime = 1\n");
        assert!(eye.contains("keyframes[0].eye"), "{eye}");
        // no keyframes: asking for them is an error, not an empty animation
        let (scene, kf) = load("").unwrap();
        assert!(frames(&scene, &kf, &Motion::Keyframes { fps: 24.0 }).is_err());
    }
}
