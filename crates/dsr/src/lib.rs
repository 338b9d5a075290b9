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
//!
//! ```
//! use dsr::math::DVec3;
//! use dsr::scene::{auto_camera, Light, RenderSettings, Scene, Surface, Transform, Volume};
//! use dsr::shade::Material;
//! use std::sync::Arc;
//!
//! // a ball of radius 10, positive inside, sampled on a 32³ grid
//! let grid = dsr::Grid::from_fn([32; 3], [1.0; 3], [0.0; 3], |i, j, k| {
//!     (10.0 - (DVec3::new(i as f64, j as f64, k as f64) - DVec3::splat(15.5)).length()) as f32
//! })?;
//! let volume = Volume::new("ball", Arc::new(grid), &Transform::default())?;
//! let (lo, hi) = volume.world_bounds();
//! let scene = Scene {
//!     width: 64,
//!     height: 64,
//!     samples: 1,
//!     antialias: dsr::scene::Antialias::Grid,
//!     background: DVec3::splat(0.1),
//!     camera: auto_camera(lo, hi)?,
//!     lights: vec![Light::Directional { direction: DVec3::new(-1.0, 1.0, -1.0).normalize(), color: DVec3::ONE }],
//!     settings: RenderSettings::default(),
//!     volumes: vec![volume],
//!     surfaces: vec![Surface { volume: 0, iso: 0.0, material: Material::default(), texture: None, opacity: 1.0 }],
//!     planes: vec![],
//!     clips: vec![],
//!     slices: vec![],
//! };
//! let out = dsr::render_scene(&scene, &dsr::Control::default())?;
//! assert!(out.depth[32 * 64 + 32].is_finite(), "the centre ray hits the ball");
//! # Ok::<(), dsr::Error>(())
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod classify;
pub mod colormap;
pub mod error;
pub mod image;
pub mod input;
pub mod intersect;
pub mod io;
pub mod limits;
pub mod math;
pub mod mesh;
pub mod output;
pub mod render;
pub mod scene;
pub mod setting;
pub mod shade;
pub mod traverse;
pub mod video;
pub mod volume;
pub mod voxelise;

pub use error::{Error, Result};
pub use image::Image;
pub use render::{render, render_scene, Control, PrepCache, Prepared, RenderOutput, RenderStats};
pub use scene::Scene;
pub use volume::Grid;
