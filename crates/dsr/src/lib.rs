//! # dsr: direct surface rendering of volume isosurfaces
//!
//! `dsr` ray-casts isosurfaces of regular scalar grids (CT/MR scans,
//! simulations, voxelised meshes) following Mark W. Jones, *An Efficient
//! Shadow Detection Algorithm and the Direct Surface Rendering Volume
//! Visualisation Model* (1997):
//!
//! * cells are pre-classified by the paper's 8-bit corner flag ([`classify`]),
//! * rays walk the cells with the Amanatides–Woo 3D-DDA ([`traverse`]),
//! * the surface point is found in transverse cells ([`intersect`]),
//! * normals come from trilinearly interpolated central differences
//!   ([`volume::sample`]) and are Phong-shaded ([`shade`]).
//!
//! The library never prints or exits; every fallible function returns
//! [`Result`].

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod classify;
pub mod colormap;
pub mod error;
pub mod image;
pub mod intersect;
pub mod io;
pub mod mesh;
pub mod limits;
pub mod math;
pub mod output;
pub mod render;
pub mod scene;
pub mod shade;
pub mod traverse;
pub mod volume;
pub mod voxelize;

pub use error::{Error, Result};
pub use image::Image;
pub use render::{render, render_scene, Control, Prepared, RenderOutput, RenderStats};
pub use scene::Scene;
pub use volume::Grid;
