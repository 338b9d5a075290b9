//! Planes: infinite or rectangular floors and mirrors, optionally with a
//! checker pattern, and their ray intersection (the paper's scenes put
//! volumes over such planes, Jones 1997, section 5).

use crate::math::{DVec3, Ray};
use crate::shade::Material;
use crate::{Error, Result};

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
    /// [`Error::InvalidInput`] for a zero or non-finite normal or a non-positive size.
    pub fn new(
        point: DVec3,
        normal: DVec3,
        size: Option<(f64, f64)>,
        material: Material,
        checker: Option<Checker>,
    ) -> Result<Self> {
        if !normal.is_finite() || normal.length() == 0.0 || !point.is_finite() {
            return Err(Error::invalid("plane normal must be a finite, non-zero vector"));
        }
        if let Some((w, h)) = size {
            if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
                return Err(Error::invalid(format!("plane size [{w}, {h}] must be positive")));
            }
        }
        if let Some(c) = checker {
            if !(c.tile > 0.0 && c.tile.is_finite()) {
                return Err(Error::invalid(format!("plane checker tile {} must be positive", c.tile)));
            }
        }
        let n = normal.normalize();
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
    /// and, for a finite plane, inside its rectangle.
    #[inline]
    pub fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        let denom = self.normal.dot(ray.dir);
        if denom == 0.0 {
            return None;
        }
        let t = self.normal.dot(self.point - ray.origin) / denom;
        if !(t > t_min && t < t_max) {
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
                if (a + b).rem_euclid(2) == 0 {
                    self.material.color
                } else {
                    c.color
                }
            }
            None => self.material.color,
        }
    }
}
