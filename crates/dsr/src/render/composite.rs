//! Translucent layers: with any surface or slice of opacity below 1, a
//! camera or mirror ray shades every layer it crosses, in order, and
//! composites them front to back over what it meets behind them:
//!
//! `C += T·α·c`, `T *= 1 − α`, from `T = 1`, stopping once `T` falls below
//! [`MIN_TRANSMITTANCE`]; then `C += T·c_behind`, the first opaque hit's
//! colour (or the background).
//!
//! A layer is a crossing of a translucent surface, entering or leaving (a
//! glass shell is seen twice, as in renderers that treat isosurfaces as
//! surfaces: VTK's `ISOSURFACE_BLEND` counts at most one crossing per ray
//! step, so it can miss a thin shell; here the crossings are exact, from
//! [`crate::intersect::crossings()`]), a cap of a clipped translucent surface,
//! or a translucent slice. Layers of opacity 0 are not shaded at all, so a
//! surface of opacity 0 leaves the image as it is without it. A layer's
//! colour `c` includes its mirror reflection (`local·(1 − r) + reflected·r`),
//! so a translucent mirror reflects in proportion to its α; the reflected
//! ray composites its own layers, up to the scene's `max_depth`.
//!
//! The depth and normal a camera ray reports are those of its first layer.

use super::tracer::{Shaded, Target, Tracer, ALL_SURFACES};
use crate::intersect::TraversalStats;
use crate::math::{DVec3, Ray};

/// The transmittance below which compositing stops: what lies behind would
/// change the colour by less than 1e-3 of its value.
pub const MIN_TRANSMITTANCE: f64 = 1e-3;

impl Tracer<'_, '_> {
    /// The opacity of `target`: its surface's or slice's (1 for planes).
    #[inline]
    fn opacity(&self, target: &Target) -> f64 {
        let scene = self.prep.scene();
        match *target {
            Target::Surface(si, _) | Target::Cap { surface: si, .. } => scene.surfaces[si].opacity,
            Target::Slice(k, _) => scene.slices[k].opacity,
            Target::Plane(_) => 1.0,
        }
    }

    /// Traces `ray` through translucent layers, composited front to back
    /// (see the module docs); `None` if it meets nothing visible. `depth`
    /// and `mask` as for [`Tracer::trace`]; `travelled`, the path length
    /// from the eye to `ray`'s origin (for the footprint filter).
    pub fn composite(&mut self, ray: &Ray, depth: u32, mask: u64, travelled: f64) -> Option<Shaded> {
        let opaque = self.nearest(ray, 0.0, f64::INFINITY, mask & self.opaque_mask);
        let t_end = opaque.map_or(f64::INFINITY, |(t, _)| t);
        let d = depth as usize;
        if self.layers.len() <= d {
            self.layers.resize_with(d + 1, Vec::new);
        }
        let mut layers = std::mem::take(&mut self.layers[d]);
        layers.clear();
        self.collect_layers(ray, t_end, mask, &mut layers);
        let mut color = DVec3::ZERO;
        let mut through = 1.0;
        let mut first: Option<(f64, DVec3, Target)> = None;
        for &(t, target) in &layers {
            let alpha = self.opacity(&target);
            let s = self.shade_with_reflection(ray, t, &target, depth, travelled);
            first.get_or_insert((t, s.normal, target));
            color += through * alpha * s.color;
            through *= 1.0 - alpha;
            if through < MIN_TRANSMITTANCE {
                break;
            }
        }
        self.layers[d] = layers;
        if through >= MIN_TRANSMITTANCE {
            match opaque {
                Some((t, target)) => {
                    let s = self.shade_with_reflection(ray, t, &target, depth, travelled);
                    first.get_or_insert((t, s.normal, target));
                    color += through * s.color;
                }
                None if first.is_some() => color += through * self.prep.scene().background,
                None => return None,
            }
        }
        let (t, normal, target) = first?;
        Some(Shaded { color, t, normal, target })
    }

    /// The translucent layers (of opacity above 0) along `ray` before
    /// `t_end`, sorted by `t`, into `out`; a surface's layer closer to
    /// `t_end` than its spawn offset (1e-2 voxel) counts as on the opaque
    /// surface there, and hidden by it.
    fn collect_layers(&mut self, ray: &Ray, t_end: f64, mask: u64, out: &mut Vec<(f64, Target)>) {
        let scene = self.prep.scene();
        let mut trav = TraversalStats::default();
        for (si, s) in scene.surfaces.iter().enumerate() {
            if (si < 64 && (mask >> si) & 1 == 0) || !(s.opacity > 0.0 && s.opacity < 1.0) {
                continue;
            }
            // a layer within the spawn offset of the opaque hit lies on it
            // (adjacent labels of a segmentation share their boundary):
            // hidden, not composited in an order set by rounding
            let t_cut = t_end - self.prep.spawn_offset(Some(si));
            self.layers_of(si, ray, 0.0, t_cut, &mut trav, out);
        }
        self.stats.add_traversal(trav);
        for (k, sl) in scene.slices.iter().enumerate() {
            if !(sl.opacity > 0.0 && sl.opacity < 1.0) {
                continue;
            }
            if let Some(h) = sl.hit(&scene.volumes[sl.volume], ray, 0.0, t_end) {
                out.push((h.t, Target::Slice(k, h)));
            }
        }
        // stable: layers at the same t keep the order of the scene's surfaces
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
    }

    /// The colour of the layer at `t` on `target`: its local shading and,
    /// for a mirror, what the reflected ray composites, mixed by the
    /// reflectivity.
    fn shade_with_reflection(&mut self, ray: &Ray, t: f64, target: &Target, depth: u32, travelled: f64) -> Shaded {
        let hit = self.shade(ray, t, target, travelled);
        let max_depth = self.prep.scene().settings.max_depth;
        let color = if hit.reflectivity > 0.0 && depth < max_depth {
            self.stats.reflection_rays += 1;
            let d = ray.dir.normalize();
            let reflected = Ray::new(hit.origin, d - 2.0 * d.dot(hit.normal) * hit.normal);
            let behind = match self.composite(&reflected, depth + 1, ALL_SURFACES, travelled + t) {
                Some(s) => s.color,
                None => self.prep.scene().background,
            };
            hit.local * (1.0 - hit.reflectivity) + behind * hit.reflectivity
        } else {
            hit.local
        };
        Shaded { color, t, normal: hit.normal, target: *target }
    }
}
