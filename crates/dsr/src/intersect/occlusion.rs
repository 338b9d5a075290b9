//! Whether a ray segment is blocked by the surface of one field: the full
//! first-hit search, and the walk of the paper's fast occlusion test (Jones
//! 1997, section 4) with the exact pass that may follow it. Which of them a
//! shadow ray gets, and what each verdict counts as, is decided in
//! [`crate::render::shadow`].
//!
//! # The scan
//! [`Search::scan`] walks the ray with the classification bits only:
//! * an **interior** cell or a full block on the way: the ray has entered
//!   the solid (all eight corners are above iso and trilinear interpolation
//!   is a convex combination);
//! * no interior and no transverse cell: the ray is clear of the surface;
//! * transverse cells but no interior one: only the cell test can tell, and
//!   the scan keeps what it needs ([`Pending`]), so that
//!   [`Search::exact_pass`] needs no second walk.
//!
//! A ray that starts on this field's surface starts in the transverse cells
//! that hold it (its *shell*); those are tested on the spot, as the scan
//! passes them, with the same cell test the exact pass would run.
//!
//! # Rays that end inside the solid
//! A ray that reaches the end of its segment, or leaves the grid, while
//! inside the solid counts as blocked, in every test here: the solid is taken
//! to be closed by the grid's box. So does a ray that enters a no-data cell
//! (a NaN corner) from inside the solid: for shadows, the solid is closed at
//! the edge of the data too (camera rays see it open: no surface there).
//! This is what the interior-cell rule implies, and it keeps the scan and
//! the full search identical.

use std::ops::ControlFlow;

use super::cell::Entry;
use super::field::FLAT_WALK_CELLS;
use super::walk::{FirstCrossing, Search, Visitor};
use crate::traverse::CellSpan;

/// What the scan of one ray through one field concluded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scan {
    /// Met an interior cell or a full block: blocked.
    Interior,
    /// The surface was crossed inside the ray's starting shell (or the ray
    /// ended there inside the solid): blocked.
    ShellHit,
    /// Met neither interior nor transverse cells (after the shell): clear.
    Empty,
    /// Met transverse cells but no interior one: [`Search::exact_pass`]
    /// over the kept cells decides.
    Transverse(ExactFrom),
}

/// Where the exact pass after a [`Scan::Transverse`] starts: what is known
/// of the ray's entry into the first kept cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactFrom(Entry);

/// What the exact pass after a scan has to look at, in ray order: the
/// transverse cells from the first one on, each exterior cell that follows
/// one or a no-data cell (where a ray leaving the solid would cross on the
/// facet), the no-data cells, and the runs of empty blocks (after which the
/// ray is outside). The cells in between are exterior and change nothing, so
/// the pass needs no second walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pending {
    /// A cell to test (transverse) or to cross (exterior).
    Cell(CellSpan),
    /// Empty blocks: the ray is outside after them.
    EmptyBlocks,
    /// A no-data cell: blocked if the ray is inside when it gets there;
    /// nothing known of its side after it.
    NoData,
}

impl Search<'_> {
    /// The full search: whether the surface is crossed for `t` in
    /// `[t_min, t_max]`, or the ray ends inside the solid.
    pub fn blocked(&mut self, t_min: f64, t_max: f64) -> bool {
        let field = self.field;
        let Some((t0, t1, entry)) = field.walk_span(self.ray, self.inv, t_min, t_max) else {
            return false;
        };
        let mut first = FirstCrossing::new(entry);
        self.walk_between(t0, t1, FLAT_WALK_CELLS, &mut first).is_break()
            || first.entry.is_inside()
            || first.inside_at_no_data
    }

    /// The fast test's scan over `[t_min, t_max]` (see the module docs).
    /// `own_surface` says the ray starts on this field's surface, so its
    /// leading transverse cells are tested on the spot. `pending` is cleared
    /// and, for a [`Scan::Transverse`] verdict, holds what the exact pass needs.
    pub fn scan(&mut self, t_min: f64, t_max: f64, own_surface: bool, pending: &mut Vec<Pending>) -> Scan {
        pending.clear();
        let field = self.field;
        let Some((t0, t1, start)) = field.walk_span(self.ray, self.inv, t_min, t_max) else {
            return Scan::Empty;
        };
        let mut scan = Scanner { pending, entry: start, in_shell: own_surface, first: None, before: start };
        if let ControlFlow::Break(verdict) = self.walk_between(t0, t1, FLAT_WALK_CELLS, &mut scan) {
            return verdict;
        }
        if scan.in_shell && scan.entry.is_inside() {
            // the walk ended in the shell while inside the solid
            return Scan::ShellHit;
        }
        match scan.first {
            Some(entry) => Scan::Transverse(ExactFrom(entry)),
            None => Scan::Empty,
        }
    }

    /// The exact pass after [`Scan::Transverse`]: whether the surface is
    /// crossed in the cells the scan kept (`pending`), from `from`; a ray
    /// that ends inside the solid is blocked too. The same cell tests and
    /// facet crossings as a walk from the first transverse cell on (the
    /// cells left out are exterior ones after an exterior one).
    pub fn exact_pass(&mut self, pending: &[Pending], from: ExactFrom) -> bool {
        let ExactFrom(mut entry) = from;
        for p in pending {
            match p {
                Pending::Cell(span) => {
                    if self.test_cell(span, &mut entry).is_some() {
                        return true;
                    }
                }
                Pending::EmptyBlocks => entry = Entry::Outside,
                Pending::NoData => {
                    if entry.is_inside() {
                        return true;
                    }
                    entry = Entry::Unknown;
                }
            }
        }
        entry.is_inside()
    }
}

/// The scan's visitor.
struct Scanner<'p> {
    pending: &'p mut Vec<Pending>,
    /// The entry value carried through the shell.
    entry: Entry,
    in_shell: bool,
    /// The entry into the first transverse cell after the shell.
    first: Option<Entry>,
    /// What is known of the entry into the next step, while nothing is kept:
    /// what the walk knew at its first step, then what the last step left.
    before: Entry,
}

impl Scanner<'_> {
    /// Whether the last thing kept is a cell (so that what follows matters).
    #[inline(always)]
    fn after_kept_cell(&self) -> bool {
        matches!(self.pending.last(), Some(Pending::Cell(_) | Pending::NoData))
    }
}

impl Visitor for Scanner<'_> {
    type Break = Scan;

    #[inline(always)]
    fn full(&mut self, search: &mut Search) -> ControlFlow<Scan> {
        search.stats.blocks_skipped += 1;
        ControlFlow::Break(Scan::Interior)
    }

    #[inline(always)]
    fn empty(&mut self, search: &mut Search) -> ControlFlow<Scan> {
        search.stats.blocks_skipped += 1;
        self.in_shell = false;
        if self.after_kept_cell() {
            self.pending.push(Pending::EmptyBlocks);
        }
        self.before = Entry::Outside;
        ControlFlow::Continue(())
    }

    #[inline(always)]
    fn plain(&mut self, search: &mut Search, span: &CellSpan, interior: bool) -> ControlFlow<Scan> {
        if interior {
            search.stats.cells_visited += 1;
            return ControlFlow::Break(Scan::Interior);
        }
        self.in_shell = false;
        if self.after_kept_cell() {
            self.pending.push(Pending::Cell(*span));
        }
        self.before = Entry::Outside;
        // the engine crosses the exterior cells after it
        ControlFlow::Continue(())
    }

    #[inline(always)]
    fn transverse(&mut self, search: &mut Search, span: &CellSpan) -> ControlFlow<Scan> {
        if self.in_shell {
            search.stats.cells_visited += 1;
            if search.test_transverse(span, &mut self.entry).is_some() {
                return ControlFlow::Break(Scan::ShellHit);
            }
        } else {
            if self.first.is_none() {
                // what the step before left (exterior or no-data), or, at
                // the first step, what the walk knew
                self.first = Some(self.before);
            }
            self.pending.push(Pending::Cell(*span));
            search.stats.cells_visited += 1;
        }
        self.before = Entry::Outside;
        ControlFlow::Continue(())
    }

    #[inline(always)]
    fn no_data(&mut self, search: &mut Search, _span: &CellSpan) -> ControlFlow<Scan> {
        search.stats.cells_visited += 1;
        if self.in_shell {
            // the full search's rule: entering no data from inside is blocked
            if self.entry.is_inside() {
                return ControlFlow::Break(Scan::ShellHit);
            }
            self.in_shell = false;
        }
        if self.first.is_some() {
            self.pending.push(Pending::NoData);
        }
        self.before = Entry::Unknown;
        ControlFlow::Continue(())
    }
}
