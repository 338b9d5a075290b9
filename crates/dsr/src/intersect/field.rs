//! One surface's view of a grid ([`Field`]): the samples, the cell classes
//! for its isovalue and the min/max blocks, and where a walk along a ray
//! starts and ends in it.

use super::cell::Entry;
use crate::classify::{CellClasses, MinMaxBlocks};
use crate::math::{clip_to_box_inv, DVec3, Ray};
use crate::traverse::{Dda, HierWalk};
use crate::volume::Grid;

/// Spans shorter than this many cells (along the ray's main axis) are
/// walked without the blocks. Measured with callgrind on the framed
/// hydrogen and the 256³ embryo (docs/benchmarks.md): shorter spans favour
/// the flat walk, longer ones through empty space the blocks.
pub const FLAT_WALK_CELLS: f64 = 16.0;

/// [`FLAT_WALK_CELLS`] for spans that a conservative bound of where the
/// surfaces lie has already cut to the data (the camera bound,
/// [`crate::render::camera_bound`]): the empty space in front is gone, so
/// the blocks pay only on longer spans.
pub const FLAT_BOUNDED_WALK_CELLS: f64 = 64.0;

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
    /// `inv` is the reciprocal of the ray's direction (`ray.dir.recip()`).
    #[inline(always)]
    pub fn walk_span(&self, ray: &Ray, inv: DVec3, t_min: f64, t_max: f64) -> Option<(f64, f64, Entry)> {
        let cd = self.classes.cell_dims();
        let grid_hi = DVec3::new(cd[0] as f64, cd[1] as f64, cd[2] as f64);
        if cd.contains(&0) {
            return None;
        }
        match self.blocks {
            None => {
                let (t0, t1) = clip_to_box_inv(ray, inv, DVec3::ZERO, grid_hi, t_min, t_max)?;
                Some((t0, t1, Entry::Unknown))
            }
            Some(_) => {
                // the active box lies inside the grid's box
                let [lo, hi] = self.active?;
                let (t0, t1) = clip_to_box_inv(ray, inv, lo, hi, t_min, t_max)?;
                // entering the active box after crossing part of the grid
                // means having crossed empty blocks only
                let entry = if t0 > t_min {
                    match clip_to_box_inv(ray, inv, DVec3::ZERO, grid_hi, t_min, t_max) {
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
    /// `inv` the reciprocal of the ray's direction, built where the caller
    /// binds it (a walk is a few hundred bytes, and moving it out of an
    /// `Option` cost a copy per ray).
    ///
    /// A span shorter than [`FLAT_WALK_CELLS`] is walked cell by cell,
    /// without the blocks: there the blocks' setup costs more than the
    /// empty cells they would skip.
    #[inline(always)]
    pub fn walk_over(&self, ray: &Ray, inv: DVec3, t0: f64, t1: f64) -> HierWalk<'a> {
        let blocks = if self.walks_flat(ray, t0, t1, FLAT_WALK_CELLS) { None } else { self.blocks };
        HierWalk::from_clipped(ray, inv, self.classes.cell_dims(), blocks, self.classes.iso(), t0, t1)
    }

    /// Whether a walk over `[t0, t1]` goes cell by cell: without blocks, or
    /// over a span of fewer than `flat_cells` cells along the ray's main axis.
    #[inline(always)]
    pub fn walks_flat(&self, ray: &Ray, t0: f64, t1: f64, flat_cells: f64) -> bool {
        self.blocks.is_none() || (t1 - t0) * ray.dir.abs().max_element() < flat_cells
    }

    /// The cell-by-cell walk over `[t0, t1]` (from [`Field::walk_span`]),
    /// `inv` the reciprocal of the ray's direction.
    #[inline(always)]
    pub fn cell_walk(&self, ray: &Ray, inv: DVec3, t0: f64, t1: f64) -> Dda {
        Dda::from_clipped(ray, inv, self.classes.cell_dims(), t0, t1)
    }

    /// The walk over `[t0, t1]` (from [`Field::walk_span`]) over the blocks,
    /// if there are any, `inv` the reciprocal of the ray's direction.
    #[inline(always)]
    pub fn block_walk(&self, ray: &Ray, inv: DVec3, t0: f64, t1: f64) -> HierWalk<'a> {
        HierWalk::from_clipped(ray, inv, self.classes.cell_dims(), self.blocks, self.classes.iso(), t0, t1)
    }
}
