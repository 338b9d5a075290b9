//! Integration tests of the dsr library: one test binary (see STYLE.md).
#![allow(clippy::unwrap_used)]

mod analytic;
mod antialias;
mod camera_bound;
mod cheap_reject;
mod common;
mod golden;
mod hostile;
mod images;
mod inside;
mod labels;
mod nan;
mod native_dtype;
mod normals;
mod orientation;
mod prep_cache;
mod properties;
mod shadow_bound;
mod soft_shadows;
mod terminator;
mod thirdparty;
mod tiles;
