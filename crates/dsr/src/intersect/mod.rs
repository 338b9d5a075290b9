//! Ray–isosurface intersection in the cells of one grid.
//!
//! [`first_hit`] walks the ray through the block hierarchy
//! ([`HierWalk`](crate::traverse::HierWalk): empty and full blocks in one step, the Amanatides–Woo
//! DDA in the blocks that straddle iso), skips non-transverse cells with the
//! paper's bit test (Jones 1997, section 3), and asks
//! [`cell::intersect_cell`] for the first crossing of `iso` inside each
//! transverse cell, by the chosen [`Method`]. [`crossings()`] walks the same
//! way and yields every crossing, entering and leaving; the shadow tests in
//! [`occlusion`] walk the same way too. The one walk they share is
//! [`Search::walk`] ([`walk`]).
//!
//! Everything here is in the grid's **index space**; `t` is the ray
//! parameter, which is the same in world space (see [`crate::math`]).

pub mod cell;
pub mod crossings;
mod field;
mod hit;
mod method;
pub mod occlusion;
pub mod walk;

#[cfg(test)]
mod tests;

use std::ops::ControlFlow;

use crate::math::Ray;
pub use crossings::{crossings, Crossing, Crossings};
pub use field::{Field, FLAT_BOUNDED_WALK_CELLS, FLAT_WALK_CELLS};
pub use hit::{Hit, TraversalStats};
pub use method::Method;
pub use walk::{CornerCache, FirstCrossing, Search, Visitor};

/// The first crossing of `iso` along `ray` (index space) with `t` in `[t_min, t_max]`.
pub fn first_hit(
    field: &Field,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    method: Method,
    stats: &mut TraversalStats,
) -> Option<Hit> {
    let search = Search::new(field, ray, method, stats);
    first_hit_walked_flat_below(search, (t_min, t_max), FLAT_WALK_CELLS)
}

/// [`first_hit`] of `search` over `span`, walking cell by cell a span shorter than
/// `flat_cells` cells ([`FLAT_WALK_CELLS`] for any span; for one that a
/// conservative bound of where the surfaces lie has cut to the data, as
/// the camera bound does, [`FLAT_BOUNDED_WALK_CELLS`]: the same hit, found
/// with the walk suited to the span). Out of line: inlined into the
/// tracer's search it cost 3% more instructions per camera ray.
#[inline(never)]
pub(crate) fn first_hit_walked_flat_below(mut search: Search, span: (f64, f64), flat_cells: f64) -> Option<Hit> {
    let (t0, t1, entry) = search.field.walk_span(search.ray, search.inv, span.0, span.1)?;
    match search.walk_between(t0, t1, flat_cells, &mut FirstCrossing::new(entry)) {
        ControlFlow::Break(hit) => Some(hit),
        ControlFlow::Continue(()) => None,
    }
}
