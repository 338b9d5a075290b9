//! Clip planes: a [`Clip`] removes the part of some volumes on one side of a
//! plane (or outside a box), so that a user can look into a solid; where the
//! cut passes through the inside of a surface it may draw a *cap*, the cut
//! face, shaded with the surface's material or coloured by a field.
//!
//! What a clip keeps is an intersection of half-spaces `n·p <= d` (one for a
//! plane, six for a box); several clips on one volume keep what all of them
//! keep, a convex region, so a ray meets it in one interval
//! ([`kept_interval`]). The tracer searches each surface only over its
//! interval, and adds the cap where the ray enters (or leaves) the interval
//! inside the solid (see `render::clipping`).

use crate::math::{DVec3, Ray};
use crate::scene::check;
use crate::scene::surface::Texture;

/// One half-space a clip keeps: the points `p` with `normal·p <= offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    /// Unit normal, pointing to the side removed.
    pub normal: DVec3,
    /// `normal · point` for a point on the plane.
    pub offset: f64,
}

impl HalfSpace {
    /// The half-space behind the plane through `point` with `normal` (the
    /// side the normal points to is removed).
    ///
    /// # Errors
    /// A message naming `key` for a non-finite point or a zero normal.
    pub fn new(key: &str, point: DVec3, normal: DVec3) -> std::result::Result<Self, String> {
        let point = check::position(&format!("{key}.point"), point)?;
        let normal = check::direction(&format!("{key}.normal"), normal)?;
        Ok(Self { normal, offset: normal.dot(point) })
    }
}

/// A clip: what it keeps, which volumes it cuts and how its cut faces look.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    /// The kept region: the intersection of these half-spaces.
    pub keep: Vec<HalfSpace>,
    /// Indices of the volumes it cuts (`None`: all of them).
    pub volumes: Option<Vec<usize>>,
    /// Whether the cut face inside a surface is drawn (`false`: the
    /// inside of the surface shows through the cut).
    pub cap: bool,
    /// A field whose values colour the cut face (`None`: the surface's
    /// texture or colour).
    pub cap_texture: Option<Texture>,
}

impl Clip {
    /// Whether this clip cuts volume `v`.
    pub fn cuts(&self, v: usize) -> bool {
        self.volumes.as_ref().is_none_or(|vs| vs.contains(&v))
    }

    /// The six half-spaces that keep the inside of the box `[lo, hi]`.
    pub fn box_keep(lo: DVec3, hi: DVec3) -> Vec<HalfSpace> {
        let mut keep = Vec::with_capacity(6);
        for a in 0..3 {
            let mut n = DVec3::ZERO;
            n[a] = 1.0;
            keep.push(HalfSpace { normal: n, offset: hi[a] });
            keep.push(HalfSpace { normal: -n, offset: -lo[a] });
        }
        keep
    }
}

/// One end of the part of a ray a set of clips keeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipEnd {
    /// Ray parameter.
    pub t: f64,
    /// The clip and half-space whose plane the ray crosses there, if a
    /// plane (`None`: the end of the ray's own range).
    pub by: Option<(usize, usize)>,
}

/// The part `[enter, leave]` of `ray`'s range `[t_min, t_max]` inside every
/// half-space of `clips` (given as (clip index, clip)), with the planes
/// that bound it; `None` if the ray keeps no part. A ray parallel to a
/// plane is kept or removed whole by it (a point on the plane is kept).
pub fn kept_interval<'c>(
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    clips: impl IntoIterator<Item = (usize, &'c Clip)>,
) -> Option<(ClipEnd, ClipEnd)> {
    let mut enter = ClipEnd { t: t_min, by: None };
    let mut leave = ClipEnd { t: t_max, by: None };
    for (ci, clip) in clips {
        for (hi, h) in clip.keep.iter().enumerate() {
            // s(t) = n·(o + t d) - offset <= 0 is kept
            let s0 = h.normal.dot(ray.origin) - h.offset;
            let ds = h.normal.dot(ray.dir);
            if ds == 0.0 {
                if s0 > 0.0 {
                    return None;
                }
                continue;
            }
            let t = -s0 / ds;
            if ds > 0.0 {
                // going out through this plane
                if t < leave.t {
                    leave = ClipEnd { t, by: Some((ci, hi)) };
                }
            } else if t > enter.t {
                enter = ClipEnd { t, by: Some((ci, hi)) };
            }
        }
    }
    (enter.t <= leave.t).then_some((enter, leave))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clip(keep: Vec<HalfSpace>) -> Clip {
        Clip { keep, volumes: None, cap: true, cap_texture: None }
    }

    #[test]
    fn a_plane_keeps_the_side_its_normal_points_away_from() {
        let c = clip(vec![HalfSpace::new("clips[0]", DVec3::new(0.0, 0.0, 1.0), DVec3::Z).unwrap()]);
        // from below, going up: kept until z = 1
        let up = Ray::new(DVec3::ZERO, DVec3::Z);
        let (a, b) = kept_interval(&up, 0.0, 10.0, [(0, &c)]).unwrap();
        assert_eq!((a.t, a.by, b.t, b.by), (0.0, None, 1.0, Some((0, 0))));
        // from above, going down: kept from z = 1 on
        let down = Ray::new(DVec3::new(0.0, 0.0, 5.0), -DVec3::Z);
        let (a, b) = kept_interval(&down, 0.0, 10.0, [(0, &c)]).unwrap();
        assert_eq!((a.t, a.by, b.t), (4.0, Some((0, 0)), 10.0));
        // parallel: all or nothing
        assert!(kept_interval(&Ray::new(DVec3::new(0.0, 0.0, 2.0), DVec3::X), 0.0, 1.0, [(0, &c)]).is_none());
        assert!(kept_interval(&Ray::new(DVec3::ZERO, DVec3::X), 0.0, 1.0, [(0, &c)]).is_some());
        // entirely on the removed side
        assert!(kept_interval(&down, 0.0, 3.0, [(0, &c)]).is_none());
    }

    #[test]
    fn a_box_keeps_its_inside_and_clips_combine() {
        let b = clip(Clip::box_keep(DVec3::splat(-1.0), DVec3::splat(1.0)));
        let r = Ray::new(DVec3::new(-5.0, 0.0, 0.0), DVec3::X);
        let (a, z) = kept_interval(&r, 0.0, 100.0, [(3, &b)]).unwrap();
        assert_eq!((a.t, z.t), (4.0, 6.0));
        assert_eq!((a.by, z.by), (Some((3, 1)), Some((3, 0))));
        let half = clip(vec![HalfSpace::new("c", DVec3::ZERO, DVec3::X).unwrap()]);
        let (a, z) = kept_interval(&r, 0.0, 100.0, [(3, &b), (4, &half)]).unwrap();
        assert_eq!((a.t, z.t, z.by), (4.0, 5.0, Some((4, 0))));
        assert!(HalfSpace::new("clips[2]", DVec3::ZERO, DVec3::ZERO).unwrap_err().starts_with("clips[2].normal"));
    }

    #[test]
    fn a_clip_cuts_the_volumes_it_names_or_all() {
        let mut c = clip(vec![]);
        assert!(c.cuts(0) && c.cuts(7));
        c.volumes = Some(vec![2]);
        assert!(c.cuts(2) && !c.cuts(0));
    }
}
