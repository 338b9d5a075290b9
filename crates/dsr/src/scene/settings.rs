//! Render settings: the `[render]` table of a scene file, deserialised
//! directly (every key optional, unknown keys refused), and the shadow
//! settings. Their names come from serde alone ([`crate::setting`]).

use serde::Deserialize;

use crate::intersect::Method;
use crate::setting::parse_setting;
use crate::shade::NormalMethod;
use crate::{Error, Result};

/// How shadow rays are resolved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadowMode {
    /// The paper's fast test (Jones 1997, section 4): an interior cell on the
    /// way means occluded at once; no interior and no transverse cell means
    /// lit; otherwise the exact surface test.
    #[default]
    Fast,
    /// A full first-hit search along every shadow ray (for comparison).
    Naive,
    /// No shadows.
    Off,
}

impl std::str::FromStr for ShadowMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_setting(s, "shadow mode")
    }
}

/// Whether the fast shadow test shortens shadow rays with a light-space
/// depth bound ([`crate::render::light_depth`]). The images are the same
/// either way; only the time differs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadowBound {
    /// Build the bound when the image is large enough, against the number of
    /// transverse cells, for it to pay (see [`crate::render::light_depth::worth_building`]).
    #[default]
    Auto,
    /// Always build it (where the light allows one).
    On,
    /// Never: shadow rays walk in full.
    Off,
}

impl std::str::FromStr for ShadowBound {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_setting(s, "shadow bound")
    }
}

/// How a pixel's colour is sampled (`[image] antialias`, `--antialias`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Antialias {
    /// `samples × samples` stratified rays in every pixel (one for `samples = 1`).
    #[default]
    Grid,
    /// One ray per pixel, then the `samples × samples` stratified rays only
    /// in pixels that differ from a neighbour (colour or what was hit), and
    /// checker floors box-filtered by the pixel's footprint
    /// ([`crate::render::antialias`]).
    Adaptive,
}

impl std::str::FromStr for Antialias {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_setting(s, "antialias mode")
    }
}

/// The largest `max_depth`: more mirror bounces than this are refused. Each
/// bounce is a ray per pixel, so the limit bounds the work of two facing
/// perfect mirrors; a chain of 100 mirrors is far beyond what changes an
/// 8-bit pixel unless every mirror is perfect.
pub const MAX_DEPTH_LIMIT: u32 = 100;

/// Checks `max_depth` against [`MAX_DEPTH_LIMIT`].
///
/// # Errors
/// [`Error::InvalidInput`]: `max_depth = N is above the limit of 100 mirror bounces`.
pub fn check_max_depth(max_depth: u32) -> Result<()> {
    if max_depth > MAX_DEPTH_LIMIT {
        return Err(Error::invalid(format!(
            "max_depth = {max_depth} is above the limit of {MAX_DEPTH_LIMIT} mirror bounces"
        )));
    }
    Ok(())
}

/// `max_depth` read and checked as it is parsed, so that the error carries
/// the value's line and column.
fn max_depth_in_range<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    let v = u32::deserialize(d)?;
    check_max_depth(v).map_err(serde::de::Error::custom)?;
    Ok(v)
}

/// The most shadow rays per area light per shaded point
/// (`light_samples`), and AO rays per shaded point (`ambient_occlusion.samples`).
pub const MAX_LIGHT_SAMPLES: u32 = 1024;

/// Checks `light_samples` (1..=[`MAX_LIGHT_SAMPLES`]).
///
/// # Errors
/// [`Error::InvalidInput`]: `light_samples = N must be in 1..=1024`.
pub fn check_light_samples(n: u32) -> Result<()> {
    if !(1..=MAX_LIGHT_SAMPLES).contains(&n) {
        return Err(Error::invalid(format!("light_samples = {n} must be in 1..={MAX_LIGHT_SAMPLES}")));
    }
    Ok(())
}

fn light_samples_in_range<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    let v = u32::deserialize(d)?;
    check_light_samples(v).map_err(serde::de::Error::custom)?;
    Ok(v)
}

/// Ambient occlusion (`[render] ambient_occlusion = { samples, distance }`):
/// each shaded point casts `samples` cosine-weighted rays about its normal,
/// up to `distance` world units, and its ambient term is scaled by the
/// fraction of light they bring back (an opaque hit stops a ray; a
/// translucent surface keeps `1 − α` of it, as for shadow rays).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct AmbientOcclusion {
    /// Rays per shaded point, 1..=[`MAX_LIGHT_SAMPLES`] (default 16).
    #[serde(default = "default_ao_samples", deserialize_with = "ao_samples_in_range")]
    pub samples: u32,
    /// How far an occluder counts, world units: finite, positive, at most 1e30.
    #[serde(deserialize_with = "ao_distance_in_range")]
    pub distance: f64,
}

fn default_ao_samples() -> u32 {
    16
}

impl AmbientOcclusion {
    /// Checks both keys.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `ambient_occlusion.samples` or
    /// `ambient_occlusion.distance`.
    pub fn check(&self) -> Result<()> {
        if !(1..=MAX_LIGHT_SAMPLES).contains(&self.samples) {
            return Err(Error::invalid(format!(
                "ambient_occlusion.samples = {} must be in 1..={MAX_LIGHT_SAMPLES}",
                self.samples
            )));
        }
        crate::scene::check::length("ambient_occlusion.distance", self.distance).map_err(Error::InvalidInput)?;
        Ok(())
    }
}

fn ao_samples_in_range<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    let samples = u32::deserialize(d)?;
    AmbientOcclusion { samples, distance: 1.0 }.check().map_err(serde::de::Error::custom)?;
    Ok(samples)
}

fn ao_distance_in_range<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    let distance = f64::deserialize(d)?;
    AmbientOcclusion { samples: 1, distance }.check().map_err(serde::de::Error::custom)?;
    Ok(distance)
}

/// Render settings; as `[render]` in a scene file, every key is optional.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSettings {
    /// Surface test in transverse cells.
    pub intersection: Method,
    /// Normal estimate.
    pub normals: NormalMethod,
    /// Shadow algorithm.
    pub shadows: ShadowMode,
    /// Maximum number of mirror bounces (0 turns reflections off), at most
    /// [`MAX_DEPTH_LIMIT`].
    #[serde(deserialize_with = "max_depth_in_range")]
    pub max_depth: u32,
    /// Cross blocks of cells that are wholly outside or inside in one step
    /// (min/max blocks); off walks every cell, as the paper does.
    pub skip_empty: bool,
    /// Shorten fast shadow rays with a light-space depth bound.
    pub shadow_bound: ShadowBound,
    /// Start and end camera rays' surface searches where a per-pixel bound
    /// of the surfaces' cells says ([`crate::render::camera_bound`]; the
    /// same auto, on and off as `shadow_bound`; the image is the same).
    pub camera_bound: ShadowBound,
    /// Start shadow rays from volume surfaces at the shadow-terminator
    /// offset ([`crate::shade::terminator`]); off: at the spawn point, as
    /// before.
    pub terminator_offset: bool,
    /// Shadow rays per area light (a point light with `radius`, a
    /// directional one with `angle`) per shaded point, stratified over the
    /// light; 1..=[`MAX_LIGHT_SAMPLES`], default 16. Point and directional
    /// lights cast one whatever this is.
    #[serde(deserialize_with = "light_samples_in_range")]
    pub light_samples: u32,
    /// Ambient occlusion (default off).
    pub ambient_occlusion: Option<AmbientOcclusion>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            intersection: Method::default(),
            normals: NormalMethod::default(),
            shadows: ShadowMode::default(),
            max_depth: 10,
            skip_empty: true,
            shadow_bound: ShadowBound::default(),
            camera_bound: ShadowBound::default(),
            terminator_offset: true,
            light_samples: 16,
            ambient_occlusion: None,
        }
    }
}

impl RenderSettings {
    /// Checks the keys whose range the type does not hold (for settings
    /// built in code; a scene file's are checked as they are parsed).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the key.
    pub fn check(&self) -> Result<()> {
        check_max_depth(self.max_depth)?;
        check_light_samples(self.light_samples)?;
        if let Some(ao) = &self.ambient_occlusion {
            ao.check()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shadow_settings_parse_from_their_serde_names_with_the_old_wording() {
        assert_eq!("naive".parse::<ShadowMode>().unwrap(), ShadowMode::Naive);
        assert_eq!("on".parse::<ShadowBound>().unwrap(), ShadowBound::On);
        let e = "soft".parse::<ShadowMode>().unwrap_err().to_string();
        assert_eq!(e, "unknown shadow mode \"soft\"; expected one of: fast, naive, off");
        let e = "maybe".parse::<ShadowBound>().unwrap_err().to_string();
        assert_eq!(e, "unknown shadow bound \"maybe\"; expected one of: auto, on, off");
    }

    #[test]
    fn antialias_modes_parse_from_their_serde_names() {
        assert_eq!("adaptive".parse::<Antialias>().unwrap(), Antialias::Adaptive);
        assert_eq!("grid".parse::<Antialias>().unwrap(), Antialias::Grid);
        let e = "smart".parse::<Antialias>().unwrap_err().to_string();
        assert_eq!(e, "unknown antialias mode \"smart\"; expected one of: grid, adaptive");
    }

    #[test]
    fn an_empty_render_table_is_the_defaults_and_every_key_is_read() {
        let s: RenderSettings = toml::from_str("").unwrap();
        assert_eq!(s, RenderSettings::default());
        let s: RenderSettings = toml::from_str(
            "intersection = \"linear\"\nnormals = \"trilinear\"\nshadows = \"off\"\nmax_depth = 2\n\
             skip_empty = false\nshadow_bound = \"on\"\ncamera_bound = \"off\"\nterminator_offset = false\n",
        )
        .unwrap();
        let want = RenderSettings {
            intersection: Method::Linear,
            normals: NormalMethod::Trilinear,
            shadows: ShadowMode::Off,
            max_depth: 2,
            skip_empty: false,
            shadow_bound: ShadowBound::On,
            camera_bound: ShadowBound::Off,
            terminator_offset: false,
            light_samples: 16,
            ambient_occlusion: None,
        };
        assert_eq!(s, want);
        assert!(toml::from_str::<RenderSettings>("shadow = \"fast\"\n").is_err());
    }

    #[test]
    fn soft_shadow_and_ao_keys_are_read_and_checked_naming_the_key() {
        let s: RenderSettings =
            toml::from_str("light_samples = 4\nambient_occlusion = { samples = 8, distance = 2.5 }\n").unwrap();
        assert_eq!(s.light_samples, 4);
        assert_eq!(s.ambient_occlusion, Some(AmbientOcclusion { samples: 8, distance: 2.5 }));
        let s: RenderSettings = toml::from_str("ambient_occlusion = { distance = 1 }\n").unwrap();
        assert_eq!(s.ambient_occlusion.unwrap().samples, 16);
        let e = |t: &str| toml::from_str::<RenderSettings>(t).unwrap_err().message().to_string();
        assert_eq!(e("light_samples = 0\n"), "light_samples = 0 must be in 1..=1024");
        assert_eq!(e("light_samples = 5000\n"), "light_samples = 5000 must be in 1..=1024");
        assert!(e("light_samples = -1\n").contains("invalid value"), "{}", e("light_samples = -1\n"));
        assert_eq!(
            e("ambient_occlusion = { samples = 0, distance = 1 }\n"),
            "ambient_occlusion.samples = 0 must be in 1..=1024"
        );
        for d in ["0", "-1", "nan", "inf", "1e31"] {
            let m = e(&format!("ambient_occlusion = {{ distance = {d} }}\n"));
            assert!(m.starts_with("ambient_occlusion.distance "), "{d}: {m}");
            assert!(m.ends_with("must be positive and at most 1e30"), "{d}: {m}");
        }
        assert!(e("ambient_occlusion = { samples = 4 }\n").contains("missing field `distance`"));
        assert!(e("ambient_occlusion = { distance = 1, radius = 2 }\n").contains("unknown field `radius`"));
        let bad = RenderSettings { light_samples: 0, ..RenderSettings::default() };
        assert_eq!(bad.check().unwrap_err().to_string(), "light_samples = 0 must be in 1..=1024");
    }

    #[test]
    fn max_depth_is_capped_with_the_value_located() {
        let s: RenderSettings = toml::from_str("max_depth = 100\n").unwrap();
        assert_eq!(s.max_depth, MAX_DEPTH_LIMIT);
        let e = toml::from_str::<RenderSettings>("shadows = \"off\"\nmax_depth = 101\n").unwrap_err();
        assert_eq!(e.message(), "max_depth = 101 is above the limit of 100 mirror bounces");
        assert_eq!(e.span(), Some(28..31));
        assert!(toml::from_str::<RenderSettings>("max_depth = -1\n").is_err());
    }
}
