//! Regular scalar grids: storage, placement and sampling.
//!
//! # Conventions
//! * Samples sit at grid points (the cell-corner convention of Jones 1997,
//!   section 3): sample `(i, j, k)` is at index-space point `(i, j, k)`, and
//!   *cell* `(i, j, k)` is the cube between samples `(i..=i+1, j..=j+1, k..=k+1)`.
//!   A grid of `dims = [nx, ny, nz]` has `(nx-1)(ny-1)(nz-1)` cells.
//! * **x varies fastest in memory**: the sample `(i, j, k)` is at
//!   `data[i + nx * (j + ny * k)]`. A C-order numpy array of shape
//!   `(nz, ny, nx)` therefore maps onto a grid with no copy.
//! * The *physical* position of sample `(i, j, k)` is the grid's affine map
//!   applied to `(i, j, k)` (for an axis-aligned grid `origin + (i*sx, j*sy,
//!   k*sz)`): the file's own frame, RAS+ millimetres for files with an
//!   orientation, before any scene placement; see [`Grid::physical_from_index`]. The world position adds the
//!   placement transform ([`crate::scene::Volume::world_from_index`]).
//! * Values are stored in the file's type where it is u8, i16 or u16, and as
//!   `f32` otherwise ([`Samples`]); every stored type converts to `f32` and
//!   `f64` exactly, so what is computed from the samples does not depend on
//!   the stored type. The hot paths are generic over it ([`Sample`]).
//! * **NaN means "no data"** (as resampled scans store outside the scanned
//!   region); infinite samples are refused. A cell with a NaN corner holds
//!   no surface and is never interior ([`crate::classify`]), gradients next
//!   to NaN use one-sided differences from the finite neighbours
//!   ([`sample::sample_gradient`]), and statistics skip NaN ([`stats`]). The
//!   grid counts its NaN samples once ([`Grid::nan_count`]); with none, none
//!   of this costs anything.

pub mod cell_cache;
mod grid;
pub mod labels;
pub mod sample;
mod samples;
pub mod smooth;
pub mod stats;

pub(crate) use grid::validate_affine;
pub use grid::Grid;
pub(crate) use samples::with_samples;
pub use samples::{Sample, Samples};
