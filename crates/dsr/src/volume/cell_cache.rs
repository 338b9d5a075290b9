//! A small cache of what was last read from the samples around a cell
//! (beyond the paper): the corner values a cell test needs, or the corner
//! values and central-difference corner gradients (Jones 1997, section 3)
//! that shading needs, so that neighbouring rays meeting the same cell
//! read its samples once.
//!
//! At 1024² a cell of the framed hydrogen spans about nine pixels, and a
//! tile's rows are traced one after another, so most cells a ray tests or
//! shades were met by a ray of the tile just before. The cache is
//! direct-mapped: a cell's slot is the low two bits of each of its indices,
//! so any 4³ block of cells fits without a conflict. It is keyed by the
//! grid's address and the cell, and a slot holds exactly what the read
//! returned, so a cached cell gives bit for bit what a fresh read would.
//! One cache per tracer (per thread); the grids it has seen must neither
//! move nor change while it lives, which holds for a render's scene.

use super::Grid;

/// Slots: one per cell of a 4³ block.
const SLOTS: usize = 64;

/// One cell's value, keyed by grid and cell.
#[derive(Clone, Copy)]
struct Slot<T> {
    /// The grid's address (0: empty; a reference is never null).
    grid: usize,
    cell: [usize; 3],
    value: T,
}

/// A direct-mapped cache of a value per (grid, cell); see the module docs.
pub struct CellCache<T> {
    slots: Box<[Slot<T>; SLOTS]>,
}

impl<T> std::fmt::Debug for CellCache<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let used = self.slots.iter().filter(|s| s.grid != 0).count();
        write!(f, "CellCache {{ {used} of {SLOTS} slots used }}")
    }
}

impl<T: Copy + Default> Default for CellCache<T> {
    fn default() -> Self {
        let empty = Slot { grid: 0, cell: [0; 3], value: T::default() };
        CellCache { slots: Box::new([empty; SLOTS]) }
    }
}

impl<T> CellCache<T> {
    /// The value of `cell` of `grid`: the cached one, or else the one
    /// `read` writes into the cell's slot (which it may overwrite fully).
    #[inline(always)]
    pub fn get(&mut self, grid: &Grid, cell: [usize; 3], read: impl FnOnce(&mut T)) -> &T {
        let i = (cell[0] & 3) | (cell[1] & 3) << 2 | (cell[2] & 3) << 4;
        let key = grid as *const Grid as usize;
        let slot = &mut self.slots[i];
        if slot.grid != key || slot.cell != cell {
            read(&mut slot.value);
            slot.grid = key;
            slot.cell = cell;
        }
        &slot.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DVec3;
    use crate::volume::sample::{cell_corners, corners_and_gradients};

    /// A 6³ grid whose samples all differ, so that no two cells share
    /// corner values.
    fn grid(offset: f32) -> Grid {
        let v: Vec<f32> = (0..216).map(|i| offset + (i as f32).powf(1.3)).collect();
        Grid::new([6, 6, 6], v, [1.0; 3], [0.0; 3]).unwrap()
    }

    /// Cells that share a slot (indices 4 apart), two grids, repeats.
    const CELLS: [[usize; 3]; 8] =
        [[1, 1, 1], [1, 1, 1], [0, 0, 0], [4, 0, 0], [0, 0, 0], [2, 3, 1], [4, 4, 4], [2, 3, 1]];

    #[test]
    fn a_cached_cell_gives_what_a_fresh_read_does() {
        let (a, b) = (grid(0.0), grid(1000.0));
        let mut corners = CellCache::<[f64; 8]>::default();
        let mut both = CellCache::<([f64; 8], [DVec3; 8])>::default();
        let mut reads = 0;
        for g in [&a, &b] {
            for (n, &cell) in CELLS.iter().enumerate() {
                let got = *corners.get(g, cell, |v| {
                    reads += 1;
                    *v = cell_corners(g, cell)
                });
                assert_eq!(got, cell_corners(g, cell), "corners of {cell:?} (step {n})");
                let mut want = [DVec3::ZERO; 8];
                let values = corners_and_gradients(g, cell, &mut want);
                let got = *both.get(g, cell, |(v, gr)| *v = corners_and_gradients(g, cell, gr));
                assert_eq!(got, (values, want), "corners and gradients of {cell:?} (step {n})");
            }
        }
        // per grid, the repeat right after a read and the one past a cell
        // of another slot are hits; the cells 4 apart evict each other:
        // 16 lookups, 4 of them hits
        assert_eq!(reads, 12);
    }
}
