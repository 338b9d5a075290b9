//! Golden images of the example scenes at small sizes
//! (`UPDATE_GOLDEN=1 cargo test` rewrites them).

use crate::common::*;
use dsr::{render_scene, Control};

fn golden(name: &str, scene_file: &str, w: u32, h: u32) {
    let mut s = dsr::scene::desc::load_scene(&repo_root().join("examples").join(scene_file)).unwrap();
    s.width = w;
    s.height = h;
    let out = render_scene(&s, &Control::default()).unwrap();
    assert_image_close(name, &out.image, Tol::default());
}

#[test]
fn golden_hydrogen() {
    golden("hydrogen", "hydrogen.toml", 96, 96);
}

#[test]
fn golden_hydrogen_shadows() {
    golden("hydrogen_shadows", "hydrogen_shadows.toml", 96, 96);
}

#[test]
fn golden_hydrogen_textured() {
    golden("hydrogen_textured", "hydrogen_textured.toml", 96, 96);
}

#[test]
fn golden_head_mirrors() {
    golden("head_mirrors", "head_mirrors.toml", 96, 96);
}

#[test]
fn golden_queen_shadows() {
    golden("queen_shadows", "queen_shadows.toml", 72, 96);
}

#[test]
fn golden_blobs() {
    golden("blobs", "blobs.toml", 96, 72);
}

#[test]
fn golden_head_and_queen() {
    golden("head_and_queen", "head_and_queen.toml", 128, 80);
}

#[test]
fn golden_soft_shadows() {
    golden("soft_shadows", "soft_shadows.toml", 80, 60);
}
