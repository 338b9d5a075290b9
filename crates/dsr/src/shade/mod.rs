//! Shading: what a hit looks like. Materials and the Phong model in
//! [`phong`] (Jones 1997, section 3); the shading frame of a hit (normal,
//! base or texture colour, where secondary rays start) in [`surface`], the
//! shadow-terminator offset of shadow-ray origins in [`terminator`]. All
//! colours are **linear RGB**; the image is encoded to sRGB only when
//! written.

pub mod cut;
pub mod phong;
pub mod surface;
pub mod terminator;

pub use phong::{ambient, phong_light, Material};
pub use surface::{NormalMethod, SurfacePoint};
