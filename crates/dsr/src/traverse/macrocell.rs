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
use crate::math::{clip_to_box, DVec3, Ray};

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

/// A resumable hierarchical walk along a ray (index space).
#[derive(Clone, Debug)]
pub struct HierWalk<'b> {
    blocks: Option<&'b MinMaxBlocks>,
    outer: Option<Dda>,
    ray_blocks: Ray,
    ray: Ray,
    cell_dims: [usize; 3],
    iso: f64,
    inner: Option<(Dda, [usize; 3])>,
    /// Without blocks: the flat cell walk.
    flat: Option<Dda>,
    current: Option<Step>,
}

impl<'b> HierWalk<'b> {
    /// Starts a walk of the `cell_dims` cells along `ray` over `[t_min, t_max]`;
    /// `blocks: None` walks every cell (no skipping). `None` if the ray misses
    /// the grid box.
    pub fn new(ray: &Ray, cell_dims: [usize; 3], blocks: Option<&'b MinMaxBlocks>, iso: f64, t_min: f64, t_max: f64) -> Option<Self> {
        if cell_dims.contains(&0) {
            return None;
        }
        let hi = DVec3::new(cell_dims[0] as f64, cell_dims[1] as f64, cell_dims[2] as f64);
        let (t0, t1) = clip_to_box(ray, DVec3::ZERO, hi, t_min, t_max)?;
        Some(Self::from_clipped(ray, cell_dims, blocks, iso, t0, t1))
    }

    /// As [`HierWalk::new`] for an interval already inside the grid box.
    pub fn from_clipped(ray: &Ray, cell_dims: [usize; 3], blocks: Option<&'b MinMaxBlocks>, iso: f64, t0: f64, t1: f64) -> Self {
        let mut w = HierWalk {
            blocks,
            outer: None,
            ray_blocks: Ray::new(ray.origin / BLOCK_CELLS as f64, ray.dir / BLOCK_CELLS as f64),
            ray: *ray,
            cell_dims,
            iso,
            inner: None,
            flat: None,
            current: None,
        };
        match blocks {
            None => w.flat = Some(Dda::from_clipped(ray, cell_dims, t0, t1)),
            // the grid's box lies inside the blocks' box: no clipping needed
            Some(b) => w.outer = Some(Dda::from_clipped(&w.ray_blocks, b.block_dims(), t0, t1)),
        }
        w.current = w.compute();
        w
    }

    /// The current step, or `None` when the walk is over.
    #[inline]
    pub fn current(&self) -> Option<Step> {
        self.current
    }

    /// Moves to the next step.
    #[inline]
    pub fn advance(&mut self) {
        if let Some(flat) = &mut self.flat {
            flat.advance();
        } else if let Some((inner, _)) = &mut self.inner {
            inner.advance();
            if inner.current().is_none() {
                self.inner = None;
                if let Some(o) = &mut self.outer {
                    o.advance();
                }
            }
        } else if self.current != Some(Step::Empty) {
            // an empty step already left the outer walk at the next block
            if let Some(o) = &mut self.outer {
                o.advance();
            }
        }
        self.current = self.compute();
    }

    #[allow(clippy::needless_range_loop)]
    fn compute(&mut self) -> Option<Step> {
        if let Some(flat) = &self.flat {
            return flat.current().map(Step::Cell);
        }
        loop {
            if let Some((inner, base)) = &self.inner {
                if let Some(mut s) = inner.current() {
                    for a in 0..3 {
                        s.cell[a] += base[a];
                    }
                    return Some(Step::Cell(s));
                }
                self.inner = None;
                self.outer.as_mut()?.advance();
            }
            let blocks = self.blocks?;
            // a run of empty blocks is one step; the walk is left standing
            // at the first block after the run
            let mut empty = false;
            let span = loop {
                let Some(span) = self.outer.as_ref()?.current() else {
                    return empty.then_some(Step::Empty);
                };
                if (blocks.range(span.cell)[1] as f64) > self.iso {
                    break span;
                }
                empty = true;
                self.outer.as_mut()?.advance();
            };
            if empty {
                return Some(Step::Empty);
            }
            let [mn, _] = blocks.range(span.cell);
            if (mn as f64) > self.iso {
                return Some(Step::Full);
            }
            let base = span.cell.map(|c| c * BLOCK_CELLS);
            let local_dims = [0, 1, 2].map(|a| BLOCK_CELLS.min(self.cell_dims[a] - base[a]));
            let offset = DVec3::new(base[0] as f64, base[1] as f64, base[2] as f64);
            let local_ray = Ray::new(self.ray.origin - offset, self.ray.dir);
            match Dda::new(&local_ray, local_dims, span.t_enter, span.t_exit) {
                Some(d) => self.inner = Some((d, base)),
                // the block's span is empty after rounding: nothing inside to test
                None => {
                    self.outer.as_mut()?.advance();
                }
            }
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
