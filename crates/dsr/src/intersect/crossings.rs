//! Every crossing of the isosurface along a ray, in order: the walk of
//! [`first_hit`](super::first_hit), carried on past each hit.
//!
//! Each crossing says whether the ray goes inside there (inside means a
//! value above iso) or leaves. The entry value is carried from cell to cell
//! as in the first-hit search (Jones 1997, section 3: the exit of one cell is
//! the entry of the next), so a crossing on a facet shared by two cells is
//! found in one of them only, and crossings alternate: entering, leaving,
//! entering, …
//!
//! A ray that starts inside the solid has a leaving crossing first; what is
//! known at the start is what [`Field::walk_span`] knows (nothing, inside the
//! active box), so the first transverse cell's own value decides.
//!
//! # Accuracy
//! With [`Method::Exact`] every sign change of the trilinear interpolant
//! along the ray is found, up to three in one cell (the interpolant along a
//! ray is a cubic), each refined as [`first_hit`](super::first_hit) refines
//! its hit, and the first crossing is `first_hit`'s hit bit for bit. A root
//! where the interpolant only touches iso without changing side is no
//! crossing. With [`Method::Linear`] a cell holds at most one crossing, where
//! the paper's method sees one (its ends on opposite sides).
//!
//! A walk crosses an empty or full block without looking at its cells:
//! every sample of a full block is above iso, so the cell before it was left
//! inside. Only a rounding of that cell's exit value onto the other side
//! (within an ulp of iso) could hide a crossing there, as it does for
//! `first_hit`.

use std::ops::ControlFlow;

use super::cell::{self, Entry};
use super::field::Field;
use super::hit::{Hit, TraversalStats};
use super::method::Method;
use super::walk::{plain_crossing, Search, Visitor};
use crate::math::Ray;
use crate::traverse::{CellSpan, HierWalk};

/// One crossing of the isosurface along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Where it is.
    pub hit: Hit,
    /// Whether the ray goes inside the solid there (`false`: it leaves).
    pub entering: bool,
}

/// Iterator over the crossings along a ray, in increasing `t` (see the module docs).
#[derive(Debug)]
pub struct Crossings<'a> {
    search: Search<'a>,
    /// `None` once the walk is over (or there was nothing to walk).
    walk: Option<HierWalk<'a>>,
    visitor: AllCrossings,
}

/// Every crossing of `iso` along `ray` (index space) with `t` in
/// `[t_min, t_max]`, in order, by `method`; the walk's work is added to
/// `stats` as the iterator runs.
pub fn crossings<'a>(
    field: &'a Field<'a>,
    ray: &'a Ray,
    t_min: f64,
    t_max: f64,
    method: Method,
    stats: &'a mut TraversalStats,
) -> Crossings<'a> {
    Search::new(field, ray, method, stats).crossings(t_min, t_max)
}

impl<'a> Search<'a> {
    /// Every crossing along this search's ray with `t` in `[t_min, t_max]`.
    pub fn crossings(self, t_min: f64, t_max: f64) -> Crossings<'a> {
        let (walk, entry) = match self.field.walk_span(self.ray, self.inv, t_min, t_max) {
            Some((t0, t1, entry)) => (Some(self.field.walk_over(self.ray, self.inv, t0, t1)), entry),
            None => (None, Entry::Unknown),
        };
        let visitor = AllCrossings { entry, kept: [None; 2], next: 2, resume_past: false };
        Crossings { search: self, walk, visitor }
    }
}

impl Iterator for Crossings<'_> {
    type Item = Crossing;

    fn next(&mut self) -> Option<Crossing> {
        if let Some(c) = self.visitor.pop() {
            return Some(c);
        }
        let w = self.walk.as_mut()?;
        if std::mem::take(&mut self.visitor.resume_past) {
            // the walk broke on a transverse cell whose crossings are all out
            w.advance();
        }
        match self.search.walk(w, &mut self.visitor) {
            ControlFlow::Break(c) => Some(c),
            ControlFlow::Continue(()) => {
                self.walk = None;
                None
            }
        }
    }
}

/// The visitor behind [`Crossings`]: the first-hit visitor
/// ([`FirstCrossing`](super::FirstCrossing)) that keeps the later crossings
/// of a transverse cell for the next calls.
#[derive(Clone, Copy, Debug)]
struct AllCrossings {
    entry: Entry,
    /// The later crossings of the last transverse cell that had any.
    kept: [Option<Crossing>; 2],
    /// How many of them were yielded.
    next: usize,
    /// Whether the walk stands at a cell whose crossings were taken.
    resume_past: bool,
}

impl AllCrossings {
    /// The next crossing kept from the last transverse cell, if any is left.
    fn pop(&mut self) -> Option<Crossing> {
        let c = *self.kept.get(self.next)?;
        self.next += 1;
        c
    }
}

impl Visitor for AllCrossings {
    type Break = Crossing;

    fn empty(&mut self, search: &mut Search) -> ControlFlow<Crossing> {
        search.stats.blocks_skipped += 1;
        self.entry = Entry::Outside;
        ControlFlow::Continue(())
    }

    fn full(&mut self, search: &mut Search) -> ControlFlow<Crossing> {
        search.stats.blocks_skipped += 1;
        self.entry = Entry::Inside;
        ControlFlow::Continue(())
    }

    fn plain(&mut self, search: &mut Search, span: &CellSpan, interior: bool) -> ControlFlow<Crossing> {
        match plain_crossing(&mut self.entry, interior, span.t_enter) {
            // the walk repeats this cell when resumed, and crosses it then
            Some(t) => {
                search.stats.cells_visited += 1;
                ControlFlow::Break(Crossing { hit: search.hit_at(span.cell, t, interior), entering: interior })
            }
            None => ControlFlow::Continue(()),
        }
    }

    fn transverse(&mut self, search: &mut Search, span: &CellSpan) -> ControlFlow<Crossing> {
        search.stats.cells_visited += 1;
        search.stats.cell_tests += 1;
        let corners = search.corners(span.cell);
        let found =
            cell::cell_crossings(&corners, span, search.ray, search.field.classes.iso(), search.method, self.entry);
        self.entry = Entry::Value(found.exit);
        if found.len == 0 {
            return ControlFlow::Continue(());
        }
        let crossing = |k: usize| Crossing {
            hit: search.hit_at(span.cell, found.t[k], found.entering[k]),
            entering: found.entering[k],
        };
        self.kept = [1, 2].map(|k| (k < found.len).then(|| crossing(k)));
        self.next = 0;
        self.resume_past = true;
        ControlFlow::Break(crossing(0))
    }

    fn no_data(&mut self, search: &mut Search, _span: &CellSpan) -> ControlFlow<Crossing> {
        search.stats.cells_visited += 1;
        self.entry = Entry::Unknown;
        ControlFlow::Continue(())
    }
}
