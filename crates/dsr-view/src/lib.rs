//! # dsr-view: look around a scene in the browser
//!
//! A local HTTP server with one page and one WebSocket. The page orbits,
//! dollies and pans the camera, moves isovalue and opacity sliders, turns
//! the lights, toggles shadows and the intersection method; the server
//! renders the newest view progressively on all cores (quarter and half
//! resolution while the user drags, then full resolution, then the scene's
//! anti-aliasing) and cancels a frame as soon as newer input arrives.
//!
//! * [`protocol`]: the messages (JSON, and frames as binary messages);
//! * [`state`]: the page's view applied to a scene, and written back as a
//!   scene file;
//! * [`session`]: one page's render thread (progressive refinement,
//!   cancellation, cell classes kept between frames);
//! * [`server`]: the token, the page and the WebSocket (axum on tokio).
//!
//! The CLI's `dsr view` and the Python package's `dsr.view` both start a
//! [`Viewer`].

pub mod protocol;
pub mod server;
pub mod session;
pub mod state;

pub use server::{ViewError, ViewOptions, Viewer, PAGE};
pub use state::{scene_file_table, Source};
