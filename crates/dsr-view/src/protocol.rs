//! The messages between the page and the server, as JSON over the
//! WebSocket (frames travel as binary messages: see [`frame_message`]).
//!
//! The page sends [`ClientMessage`]s; the server answers with a
//! [`Hello`] on connecting, a frame after every stage of refinement, and
//! text replies to [`ClientMessage::Pick`] and [`ClientMessage::Toml`].

use serde::{Deserialize, Serialize};

/// What the page asks for.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ClientMessage {
    /// The current view: render it (cancelling the frame in progress).
    Input(Box<Input>),
    /// The first hit under the image point (`x`, `y` in [0, 1] from the
    /// top-left), for re-centring the camera on it.
    Pick {
        /// Fraction of the image width.
        x: f64,
        /// Fraction of the image height, from the top.
        y: f64,
    },
    /// The current view as a scene file for `dsr render`.
    Toml,
}

/// The view the page shows: camera, per-surface isovalue and opacity, and
/// the settings it offers.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Input {
    /// True while the user drags (preview frames only); false when the
    /// input stopped (full resolution, then anti-aliasing).
    pub drag: bool,
    /// The camera.
    pub camera: CameraState,
    /// One entry per surface of the scene, in order.
    pub surfaces: Vec<SurfaceState>,
    /// Shadows on (the scene's shadow mode, or `fast` if it had none) or off.
    pub shadows: bool,
    /// `exact` or `linear` (the scene file's names).
    pub intersection: String,
    /// Row-major 3×3 rotation applied to every light (directions, and
    /// positions about the scene's centre); the identity leaves them as
    /// the scene has them.
    pub light_rotation: [f64; 9],
}

/// A pinhole (or orthographic) camera as the page moves it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraState {
    /// Eye position, world units.
    pub eye: [f64; 3],
    /// The point orbited about.
    pub look_at: [f64; 3],
    /// Up hint.
    pub up: [f64; 3],
    /// Vertical field of view, degrees (perspective cameras).
    pub fov: f64,
    /// View height, world units (orthographic cameras; `None` otherwise).
    pub ortho_height: Option<f64>,
}

/// A surface's settings on the page.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceState {
    /// Isovalue.
    pub iso: f64,
    /// Opacity in [0, 1].
    pub opacity: f64,
}

/// A surface as the page's controls need it.
#[derive(Clone, Debug, Serialize)]
pub struct SurfaceInfo {
    /// The volume it is a surface of.
    pub volume: String,
    /// The slider's range: the volume's smallest and largest finite sample.
    pub min: f64,
    /// See `min`.
    pub max: f64,
}

/// The first message on a connection: the scene's view and controls.
#[derive(Clone, Debug, Serialize)]
pub struct Hello {
    /// Always `"hello"`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// Full-resolution frame size.
    pub width: u32,
    /// See `width`.
    pub height: u32,
    /// The view as the scene has it.
    pub input: Input,
    /// One per surface.
    pub surfaces: Vec<SurfaceInfo>,
    /// The largest extent of the scene's box (world units), to scale
    /// panning and the nearest dolly distance.
    pub scene_size: f64,
}

/// The header of a frame: what it is and what it cost.
#[derive(Clone, Debug, Serialize)]
pub struct FrameHeader {
    /// Increasing from 1 on each connection.
    pub frame: u64,
    /// `preview` or `final` (the last stage for the current input).
    pub quality: &'static str,
    /// `1/4`, `1/2`, `full` or `anti-aliased`.
    pub stage: &'static str,
    /// Frame size.
    pub width: u32,
    /// See `width`.
    pub height: u32,
    /// Render time (preparation included), milliseconds.
    pub ms: f64,
    /// Primary rays cast.
    pub rays: u64,
    /// Primary rays that hit (`None` for the first pass of adaptive
    /// anti-aliasing, which does not count them apart).
    pub hits: Option<u64>,
}

/// A frame as one binary message: the header's length (u32, little
/// endian), the header as JSON, then the PNG.
pub fn frame_message(header: &FrameHeader, png: &[u8]) -> Vec<u8> {
    // serialising a struct of numbers and static strings cannot fail
    let h = serde_json::to_vec(header).unwrap_or_default();
    let mut out = Vec::with_capacity(4 + h.len() + png.len());
    out.extend_from_slice(&(h.len() as u32).to_le_bytes());
    out.extend_from_slice(&h);
    out.extend_from_slice(png);
    out
}
