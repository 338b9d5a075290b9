//! Materials and the Phong model (Jones 1997, section 3: "a shading
//! technique, such as Phong shading"): an ambient term, and the diffuse and
//! specular terms of each light. Colours are linear RGB.

use crate::math::DVec3;

/// Surface appearance: Phong coefficients and mirror reflectivity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Base (diffuse) colour, linear RGB in [0, 1].
    pub color: DVec3,
    /// Ambient coefficient: the fraction of `color` seen with no light.
    pub ambient: f64,
    /// Diffuse coefficient.
    pub diffuse: f64,
    /// Specular coefficient (white highlights scaled by the light colour).
    pub specular: f64,
    /// Phong exponent.
    pub shininess: f64,
    /// Mirror reflectivity in [0, 1]: colour = (1 - r) local + r reflected.
    pub reflectivity: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            color: DVec3::new(0.9, 0.72, 0.35),
            ambient: 0.1,
            diffuse: 0.7,
            specular: 0.3,
            shininess: 32.0,
            reflectivity: 0.0,
        }
    }
}

/// The ambient term of `color` under material `m`.
#[inline]
pub fn ambient(m: &Material, color: DVec3) -> DVec3 {
    color * m.ambient
}

/// Diffuse plus specular contribution of one light.
///
/// `n` is the unit normal facing the viewer, `to_light` and `to_eye` are unit
/// vectors from the surface point, `light` the light's colour times intensity.
#[inline]
pub fn phong_light(m: &Material, color: DVec3, n: DVec3, to_light: DVec3, to_eye: DVec3, light: DVec3) -> DVec3 {
    let n_dot_l = n.dot(to_light);
    if n_dot_l <= 0.0 {
        return DVec3::ZERO;
    }
    let r = 2.0 * n_dot_l * n - to_light;
    let spec = if m.specular > 0.0 { m.specular * r.dot(to_eye).max(0.0).powf(m.shininess) } else { 0.0 };
    (color * (m.diffuse * n_dot_l) + DVec3::splat(spec)) * light
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diffuse_follows_cosine_and_back_faces_get_nothing() {
        let m = Material { specular: 0.0, ..Material::default() };
        let n = DVec3::Z;
        let l = DVec3::new(0.0, 0.6, 0.8);
        let c = phong_light(&m, DVec3::ONE, n, l, n, DVec3::ONE);
        assert!((c - DVec3::splat(0.7 * 0.8)).length() < 1e-12);
        assert_eq!(phong_light(&m, DVec3::ONE, n, -l, n, DVec3::ONE), DVec3::ZERO);
    }

    #[test]
    fn specular_peaks_at_mirror_direction() {
        let m = Material { diffuse: 0.0, specular: 1.0, shininess: 10.0, ..Material::default() };
        let n = DVec3::Z;
        let l = DVec3::new(0.6, 0.0, 0.8);
        let mirror = DVec3::new(-0.6, 0.0, 0.8);
        let peak = phong_light(&m, DVec3::ONE, n, l, mirror, DVec3::ONE);
        assert!((peak.x - 1.0).abs() < 1e-12);
        let off = phong_light(&m, DVec3::ONE, n, l, n, DVec3::ONE);
        assert!(off.x < peak.x);
    }
}
