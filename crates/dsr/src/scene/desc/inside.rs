//! The scene file's tables for looking inside: `[[clips]]` and `[[slices]]`
//! (see [`crate::scene::clip`] and [`crate::scene::slice`]; the keys are
//! listed in the [module docs](super)).

use serde::Deserialize;

use super::TextureDesc;

/// `[[clips]]`: a plane (`point` and `normal`) or a `box`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClipDesc {
    /// A point on the clip plane.
    pub point: Option<[f64; 3]>,
    /// The plane's normal: the side it points to is removed.
    pub normal: Option<[f64; 3]>,
    /// Instead of a plane: keep the inside of this box.
    #[serde(rename = "box")]
    pub keep_box: Option<BoxDesc>,
    /// Names of the volumes cut (default: all).
    pub volumes: Option<Vec<String>>,
    /// Draw the cut face inside surfaces (default true).
    #[serde(default = "yes")]
    pub cap: bool,
    /// Colour the cut face by a field.
    pub cap_texture: Option<TextureDesc>,
}

/// `box = { min = [...], max = [...] }` of a clip.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDesc {
    /// The low corner (world space).
    pub min: [f64; 3],
    /// The high corner.
    pub max: [f64; 3],
}

/// A grid axis named in a slice.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum AxisName {
    /// The first index axis.
    X,
    /// The second.
    Y,
    /// The third.
    Z,
}

impl AxisName {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// `[[slices]]`: `axis` and `index`, or `point` and `normal`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SliceDesc {
    /// The volume sliced.
    pub volume: String,
    /// The grid axis the slice is perpendicular to.
    pub axis: Option<AxisName>,
    /// The sample index along `axis` (fractional allowed).
    pub index: Option<f64>,
    /// Or a point on the slice plane (world space).
    pub point: Option<[f64; 3]>,
    /// And its normal.
    pub normal: Option<[f64; 3]>,
    /// Colour map name (default "gray").
    #[serde(default = "gray")]
    pub colormap: String,
    /// Values mapped to the ends of the map (default: the volume's range).
    pub range: Option<[f64; 2]>,
    /// In [0, 1] (default 1).
    #[serde(default = "one")]
    pub opacity: f64,
    /// Shaded by the lights (default false: the data's colour as is).
    #[serde(default)]
    pub lit: bool,
    /// Casts shadows (default false).
    #[serde(default)]
    pub shadows: bool,
}

fn yes() -> bool {
    true
}

fn gray() -> String {
    "gray".into()
}

fn one() -> f64 {
    1.0
}
