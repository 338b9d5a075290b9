//! Shadow rays: the paper's fast occlusion test (Jones 1997, section 4) and
//! the naive first-hit search it is compared with.
//!
//! # The fast test
//! A shadow ray is walked through the cells of each surface's grid with the
//! DDA, using the classification bits computed once per (volume, iso):
//! * an **interior** cell (or a full block) on the way means occluded at once: all eight
//!   corners are above iso and trilinear interpolation is a convex
//!   combination, so the ray has entered the solid;
//! * a ray that meets **no interior and no transverse** cell is lit with no
//!   further test;
//! * only a ray that met a transverse cell and no interior cell gets the
//!   exact surface test ([`first_hit`] from the first such cell on).
//!
//! A shadow ray leaving a surface starts in the transverse cells that hold
//! that surface (its *shell*). Read literally, the paper's rule would send
//! nearly every lit ray to the exact test for that reason alone. Here the
//! shell cells of the ray's own surface are tested on the spot, as the walk
//! passes them (the same cell test the exact search would run); the three
//! rules above then apply to the rest of the ray. The result is identical to
//! the naive search, and the statistics show what the interior and empty
//! rules saved.
//!
//! # Rays that end inside the solid
//! A shadow ray that reaches the light, or leaves the grid, while inside
//! the solid (a hit point slightly inside the surface, on data cut off by
//! the grid's edge) counts as occluded, in both modes: the solid is taken
//! to be closed by the grid's box. This is what the interior-cell rule
//! implies, and it keeps the fast and the naive test identical.

use crate::intersect::{cell::Entry, test_span, walk_with_end, Field, Method, TraversalStats};
use crate::math::Ray;
use crate::traverse::Step;

/// What the fast walk of one shadow ray through one grid concluded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FastShadow {
    /// Met an interior cell or a full block: occluded.
    Interior,
    /// The surface was crossed inside the ray's starting shell: occluded.
    ShellHit,
    /// Met neither interior nor transverse cells (after the shell): lit by this grid.
    Empty,
    /// Met transverse cells but no interior one: needs the exact test
    /// ([`exact_test`]) from `t`, where the ray enters the first such cell,
    /// with what is known of its `entry` there.
    Transverse {
        /// Ray parameter of the first transverse cell's entry.
        t: f64,
        /// What is known of the ray's entry into it.
        entry: Entry,
    },
}

/// Walks `ray` (index space) over `[t_min, t_max]` with the fast test.
/// `own_surface` says the ray starts on this grid's surface, so its leading
/// transverse cells are tested on the spot.
pub fn fast_scan(
    field: &Field,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    method: Method,
    own_surface: bool,
    stats: &mut TraversalStats,
) -> FastShadow {
    let Some((mut w, start)) = field.walk(ray, t_min, t_max) else {
        return FastShadow::Empty;
    };
    let classes = field.classes;
    let mut entry = start;
    let mut in_shell = own_surface;
    // where the first transverse cell after the shell begins, and the entry there
    let mut first: Option<(f64, Entry)> = None;
    let mut first_step = true;
    while let Some(step) = w.current() {
        let span = match step {
            Step::Full => {
                stats.blocks_skipped += 1;
                return FastShadow::Interior;
            }
            Step::Empty => {
                stats.blocks_skipped += 1;
                in_shell = false;
                w.advance();
                first_step = false;
                continue;
            }
            Step::Cell(span) => span,
        };
        let idx = classes.cell_index(span.cell);
        if classes.is_interior(idx) {
            stats.cells_visited += 1;
            return FastShadow::Interior;
        }
        if in_shell {
            if classes.is_transverse(idx) {
                if test_span(field, ray, &span, &mut entry, method, stats).is_some() {
                    return FastShadow::ShellHit;
                }
                w.advance();
                first_step = false;
                continue;
            }
            in_shell = false;
        }
        if first.is_none() && classes.is_transverse(idx) {
            // the step before was exterior; at the first step, what the walk knew
            first = Some((span.t_enter, if first_step { start } else { Entry::Outside }));
        }
        // the cells after it that cannot change the verdict: exterior ones
        // before the first transverse cell, any but interior ones after it
        stats.cells_visited += if first.is_none() {
            w.advance_while(|c| classes.is_plain(c, false))
        } else {
            w.advance_while(|c| !classes.is_interior_cell(c))
        }
        .max(1);
        first_step = false;
    }
    if in_shell && entry.is_inside() {
        // the walk ended in the shell while inside the solid
        return FastShadow::ShellHit;
    }
    match first {
        Some((t, entry)) => FastShadow::Transverse { t, entry },
        None => FastShadow::Empty,
    }
}

/// The naive test: a full first-hit search along the ray (a ray that ends
/// inside the solid is blocked too, see the module docs).
pub fn naive_blocked(field: &Field, ray: &Ray, t_max: f64, method: Method, stats: &mut TraversalStats) -> bool {
    let Some((w, start)) = field.walk(ray, 0.0, t_max) else {
        return false;
    };
    let (hit, end) = walk_with_end(field, ray, w, start, method, stats);
    hit.is_some() || end.is_inside()
}

/// The exact test after [`FastShadow::Transverse`]: whether the surface is
/// crossed on `[t, t_max]`, given the ray's `entry` at `t`. A fresh walk from
/// `t` starts in the cell the scan met there (a point on a cell boundary
/// belongs to the cell ahead), so it sees the cells the scan saw.
pub fn exact_test(field: &Field, ray: &Ray, t: f64, t_max: f64, entry: Entry, method: Method, stats: &mut TraversalStats) -> bool {
    let Some((w, _)) = field.walk(ray, t, t_max) else {
        return false;
    };
    let (hit, end) = walk_with_end(field, ray, w, entry, method, stats);
    hit.is_some() || end.is_inside()
}
