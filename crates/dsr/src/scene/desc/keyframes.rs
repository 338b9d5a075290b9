//! `[[keyframes]]`: the camera and surface values of an animation at given
//! times, as parsed (see [`crate::scene::animation`] for the validated form
//! and the interpolation).

use serde::Deserialize;

/// `[[keyframes]]`: every key but `time` is optional; a value a keyframe
/// leaves out is interpolated from the keyframes that give it.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyframeDesc {
    /// Seconds; strictly increasing from one keyframe to the next.
    pub time: f64,
    /// Camera eye position.
    pub eye: Option<[f64; 3]>,
    /// Point the camera looks at.
    pub look_at: Option<[f64; 3]>,
    /// Camera up vector.
    pub up: Option<[f64; 3]>,
    /// Vertical field of view, degrees (perspective cameras).
    pub fov: Option<f64>,
    /// Surface values: `surfaces = [{ surface = 0, iso = 0.3, opacity = 0.5 }]`.
    #[serde(default)]
    pub surfaces: Vec<SurfaceKeyDesc>,
}

/// One surface's values in a keyframe.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceKeyDesc {
    /// Index into `[[surfaces]]`, from 0.
    pub surface: usize,
    /// Isovalue.
    pub iso: Option<f64>,
    /// Opacity in [0, 1].
    pub opacity: Option<f64>,
}
