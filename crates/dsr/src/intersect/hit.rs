//! What a search reports: a crossing ([`Hit`]) and the work it did
//! ([`TraversalStats`]).

use crate::math::DVec3;

/// A crossing of the isosurface by a ray in one grid (the first, from [`first_hit`](super::first_hit)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f64,
    /// The cell holding the hit.
    pub cell: [usize; 3],
    /// Local coordinates of the hit inside that cell, in [0, 1]³.
    pub local: DVec3,
    /// Whether the ray goes inside the surface there (from values at most
    /// iso to values above): the side it came from, which the shading
    /// normal faces ([`crate::shade::surface::shading_normal`]).
    pub entering: bool,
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
