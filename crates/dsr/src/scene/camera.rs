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
use crate::scene::check;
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

/// Parts of a camera to replace, each `None` to keep it
/// ([`Camera::with_change`]): the command line's `--eye`, `--look-at`,
/// `--up` and `--fov` over a scene's camera.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CameraChange {
    /// A new eye position.
    pub eye: Option<DVec3>,
    /// A new point to look at.
    pub look_at: Option<DVec3>,
    /// A new up vector.
    pub up: Option<DVec3>,
    /// A new vertical field of view, degrees: the camera becomes a
    /// perspective one (an orthographic camera too).
    pub fov_degrees: Option<f64>,
}

impl CameraChange {
    /// Whether no part is replaced.
    pub fn is_empty(&self) -> bool {
        *self == CameraChange::default()
    }
}

/// The parts given, as `eye = [1.0, 2.0, 3.0], fov = 20` (for messages).
impl std::fmt::Display for CameraChange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let vectors = [("eye", self.eye), ("look_at", self.look_at), ("up", self.up)];
        let mut parts: Vec<String> =
            vectors.iter().filter_map(|(k, v)| v.map(|v| format!("{k} = {:?}", v.to_array()))).collect();
        parts.extend(self.fov_degrees.map(|d| format!("fov = {d}")));
        f.write_str(&parts.join(", "))
    }
}

/// A camera: position, orientation and projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    eye: DVec3,
    /// The point looked at, as given (for callers that change one part of
    /// a camera and keep the rest).
    look_at: DVec3,
    /// The up vector as given (before it is made orthogonal to `forward`).
    up_hint: DVec3,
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
    /// [`Error::InvalidInput`] if `eye` or `look_at` is not finite or beyond
    /// [`WORLD_LIMIT`](crate::scene::check::WORLD_LIMIT), `eye == look_at`,
    /// `up` is zero, not finite or parallel to the view direction, or the
    /// field of view is not in (0, 180) degrees / the ortho height not
    /// positive (or above the world limit). Vectors too long or too short
    /// to normalise directly are scaled first ([`check::unit`]).
    pub fn new(eye: DVec3, look_at: DVec3, up: DVec3, projection: Projection) -> Result<Self> {
        check::position("camera eye", eye).map_err(Error::InvalidInput)?;
        check::position("camera look_at", look_at).map_err(Error::InvalidInput)?;
        if !up.is_finite() {
            return Err(Error::invalid(format!("camera up {:?} must be finite", up.to_array())));
        }
        let view = look_at - eye;
        if view == DVec3::ZERO {
            return Err(Error::invalid("camera eye and look_at are the same point"));
        }
        let forward = check::unit(view).ok_or_else(|| Error::invalid("camera eye and look_at are the same point"))?;
        let up_unit = check::unit(up).ok_or_else(|| Error::invalid("camera up vector has zero length"))?;
        let side = forward.cross(up_unit);
        if side.length() < 1e-9 {
            return Err(Error::invalid("camera up vector is parallel to the view direction"));
        }
        let right = side.normalize();
        let true_up = right.cross(forward);
        match projection {
            Projection::Perspective { fov_y_radians }
                if !(fov_y_radians > 0.0 && fov_y_radians < std::f64::consts::PI) =>
            {
                return Err(Error::invalid(format!(
                    "camera fov {} degrees must be in (0, 180)",
                    fov_y_radians.to_degrees()
                )))
            }
            Projection::Orthographic { ortho_height } => {
                check::length("camera ortho_height", ortho_height).map_err(Error::InvalidInput)?;
            }
            _ => {}
        }
        let tan_half_fov = match projection {
            Projection::Perspective { fov_y_radians } => (0.5 * fov_y_radians).tan(),
            Projection::Orthographic { .. } => 0.0,
        };
        Ok(Self { eye, look_at, up_hint: up, forward, right, up: true_up, projection, tan_half_fov })
    }

    /// The eye position.
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// The point looked at, as given to [`Camera::new`].
    pub fn look_at(&self) -> DVec3 {
        self.look_at
    }

    /// The up vector as given to [`Camera::new`] (not made orthogonal to
    /// the view direction).
    pub fn up_hint(&self) -> DVec3 {
        self.up_hint
    }

    /// Unit view direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// The unit direction to the image's right, `forward × up` normalised.
    pub fn right(&self) -> DVec3 {
        self.right
    }

    /// The unit direction to the image's top: `right × forward`, the up
    /// vector made orthogonal to the view direction.
    pub fn up(&self) -> DVec3 {
        self.up
    }

    /// The camera with some of its parts replaced (see [`CameraChange`]);
    /// the parts not given are kept: eye, look-at point, up vector as
    /// given and projection.
    ///
    /// # Errors
    /// As [`Camera::new`] for the camera that results (an eye moved onto
    /// the look-at point, an up vector along the new view direction, a
    /// field of view outside (0, 180) degrees).
    pub fn with_change(&self, change: &CameraChange) -> Result<Self> {
        let projection = match change.fov_degrees {
            Some(fov) => Projection::Perspective { fov_y_radians: fov.to_radians() },
            None => self.projection,
        };
        Camera::new(
            change.eye.unwrap_or(self.eye),
            change.look_at.unwrap_or(self.look_at),
            change.up.unwrap_or(self.up_hint),
            projection,
        )
    }

    /// The projection.
    pub fn projection(&self) -> Projection {
        self.projection
    }

    /// The footprint of one pixel of an image `height` pixels high: its
    /// width in world units at distance `t` along a camera ray is
    /// `w0 + spread · t` for the returned `(w0, spread)` (perspective: `w0 = 0`
    /// and the angle one pixel subtends at the image centre; orthographic: a
    /// constant width). Used to filter textures (adaptive anti-aliasing).
    pub fn pixel_cone(&self, height: u32) -> (f64, f64) {
        match self.projection {
            Projection::Perspective { .. } => (0.0, 2.0 * self.tan_half_fov / height as f64),
            Projection::Orthographic { ortho_height } => (ortho_height / height as f64, 0.0),
        }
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

/// A perspective camera looking at the centre of the box `[lo, hi]` from
/// the unit direction `toward_eye`, `up` roughly upwards, with vertical
/// field of view `fov_y_radians`, at the distance where the box's bounding
/// sphere fits the view's height with 5% to spare (the automatic camera and
/// the named views, [`crate::scene::auto_camera`] and
/// [`crate::scene::quick::view_camera`]). `subject` names the box in
/// messages ("the volumes' box").
///
/// # Errors
/// A message (for the caller to give context) for a box that is not
/// finite or not within the world limit, one too small to frame at its
/// distance from the world origin (below about 1e-10 of that distance,
/// `f64` cannot place an eye that sees it whole), and as [`Camera::new`].
pub(crate) fn frame_box(
    lo: DVec3,
    hi: DVec3,
    toward_eye: DVec3,
    up: DVec3,
    fov_y_radians: f64,
    subject: &str,
) -> std::result::Result<Camera, String> {
    for p in [lo, hi] {
        check::position("the box to frame", p)?;
    }
    let c = 0.5 * (lo + hi);
    // the half diagonal; scaled before squaring where that under- or overflows
    let r = match 0.5 * (hi - lo).length() {
        r if r.is_normal() => r,
        _ => {
            let half = 0.5 * (hi - lo);
            let m = half.abs().max_element();
            if m > 0.0 {
                (half / m).length() * m
            } else {
                0.0
            }
        }
    };
    if r.is_nan() || r <= 1e-10 * c.abs().max_element() || r < check::MIN_VOXEL {
        return Err(format!(
            "{subject} (half diagonal {r:e}, centre {:?}) is too small to frame at its distance from the world origin",
            c.to_array()
        ));
    }
    let dist = r / (0.5 * fov_y_radians).sin() * 1.05;
    Camera::new(c + toward_eye * dist, c, up, Projection::Perspective { fov_y_radians }).map_err(|e| e.to_string())
}

impl Camera {
    /// A rectangle `[x0, y0, x1, y1]` of continuous pixel coordinates (the
    /// `px + sx`, `py + sy` of [`Camera::ray`]) outside of which no camera
    /// ray meets the convex hull of `points`, for a `width` × `height`
    /// image; `None` when no such bound is known (a point at or behind the
    /// eye of a perspective camera).
    ///
    /// This is the screen-space bounding of the old ray tracers' "vista
    /// buffer" (POV-Ray 3.x): a ray through a pixel outside the rectangle
    /// need not visit the volume at all. The rectangle bounds the projected
    /// points with a margin of one pixel against rounding.
    pub fn footprint(&self, points: &[DVec3], width: u32, height: u32) -> Option<[f64; 4]> {
        let (w, h) = (width as f64, height as f64);
        let aspect = w / h;
        let mut r = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for &p in points {
            let v = p - self.eye;
            // image-plane coordinates u, v in [-1, 1] across the image
            let (u, vv) = match self.projection {
                Projection::Perspective { .. } => {
                    let z = v.dot(self.forward);
                    if z.is_nan() || z <= 0.0 {
                        return None;
                    }
                    let k = 1.0 / (z * self.tan_half_fov);
                    (v.dot(self.right) * k / aspect, v.dot(self.up) * k)
                }
                Projection::Orthographic { ortho_height } => {
                    let k = 2.0 / ortho_height;
                    (v.dot(self.right) * k / aspect, v.dot(self.up) * k)
                }
            };
            // inverse of u = 2x/w - 1, v = 1 - 2y/h
            let (x, y) = ((u + 1.0) * 0.5 * w, (1.0 - vv) * 0.5 * h);
            if !(x.is_finite() && y.is_finite()) {
                return None;
            }
            r = [r[0].min(x), r[1].min(y), r[2].max(x), r[3].max(y)];
        }
        Some([r[0] - 1.0, r[1] - 1.0, r[2] + 1.0, r[3] + 1.0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_pixel_looks_forward_and_corners_are_symmetric() {
        let cam = Camera::new(
            DVec3::ZERO,
            DVec3::new(0.0, 10.0, 0.0),
            DVec3::Z,
            Projection::Perspective { fov_y_radians: 90f64.to_radians() },
        )
        .unwrap();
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

    /// Every pixel whose ray meets a box lies inside the box's footprint.
    #[test]
    fn footprint_holds_every_pixel_whose_ray_meets_the_box() {
        use crate::math::clip_to_box;
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (w, h) = (48, 32);
        let mut inside = 0;
        for case in 0..60 {
            let lo = DVec3::new(rnd(), rnd(), rnd()) * 4.0 - 2.0;
            let hi = lo + DVec3::new(rnd(), rnd(), rnd()) * 2.0 + 0.01;
            let eye = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 20.0;
            let projection = if case % 3 == 0 {
                Projection::Orthographic { ortho_height: 1.0 + rnd() * 6.0 }
            } else {
                Projection::Perspective { fov_y_radians: (20.0 + rnd() * 100.0_f64).to_radians() }
            };
            let look = (lo + hi) * 0.5 + DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 3.0;
            let Ok(cam) = Camera::new(eye, look, DVec3::Z, projection) else { continue };
            let corners = crate::math::box_corners(lo, hi);
            let Some([x0, y0, x1, y1]) = cam.footprint(&corners, w, h) else { continue };
            for py in 0..h {
                for px in 0..w {
                    let r = cam.ray(px, py, 0.5, 0.5, w, h);
                    if clip_to_box(&r, lo, hi, 0.0, f64::INFINITY).is_some() {
                        let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
                        assert!(
                            x >= x0 && x <= x1 && y >= y0 && y <= y1,
                            "case {case}: pixel ({px}, {py}) outside {:?}",
                            [x0, y0, x1, y1]
                        );
                        inside += 1;
                    }
                }
            }
        }
        assert!(inside > 1000, "{inside}");
    }

    /// A change replaces the parts it gives and keeps the rest as given
    /// (the up vector before it was made orthogonal); no change is the
    /// same camera, bit for bit.
    #[test]
    fn a_changed_camera_keeps_the_parts_not_given() {
        let o = Projection::Orthographic { ortho_height: 3.0 };
        let cam =
            Camera::new(DVec3::new(1.0, -5.0, 2.0), DVec3::new(0.5, 0.0, 0.0), DVec3::new(0.0, 0.3, 2.0), o).unwrap();
        assert_eq!((cam.look_at(), cam.up_hint()), (DVec3::new(0.5, 0.0, 0.0), DVec3::new(0.0, 0.3, 2.0)));
        assert_eq!(cam.with_change(&CameraChange::default()).unwrap(), cam);
        let change = CameraChange { eye: Some(DVec3::new(0.0, -9.0, 0.0)), ..CameraChange::default() };
        let moved = cam.with_change(&change).unwrap();
        assert_eq!(moved, Camera::new(DVec3::new(0.0, -9.0, 0.0), cam.look_at(), cam.up_hint(), o).unwrap());
        let change = CameraChange { up: Some(DVec3::X), fov_degrees: Some(20.0), ..change };
        let p = Projection::Perspective { fov_y_radians: 20f64.to_radians() };
        let turned = cam.with_change(&change).unwrap();
        assert_eq!(turned, Camera::new(DVec3::new(0.0, -9.0, 0.0), cam.look_at(), DVec3::X, p).unwrap());
        assert_eq!(change.to_string(), "eye = [0.0, -9.0, 0.0], up = [1.0, 0.0, 0.0], fov = 20");
        let onto = CameraChange { look_at: Some(cam.eye()), ..CameraChange::default() };
        assert!(cam.with_change(&onto).is_err());
        assert!((cam.right().dot(cam.forward())).abs() < 1e-15 && (cam.up().dot(cam.forward())).abs() < 1e-15);
    }

    #[test]
    fn bad_cameras_are_refused() {
        let p = Projection::Perspective { fov_y_radians: 0.7 };
        assert!(Camera::new(DVec3::ZERO, DVec3::X, DVec3::ZERO, p).is_err());
        assert!(Camera::new(DVec3::ZERO, DVec3::X, DVec3::X * 3.0, p).is_err());
        assert!(Camera::new(DVec3::ONE, DVec3::ONE, DVec3::Z, p).is_err());
        assert!(Camera::new(DVec3::splat(2e30), DVec3::ONE, DVec3::Z, p).is_err());
        assert!(Camera::new(DVec3::ZERO, DVec3::X, DVec3::new(0.0, f64::NAN, 1.0), p).is_err());
        let o = Projection::Orthographic { ortho_height: f64::INFINITY };
        assert!(Camera::new(DVec3::ZERO, DVec3::X, DVec3::Z, o).is_err());
    }

    /// Vectors whose length over- or underflows are normalised after
    /// scaling, never to zero or NaN.
    #[test]
    fn extreme_view_and_up_vectors_make_a_valid_frame() {
        let p = Projection::Perspective { fov_y_radians: 0.7 };
        let cam = Camera::new(DVec3::splat(-1e30), DVec3::splat(1e30), DVec3::splat(1e308).with_z(-1e308), p).unwrap();
        assert!((cam.forward() - DVec3::ONE.normalize()).length() < 1e-12);
        let r = cam.ray(3, 4, 0.5, 0.5, 8, 8);
        assert!(r.dir.is_finite() && (r.dir.length() - 1.0).abs() < 1e-12);
        let tiny = Camera::new(DVec3::ZERO, DVec3::new(1e-300, 0.0, 0.0), DVec3::new(0.0, 0.0, 1e-310), p).unwrap();
        assert_eq!(tiny.forward(), DVec3::X);
    }
}
