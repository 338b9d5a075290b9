//! Light sources: point lights (no distance falloff, as in the paper's
//! renderer) and directional lights, and their area versions for soft
//! shadows: a sphere light (a point light with `radius`) and a sun (a
//! directional light with `angle`, the angular diameter of its disc).
//!
//! # Area lights
//! An area light shades from its centre ([`Light::sample`]: the Phong
//! direction and radiance are those of the point or directional light it
//! grows from) and is *seen* through [`Light::sample_area`]: a shadow ray
//! towards a point of the light, drawn uniformly over the solid angle the
//! light subtends (a cone from the shaded point). The tracer averages the
//! transmittance of `light_samples` such rays and scales the radiance by
//! it, so a fully lit or fully shadowed point shades exactly as under the
//! point light, and only the penumbra differs. Uniform in the cone is the
//! right weight for a light of uniform radiance (every direction in it
//! brings the same light); sampling the disc facing the point uniformly by
//! area would over-weight its rim by `1/cos³`.
//!
//! `radius = 0` and `angle = 0` build the plain [`Light::Point`] and
//! [`Light::Directional`], so those images are today's, bit for bit.
//!
//! Shading and shadows see a light only through [`Light::sample`]: from a
//! surface point, the unit direction towards the light, how far away it is
//! and the radiance it sends; the light-space depth bound asks
//! [`Light::focus`] where its shadow rays converge. A new kind of light is
//! one variant here, its arms of `sample` and `focus`, a validating
//! constructor, and one arm in the scene file's `[[lights]]` schema
//! ([`crate::scene::desc::LightKind`]).
//!
//! Lights are built with [`Light::point`] and [`Light::directional`], which
//! refuse what would shade as NaN or overflow: non-finite or zero vectors,
//! positions beyond [`WORLD_LIMIT`](check::WORLD_LIMIT), and colours or intensities that are
//! negative, not finite or above [`MAX_COEFFICIENT`]. A direction too long
//! or too short to normalise directly is scaled first ([`check::unit`]).

use crate::math::DVec3;
use crate::scene::check::{self, MAX_COEFFICIENT};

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
    /// A sphere of uniform radiance: a point light with a radius, casting
    /// soft shadows.
    Sphere {
        /// World position of the centre.
        position: DVec3,
        /// Radius, world units (positive).
        radius: f64,
        /// Linear RGB radiance (as a point light's, from the centre).
        color: DVec3,
    },
    /// A directional light with a disc of angular size (the sun: about
    /// 0.53°), casting soft shadows.
    Sun {
        /// Unit direction the light travels in (through the disc's centre).
        direction: DVec3,
        /// Cosine of the disc's angular radius (half of `angle`), in (0, 1).
        cos_half_angle: f64,
        /// Linear RGB radiance.
        color: DVec3,
    },
}

/// What a surface point sees of a light ([`Light::sample`]).
///
/// # The shadow ray
/// `direction` and `distance` describe the light geometrically. The
/// renderer's shadow ray is parameterised differently, and its walk (cell
/// crossings, `t` comparisons) depends on that parameterisation bit for bit:
/// it is `Ray::new(p, to_light)` over `t` in `(0, t_max)`, with `to_light`
/// unnormalised (the light sits at `t = 1` for a point light). Use
/// `to_light` and `t_max` to build it and `direction` to shade; then
/// `direction == to_light.normalize()` exactly, as the tracer computes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit vector from the point towards the light (`to_light.normalize()`).
    pub direction: DVec3,
    /// Distance to the light along `direction`, world units; infinity for a
    /// directional light.
    pub distance: f64,
    /// Linear RGB radiance arriving at the point.
    pub radiance: DVec3,
    /// The shadow ray's direction: `position - p` for a point light,
    /// `-direction` for a directional one.
    pub to_light: DVec3,
    /// The shadow ray's parameter bound along `to_light`: 1 for a point
    /// light (the ray ends at the light), infinity for a directional one.
    pub t_max: f64,
}

/// Where the shadow rays towards a light converge ([`Light::focus`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightFocus {
    /// Every shadow ray ends at this world point (a point light).
    Point(DVec3),
    /// Every shadow ray runs against this unit direction of travel (a
    /// directional light).
    Direction(DVec3),
}

/// Why a light was refused ([`Light::point`], [`Light::directional`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LightError {
    /// A negative, non-finite or too large (above [`MAX_COEFFICIENT`])
    /// colour component or intensity.
    #[error("light color and intensity must be finite, non-negative and at most 1e6")]
    Radiance,
    /// A point light at a non-finite position or one beyond [`WORLD_LIMIT`](check::WORLD_LIMIT).
    #[error("light position must be finite and within ±1e30")]
    Position,
    /// A directional light whose direction is zero or not finite.
    #[error("light direction must be a finite, non-zero vector")]
    Direction,
    /// A sphere light's radius negative, not finite or above the world limit.
    #[error("light radius must be finite, non-negative and at most 1e30")]
    Radius,
    /// A sun's angle negative, not finite or not below 180 degrees.
    #[error("light angle must be in [0, 180) degrees")]
    Angle,
}

impl LightError {
    /// The message for the light called `light` (say `lights[2]`), in the
    /// scene file's wording.
    pub fn at(self, light: &str) -> String {
        match self {
            LightError::Radiance => {
                format!("{light}: color and intensity must be finite, non-negative and at most 1e6")
            }
            LightError::Position => format!("{light}.position must be finite and within ±1e30"),
            LightError::Direction => format!("{light}.direction must be a finite, non-zero vector"),
            LightError::Radius => format!("{light}.radius must be finite, non-negative and at most 1e30"),
            LightError::Angle => format!("{light}.angle must be in [0, 180) degrees"),
        }
    }
}

impl From<LightError> for crate::Error {
    fn from(e: LightError) -> Self {
        crate::Error::invalid(e.to_string())
    }
}

impl Light {
    /// A point light at `position` with radiance `color * intensity`.
    ///
    /// # Errors
    /// [`LightError::Radiance`] for a negative or non-finite colour or
    /// intensity (checked first), [`LightError::Position`] for a non-finite
    /// position or one beyond [`WORLD_LIMIT`](check::WORLD_LIMIT).
    pub fn point(position: DVec3, color: DVec3, intensity: f64) -> Result<Self, LightError> {
        let color = radiance(color, intensity)?;
        if check::position("", position).is_err() {
            return Err(LightError::Position);
        }
        Ok(Light::Point { position, color })
    }

    /// A directional light travelling along `direction` (normalised here)
    /// with radiance `color * intensity`.
    ///
    /// # Errors
    /// [`LightError::Radiance`] as for [`Light::point`] (checked first),
    /// [`LightError::Direction`] for a zero or non-finite direction. One
    /// whose length overflows (`[1e308; 3]`) or underflows is scaled before
    /// it is normalised ([`check::unit`]).
    pub fn directional(direction: DVec3, color: DVec3, intensity: f64) -> Result<Self, LightError> {
        let color = radiance(color, intensity)?;
        // `unit` is `direction.normalize()` wherever that is finite
        let direction = check::unit(direction).ok_or(LightError::Direction)?;
        Ok(Light::Directional { direction, color })
    }

    /// A sphere light at `position` of `radius` (world units) with radiance
    /// `color * intensity`; `radius = 0` is [`Light::point`] exactly.
    ///
    /// # Errors
    /// As [`Light::point`], then [`LightError::Radius`] for a negative,
    /// non-finite or too large (above [`WORLD_LIMIT`](check::WORLD_LIMIT)) radius.
    pub fn sphere(position: DVec3, radius: f64, color: DVec3, intensity: f64) -> Result<Self, LightError> {
        let point = Light::point(position, color, intensity)?;
        if !(0.0..=check::WORLD_LIMIT).contains(&radius) {
            return Err(LightError::Radius);
        }
        match point {
            Light::Point { position, color } if radius > 0.0 => Ok(Light::Sphere { position, radius, color }),
            other => Ok(other),
        }
    }

    /// A sun: a directional light along `direction` whose disc is
    /// `angle_degrees` across (in [0, 180)); `angle = 0` is
    /// [`Light::directional`] exactly.
    ///
    /// # Errors
    /// As [`Light::directional`], then [`LightError::Angle`] for an angle
    /// that is negative, not finite or at least 180 degrees.
    pub fn sun(direction: DVec3, angle_degrees: f64, color: DVec3, intensity: f64) -> Result<Self, LightError> {
        let directional = Light::directional(direction, color, intensity)?;
        if !(0.0..180.0).contains(&angle_degrees) {
            return Err(LightError::Angle);
        }
        let cos_half_angle = (0.5 * angle_degrees).to_radians().cos();
        match directional {
            // an angle too small to change the cosine is a point-like sun
            Light::Directional { direction, color } if cos_half_angle < 1.0 => {
                Ok(Light::Sun { direction, cos_half_angle, color })
            }
            other => Ok(other),
        }
    }

    /// Whether this light has an extent (casts soft shadows): its shadow
    /// rays come from [`Light::sample_area`].
    #[inline]
    pub fn is_area(&self) -> bool {
        matches!(self, Light::Sphere { .. } | Light::Sun { .. })
    }

    /// What the point `p` sees of this light; see [`LightSample`] for how to
    /// build the shadow ray from it. For an area light, its centre: the
    /// direction and radiance it is shaded with.
    #[inline]
    pub fn sample(&self, p: DVec3) -> LightSample {
        let (to_light, t_max) = self.shadow_direction(p);
        let distance = match self {
            Light::Point { .. } | Light::Sphere { .. } => to_light.length(),
            Light::Directional { .. } | Light::Sun { .. } => f64::INFINITY,
        };
        // zero (lighting nothing) at the light itself, where there is no direction
        LightSample { direction: to_light.normalize_or_zero(), distance, radiance: self.color(), to_light, t_max }
    }

    /// A shadow ray from `p` towards a point of an area light, from `u`
    /// in the unit square: `u[0]` the cosine of the angle from the light's
    /// centre (uniform in `[cos θ_max, 1]`), `u[1]` the azimuth, so a
    /// uniform `u` is uniform over the solid angle of the light (the cone
    /// from `p` around the sphere, or the sun's disc). `direction` is the
    /// sample's, `radiance` the light's. The ray of a sphere light ends on
    /// the near side of the sphere (`t_max = 1`); from inside the sphere,
    /// it goes to a point of the sphere drawn uniformly by area. A point
    /// or directional light gives [`Light::sample`] whatever `u` is.
    #[inline]
    pub fn sample_area(&self, p: DVec3, u: [f64; 2]) -> LightSample {
        match *self {
            Light::Sphere { position, radius, color } => {
                let to_centre = position - p;
                let d2 = to_centre.length_squared();
                let target = if d2 > radius * radius {
                    let d = d2.sqrt();
                    let axis = to_centre / d;
                    let sin_max = radius / d;
                    let cos_max = (1.0 - sin_max * sin_max).max(0.0).sqrt();
                    let w = cone_direction(axis, cos_max, u);
                    // the near crossing of the sphere along w
                    let b = w.dot(to_centre);
                    let t = b - (radius * radius - (d2 - b * b)).max(0.0).sqrt();
                    p + w * t.max(0.0)
                } else {
                    position + radius * cone_direction(DVec3::Z, -1.0, u)
                };
                let to_light = target - p;
                let distance = to_light.length();
                LightSample { direction: to_light.normalize_or_zero(), distance, radiance: color, to_light, t_max: 1.0 }
            }
            Light::Sun { direction, cos_half_angle, color } => {
                let w = cone_direction(-direction, cos_half_angle, u);
                LightSample {
                    direction: w,
                    distance: f64::INFINITY,
                    radiance: color,
                    to_light: w,
                    t_max: f64::INFINITY,
                }
            }
            Light::Point { .. } | Light::Directional { .. } => self.sample(p),
        }
    }

    /// Where every shadow ray towards this light ends up, for bounds built
    /// from the light's point of view ([`crate::render::light_depth`]):
    /// `None` for a light whose shadow rays do not share one end point or
    /// one direction (an area light, which then gets no bound).
    #[inline]
    pub fn focus(&self) -> Option<LightFocus> {
        match *self {
            Light::Point { position, .. } => Some(LightFocus::Point(position)),
            Light::Directional { direction, .. } => Some(LightFocus::Direction(direction)),
            Light::Sphere { .. } | Light::Sun { .. } => None,
        }
    }

    /// The light's colour.
    fn color(&self) -> DVec3 {
        match self {
            Light::Point { color, .. }
            | Light::Directional { color, .. }
            | Light::Sphere { color, .. }
            | Light::Sun { color, .. } => *color,
        }
    }

    /// From point `p`: the unnormalised direction towards the light and the
    /// ray-parameter bound of a shadow ray along it (1 for a point light, so
    /// the ray ends at the light; infinity for a directional one).
    #[inline]
    fn shadow_direction(&self, p: DVec3) -> (DVec3, f64) {
        match self {
            Light::Point { position, .. } | Light::Sphere { position, .. } => (*position - p, 1.0),
            Light::Directional { direction, .. } | Light::Sun { direction, .. } => (-*direction, f64::INFINITY),
        }
    }
}

/// The unit direction within angle `acos(cos_max)` of unit `axis` for `u`
/// in the unit square: `cos θ = 1 − u[0] (1 − cos_max)`, azimuth `2π u[1]`
/// (uniform over the cone's solid angle; `cos_max = -1`: the whole sphere).
#[inline]
pub fn cone_direction(axis: DVec3, cos_max: f64, u: [f64; 2]) -> DVec3 {
    let cos_t = 1.0 - u[0] * (1.0 - cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let (sin_p, cos_p) = (std::f64::consts::TAU * u[1]).sin_cos();
    let (e1, e2) = axis.any_orthonormal_pair();
    (e1 * (sin_t * cos_p) + e2 * (sin_t * sin_p) + axis * cos_t).normalize()
}

/// `color * intensity`, refused unless both are finite, non-negative and at
/// most [`MAX_COEFFICIENT`].
fn radiance(color: DVec3, intensity: f64) -> Result<DVec3, LightError> {
    let ok = |c: f64| (0.0..=MAX_COEFFICIENT).contains(&c);
    let product = color * intensity;
    if !(ok(intensity) && color.to_array().into_iter().all(ok) && product.is_finite()) {
        return Err(LightError::Radiance);
    }
    Ok(product)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BAD_VECTORS: [DVec3; 4] = [
        DVec3::ZERO,
        DVec3::new(f64::NAN, 0.0, 1.0),
        DVec3::new(0.0, f64::INFINITY, 0.0),
        DVec3::new(0.0, 0.0, f64::NEG_INFINITY),
    ];

    #[test]
    fn directional_lights_refuse_zero_and_non_finite_directions() {
        for d in BAD_VECTORS {
            assert_eq!(Light::directional(d, DVec3::ONE, 1.0), Err(LightError::Direction), "{d:?}");
        }
        let l = Light::directional(DVec3::new(0.0, 0.0, -2.0), DVec3::ONE, 0.5).unwrap();
        assert_eq!(l, Light::Directional { direction: -DVec3::Z, color: DVec3::splat(0.5) });
    }

    /// A direction whose length overflows (`[1e308; 3]`) or underflows
    /// (`[1e-300, 0, 0]`) is normalised after scaling, never to 0 or NaN.
    #[test]
    fn directions_too_long_or_short_to_normalise_directly_are_scaled_first() {
        for (d, want) in [
            (DVec3::splat(1e308), DVec3::ONE.normalize()),
            (DVec3::new(1e-300, 0.0, 0.0), DVec3::X),
            (DVec3::new(0.0, -5e-324, 0.0), -DVec3::Y),
        ] {
            let Light::Directional { direction, .. } = Light::directional(d, DVec3::ONE, 1.0).unwrap() else {
                panic!("not directional")
            };
            assert!((direction - want).length() < 1e-15, "{d:?}: {direction:?}");
        }
    }

    #[test]
    fn point_lights_refuse_non_finite_positions() {
        for p in BAD_VECTORS.into_iter().filter(|p| !p.is_finite()).chain([DVec3::splat(1e308), DVec3::X * -2e30]) {
            assert_eq!(Light::point(p, DVec3::ONE, 1.0), Err(LightError::Position), "{p:?}");
        }
        // a point light may sit at the origin or far away, up to the world limit
        assert!(Light::point(DVec3::ZERO, DVec3::ONE, 1.0).is_ok());
        assert!(Light::point(DVec3::splat(1e30), DVec3::ONE, 1.0).is_ok());
    }

    #[test]
    fn both_constructors_refuse_bad_colours_and_intensities() {
        let bad: [(DVec3, f64); 6] = [
            (DVec3::new(-0.1, 1.0, 1.0), 1.0),
            (DVec3::new(f64::NAN, 1.0, 1.0), 1.0),
            (DVec3::new(1.0, f64::INFINITY, 1.0), 1.0),
            (DVec3::ONE, -1.0),
            (DVec3::ONE, f64::NAN),
            // each finite, but above the limit
            (DVec3::splat(1e300), 1.0),
        ];
        for (c, i) in bad {
            assert_eq!(Light::point(DVec3::ZERO, c, i), Err(LightError::Radiance), "{c:?} {i}");
            assert_eq!(Light::directional(DVec3::Z, c, i), Err(LightError::Radiance), "{c:?} {i}");
        }
        assert_eq!(
            Light::point(DVec3::ZERO, DVec3::new(1.0, 0.5, 0.0), 2.0).unwrap().color(),
            DVec3::new(2.0, 1.0, 0.0)
        );
    }

    #[test]
    fn zero_radius_and_angle_are_the_hard_lights_and_bad_ones_are_refused() {
        let p = DVec3::new(1.0, 2.0, 3.0);
        assert_eq!(Light::sphere(p, 0.0, DVec3::ONE, 1.0), Light::point(p, DVec3::ONE, 1.0));
        assert_eq!(Light::sun(DVec3::Z, 0.0, DVec3::ONE, 1.0), Light::directional(DVec3::Z, DVec3::ONE, 1.0));
        assert!(Light::sphere(p, 2.0, DVec3::ONE, 1.0).unwrap().is_area());
        assert!(Light::sun(DVec3::Z, 0.53, DVec3::ONE, 1.0).unwrap().is_area());
        for r in [-1.0, f64::NAN, f64::INFINITY, 2e30] {
            assert_eq!(Light::sphere(p, r, DVec3::ONE, 1.0), Err(LightError::Radius), "{r}");
        }
        for a in [-0.1, 180.0, 400.0, f64::NAN, f64::INFINITY] {
            assert_eq!(Light::sun(DVec3::Z, a, DVec3::ONE, 1.0), Err(LightError::Angle), "{a}");
        }
        assert_eq!(LightError::Angle.at("lights[2]"), "lights[2].angle must be in [0, 180) degrees");
    }

    /// Area samples stay within the light's cone, end on the sphere, and a
    /// uniform `u` covers the cone's solid angle uniformly (the mean cosine
    /// from the axis is that of the cone's centroid, (1 + cos θ_max) / 2).
    #[test]
    fn area_samples_lie_in_the_lights_cone_and_on_the_sphere() {
        let p = DVec3::new(0.5, -1.0, 0.0);
        let c = DVec3::new(3.0, 4.0, 20.0);
        let l = Light::sphere(c, 2.0, DVec3::ONE, 1.0).unwrap();
        let d = (c - p).length();
        let cos_max = (1.0 - (2.0 / d) * (2.0 / d)).sqrt();
        let axis = (c - p) / d;
        let n = 64;
        let mut mean_cos = 0.0;
        for i in 0..n {
            for j in 0..n {
                let u = [(i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64];
                let s = l.sample_area(p, u);
                assert!(((p + s.to_light - c).length() - 2.0).abs() < 1e-9, "{u:?}");
                let cos = s.direction.dot(axis);
                assert!(cos >= cos_max - 1e-12, "{u:?}");
                mean_cos += cos;
            }
        }
        mean_cos /= (n * n) as f64;
        assert!((mean_cos - 0.5 * (1.0 + cos_max)).abs() < 1e-6, "{mean_cos}");
        let sun = Light::sun(-DVec3::Z, 10.0, DVec3::ONE, 1.0).unwrap();
        for u in [[0.0, 0.0], [1.0, 0.3], [0.999, 0.7]] {
            let s = sun.sample_area(p, u);
            assert!(s.direction.z >= 5f64.to_radians().cos() - 1e-12);
            assert_eq!((s.t_max, s.distance), (f64::INFINITY, f64::INFINITY));
        }
    }

    #[test]
    fn errors_name_the_light_and_the_key() {
        assert_eq!(LightError::Direction.at("lights[1]"), "lights[1].direction must be a finite, non-zero vector");
        assert_eq!(
            LightError::Radiance.at("lights[0]"),
            "lights[0]: color and intensity must be finite, non-negative and at most 1e6"
        );
        assert_eq!(
            crate::Error::from(LightError::Position).to_string(),
            "light position must be finite and within ±1e30"
        );
    }

    /// Before `sample`, the tracer shaded with `shadow_direction(p).0.normalize()`
    /// and cast its shadow ray along the unnormalised vector up to its bound:
    /// `sample` must give exactly those numbers, so images stay byte-identical.
    #[test]
    fn sample_is_bit_identical_to_the_tracers_arithmetic() {
        let lights = [
            Light::point(DVec3::new(400.0, -300.0, 500.0), DVec3::ONE, 1.0).unwrap(),
            Light::point(DVec3::new(0.1, 1e-3, -7.3), DVec3::new(0.2, 0.3, 0.4), 3.0).unwrap(),
            Light::directional(DVec3::new(1.0, 2.0, -3.0), DVec3::ONE, 0.7).unwrap(),
            Light::directional(DVec3::new(-0.3, 1e-9, 0.2), DVec3::ONE, 1.0).unwrap(),
        ];
        let points = [DVec3::ZERO, DVec3::new(63.5, 63.5, 63.5), DVec3::new(-1e-7, 3.25, 1e4), DVec3::splat(0.1)];
        for l in &lights {
            for p in points {
                let (to_light, t_max) = l.shadow_direction(p);
                let s = l.sample(p);
                assert_eq!(s.to_light.to_array().map(f64::to_bits), to_light.to_array().map(f64::to_bits));
                assert_eq!(s.t_max.to_bits(), t_max.to_bits());
                let l_dir = to_light.normalize();
                assert_eq!(s.direction.to_array().map(f64::to_bits), l_dir.to_array().map(f64::to_bits));
                assert_eq!(s.radiance, l.color());
                match l {
                    Light::Point { position, .. } => {
                        assert_eq!(s.distance, (*position - p).length());
                        assert!((p + s.direction * s.distance - *position).length() <= 1e-9 * s.distance.max(1.0));
                    }
                    Light::Directional { .. } => assert_eq!(s.distance, f64::INFINITY),
                    Light::Sphere { .. } | Light::Sun { .. } => unreachable!("only hard lights here"),
                }
            }
        }
    }
}
