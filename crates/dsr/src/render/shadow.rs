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
//!   exact surface test, the cell test of [`first_hit`](crate::intersect::first_hit) from the first such
//!   cell on. The scan keeps those cells as it passes them ([`Pending`]), so
//!   the exact test needs no second walk.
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
use crate::traverse::{CellSpan, Step};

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
    /// ([`exact_test`]) over the cells the scan kept, from the first such
    /// cell on, with what is known of the ray's `entry` into it.
    Transverse {
        /// What is known of the ray's entry into the first kept cell.
        entry: Entry,
    },
}

/// What the exact test after a scan has to look at, in ray order: the
/// transverse cells from the first one on, each exterior cell that follows
/// one (where a ray leaving the solid would cross on the facet), and the
/// runs of empty blocks (after which the ray is outside). The cells in
/// between are exterior and change nothing, so the test needs no second walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pending {
    /// A cell to test (transverse) or to cross (exterior).
    Cell(CellSpan),
    /// Empty blocks: the ray is outside after them.
    EmptyBlocks,
}

/// Walks `ray` (index space) over `[t_min, t_max]` with the fast test.
/// `own_surface` says the ray starts on this grid's surface, so its leading
/// transverse cells are tested on the spot. `pending` is cleared and, for a
/// [`FastShadow::Transverse`] verdict, holds what the exact test needs.
#[allow(clippy::too_many_arguments)]
pub fn fast_scan(
    field: &Field,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    method: Method,
    own_surface: bool,
    pending: &mut Vec<Pending>,
    stats: &mut TraversalStats,
) -> FastShadow {
    pending.clear();
    let Some((t0, t1, start)) = field.walk_span(ray, t_min, t_max) else {
        return FastShadow::Empty;
    };
    let mut w = field.walk_over(ray, t0, t1);
    let classes = field.classes;
    let mut entry = start;
    let mut in_shell = own_surface;
    // the entry into the first transverse cell after the shell
    let mut first: Option<Entry> = None;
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
                if matches!(pending.last(), Some(Pending::Cell(_))) {
                    pending.push(Pending::EmptyBlocks);
                }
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
        let transverse = classes.is_transverse(idx);
        if in_shell {
            if transverse {
                if test_span(field, ray, &span, &mut entry, method, stats).is_some() {
                    return FastShadow::ShellHit;
                }
                w.advance();
                first_step = false;
                continue;
            }
            in_shell = false;
        }
        if transverse {
            if first.is_none() {
                // the step before was exterior; at the first step, what the walk knew
                first = Some(if first_step { start } else { Entry::Outside });
            }
            pending.push(Pending::Cell(span));
            stats.cells_visited += 1;
            w.advance();
        } else {
            if matches!(pending.last(), Some(Pending::Cell(_))) {
                pending.push(Pending::Cell(span));
            }
            // the exterior cells after it change nothing
            stats.cells_visited += w.advance_while(|c| classes.is_plain(c, false)).max(1);
        }
        first_step = false;
    }
    if in_shell && entry.is_inside() {
        // the walk ended in the shell while inside the solid
        return FastShadow::ShellHit;
    }
    match first {
        Some(entry) => FastShadow::Transverse { entry },
        None => FastShadow::Empty,
    }
}

/// The naive test: a full first-hit search along the ray (a ray that ends
/// inside the solid is blocked too, see the module docs).
pub fn naive_blocked(field: &Field, ray: &Ray, t_max: f64, method: Method, stats: &mut TraversalStats) -> bool {
    let Some((t0, t1, start)) = field.walk_span(ray, 0.0, t_max) else {
        return false;
    };
    let (hit, end) = walk_with_end(field, ray, field.walk_over(ray, t0, t1), start, method, stats);
    hit.is_some() || end.is_inside()
}

/// The exact test after [`FastShadow::Transverse`]: whether the surface is
/// crossed in the cells the scan kept (`pending`), given the ray's `entry`
/// into the first; a ray that ends inside the solid is blocked too. The same
/// cell tests and facet crossings as a walk from the first transverse cell
/// on (the cells left out are exterior ones after an exterior one).
pub fn exact_test(
    field: &Field,
    ray: &Ray,
    pending: &[Pending],
    mut entry: Entry,
    method: Method,
    stats: &mut TraversalStats,
) -> bool {
    for p in pending {
        match p {
            Pending::Cell(span) => {
                if test_span(field, ray, span, &mut entry, method, stats).is_some() {
                    return true;
                }
            }
            Pending::EmptyBlocks => entry = Entry::Outside,
        }
    }
    entry.is_inside()
}
