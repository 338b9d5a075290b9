//! Planes: infinite or rectangular floors and mirrors, optionally with a
//! checker pattern, and their ray intersection (the paper's scenes put
//! volumes over such planes, Jones 1997, section 5).

use crate::math::{DVec3, Ray};
use crate::scene::check;
use crate::shade::Material;
use crate::{Error, Result};

/// The farthest a plane hit may be along a ray (world units for the unit
/// directions of camera and mirror rays): 4e30, beyond the diagonal of the
/// world box of [`WORLD_LIMIT`](crate::scene::check::WORLD_LIMIT). A ray
/// that grazes a plane and meets it farther away meets it outside the world,
/// and misses (it would also overflow a depth stored as `f32`).
pub const FARTHEST_HIT: f64 = 4.0 * check::WORLD_LIMIT;

/// A two-colour checker pattern on a plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checker {
    /// The second colour (linear RGB); the first is the material colour.
    pub color: DVec3,
    /// Edge length of one tile, world units.
    pub tile: f64,
}

/// An infinite or rectangular plane (floors, mirrors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane (the centre of a finite one).
    pub point: DVec3,
    /// Unit normal.
    pub normal: DVec3,
    /// In-plane unit axes for `size` and the checker pattern.
    pub axes: (DVec3, DVec3),
    /// Half extents along `axes`, or `None` for an infinite plane.
    pub half_size: Option<(f64, f64)>,
    /// Appearance.
    pub material: Material,
    /// Optional checker pattern.
    pub checker: Option<Checker>,
}

impl Plane {
    /// A plane through `point` with normal `normal`, optionally `size = (w, h)`.
    /// The in-plane axes are `u = normalize(normal × a)` with `a` the world
    /// axis least aligned with the normal, and `v = normal × u`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a zero or non-finite normal (one too long
    /// or too short to normalise directly is scaled first, [`check::unit`]),
    /// a point beyond the world limit, a size or checker tile that is not
    /// positive or above the world limit, or a checker colour out of range.
    pub fn new(
        point: DVec3,
        normal: DVec3,
        size: Option<(f64, f64)>,
        material: Material,
        checker: Option<Checker>,
    ) -> Result<Self> {
        let n = check::unit(normal).ok_or_else(|| {
            Error::invalid(format!("normal {:?} must be a finite, non-zero vector", normal.to_array()))
        })?;
        check::position("point", point).map_err(Error::InvalidInput)?;
        if let Some((w, h)) = size {
            if check::length("", w).is_err() || check::length("", h).is_err() {
                return Err(Error::invalid(format!("size [{w}, {h}] must be positive and at most 1e30")));
            }
        }
        if let Some(c) = checker {
            check::length("checker.tile", c.tile).map_err(Error::InvalidInput)?;
            check::color("checker.color", c.color).map_err(Error::InvalidInput)?;
        }
        let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
            DVec3::X
        } else if n.y.abs() <= n.z.abs() {
            DVec3::Y
        } else {
            DVec3::Z
        };
        let u = n.cross(a).normalize();
        let v = n.cross(u);
        Ok(Self { point, normal: n, axes: (u, v), half_size: size.map(|(w, h)| (0.5 * w, 0.5 * h)), material, checker })
    }

    /// The ray parameter where `ray` meets the plane, if in `(t_min, t_max)`
    /// and below [`FARTHEST_HIT`], and, for a finite plane, inside its
    /// rectangle.
    #[inline]
    pub fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        let denom = self.normal.dot(ray.dir);
        if denom == 0.0 {
            return None;
        }
        let t = self.normal.dot(self.point - ray.origin) / denom;
        if !(t > t_min && t < t_max && t < FARTHEST_HIT) {
            return None;
        }
        if let Some((hw, hh)) = self.half_size {
            let d = ray.at(t) - self.point;
            if d.dot(self.axes.0).abs() > hw || d.dot(self.axes.1).abs() > hh {
                return None;
            }
        }
        Some(t)
    }

    /// The base colour at point `at` on the plane: the material's colour, or
    /// the checker's two colours in alternating tiles.
    pub fn color_at(&self, at: DVec3) -> DVec3 {
        match self.checker {
            Some(c) => {
                let d = at - self.point;
                let (a, b) =
                    ((d.dot(self.axes.0) / c.tile).floor() as i64, (d.dot(self.axes.1) / c.tile).floor() as i64);
                // wrapping: tiles far from the point (beyond 2^63 tiles) saturate the casts
                if a.wrapping_add(b).rem_euclid(2) == 0 {
                    self.material.color
                } else {
                    c.color
                }
            }
            None => self.material.color,
        }
    }

    /// The base colour averaged over the footprint on the plane of a ray
    /// `width` world units wide (a pixel's cone at the hit) reaching `at`
    /// along `dir`: the checker box-filtered analytically over the
    /// bounding rectangle, along the plane's axes, of the footprint: an
    /// ellipse `width / |dir·normal|` long along the ray's direction on the
    /// plane and `width` across, so it stretches at grazing angles. The box integral
    /// of the ±1 square wave of a tile row is a triangle wave, and the
    /// checker is the product of two such waves, so the box filter over a
    /// rectangle is exact ("Filtering the checkerboard pattern", Inigo
    /// Quilez, <https://iquilezles.org/articles/checkerfiltering/>).
    /// A zero width gives [`Plane::color_at`]'s two colours.
    pub fn filtered_color_at(&self, at: DVec3, dir: DVec3, width: f64) -> DVec3 {
        let Some(c) = self.checker else { return self.material.color };
        let dir = dir.normalize();
        let d = at - self.point;
        let n = self.normal;
        let along = dir - dir.dot(n) * n;
        let (e1, e2) = match along.try_normalize() {
            Some(e1) => (e1, n.cross(e1)),
            None => self.axes,
        };
        let long = width / dir.dot(n).abs().max(1e-12);
        let extent = |axis: DVec3| ((long * axis.dot(e1)).powi(2) + (width * axis.dot(e2)).powi(2)).sqrt() / c.tile;
        let p = square_wave_mean(d.dot(self.axes.0) / c.tile, extent(self.axes.0))
            * square_wave_mean(d.dot(self.axes.1) / c.tile, extent(self.axes.1));
        // p = +1: all of the first colour, -1: all of the second
        self.material.color * (0.5 + 0.5 * p) + c.color * (0.5 - 0.5 * p)
    }
}

/// The mean over `[x - w/2, x + w/2]` of the square wave that is +1 on tiles
/// with an even `floor(x)` and -1 on odd ones (its integral is the triangle
/// wave `1 - |x mod 2 - 1|`). Below `w = 1e-9` tile (or for a non-finite
/// argument) the wave itself; the result is clamped to `[-1, 1]`, which
/// rounding far from the plane's point (huge `x`, tiny `w`) could leave.
fn square_wave_mean(x: f64, w: f64) -> f64 {
    // x mod 2 by `floor` (`rem_euclid` calls libm's slow `fmod`)
    let mod2 = |x: f64| x - 2.0 * (0.5 * x).floor();
    let tri = |x: f64| 1.0 - (mod2(x) - 1.0).abs();
    if !(w >= 1e-9 && x.is_finite() && w.is_finite()) {
        return if x.is_finite() && mod2(x.floor()) == 0.0 { 1.0 } else { -1.0 };
    }
    ((tri(x + 0.5 * w) - tri(x - 0.5 * w)) / w).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_normal_too_long_to_normalise_directly_still_makes_a_plane() {
        let m = Material::default();
        let p = Plane::new(DVec3::ZERO, DVec3::splat(1e308), None, m, None).unwrap();
        assert!((p.normal - DVec3::ONE.normalize()).length() < 1e-15, "{:?}", p.normal);
        assert!(p.axes.0.is_finite() && p.axes.1.is_finite());
        let ray = Ray::new(DVec3::splat(5.0), -DVec3::ONE.normalize());
        assert!(p.hit(&ray, 0.0, f64::INFINITY).is_some());
        let p = Plane::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 1e-320), None, m, None).unwrap();
        assert_eq!(p.normal, DVec3::Z);
    }

    #[test]
    fn a_checker_of_tiny_tiles_far_from_its_point_does_not_overflow() {
        let c = Checker { color: DVec3::ZERO, tile: 1e-30 };
        let p = Plane::new(DVec3::ZERO, DVec3::Z, None, Material::default(), Some(c)).unwrap();
        for at in [DVec3::new(1e30, 1e30, 0.0), DVec3::new(-1e30, 1e30, 0.0), DVec3::new(0.5e-30, 0.0, 0.0)] {
            assert!(p.color_at(at).is_finite());
        }
    }

    #[test]
    fn the_filtered_checker_is_the_box_mean_of_the_pattern() {
        let (white, black) = (DVec3::ONE, DVec3::ZERO);
        let m = Material { color: white, ..Material::default() };
        let p = Plane::new(DVec3::ZERO, DVec3::Z, None, m, Some(Checker { color: black, tile: 1.0 })).unwrap();
        let down = -DVec3::Z;
        // a tiny footprint: the unfiltered colours
        for at in [DVec3::new(0.5, 0.5, 0.0), DVec3::new(1.5, 0.5, 0.0), DVec3::new(-0.25, 3.7, 0.0)] {
            assert_eq!(p.filtered_color_at(at, down, 0.0), p.color_at(at));
            let small = p.filtered_color_at(at, down, 1e-3);
            assert!((small - p.color_at(at)).abs().max_element() < 1e-9, "{small:?}");
        }
        // centred on a vertical tile edge, one tile wide: half and half
        let e = p.filtered_color_at(DVec3::new(1.0, 0.5, 0.0), down, 1.0);
        assert!((e - DVec3::splat(0.5)).abs().max_element() < 1e-12, "{e:?}");
        // two tiles wide anywhere: exactly grey (a whole period each way)
        let g = p.filtered_color_at(DVec3::new(0.3, 0.8, 0.0), down, 2.0);
        assert!((g - DVec3::splat(0.5)).abs().max_element() < 1e-12, "{g:?}");
        // against a brute-force mean over the footprint
        let (at, w) = (DVec3::new(0.2, 0.9, 0.0), 0.7);
        let n = 400;
        let mut sum = DVec3::ZERO;
        for i in 0..n {
            for j in 0..n {
                let o = DVec3::new((i as f64 + 0.5) / n as f64 - 0.5, (j as f64 + 0.5) / n as f64 - 0.5, 0.0) * w;
                sum += p.color_at(at + o);
            }
        }
        let want = sum / (n * n) as f64;
        let got = p.filtered_color_at(at, down, w);
        assert!((got - want).abs().max_element() < 5e-3, "{got:?} vs {want:?}");
        // grazing: the footprint stretches along the ray's direction on the plane
        let grazing = DVec3::new(1.0, 0.0, -0.01).normalize();
        let s = p.filtered_color_at(DVec3::new(0.5, 0.5, 0.0), grazing, 0.1);
        assert!((s.x - 0.5).abs() < 0.05, "{s:?}: stretched over ~10 tiles along x");
        // grazing along the diagonal of the tiles: stretched along both axes
        let diagonal = DVec3::new(1.0, 1.0, -0.02).normalize();
        let s = p.filtered_color_at(DVec3::new(0.5, 0.5, 0.0), diagonal, 0.1);
        assert!((s.x - 0.5).abs() < 0.05, "{s:?}: stretched over ~5 tiles along x and y");
        // no checker: the material colour; huge coordinates stay in range
        assert!(p.filtered_color_at(DVec3::new(1e30, -1e30, 0.0), down, 1e-20).is_finite());
        let plain = Plane::new(DVec3::ZERO, DVec3::Z, None, m, None).unwrap();
        assert_eq!(plain.filtered_color_at(DVec3::ONE, down, 5.0), white);
    }

    #[test]
    fn bad_planes_are_refused_naming_the_key() {
        let m = Material::default();
        let e = |point, normal, size, checker| Plane::new(point, normal, size, m, checker).unwrap_err().to_string();
        assert!(e(DVec3::ZERO, DVec3::ZERO, None, None).starts_with("normal [0.0, 0.0, 0.0]"));
        assert!(e(DVec3::new(f64::NAN, 0.0, 0.0), DVec3::Z, None, None).starts_with("point [NaN"));
        assert!(e(DVec3::splat(2e30), DVec3::Z, None, None).starts_with("point"));
        assert!(e(DVec3::ZERO, DVec3::Z, Some((1.0, f64::INFINITY)), None).starts_with("size [1, inf]"));
        let bad_colour = Checker { color: DVec3::new(f64::NAN, 0.0, 0.0), tile: 1.0 };
        assert!(e(DVec3::ZERO, DVec3::Z, None, Some(bad_colour)).starts_with("checker.color"));
        let bad_tile = Checker { color: DVec3::ONE, tile: 0.0 };
        assert!(e(DVec3::ZERO, DVec3::Z, None, Some(bad_tile)).starts_with("checker.tile 0"));
    }
}
