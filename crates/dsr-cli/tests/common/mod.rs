//! What the CLI test binaries share: the binary, the repository root and a
//! small generated volume. (Each test file is its own crate and uses only
//! part of this, hence the `dead_code` allowance.)
#![allow(dead_code, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `dsr` binary built for these tests.
pub fn dsr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dsr"))
}

/// The repository's root folder.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// A scene of the [`write_ball`] ball (`ball.raw`), 40×30, with a camera
/// and a point light.
pub const BALL_SCENE: &str = r#"
[image]
width = 40
height = 30

[camera]
eye = [40.0, -30.0, 30.0]
look_at = [7.5, 7.5, 7.5]

[[lights]]
type = "point"
position = [50.0, -40.0, 60.0]

[volumes.ball]
file = "ball.raw"
dims = [16, 16, 16]
dtype = "u8"

[[surfaces]]
volume = "ball"
iso = 100.0
"#;

/// A 16³ u8 ball, `200 - 25 · distance from (7.5, 7.5, 7.5)` clamped to
/// 0..255 (largest sample 178), as `ball.raw` in `dir`.
pub fn write_ball(dir: &Path) -> PathBuf {
    let n = 16usize;
    let mut data = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let d = ((i as f64 - 7.5).powi(2) + (j as f64 - 7.5).powi(2) + (k as f64 - 7.5).powi(2)).sqrt();
                data.push((200.0 - d * 25.0).clamp(0.0, 255.0) as u8);
            }
        }
    }
    let p = dir.join("ball.raw");
    std::fs::write(&p, data).unwrap();
    p
}
