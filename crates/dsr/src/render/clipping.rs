//! Clipped and translucent surfaces in the tracer: the first visible hit on
//! a clipped surface (a crossing in the part of the ray its clips keep, or
//! the cap where the ray enters or leaves that part inside the solid), every
//! visible layer of a surface along a ray (for compositing), and the light a
//! shadow ray keeps through such a surface.
//!
//! A clip keeps a convex region ([`crate::scene::clip`]), so a ray meets it
//! in one interval `[enter, leave]` ([`kept_interval`]). Along it:
//! * the surface's crossings in `[enter, leave]` are what they are unclipped;
//! * where `enter` is on a capped clip plane and the point is inside the
//!   solid (its interpolated value above iso, inside the grid's box), the ray
//!   meets the cap there, before any crossing; likewise at `leave`, seen
//!   from inside (a ray that starts inside the solid, or a layer behind a
//!   translucent one);
//! * on a plane without caps the solid is open: the ray goes in and sees
//!   the inside of the surface (its leaving crossing).

use super::tracer::{Target, Tracer};
use crate::intersect::{crossings, first_hit, Search, TraversalStats};
use crate::math::{DVec3, Ray};
use crate::scene::clip::{kept_interval, ClipEnd};
use crate::scene::ShadowMode;
use crate::volume::sample::value_at;

use super::shadow;

/// How far outside the grid's index box a cap point may be and still be
/// tested (index units): rounding of the world-to-index map.
const EDGE_SLACK: f64 = 1e-9;

impl Tracer<'_, '_> {
    /// The part of world `ray` in `[t_min, t_max]` that surface `si`'s clips
    /// keep (`si` must have clips).
    #[inline]
    fn kept(&self, si: usize, ray: &Ray, t_min: f64, t_max: f64) -> Option<(ClipEnd, ClipEnd)> {
        let clips = &self.prep.scene().clips;
        kept_interval(ray, t_min, t_max, self.clips_of[si].iter().map(|&ci| (ci, &clips[ci])))
    }

    /// The cap target at clip end `end` of surface `si`, if that end is on
    /// a capped clip plane and the point there (index-space ray `r`) is
    /// inside the solid.
    #[inline]
    fn cap_at(&self, si: usize, r: &Ray, end: ClipEnd) -> Option<Target> {
        let (ci, hi) = end.by?;
        if !self.prep.scene().clips[ci].cap || !self.inside(si, r.at(end.t)) {
            return None;
        }
        Some(Target::Cap { surface: si, clip: ci, plane: hi })
    }

    /// Whether index-space point `q` of surface `si`'s grid is inside its
    /// solid: in the grid's box, the interpolated value above iso (NaN is not).
    #[inline]
    fn inside(&self, si: usize, q: DVec3) -> bool {
        let grid = self.surfaces[si].0.grid;
        let dims = grid.dims();
        let in_box = (0..3).all(|a| q[a] >= -EDGE_SLACK && q[a] <= (dims[a] - 1) as f64 + EDGE_SLACK);
        in_box && value_at(grid, q) > self.prep.scene().surfaces[si].iso
    }

    /// Whether clip end `end` closes the solid: the end of the ray's own
    /// range, or a capped clip plane.
    #[inline]
    fn closed(&self, end: ClipEnd) -> bool {
        end.by.is_none_or(|(ci, _)| self.prep.scene().clips[ci].cap)
    }

    /// The first visible hit on clipped surface `si` along world `ray` in
    /// `[t_min, t_max]`: the cap where the ray enters the kept part inside
    /// the solid, else the first crossing in the kept part, else the cap
    /// where it leaves it inside the solid.
    #[inline(never)]
    pub(super) fn first_clipped(
        &self,
        si: usize,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        trav: &mut TraversalStats,
    ) -> Option<(f64, Target)> {
        let (enter, leave) = self.kept(si, ray, t_min, t_max)?;
        let (field, to_index) = &self.surfaces[si];
        let r = ray.transformed(to_index);
        if enter.t > t_min {
            if let Some(cap) = self.cap_at(si, &r, enter) {
                return Some((enter.t, cap));
            }
        }
        let method = self.prep.scene().settings.intersection;
        if let Some(hit) = first_hit(field, &r, enter.t, leave.t, method, trav) {
            return Some((hit.t, Target::Surface(si, hit)));
        }
        if leave.t < t_max {
            return self.cap_at(si, &r, leave).map(|cap| (leave.t, cap));
        }
        None
    }

    /// Every visible layer of surface `si` along world `ray` in
    /// `(t_min, t_max)`, in order, appended to `out`: its crossings in the
    /// part its clips keep and the caps at the ends of that part.
    pub(super) fn layers_of(
        &self,
        si: usize,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        trav: &mut TraversalStats,
        out: &mut Vec<(f64, Target)>,
    ) {
        let (enter, leave) = if self.clips_of[si].is_empty() {
            (ClipEnd { t: t_min, by: None }, ClipEnd { t: t_max, by: None })
        } else {
            match self.kept(si, ray, t_min, t_max) {
                Some(k) => k,
                None => return,
            }
        };
        let (field, to_index) = &self.surfaces[si];
        let r = ray.transformed(to_index);
        if enter.t > t_min {
            if let Some(cap) = self.cap_at(si, &r, enter) {
                out.push((enter.t, cap));
            }
        }
        let method = self.prep.scene().settings.intersection;
        for c in crossings(field, &r, enter.t, leave.t, method, trav) {
            if c.hit.t > t_min && c.hit.t < t_max {
                out.push((c.hit.t, Target::Surface(si, c.hit)));
            }
        }
        if leave.t < t_max {
            if let Some(cap) = self.cap_at(si, &r, leave) {
                out.push((leave.t, cap));
            }
        }
    }

    /// The light kept along shadow `ray` over `(0, t_max)` by the clipped or
    /// translucent surfaces (the others are tested by the caller): 0 where
    /// a clipped opaque surface or its cap blocks it, else the product of
    /// `1 − α` over the layers of the translucent ones (see [`shadow`]).
    pub(super) fn special_transmittance(
        &mut self,
        ray: &Ray,
        t_max: f64,
        own_surface: Option<usize>,
        light: Option<usize>,
        trav: &mut TraversalStats,
    ) -> f64 {
        let scene = self.prep.scene();
        let t_walk = match light.and_then(|li| self.light_depth.get(li)) {
            Some(Some(bound)) if scene.settings.shadows == ShadowMode::Fast => bound.walk_limit(ray, t_max),
            _ => t_max,
        };
        if t_walk <= 0.0 {
            return 1.0;
        }
        let mut through = 1.0;
        let mut layers = std::mem::take(&mut self.layers_scratch);
        for si in 0..self.surfaces.len() {
            if !self.special[si] {
                continue;
            }
            let alpha = scene.surfaces[si].opacity;
            if alpha < 1.0 {
                layers.clear();
                self.layers_of(si, ray, 0.0, t_walk, trav, &mut layers);
                through *= (1.0 - alpha).powi(layers.len() as i32);
            } else if self.clipped_blocks(si, ray, t_walk, own_surface == Some(si), trav) {
                through = 0.0;
            }
            if through == 0.0 {
                break;
            }
        }
        self.layers_scratch = layers;
        if through == 0.0 {
            self.stats.shadow_exact_tests += 1;
        }
        through
    }

    /// Whether clipped opaque surface `si` blocks shadow `ray` over
    /// `(0, t_max)`; `own`: the ray leaves this surface.
    fn clipped_blocks(&mut self, si: usize, ray: &Ray, t_max: f64, own: bool, trav: &mut TraversalStats) -> bool {
        let Some((enter, leave)) = self.kept(si, ray, 0.0, t_max) else {
            return false;
        };
        let (field, to_index) = self.surfaces[si];
        let r = ray.transformed(&to_index);
        if enter.t > 0.0 && self.cap_at(si, &r, enter).is_some() {
            return true;
        }
        let method = self.prep.scene().settings.intersection;
        if self.closed(enter) && self.closed(leave) {
            // the solid is closed at both ends: the usual tests apply
            let search = Search::new(&field, &r, method, trav);
            return match self.prep.scene().settings.shadows {
                ShadowMode::Fast => !matches!(
                    shadow::fast_test(search, enter.t, leave.t, own && enter.t == 0.0, &mut self.pending),
                    shadow::FastShadow::Empty | shadow::FastShadow::Exact { blocked: false }
                ),
                ShadowMode::Naive | ShadowMode::Off => shadow::naive_blocked(search, enter.t, leave.t),
            };
        }
        // open at an end: only a crossing, or a cap at the other end, blocks
        first_hit(&field, &r, enter.t, leave.t, method, trav).is_some()
            || (leave.t < t_max && self.cap_at(si, &r, leave).is_some())
    }
}
