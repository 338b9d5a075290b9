//! Work counters of a render: how many rays of each kind were cast, how the
//! walks went and what decided each shadow ray (the paper's Table 3 counts
//! the same things for its fast shadow test, Jones 1997, section 4).
//!
//! Every counter is an integer sum over threads, so the statistics are the
//! same for any thread count.

use crate::intersect::TraversalStats;

/// Declares [`RenderStats`] with its fields and adds them all in `add`, so a
/// new counter is one line.
macro_rules! render_stats {
    ($($(#[$doc:meta])* $field:ident),* $(,)?) => {
        /// Work counters of one render (all rays, all threads).
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
        pub struct RenderStats {
            $($(#[$doc])* pub $field: u64,)*
        }

        impl std::ops::AddAssign for RenderStats {
            fn add_assign(&mut self, o: Self) {
                $(self.$field += o.$field;)*
            }
        }
    };
}

render_stats! {
    /// Rays cast from the camera (pixels × samples²).
    primary_rays,
    /// Primary rays that hit a surface or plane.
    primary_hits,
    /// Pixels that adaptive anti-aliasing refined after the first ray per
    /// pixel: the corners of their `samples²` grid, at least (0 with
    /// `antialias = "grid"`).
    refined_pixels,
    /// Refined pixels whose corners disagreed, so all `samples²` rays of
    /// their grid were cast.
    fully_refined_pixels,
    /// Cells stepped through by every DDA walk (primary, shadow, reflection).
    cells_visited,
    /// Transverse cells in which the surface test ran.
    cell_tests,
    /// Empty or full blocks of cells crossed in one step.
    blocks_skipped,
    /// Reflection rays cast.
    reflection_rays,
    /// Shadow rays cast (towards lights in front of the surface).
    shadow_rays,
    /// Shadow rays blocked by a plane.
    shadow_occluded_plane,
    /// Shadow rays resolved as occluded by an interior cell (fast test).
    shadow_occluded_interior,
    /// Shadow rays blocked by their own surface in the cells around their start.
    shadow_occluded_shell,
    /// Shadow rays resolved as lit with no exact test (fast test).
    shadow_lit_empty,
    /// Shadow rays that needed the exact surface test (all of them, naive).
    shadow_exact_tests,
    /// Shadow rays that reached the light with part of its light, through
    /// translucent surfaces or slices.
    shadow_attenuated,
    /// Boxes of cells rasterised into the lights' depth bounds, which
    /// shorten fast shadow rays (0: no bound was built; see
    /// [`light_depth`](super::light_depth)).
    shadow_bound_boxes,
    /// Boxes (groups of cells) rasterised into the camera bound.
    camera_bound_boxes,
    /// Ambient-occlusion rays cast (`ambient_occlusion.samples` per shaded
    /// point); they are not counted among the shadow rays or their verdicts.
    ao_rays,
}

impl RenderStats {
    /// Adds the counters of a traversal.
    #[inline]
    pub fn add_traversal(&mut self, t: TraversalStats) {
        self.cells_visited += t.cells_visited;
        self.cell_tests += t.cell_tests;
        self.blocks_skipped += t.blocks_skipped;
    }

    /// Puts back the shadow-ray counters of `before` (the rays and their
    /// verdicts), keeping every other counter: for rays that take the
    /// shadow test but are not shadow rays (ambient occlusion).
    #[inline]
    pub(crate) fn restore_shadow_counters(&mut self, before: &RenderStats) {
        self.shadow_rays = before.shadow_rays;
        self.shadow_occluded_plane = before.shadow_occluded_plane;
        self.shadow_occluded_interior = before.shadow_occluded_interior;
        self.shadow_occluded_shell = before.shadow_occluded_shell;
        self.shadow_lit_empty = before.shadow_lit_empty;
        self.shadow_exact_tests = before.shadow_exact_tests;
        self.shadow_attenuated = before.shadow_attenuated;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn add_sums_every_counter() {
        let one = RenderStats {
            primary_rays: 1,
            primary_hits: 2,
            cells_visited: 3,
            cell_tests: 4,
            blocks_skipped: 5,
            reflection_rays: 6,
            shadow_rays: 7,
            shadow_occluded_plane: 8,
            shadow_occluded_interior: 9,
            shadow_occluded_shell: 10,
            shadow_lit_empty: 11,
            shadow_exact_tests: 12,
            shadow_attenuated: 14,
            shadow_bound_boxes: 13,
            refined_pixels: 15,
            fully_refined_pixels: 17,
            ao_rays: 16,
            camera_bound_boxes: 18,
        };
        let mut sum = one;
        sum += one;
        let (one, sum) = (serde_json::to_value(one).unwrap(), serde_json::to_value(sum).unwrap());
        let fields = sum.as_object().unwrap();
        assert_eq!(fields.len(), 18);
        for (name, v) in fields {
            assert_eq!(v.as_u64().unwrap(), 2 * one[name].as_u64().unwrap(), "{name}");
        }
    }
}
