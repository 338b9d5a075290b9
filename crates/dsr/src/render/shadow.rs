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
//! # Translucent and clipped surfaces
//! A translucent surface (opacity α below 1) lets `1 − α` of the light
//! through at each crossing: the crossings along the shadow ray are
//! counted exactly ([`crate::intersect::crossings()`]), in both modes, so
//! fast and naive still agree. A clipped opaque surface gets the test
//! above over the part of the ray its clips keep, blocked too where the ray
//! crosses a cap (it enters or leaves that part inside the solid); where
//! an end of that part is on a clip without caps, the solid is open there,
//! and only a crossing of the surface blocks (exactly, in both modes).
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

/// The fast test of `search`'s ray over `(t_min, t_max)`; `own_surface`: the
/// ray starts on this grid's surface (at `t_min`). `pending` is scratch
/// space, reused across rays.
pub fn fast_test(
    mut search: Search,
    t_min: f64,
    t_max: f64,
    own_surface: bool,
    pending: &mut Vec<Pending>,
) -> FastShadow {
    match search.scan(t_min, t_max, own_surface, pending) {
        Scan::Interior => FastShadow::Interior,
        Scan::ShellHit => FastShadow::ShellHit,
        Scan::Empty => FastShadow::Empty,
        Scan::Transverse(from) => FastShadow::Exact { blocked: search.exact_pass(pending, from) },
    }
}

/// The naive test: a full first-hit search along the ray over `(t_min, t_max)`
/// (a ray that ends inside the solid is blocked too, see the module docs).
pub fn naive_blocked(mut search: Search, t_min: f64, t_max: f64) -> bool {
    search.blocked(t_min, t_max)
}
