//! Tiles of an image rendered on their own (`render_window`) and stitched
//! together are the full render, bit for bit: with grid and adaptive
//! anti-aliasing, soft shadows, ambient occlusion, mirrors and a checker
//! plane (every per-pixel random number hangs on the absolute pixel).

use dsr::render::{render, render_window, Control, Window};
use dsr::scene::desc::SceneDesc;
use dsr::{Prepared, Scene};
use std::path::Path;

fn scene(antialias: &str, samples: u32) -> Scene {
    let text = format!(
        r#"
[image]
width = 53
height = 41
samples = {samples}
antialias = "{antialias}"
[camera]
eye = [60, -50, 40]
look_at = [16, 16, 10]
fov = 35
[render]
light_samples = 4
ambient_occlusion = {{ samples = 4, distance = 8.0 }}
[[lights]]
type = "point"
position = [50, -20, 60]
radius = 6.0
[volumes.ball]
implicit = {{ type = "sphere", center = [16, 16, 14], radius = 9 }}
resolution = 33
bounds = [[0, 0, 0], [32, 32, 32]]
[volumes.ring]
implicit = {{ type = "torus", center = [16, 16, 8], major = 11, minor = 3 }}
resolution = 33
bounds = [[0, 0, 0], [32, 32, 32]]
[[surfaces]]
volume = "ball"
iso = 0
reflectivity = 0.3
[[surfaces]]
volume = "ring"
iso = 0
color = [0.9, 0.4, 0.2]
[[planes]]
point = [0, 0, 0]
normal = [0, 0, 1]
checker = {{ color = [0.2, 0.2, 0.2], tile = 4.0 }}
"#
    );
    let desc = SceneDesc::parse(&text, Path::new("tiles.toml")).unwrap();
    dsr::scene::build_scene(desc, &text, Path::new("tiles.toml"), Path::new(".")).unwrap()
}

/// Renders `scene` in tiles of `tw` × `th` and compares every pixel, depth
/// and normal with the full render.
fn check_tiles(scene: &Scene, tw: u32, th: u32) {
    let prep = Prepared::new(scene).unwrap();
    let full = render(&prep, &Control::default()).unwrap();
    let (w, h) = (scene.width, scene.height);
    let mut seen = 0;
    for y0 in (0..h).step_by(th as usize) {
        for x0 in (0..w).step_by(tw as usize) {
            let win = Window { x0, y0, width: tw.min(w - x0), height: th.min(h - y0) };
            let tile = render_window(&prep, win, &Control::default()).unwrap();
            assert_eq!((tile.image.width, tile.image.height), (win.width, win.height));
            for y in 0..win.height {
                for x in 0..win.width {
                    let (i, j) = (((y0 + y) * w + x0 + x) as usize, (y * win.width + x) as usize);
                    assert_eq!(tile.image.pixels[j], full.image.pixels[i], "pixel ({}, {}) of {win:?}", x0 + x, y0 + y);
                    assert_eq!(tile.depth[j].to_bits(), full.depth[i].to_bits());
                    assert_eq!(tile.normals[j], full.normals[i]);
                    seen += 1;
                }
            }
        }
    }
    assert_eq!(seen, w * h);
}

#[test]
fn stitched_tiles_are_the_full_render_with_adaptive_antialiasing_and_soft_shadows() {
    let s = scene("adaptive", 3);
    let full = dsr::render_scene(&s, &Control::default()).unwrap();
    assert!(full.stats.refined_pixels > 0, "the test scene must refine some pixels");
    for (tw, th) in [(16, 16), (7, 5), (53, 1), (1, 41), (20, 41)] {
        check_tiles(&s, tw, th);
    }
}

#[test]
fn stitched_tiles_are_the_full_render_with_grid_antialiasing() {
    check_tiles(&scene("grid", 2), 10, 9);
    check_tiles(&scene("grid", 1), 17, 16);
}

#[test]
fn windows_outside_the_image_are_refused() {
    let s = scene("grid", 1);
    let prep = Prepared::new(&s).unwrap();
    for win in [
        Window { x0: 0, y0: 0, width: 0, height: 1 },
        Window { x0: 50, y0: 0, width: 4, height: 1 },
        Window { x0: 0, y0: 41, width: 1, height: 1 },
        Window { x0: u32::MAX, y0: 0, width: 2, height: 1 },
    ] {
        let e = render_window(&prep, win, &Control::default()).unwrap_err().to_string();
        assert!(e.contains("inside the 53x41 image"), "{e}");
    }
}
