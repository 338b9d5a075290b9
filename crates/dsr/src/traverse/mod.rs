//! Ray traversal of the cells of a grid (Amanatides & Woo 1987, as used by
//! Jones 1997, section 3). Traversal yields cells; it knows nothing of
//! surfaces or shading.

mod dda;
mod macrocell;

pub use dda::{CellSpan, Dda};
pub use macrocell::{HierWalk, Step, Walk};
