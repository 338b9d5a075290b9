//! Ray–isosurface intersection in the cells of one grid.
//!
//! [`first_hit`] walks the ray through the block hierarchy
//! ([`HierWalk`]: empty and full blocks in one step, the Amanatides–Woo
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
pub mod occlusion;
pub mod walk;

#[cfg(test)]
mod tests;

use std::ops::ControlFlow;

use crate::classify::CellClasses;
use crate::classify::MinMaxBlocks;
use crate::math::{clip_to_box, DVec3, Ray};
use crate::traverse::HierWalk;
use crate::volume::Grid;
use cell::Entry;
pub use crossings::{crossings, Crossing, Crossings};
pub use walk::{FirstCrossing, Search, Visitor};

/// How the surface point is found inside a transverse cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The paper's method (Jones 1997, section 3, equation (2)): the values at
    /// the ray's entry and exit points (bilinear on the cell facets), and a
    /// linear interpolation between them when they straddle `iso`.
    ///
    /// # Accuracy
    /// Misses a crossing when the ray enters and leaves the cell on the same
    /// side of `iso` but dips through the surface inside it (holes at
    /// silhouettes and in thin sheets), and places the hit off the
    /// interpolant's surface by O(h² |f''| / |f'|).
    Linear,
    /// The trilinear interpolant along the ray is a cubic in `t`; its roots
    /// are isolated between the extrema (Marmitt et al. 2004) and the first
    /// one refined to 1e-7 of a cell. Finds every sign change. The default:
    /// on the hydrogen atom at 256² it costs 0.5% more instructions than
    /// `Linear` (callgrind, whole process), see `docs/accuracy.md`.
    #[default]
    Exact,
}

impl std::str::FromStr for Method {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "linear" => Ok(Method::Linear),
            "exact" => Ok(Method::Exact),
            _ => {
                Err(crate::Error::invalid(format!("unknown intersection method {s:?}; expected one of: linear, exact")))
            }
        }
    }
}

/// A crossing of the isosurface by a ray in one grid (the first, from [`first_hit`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f64,
    /// The cell holding the hit.
    pub cell: [usize; 3],
    /// Local coordinates of the hit inside that cell, in [0, 1]³.
    pub local: DVec3,
}

/// Counters of the work done by traversals (summed into render statistics).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalStats {
    /// Cells the DDA stepped through.
    pub cells_visited: u64,
    /// Transverse cells in which an intersection test ran.
    pub cell_tests: u64,
    /// Empty or full blocks crossed in one step.
    pub blocks_skipped: u64,
}

impl std::ops::AddAssign for TraversalStats {
    fn add_assign(&mut self, o: Self) {
        self.cells_visited += o.cells_visited;
        self.cell_tests += o.cell_tests;
        self.blocks_skipped += o.blocks_skipped;
    }
}

/// One surface's view of a grid: the samples, the cell classes for its
/// isovalue and, for empty-space skipping, the grid's min/max blocks.
#[derive(Clone, Copy, Debug)]
pub struct Field<'a> {
    /// The samples.
    pub grid: &'a Grid,
    /// Transverse and interior cells for the isovalue.
    pub classes: &'a CellClasses,
    /// Min/max blocks (`None`: walk every cell).
    pub blocks: Option<&'a MinMaxBlocks>,
    /// With blocks: the index-space box around the blocks that are not empty
    /// for the isovalue ([`MinMaxBlocks::active_bounds`]); `None`: all empty.
    pub active: Option<[DVec3; 2]>,
}

impl<'a> Field<'a> {
    /// The part `[t0, t1]` of `[t_min, t_max]` a walk along `ray` covers, and
    /// what is known of the ray's entry into it. With blocks, the walk starts
    /// where the ray enters the active box: if it crossed part of the grid
    /// before, that part was empty, so it enters from outside. Without
    /// blocks, the part inside the grid's box. `None`: nothing to walk.
    #[inline(always)]
    pub fn walk_span(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<(f64, f64, Entry)> {
        let cd = self.classes.cell_dims();
        let grid_hi = DVec3::new(cd[0] as f64, cd[1] as f64, cd[2] as f64);
        if cd.contains(&0) {
            return None;
        }
        match self.blocks {
            None => {
                let (t0, t1) = clip_to_box(ray, DVec3::ZERO, grid_hi, t_min, t_max)?;
                Some((t0, t1, Entry::Unknown))
            }
            Some(_) => {
                // the active box lies inside the grid's box
                let [lo, hi] = self.active?;
                let (t0, t1) = clip_to_box(ray, lo, hi, t_min, t_max)?;
                // entering the active box after crossing part of the grid
                // means having crossed empty blocks only
                let entry = if t0 > t_min {
                    match clip_to_box(ray, DVec3::ZERO, grid_hi, t_min, t_max) {
                        Some((t_grid, _)) if t0 > t_grid => Entry::Outside,
                        _ => Entry::Unknown,
                    }
                } else {
                    Entry::Unknown
                };
                Some((t0, t1, entry))
            }
        }
    }

    /// The hierarchical walk over `[t0, t1]` from [`Field::walk_span`],
    /// built where the caller binds it (a walk is a few hundred bytes, and
    /// moving it out of an `Option` cost a copy per ray).
    #[inline(always)]
    pub fn walk_over(&self, ray: &Ray, t0: f64, t1: f64) -> HierWalk<'a> {
        HierWalk::from_clipped(ray, self.classes.cell_dims(), self.blocks, self.classes.iso(), t0, t1)
    }
}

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
    match search.walk(&mut field.walk_over(ray, t0, t1), &mut FirstCrossing { entry }) {
        ControlFlow::Break(hit) => Some(hit),
        ControlFlow::Continue(()) => None,
    }
}
