//! Shadow rays: which occlusion test a shadow ray gets, the paper's fast test
//! (Jones 1997, section 4) or the naive first-hit search it is compared with,
//! and what each verdict counts as. The walks themselves are in
//! [`crate::intersect::occlusion`].
//!
//! # The fast test
//! A shadow ray is walked through the cells of each surface's grid using the
//! classification bits computed once per (volume, iso):
//! * an **interior** cell (or a full block) on the way means occluded at once;
//! * a ray that meets **no interior and no transverse** cell is lit with no
//!   further test;
//! * only a ray that met a transverse cell and no interior cell gets the
//!   exact surface test, the cell test of [`first_hit`](crate::intersect::first_hit) from the first such
//!   cell on, over the cells the scan kept (no second walk).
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
//! to be closed by the grid's box (see [`crate::intersect::occlusion`]).

pub use crate::intersect::occlusion::Pending;
use crate::intersect::occlusion::Scan;
use crate::intersect::Search;

/// What the fast test of one shadow ray through one grid concluded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FastShadow {
    /// Met an interior cell or a full block: occluded.
    Interior,
    /// The surface was crossed inside the ray's starting shell: occluded.
    ShellHit,
    /// Met neither interior nor transverse cells (after the shell): lit by this grid.
    Empty,
    /// Met transverse cells but no interior one: the exact test decided.
    Exact {
        /// Whether it found the ray blocked.
        blocked: bool,
    },
}

/// The fast test of `search`'s ray over `(0, t_max)`; `own_surface`: the ray
/// starts on this grid's surface. `pending` is scratch space, reused across rays.
pub fn fast_test(mut search: Search, t_max: f64, own_surface: bool, pending: &mut Vec<Pending>) -> FastShadow {
    match search.scan(0.0, t_max, own_surface, pending) {
        Scan::Interior => FastShadow::Interior,
        Scan::ShellHit => FastShadow::ShellHit,
        Scan::Empty => FastShadow::Empty,
        Scan::Transverse(from) => FastShadow::Exact { blocked: search.exact_pass(pending, from) },
    }
}

/// The naive test: a full first-hit search along the ray over `(0, t_max)`
/// (a ray that ends inside the solid is blocked too, see the module docs).
pub fn naive_blocked(mut search: Search, t_max: f64) -> bool {
    search.blocked(0.0, t_max)
}
