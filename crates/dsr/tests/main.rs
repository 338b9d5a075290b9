//! Integration tests of the dsr library: one test binary (see STYLE.md).
#![allow(clippy::unwrap_used)]

mod analytic;
mod antialias;
mod common;
mod golden;
mod hostile;
mod images;
mod labels;
mod nan;
mod orientation;
mod properties;
mod shadow_bound;
mod thirdparty;
