//! Label maps: `[volumes.NAME] labels = { volume, value | values }` derives
//! the 0/1 field of the voxels carrying those labels; its surface at 0.5
//! bounds them, and bad keys are refused naming the key.

use dsr::render::{render_scene, Control};
use dsr::scene::desc::load_scene_with_warnings;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Writes `seg.raw`, a 20³ u8 label map of `label(i, d)`: `i` the x index,
/// `d` the distance from the centre (9.5, 9.5, 9.5).
fn write_label_map(dir: &Path, label: impl Fn(usize, f64) -> u8) -> PathBuf {
    let n = 20usize;
    let mut data = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let d = ((i as f64 - 9.5).powi(2) + (j as f64 - 9.5).powi(2) + (k as f64 - 9.5).powi(2)).sqrt();
                data.push(label(i, d));
            }
        }
    }
    let p = dir.join("seg.raw");
    std::fs::write(&p, data).unwrap();
    p
}

/// 0 outside, 1 in a ball of radius 7, 4 in the slab x ≥ 15 (4 wins
/// where both hold).
fn write_seg(dir: &Path) -> PathBuf {
    write_label_map(dir, |i, d| {
        if i >= 15 {
            4
        } else if d <= 7.0 {
            1
        } else {
            0
        }
    })
}

/// A scene on the label map with `volumes` (TOML) after the seg volume and
/// one surface at 0.5 on `surface_on`.
fn scene(dir: &Path, volumes: &str, surface_on: &str) -> PathBuf {
    write_seg(dir);
    let text = format!(
        "[image]\nwidth = 40\nheight = 40\n\n[camera]\nprojection = \"orthographic\"\neye = [9.5, -40.0, 9.5]\n\
         look_at = [9.5, 9.5, 9.5]\nup = [0.0, 0.0, 1.0]\northo_height = 22.0\n\n\
         [volumes.seg]\nfile = \"seg.raw\"\ndims = [20, 20, 20]\ndtype = \"u8\"\n\n{volumes}\n\n\
         [[surfaces]]\nvolume = \"{surface_on}\"\niso = 0.5\ncolor = [1.0, 0.0, 0.0]\n"
    );
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn load(p: &Path) -> dsr::Result<(dsr::Scene, Vec<String>)> {
    load_scene_with_warnings(p, &AtomicBool::new(false))
}

#[test]
fn a_label_surface_bounds_the_voxels_of_its_label() {
    let dir = tempfile::tempdir().unwrap();
    let p = scene(dir.path(), "[volumes.ball]\nlabels = { volume = \"seg\", value = 1 }\n", "ball");
    let (s, warnings) = load(&p).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let ball = s.volumes.iter().find(|v| v.name == "ball").unwrap();
    let seg = s.volumes.iter().find(|v| v.name == "seg").unwrap();
    assert_eq!(ball.world_from_index(), seg.world_from_index(), "same samples and placement");
    let (g, sg) = (ball.grid(), seg.grid());
    for (v, l) in g.data().iter().zip(sg.data().iter()) {
        assert_eq!(*v, if *l == 1.0 { 1.0 } else { 0.0 });
    }
    // the centre ray hits the ball's front (y = 9.5 - 7 at most), not the slab
    let out = render_scene(&s, &Control::default()).unwrap();
    let t = out.depth[20 * 40 + 20] as f64;
    let y = -40.0 + t;
    assert!((2.0..=3.5).contains(&y), "hit at y = {y}");
    // a pixel over the slab x ≥ 15 only (right edge) sees nothing of label 1
    assert!(out.depth[20 * 40 + 39].is_infinite());
}

#[test]
fn several_values_make_one_field_and_a_label_volume_may_read_another() {
    let dir = tempfile::tempdir().unwrap();
    let vols = "[volumes.both]\nlabels = { volume = \"seg\", values = [1, 4] }\n\n\
                [volumes.again]\nlabels = { volume = \"both\", value = 1 }\n";
    let (s, _) = load(&scene(dir.path(), vols, "again")).unwrap();
    let again = s.volumes.iter().find(|v| v.name == "again").unwrap().grid();
    let seg = s.volumes.iter().find(|v| v.name == "seg").unwrap().grid();
    let inside = again.data().iter().filter(|v| **v == 1.0).count();
    let want = seg.data().iter().filter(|v| **v == 1.0 || **v == 4.0).count();
    assert_eq!(inside, want);
}

#[test]
fn an_absent_label_is_a_warning_and_an_empty_surface() {
    let dir = tempfile::tempdir().unwrap();
    let p = scene(dir.path(), "[volumes.none]\nlabels = { volume = \"seg\", values = [1, 99] }\n", "none");
    let (_, warnings) = load(&p).unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].ends_with("volumes.none: label 99 does not occur in volume \"seg\": its surface is empty"),
        "{}",
        warnings[0]
    );
}

#[test]
fn bad_label_keys_are_refused_naming_the_key() {
    let cases = [
        ("labels = { volume = \"nope\", value = 1 }", "volumes.x: labels.volume: unknown volume \"nope\""),
        (
            "labels = { volume = \"seg\", value = 1.5 }",
            "volumes.x: labels (of volume \"seg\"): label 1.5 is not an integer",
        ),
        ("labels = { volume = \"seg\" }", "volumes.x: labels needs exactly one of value = N or values = [N, ...]"),
        ("labels = { volume = \"seg\", values = [] }", "labels needs exactly one of value"),
        ("labels = { volume = \"seg\", value = 1, values = [2] }", "labels needs exactly one of value"),
        ("labels = { volume = \"x\", value = 1 }", "volumes.x.labels.volume = \"x\": a cycle of label volumes"),
        (
            "labels = { volume = \"seg\", value = 1 }\nfile = \"seg.raw\"",
            "needs exactly one of file, mesh, blobs, implicit, csg or labels",
        ),
        ("labels = { volume = \"seg\", label = 1 }", "unknown field `label`"),
    ];
    for (keys, want) in cases {
        let dir = tempfile::tempdir().unwrap();
        let e = load(&scene(dir.path(), &format!("[volumes.x]\n{keys}\n"), "x")).unwrap_err().to_string();
        assert!(e.contains(want), "{keys}: {e}");
        assert!(e.contains("s.toml") && !e.contains('\n'), "{keys}: one line naming the file: {e}");
    }
    // a cycle through two label volumes
    let dir = tempfile::tempdir().unwrap();
    let vols =
        "[volumes.a]\nlabels = { volume = \"b\", value = 1 }\n[volumes.b]\nlabels = { volume = \"a\", value = 1 }\n";
    let e = load(&scene(dir.path(), vols, "a")).unwrap_err().to_string();
    assert!(e.contains("a cycle of label volumes"), "{e}");
    // a label map of non-integer values
    let dir = tempfile::tempdir().unwrap();
    let vols = "[volumes.f]\nimplicit = { type = \"sphere\", center = [0, 0, 0], radius = 1.0 }\n\
                bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 8\n\n\
                [volumes.x]\nlabels = { volume = \"f\", value = 1 }\n";
    let e = load(&scene(dir.path(), vols, "x")).unwrap_err().to_string();
    assert!(e.contains("volumes.x: labels (of volume \"f\"): not a label map: sample"), "{e}");
}

/// Adjacent labels share their boundary: a translucent label around an
/// opaque one must show the opaque one through its outer face only, not
/// also through its own inner face, which lies on the opaque surface (where
/// rounding would order the two and draw a dotted pattern).
#[test]
fn a_translucent_label_over_an_adjacent_opaque_one_composites_its_outer_face_only() {
    let dir = tempfile::tempdir().unwrap();
    // 2 in a ball of radius 4, 1 in the shell around it to radius 7
    write_label_map(dir.path(), |_, d| {
        if d <= 4.0 {
            2
        } else if d <= 7.0 {
            1
        } else {
            0
        }
    });
    let flat = "ambient = 1.0\ndiffuse = 0.0\nspecular = 0.0\n";
    let text = format!(
        "[image]\nwidth = 40\nheight = 40\n\n[camera]\neye = [37.0, -23.0, 31.0]\n\
         look_at = [9.5, 9.5, 9.5]\nup = [0.0, 0.0, 1.0]\nfov = 30.0\n\n[render]\nshadows = \"off\"\n\n\
         [volumes.seg]\nfile = \"seg.raw\"\ndims = [20, 20, 20]\ndtype = \"u8\"\n\n\
         [volumes.skin]\nlabels = {{ volume = \"seg\", value = 1 }}\n\n\
         [volumes.core]\nlabels = {{ volume = \"seg\", value = 2 }}\n\n\
         [[surfaces]]\nvolume = \"skin\"\niso = 0.5\ncolor = [1.0, 0.0, 0.0]\nopacity = 0.5\n{flat}\n\
         [[surfaces]]\nvolume = \"core\"\niso = 0.5\ncolor = [0.0, 0.0, 1.0]\n{flat}"
    );
    let p = dir.path().join("s.toml");
    std::fs::write(&p, text).unwrap();
    let (s, _) = load(&p).unwrap();
    let out = render_scene(&s, &Control::default()).unwrap();
    // an oblique view, so the two labels' crossings are found along
    // different paths; the pixels within 6 of the centre see skin, then the
    // core (radius 4 at a distance of 48: some 9 pixels)
    let mut checked = 0;
    for y in 0..40u32 {
        for x in 0..40u32 {
            if (x as f64 + 0.5 - 20.0).hypot(y as f64 + 0.5 - 20.0) > 6.0 {
                continue;
            }
            let c = out.image.get(x, y);
            assert!(
                (c[0] - 0.5).abs() < 1e-5 && c[1].abs() < 1e-5 && (c[2] - 0.5).abs() < 1e-5,
                "pixel ({x}, {y}) = {c:?}, want 0.5 red over 0.5 blue"
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} pixels checked");
}

/// `smooth = true` on a label volume: the stair-stepped surface of a 0/1
/// ball follows the B-spline of the samples, so the hit points' distance
/// from the centre varies far less than without it.
#[test]
fn a_smoothed_label_mask_renders_a_rounder_ball() {
    let spread = |smooth: bool| {
        let dir = tempfile::tempdir().unwrap();
        write_label_map(dir.path(), |_, d| u8::from(d <= 6.5));
        let text = format!(
            "[image]\nwidth = 48\nheight = 48\n\n[camera]\nprojection = \"orthographic\"\neye = [9.5, -40.0, 9.5]\n\
             look_at = [9.5, 9.5, 9.5]\nup = [0.0, 0.0, 1.0]\northo_height = 16.0\n\n\
             [volumes.seg]\nfile = \"seg.raw\"\ndims = [20, 20, 20]\ndtype = \"u8\"\n\n\
             [volumes.ball]\nlabels = {{ volume = \"seg\", value = 1 }}\nsmooth = {smooth}\n\n\
             [[surfaces]]\nvolume = \"ball\"\niso = 0.5\n"
        );
        let p = dir.path().join("s.toml");
        std::fs::write(&p, text).unwrap();
        let (s, _) = load(&p).unwrap();
        let out = render_scene(&s, &Control::default()).unwrap();
        // the front of the ball within 4 units of the view's centre (away
        // from the silhouette): its distance from the centre
        let mut r = Vec::new();
        for y in 0..48u32 {
            for x in 0..48u32 {
                let (dx, dz) = ((x as f64 + 0.5) / 3.0 - 8.0, (y as f64 + 0.5) / 3.0 - 8.0);
                let t = out.depth[(y * 48 + x) as usize] as f64;
                if dx.hypot(dz) <= 4.0 && t.is_finite() {
                    let dy = -40.0 + t - 9.5;
                    r.push((dx * dx + dy * dy + dz * dz).sqrt());
                }
            }
        }
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        let sd = (r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / r.len() as f64).sqrt();
        (sd, mean, r.len())
    };
    let (rough, mean_rough, n) = spread(false);
    let (smooth, mean_smooth, _) = spread(true);
    eprintln!("radius spread {rough:.4} (mean {mean_rough:.3}) stepped, {smooth:.4} (mean {mean_smooth:.3}) smoothed, {n} pixels");
    assert!(n > 300, "{n} pixels");
    // measured: 0.160 stepped, 0.102 smoothed
    assert!(smooth < 0.75 * rough, "spread {smooth} smoothed against {rough} stepped");
    // the smoothed ball stays where the mask is (radius 6.5, within a voxel)
    assert!((mean_smooth - 6.5).abs() < 0.75, "mean radius {mean_smooth}");
}
