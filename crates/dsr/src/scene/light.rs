//! Light sources: point lights (no distance falloff, as in the paper's
//! renderer) and directional lights.

use crate::math::DVec3;

/// A light source. `color` is linear RGB already multiplied by the intensity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Light emitted from a point in every direction.
    Point {
        /// World position.
        position: DVec3,
        /// Linear RGB radiance.
        color: DVec3,
    },
    /// Light arriving along a fixed direction (from infinitely far away).
    Directional {
        /// Unit direction the light travels in.
        direction: DVec3,
        /// Linear RGB radiance.
        color: DVec3,
    },
}

impl Light {
    /// The light's colour.
    pub fn color(&self) -> DVec3 {
        match self {
            Light::Point { color, .. } | Light::Directional { color, .. } => *color,
        }
    }

    /// From point `p`: the unnormalised direction towards the light and the
    /// ray-parameter bound of a shadow ray along it (1 for a point light, so
    /// the ray ends at the light; infinity for a directional one).
    #[inline]
    pub fn shadow_direction(&self, p: DVec3) -> (DVec3, f64) {
        match self {
            Light::Point { position, .. } => (*position - p, 1.0),
            Light::Directional { direction, .. } => (-*direction, f64::INFINITY),
        }
    }
}
