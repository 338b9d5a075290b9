//! The walk engine: one search context and one visitor-style walk that the
//! first-hit search, the crossings iterator and the shadow scans share.
//!
//! A [`Search`] bundles what travels together through a surface search: the
//! [`Field`], the index-space ray, the cell test [`Method`] and the work
//! counters. [`Search::walk`] runs the hierarchical walk
//! ([`HierWalk`]) and hands each step to a
//! [`Visitor`], classified the way the paper's bit test classifies cells
//! (Jones 1997, section 3): an empty or a full block, a plain cell (exterior
//! or interior, no surface in it), a transverse cell, or a no-data cell (a
//! NaN corner, see [`crate::classify`]). The visitor decides
//! what a step means (a hit, an occluded shadow ray, a cell kept for later)
//! and whether the walk goes on; the engine does the stepping, including the
//! tight loop over a run of plain cells of one class.
//!
//! Everything is in the grid's index space.

use std::ops::ControlFlow;

use super::cell::{self, CellResult, Entry};
use super::field::Field;
use super::hit::{Hit, TraversalStats};
use super::method::Method;
use crate::math::{clamp_unit, DVec3, Ray};
use crate::traverse::{CellSpan, HierWalk, Step, Walk};
use crate::volume::cell_cache::CellCache;
use crate::volume::sample::cell_corners;

/// What a surface search along one ray through one field carries: the field,
/// the ray (index space), the cell test and the counters it adds to.
#[derive(Debug)]
pub struct Search<'a> {
    /// The samples and cell classes.
    pub field: &'a Field<'a>,
    /// The ray, in the field's index space.
    pub ray: &'a Ray,
    /// How transverse cells are tested.
    pub method: Method,
    /// Work counters, added to.
    pub stats: &'a mut TraversalStats,
    /// The reciprocal of the ray's direction, per axis (`ray.dir.recip()`),
    /// computed once for the clips and the DDA.
    pub inv: DVec3,
    /// Where the cell tests read corner values through, if anywhere
    /// ([`Search::with_corner_cache`]).
    pub corners: Option<&'a mut CornerCache>,
}

/// The corner values of the cells tested last ([`cell_corners`]), shared
/// by the searches of one tracer.
pub type CornerCache = CellCache<[f64; 8]>;

/// What a walk asks of its user at each step. Each hook returns
/// `ControlFlow::Break` to end the walk with a value, or `Continue` to go on.
///
/// The engine moves past a step only after its hook returned `Continue`, so
/// a walk that broke stands at the step it broke on: a caller that resumes
/// it decides whether to repeat that step or to [`HierWalk::advance`] first.
pub trait Visitor {
    /// The value a walk ends with.
    type Break;
    /// A run of empty blocks (every cell exterior).
    fn empty(&mut self, search: &mut Search) -> ControlFlow<Self::Break>;
    /// A full block (every cell interior).
    fn full(&mut self, search: &mut Search) -> ControlFlow<Self::Break>;
    /// A cell with no surface in it, `interior` or exterior. After
    /// `Continue`, the engine crosses it and the run of cells of the same
    /// class after it in one tight loop, counting them as visited.
    fn plain(&mut self, search: &mut Search, span: &CellSpan, interior: bool) -> ControlFlow<Self::Break>;
    /// A transverse cell (the surface may cross it).
    fn transverse(&mut self, search: &mut Search, span: &CellSpan) -> ControlFlow<Self::Break>;
    /// A no-data cell (a NaN corner): no surface in it, and nothing known of
    /// the side of the surface the ray is on when it leaves it.
    fn no_data(&mut self, search: &mut Search, span: &CellSpan) -> ControlFlow<Self::Break>;
}

impl<'a> Search<'a> {
    /// A search along `ray` (index space) through `field` by `method`, adding to `stats`.
    #[inline(always)]
    pub fn new(field: &'a Field<'a>, ray: &'a Ray, method: Method, stats: &'a mut TraversalStats) -> Self {
        Search { field, ray, method, stats, inv: ray.dir.recip(), corners: None }
    }

    /// This search, its cell tests reading corner values through `cache`
    /// (the same values, read once for neighbouring rays).
    #[inline(always)]
    pub fn with_corner_cache(self, cache: &'a mut CornerCache) -> Self {
        Search { corners: Some(cache), ..self }
    }

    /// The corner values of `cell`, through the corner cache if there is one.
    #[inline(always)]
    pub fn corners(&mut self, cell: [usize; 3]) -> [f64; 8] {
        let grid = self.field.grid;
        match &mut self.corners {
            Some(cache) => *cache.get(grid, cell, |v| *v = cell_corners(grid, cell)),
            None => cell_corners(grid, cell),
        }
    }

    /// The walk along the ray over `[t_min, t_max]` ([`Field::walk_span`]),
    /// and what is known of the ray's entry into its first step; `None`:
    /// nothing to walk.
    #[inline(always)]
    pub fn start(&self, t_min: f64, t_max: f64) -> Option<(HierWalk<'a>, Entry)> {
        let (t0, t1, entry) = self.field.walk_span(self.ray, self.inv, t_min, t_max)?;
        Some((self.field.walk_over(self.ray, self.inv, t0, t1), entry))
    }

    /// Runs the walk over `[t0, t1]` (from [`Field::walk_span`]) to its
    /// end, or until `visitor` breaks: cell by cell when
    /// [`Field::walks_flat`] says so for `flat_cells`, else over the blocks.
    /// The same steps and verdicts either way, for the blocks' cells.
    #[inline(always)]
    pub fn walk_between<V: Visitor>(
        &mut self,
        t0: f64,
        t1: f64,
        flat_cells: f64,
        visitor: &mut V,
    ) -> ControlFlow<V::Break> {
        let (field, ray) = (self.field, self.ray);
        if field.walks_flat(ray, t0, t1, flat_cells) {
            self.walk(&mut field.cell_walk(ray, self.inv, t0, t1), visitor)
        } else {
            self.walk(&mut field.block_walk(ray, self.inv, t0, t1), visitor)
        }
    }

    /// Runs `w` to its end, or until `visitor` breaks (see [`Visitor`]).
    #[inline(always)]
    pub fn walk<W: Walk, V: Visitor>(&mut self, w: &mut W, visitor: &mut V) -> ControlFlow<V::Break> {
        let classes = self.field.classes;
        while let Some(step) = w.current() {
            match step {
                Step::Cell(span) => {
                    let idx = classes.cell_index(span.cell);
                    if classes.is_transverse_or_no_data(idx) {
                        if classes.is_no_data(idx) {
                            visitor.no_data(self, &span)?;
                        } else {
                            visitor.transverse(self, &span)?;
                        }
                        w.advance();
                    } else {
                        let interior = classes.is_interior(idx);
                        visitor.plain(self, &span, interior)?;
                        // the cells after it of its class change nothing
                        self.stats.cells_visited += w.advance_while(|c| classes.is_plain(c, interior));
                    }
                }
                Step::Empty => {
                    visitor.empty(self)?;
                    w.advance();
                }
                Step::Full => {
                    visitor.full(self)?;
                    w.advance();
                }
            }
        }
        ControlFlow::Continue(())
    }

    /// One cell of the walk: the paper's bit test, then the first crossing
    /// by the cell test in a transverse cell, given `entry`, which is
    /// updated for the next cell (to [`Entry::Unknown`] after a no-data cell).
    #[inline]
    pub fn test_cell(&mut self, span: &CellSpan, entry: &mut Entry) -> Option<f64> {
        self.stats.cells_visited += 1;
        let classes = self.field.classes;
        let idx = classes.cell_index(span.cell);
        if !classes.is_transverse_or_no_data(idx) {
            return plain_crossing(entry, classes.is_interior(idx), span.t_enter);
        }
        if classes.is_no_data(idx) {
            *entry = Entry::Unknown;
            return None;
        }
        self.test_transverse(span, entry).map(|(t, _)| t)
    }

    /// The cell test in transverse cell `span`: its first crossing (the ray
    /// parameter, and whether the ray goes inside there), given `entry`;
    /// without one, `entry` becomes the exit value.
    #[inline(always)]
    pub fn test_transverse(&mut self, span: &CellSpan, entry: &mut Entry) -> Option<(f64, bool)> {
        self.stats.cell_tests += 1;
        let corners = self.corners(span.cell);
        match cell::intersect_cell(&corners, span, self.ray, self.field.classes.iso(), self.method, *entry) {
            CellResult::Hit { t, entering } => Some((t, entering)),
            CellResult::Miss(exit) => {
                *entry = Entry::Value(exit);
                None
            }
        }
    }

    /// The [`Hit`] at parameter `t` in `cell`, where the ray goes inside
    /// if `entering`.
    #[inline]
    pub fn hit_at(&self, cell: [usize; 3], t: f64, entering: bool) -> Hit {
        let c = DVec3::new(cell[0] as f64, cell[1] as f64, cell[2] as f64);
        let local = clamp_unit(self.ray.at(t) - c);
        Hit { t, cell, local, entering }
    }
}

/// A plain cell (not transverse), entered with `entry` at `t_enter`: where
/// the surface was crossed on its entry facet, if it was; updates `entry`.
///
/// Every point of an interior cell, its facets included, is above iso (and
/// of an exterior one at most iso): a ray that reaches it from the other
/// side crossed the surface on the shared facet, even when rounding put the
/// last transverse cell's exit value on the wrong side (a surface lying
/// exactly on a plane of samples).
#[inline(always)]
pub fn plain_crossing(entry: &mut Entry, interior: bool, t_enter: f64) -> Option<f64> {
    let crossed = match *entry {
        Entry::Value(v) => (v > 0.0) != interior,
        Entry::Outside => interior,
        Entry::Inside => !interior,
        Entry::Unknown => false,
    };
    *entry = if interior { Entry::Inside } else { Entry::Outside };
    crossed.then_some(t_enter)
}

/// The visitor of the first-hit search: carries the entry value from step to
/// step and breaks at the first crossing. A no-data cell is crossed without
/// a hit, whichever side the ray was on, and the ray leaves it with
/// [`Entry::Unknown`].
#[derive(Clone, Copy, Debug)]
pub struct FirstCrossing {
    /// What is known of the entry into the current step; at the end of a
    /// walk without a crossing, whether the ray ends inside the solid.
    pub entry: Entry,
    /// Whether the ray entered a no-data cell from inside the solid (which
    /// a shadow ray counts as blocked, see [`crate::intersect::occlusion`]).
    pub inside_at_no_data: bool,
}

impl FirstCrossing {
    /// The visitor for a walk entered with `entry`.
    #[inline(always)]
    pub fn new(entry: Entry) -> Self {
        Self { entry, inside_at_no_data: false }
    }
}

impl Visitor for FirstCrossing {
    type Break = Hit;

    #[inline(always)]
    fn empty(&mut self, search: &mut Search) -> ControlFlow<Hit> {
        search.stats.blocks_skipped += 1;
        self.entry = Entry::Outside;
        ControlFlow::Continue(())
    }

    #[inline(always)]
    fn full(&mut self, search: &mut Search) -> ControlFlow<Hit> {
        search.stats.blocks_skipped += 1;
        self.entry = Entry::Inside;
        ControlFlow::Continue(())
    }

    #[inline(always)]
    fn plain(&mut self, search: &mut Search, span: &CellSpan, interior: bool) -> ControlFlow<Hit> {
        match plain_crossing(&mut self.entry, interior, span.t_enter) {
            Some(t) => {
                search.stats.cells_visited += 1;
                ControlFlow::Break(search.hit_at(span.cell, t, interior))
            }
            None => ControlFlow::Continue(()),
        }
    }

    #[inline(always)]
    fn transverse(&mut self, search: &mut Search, span: &CellSpan) -> ControlFlow<Hit> {
        search.stats.cells_visited += 1;
        match search.test_transverse(span, &mut self.entry) {
            Some((t, entering)) => ControlFlow::Break(search.hit_at(span.cell, t, entering)),
            None => ControlFlow::Continue(()),
        }
    }

    #[inline(always)]
    fn no_data(&mut self, search: &mut Search, _span: &CellSpan) -> ControlFlow<Hit> {
        search.stats.cells_visited += 1;
        self.inside_at_no_data |= self.entry.is_inside();
        self.entry = Entry::Unknown;
        ControlFlow::Continue(())
    }
}
