//! The hierarchical walk: a DDA over blocks of cells (see
//! [`MinMaxBlocks`]), and a cell DDA inside each block that straddles the
//! isovalue (Parker et al. 1998; OpenVDB's `LevelSetHDDA`; Open VKL's
//! macrocells). Rays cross empty and full blocks in one step each.
//!
//! The walk yields [`Step`]s in order of increasing `t`: a whole block that
//! is empty or full for the isovalue, or one cell of a block that is not.
//! The cells of a straddling block are walked with a DDA clipped to that
//! block's box, so no cell outside it is ever reported.

use super::dda::{CellSpan, Dda};
use crate::classify::{MinMaxBlocks, BLOCK_CELLS};
use crate::math::{clip_to_box_inv, DVec3, Ray};

/// One step of a hierarchical walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// One or more consecutive blocks whose every cell is exterior (max ≤ iso).
    Empty,
    /// A block whose every cell is interior (min > iso).
    Full,
    /// One cell (global coordinates) of a block that straddles iso.
    Cell(CellSpan),
}

/// A walk along a ray that yields [`Step`]s: the hierarchical
/// [`HierWalk`], or a plain [`Dda`] over cells (a walk of a short span,
/// where the blocks' setup costs more than the empty cells they would skip:
/// every step is a [`Step::Cell`], and a search monomorphised for it has no
/// block branches and no step state to copy).
pub trait Walk {
    /// The current step, or `None` when the walk is over.
    fn current(&self) -> Option<Step>;
    /// Moves to the next step.
    fn advance(&mut self);
    /// Advances past the current cell and the run of cells after it for
    /// which `skip(cell)` holds (see [`HierWalk::advance_while`]); returns
    /// the number of cells left behind.
    fn advance_while(&mut self, skip: impl FnMut([i64; 3]) -> bool) -> u64;
}

impl Walk for HierWalk<'_> {
    #[inline(always)]
    fn current(&self) -> Option<Step> {
        HierWalk::current(self)
    }
    #[inline(always)]
    fn advance(&mut self) {
        HierWalk::advance(self)
    }
    #[inline(always)]
    fn advance_while(&mut self, skip: impl FnMut([i64; 3]) -> bool) -> u64 {
        HierWalk::advance_while(self, skip)
    }
}

impl Walk for Dda {
    #[inline(always)]
    fn current(&self) -> Option<Step> {
        Dda::current(self).map(Step::Cell)
    }
    #[inline(always)]
    fn advance(&mut self) {
        Dda::advance(self)
    }
    #[inline(always)]
    fn advance_while(&mut self, skip: impl FnMut([i64; 3]) -> bool) -> u64 {
        Dda::advance_while(self, skip)
    }
}

/// A resumable hierarchical walk along a ray (index space).
#[derive(Clone, Debug)]
pub struct HierWalk<'b> {
    /// `None`: `outer` walks every cell (no skipping).
    blocks: Option<&'b MinMaxBlocks>,
    /// The walk over blocks (or over cells, without blocks).
    outer: Dda,
    /// The cell walk inside the current straddling block.
    inner: Option<Dda>,
    ray: Ray,
    inv: DVec3,
    cell_dims: [i64; 3],
    iso: f64,
    current: Option<Step>,
}

impl<'b> HierWalk<'b> {
    /// Starts a walk of the `cell_dims` cells along `ray` over `[t_min, t_max]`;
    /// `blocks: None` walks every cell (no skipping). `None` if the ray misses
    /// the grid box.
    pub fn new(
        ray: &Ray,
        cell_dims: [usize; 3],
        blocks: Option<&'b MinMaxBlocks>,
        iso: f64,
        t_min: f64,
        t_max: f64,
    ) -> Option<Self> {
        if cell_dims.contains(&0) {
            return None;
        }
        let hi = DVec3::new(cell_dims[0] as f64, cell_dims[1] as f64, cell_dims[2] as f64);
        let inv = ray.dir.recip();
        let (t0, t1) = clip_to_box_inv(ray, inv, DVec3::ZERO, hi, t_min, t_max)?;
        Some(Self::from_clipped(ray, inv, cell_dims, blocks, iso, t0, t1))
    }

    /// As [`HierWalk::new`] for an interval already inside the grid box,
    /// `inv` the reciprocal of the ray's direction (`ray.dir.recip()`).
    #[inline(always)]
    pub fn from_clipped(
        ray: &Ray,
        inv: DVec3,
        cell_dims: [usize; 3],
        blocks: Option<&'b MinMaxBlocks>,
        iso: f64,
        t0: f64,
        t1: f64,
    ) -> Self {
        let cd = cell_dims.map(|n| n as i64);
        let outer = match blocks {
            None => Dda::in_box(ray, inv, [0; 3], cd, 1.0, t0, t1),
            // the grid's box lies inside the blocks' box: no clipping needed
            Some(b) => Dda::in_box(ray, inv, [0; 3], b.block_dims().map(|n| n as i64), BLOCK_CELLS as f64, t0, t1),
        };
        let mut w = HierWalk { blocks, outer, inner: None, ray: *ray, inv, cell_dims: cd, iso, current: None };
        w.current = match blocks {
            None => w.outer.current().map(Step::Cell),
            Some(b) => w.next_block(b),
        };
        w
    }

    /// The current step, or `None` when the walk is over.
    #[inline(always)]
    pub fn current(&self) -> Option<Step> {
        self.current
    }

    /// Moves to the next step.
    #[inline(always)]
    pub fn advance(&mut self) {
        let Some(blocks) = self.blocks else {
            self.outer.advance();
            self.current = self.outer.current().map(Step::Cell);
            return;
        };
        if let Some(inner) = &mut self.inner {
            inner.advance();
            if let Some(s) = inner.current() {
                self.current = Some(Step::Cell(s));
                return;
            }
            self.current = self.leave_block(blocks);
            return;
        }
        if self.current != Some(Step::Empty) {
            // an empty step already left the outer walk at the next block
            self.outer.advance();
        }
        self.current = self.next_block(blocks);
    }

    /// Advances past the current cell and the run of cells after it, in the
    /// same block, for which `skip(cell)` holds (global cell coordinates);
    /// returns the number of cells left behind. For a walk whose current
    /// step is a block, the same as [`HierWalk::advance`] (and returns 0).
    ///
    /// This is the inner loop of a surface search: cells of one class that
    /// change nothing (exterior cells while outside the solid) are crossed
    /// without building a step for each.
    #[inline(always)]
    pub fn advance_while(&mut self, skip: impl FnMut([i64; 3]) -> bool) -> u64 {
        let Some(blocks) = self.blocks else {
            let n = self.outer.advance_while(skip);
            self.current = self.outer.current().map(Step::Cell);
            return n;
        };
        let Some(inner) = &mut self.inner else {
            self.advance();
            return 0;
        };
        let n = inner.advance_while(skip);
        self.current = match inner.current() {
            Some(s) => Some(Step::Cell(s)),
            None => self.leave_block(blocks),
        };
        n
    }

    /// The step after the cell walk has left its straddling block.
    #[inline(always)]
    fn leave_block(&mut self, blocks: &MinMaxBlocks) -> Option<Step> {
        self.inner = None;
        self.outer.advance();
        self.next_block(blocks)
    }

    /// The step at the outer walk's block: a run of empty blocks is one
    /// step, after which the walk is left standing at the first block after
    /// the run; a straddling block starts the inner walk over its cells.
    #[inline(always)]
    fn next_block(&mut self, blocks: &MinMaxBlocks) -> Option<Step> {
        let mut empty = false;
        loop {
            if self.outer.is_done() {
                return empty.then_some(Step::Empty);
            }
            let b = self.outer.cell();
            let [mn, mx] = blocks.range(b.map(|c| c as usize));
            if (mx as f64) <= self.iso {
                // the whole run of empty blocks in the tight loop
                empty = true;
                let iso = self.iso;
                self.outer.advance_while(|b| (blocks.range(b.map(|c| c as usize))[1] as f64) <= iso);
                continue;
            }
            if empty {
                return Some(Step::Empty);
            }
            if (mn as f64) > self.iso {
                return Some(Step::Full);
            }
            let span = self.outer.current()?;
            let n = BLOCK_CELLS as i64;
            let lo = b.map(|c| c * n);
            let hi = [0, 1, 2].map(|a| (lo[a] + n).min(self.cell_dims[a]));
            let inner = Dda::in_box(&self.ray, self.inv, lo, hi, 1.0, span.t_enter, span.t_exit);
            let first = inner.current();
            self.inner = Some(inner);
            return first.map(Step::Cell);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Grid;

    /// Every cell the flat DDA visits inside a straddling block is visited by
    /// the hierarchical walk, in the same order.
    #[test]
    fn hierarchical_walk_visits_the_straddling_cells_of_the_flat_walk() {
        let n = 30;
        let g = Grid::from_fn([n, n + 3, n - 4], [1.0; 3], [0.0; 3], |i, j, k| {
            let d = ((i as f64 - 14.0).powi(2) + (j as f64 - 16.0).powi(2) + (k as f64 - 12.0).powi(2)).sqrt();
            (9.0 - d) as f32
        })
        .unwrap();
        let blocks = MinMaxBlocks::new(&g);
        let cd = g.cell_dims();
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut compared = 0;
        for _ in 0..500 {
            let o = DVec3::new(rnd() * 50.0 - 10.0, rnd() * 50.0 - 10.0, rnd() * 50.0 - 10.0);
            let d = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
            let ray = Ray::new(o, d);
            let straddles = |c: [usize; 3]| {
                let [mn, mx] = blocks.range(c.map(|x| x / BLOCK_CELLS));
                (mn as f64) <= 0.0 && (mx as f64) > 0.0
            };
            let flat: Vec<[usize; 3]> = Dda::new(&ray, cd, 0.0, f64::INFINITY)
                .map(|d| d.filter(|s| s.t_exit > s.t_enter).map(|s| s.cell).filter(|c| straddles(*c)).collect())
                .unwrap_or_default();
            let mut hier = vec![];
            if let Some(mut w) = HierWalk::new(&ray, cd, Some(&blocks), 0.0, 0.0, f64::INFINITY) {
                while let Some(s) = w.current() {
                    if let Step::Cell(c) = s {
                        if c.t_exit > c.t_enter {
                            hier.push(c.cell);
                        }
                    }
                    w.advance();
                }
            }
            assert_eq!(flat, hier);
            compared += flat.len();
        }
        assert!(compared > 100);
    }
}
