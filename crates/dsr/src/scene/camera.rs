//! Pinhole and orthographic cameras, with the pixel-to-ray mapping fixed by
//! the project's specification.
//!
//! With `forward = normalize(look_at - eye)`, `right = normalize(forward × up)`,
//! `true_up = right × forward`, pixel `(px, py)` (row 0 at the top) at sub-pixel
//! offset `(sx, sy)` in [0, 1)² maps to `u = 2(px + sx)/W - 1`,
//! `v = 1 - 2(py + sy)/H` (the pixel centre is `sx = sy = 0.5`):
//! * perspective: from `eye` along
//!   `normalize(forward + u·tan(fov/2)·(W/H)·right + v·tan(fov/2)·true_up)`;
//! * orthographic: from `eye + (ortho_height/2)(u·(W/H)·right + v·true_up)` along `forward`.

use crate::math::{DVec3, Ray};
use crate::{Error, Result};

/// Projection type and its parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole camera with vertical field of view in radians.
    Perspective {
        /// Vertical field of view, radians.
        fov_y_radians: f64,
    },
    /// Parallel projection with the image height in world units.
    Orthographic {
        /// Height of the view in world units.
        ortho_height: f64,
    },
}

/// A camera: position, orientation and projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    projection: Projection,
    /// tan(fov / 2) of a perspective camera, computed once.
    tan_half_fov: f64,
}

impl Camera {
    /// A camera at `eye` looking at `look_at` with `up` roughly upwards.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if `eye == look_at`, `up` is zero or parallel to
    /// the view direction, a component is not finite, or the field of view is
    /// not in (0, 180) degrees / the ortho height not positive.
    pub fn new(eye: DVec3, look_at: DVec3, up: DVec3, projection: Projection) -> Result<Self> {
        if !(eye.is_finite() && look_at.is_finite() && up.is_finite()) {
            return Err(Error::invalid("camera eye, look_at and up must be finite"));
        }
        let view = look_at - eye;
        if view.length() == 0.0 {
            return Err(Error::invalid("camera eye and look_at are the same point"));
        }
        if up.length() == 0.0 {
            return Err(Error::invalid("camera up vector has zero length"));
        }
        let forward = view.normalize();
        let side = forward.cross(up.normalize());
        if side.length() < 1e-9 {
            return Err(Error::invalid("camera up vector is parallel to the view direction"));
        }
        let right = side.normalize();
        let true_up = right.cross(forward);
        match projection {
            Projection::Perspective { fov_y_radians } if !(fov_y_radians > 0.0 && fov_y_radians < std::f64::consts::PI) => {
                return Err(Error::invalid(format!(
                    "camera fov {} degrees must be in (0, 180)",
                    fov_y_radians.to_degrees()
                )))
            }
            Projection::Orthographic { ortho_height } if !(ortho_height > 0.0 && ortho_height.is_finite()) => {
                return Err(Error::invalid(format!("camera ortho_height {ortho_height} must be positive")))
            }
            _ => {}
        }
        let tan_half_fov = match projection {
            Projection::Perspective { fov_y_radians } => (0.5 * fov_y_radians).tan(),
            Projection::Orthographic { .. } => 0.0,
        };
        Ok(Self { eye, forward, right, up: true_up, projection, tan_half_fov })
    }

    /// The eye position.
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// Unit view direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// The projection.
    pub fn projection(&self) -> Projection {
        self.projection
    }

    /// The ray through pixel `(px, py)` of a `width × height` image at
    /// sub-pixel offset `(sx, sy)`; its direction has unit length, so `t` is
    /// the distance from the eye (perspective) or from the image plane (orthographic).
    #[inline]
    pub fn ray(&self, px: u32, py: u32, sx: f64, sy: f64, width: u32, height: u32) -> Ray {
        let aspect = width as f64 / height as f64;
        let u = 2.0 * (px as f64 + sx) / width as f64 - 1.0;
        let v = 1.0 - 2.0 * (py as f64 + sy) / height as f64;
        match self.projection {
            Projection::Perspective { .. } => {
                let h = self.tan_half_fov;
                let d = self.forward + self.right * (u * h * aspect) + self.up * (v * h);
                Ray::new(self.eye, d.normalize())
            }
            Projection::Orthographic { ortho_height } => {
                let o = self.eye + (self.right * (u * aspect) + self.up * v) * (0.5 * ortho_height);
                Ray::new(o, self.forward)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_pixel_looks_forward_and_corners_are_symmetric() {
        let cam = Camera::new(DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0), DVec3::Z, Projection::Perspective { fov_y_radians: 90f64.to_radians() }).unwrap();
        let r = cam.ray(1, 1, 0.5, 0.5, 3, 3);
        assert!((r.dir - DVec3::Y).length() < 1e-12);
        // top-left pixel corner at (u, v) = (-1, 1): direction (-1, 1, 1) normalised
        let c = cam.ray(0, 0, 0.0, 0.0, 3, 3);
        assert!((c.dir - DVec3::new(-1.0, 1.0, 1.0).normalize()).length() < 1e-12);
    }

    #[test]
    fn orthographic_rays_are_parallel() {
        let cam = Camera::new(DVec3::ZERO, DVec3::X, DVec3::Z, Projection::Orthographic { ortho_height: 2.0 }).unwrap();
        let a = cam.ray(0, 0, 0.5, 0.5, 4, 2);
        let b = cam.ray(3, 1, 0.5, 0.5, 4, 2);
        assert_eq!(a.dir, b.dir);
        assert!((a.origin.z - 0.5).abs() < 1e-12 && (b.origin.z + 0.5).abs() < 1e-12);
        // right = forward × up = X × Z = -Y
        assert!((a.origin.y - 1.5).abs() < 1e-12, "{:?}", a.origin);
    }

    #[test]
    fn bad_cameras_are_refused() {
        let p = Projection::Perspective { fov_y_radians: 0.7 };
        assert!(Camera::new(DVec3::ZERO, DVec3::X, DVec3::ZERO, p).is_err());
        assert!(Camera::new(DVec3::ZERO, DVec3::X, DVec3::X * 3.0, p).is_err());
        assert!(Camera::new(DVec3::ONE, DVec3::ONE, DVec3::Z, p).is_err());
    }
}
