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
pub use walk::{FirstCrossing, Search, Visitor};

/// The first crossing of `iso` along `ray` (index space) with `t` in `[t_min, t_max]`.
pub fn first_hit(
    field: &Field,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    method: Method,
    stats: &mut TraversalStats,
) -> Option<Hit> {
    let mut search = Search::new(field, ray, method, stats);
    let (t0, t1, entry) = field.walk_span(ray, t_min, t_max)?;
    match search.walk(&mut field.walk_over(ray, t0, t1), &mut FirstCrossing::new(entry)) {
        ControlFlow::Break(hit) => Some(hit),
        ControlFlow::Continue(()) => None,
    }
}

/// As [`first_hit`], for `[t_min, t_max]` from a conservative bound of
/// where the surfaces lie along the ray (the camera bound): the same hit,
/// found with the walk suited to such spans ([`Field::walk_over_bounded`]).
pub fn first_hit_bounded(
    field: &Field,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    method: Method,
    stats: &mut TraversalStats,
) -> Option<Hit> {
    let mut search = Search::new(field, ray, method, stats);
    let (t0, t1, entry) = field.walk_span(ray, t_min, t_max)?;
    match search.walk(&mut field.walk_over_bounded(ray, t0, t1), &mut FirstCrossing::new(entry)) {
        ControlFlow::Break(hit) => Some(hit),
        ControlFlow::Continue(()) => None,
    }
}
