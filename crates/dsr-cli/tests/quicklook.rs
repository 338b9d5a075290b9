//! `dsr render VOLUME`: quick looks without a scene file, the named views
//! of the RAS+ world, and the camera flags over a scene's camera (issue 18,
//! item 4).
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, write_ball, BALL_SCENE as SCENE};

use dsr::math::{DAffine3, DMat3, DVec3};
use dsr::Grid;
use std::path::{Path, PathBuf};
use std::process::Output;

/// Samples along each axis of the test volumes.
const N: usize = 64;

/// Inside-positive distance to the box around `c` with half sizes `h`.
fn in_box(p: DVec3, c: DVec3, h: DVec3) -> f64 {
    let q = (p - c).abs() - h;
    -(q.max(DVec3::ZERO).length() + q.max_element().min(0.0))
}

/// The test object in world (RAS+) coordinates, 0/200 with a ramp of a
/// few voxels (its surface at 100): a 16³ cube at the origin and a smaller
/// block on its right-anterior-superior corner, x 6..11, y 2..10, z 2..10
/// (standing out by 3, 2 and 2), so that it looks different from every
/// side.
fn object(p: DVec3) -> f32 {
    let a = in_box(p, DVec3::ZERO, DVec3::splat(8.0));
    let b = in_box(p, DVec3::new(8.5, 6.0, 6.0), DVec3::new(2.5, 4.0, 4.0));
    (100.0 + 50.0 * a.max(b)).clamp(0.0, 200.0) as f32
}

/// The object sampled on `N`³ points at unit spacing over ±31.5, stored
/// RAS (x grows with the index) or LAS (x falls: the index axis and the
/// affine's first column flipped), as NIfTI at `path`.
fn write_object(path: &Path, las: bool) {
    let o = -0.5 * (N as f64 - 1.0);
    let sx = if las { -1.0 } else { 1.0 };
    let mut g = Grid::from_fn([N; 3], [1.0; 3], [0.0; 3], |i, j, k| {
        object(DVec3::new(sx * (o + i as f64), o + j as f64, o + k as f64))
    })
    .unwrap();
    let m = DMat3::from_diagonal(DVec3::new(sx, 1.0, 1.0));
    g.set_physical_from_index(DAffine3::from_mat3_translation(m, DVec3::new(sx * o, o, o))).unwrap();
    dsr::io::write_volume(path, &g).unwrap();
    assert_eq!(dsr::io::load_volume(path, None).unwrap().orientation(), if las { "LAS" } else { "RAS" });
}

/// Runs `dsr render` with `args` in `dir` (a 96² image unless they say).
fn render(dir: &Path, args: &[&str]) -> Output {
    let mut cmd = dsr();
    cmd.current_dir(dir).arg("render").args(args).arg("--quiet");
    if !args.contains(&"--width") {
        cmd.args(["--width", "96", "--height", "96"]);
    }
    cmd.output().unwrap()
}

/// Renders and reads the PNG back: its pixels' sRGB bytes.
fn image(dir: &Path, args: &[&str]) -> Vec<u8> {
    let o = render(dir, args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    let out = args.iter().position(|a| *a == "-o").map(|i| dir.join(args[i + 1])).unwrap();
    dsr::image::read_png_srgb8(&out).unwrap().2
}

/// The fraction of pixels that differ from the top-left one (background).
fn covered(rgb: &[u8]) -> f64 {
    let bg = &rgb[..3];
    rgb.chunks(3).filter(|p| p != &bg).count() as f64 / (rgb.len() / 3) as f64
}

/// Reads a float32 `.npy` written by `--depth`.
fn read_npy_f32(path: &Path) -> Vec<f32> {
    let b = std::fs::read(path).unwrap();
    let header = u16::from_le_bytes([b[8], b[9]]) as usize;
    b[10 + header..].chunks(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

fn ras(dir: &Path) -> PathBuf {
    let p = dir.join("ras.nii");
    write_object(&p, false);
    p
}

#[test]
fn a_quick_look_frames_the_surface_so_the_object_fills_the_image() {
    let dir = tempfile::tempdir().unwrap();
    ras(dir.path());
    let o = render(dir.path(), &["ras.nii", "-o", "iso.png"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // the isovalue it chose is said (Otsu's threshold of the 0/200 object)
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning: no isovalue given: using ") && err.contains("Otsu"), "{err}");
    let rgb = dsr::image::read_png_srgb8(&dir.path().join("iso.png")).unwrap().2;
    let fill = covered(&rgb);
    // about 31%; framing the whole 63³ volume box instead would cover about 4%
    assert!(fill > 0.25, "the object covers {:.1}% of the image", 100.0 * fill);
    // face on, the cube covers less of the bounding sphere's frame (about 27%)
    for view in ["front", "top", "left"] {
        let fill = covered(&image(dir.path(), &["ras.nii", "-o", "v.png", "--view", view, "--iso", "100"]));
        assert!(fill > 0.2, "{view}: the object covers {:.1}%", 100.0 * fill);
    }
}

/// The check of issue 18: the same scan stored LAS and RAS gives the same
/// image, and left and right differ.
#[test]
fn a_las_and_a_ras_copy_give_the_same_left_view_and_left_differs_from_right() {
    let dir = tempfile::tempdir().unwrap();
    ras(dir.path());
    write_object(&dir.path().join("las.nii"), true);
    for view in ["left", "front", "iso"] {
        let r = image(dir.path(), &["ras.nii", "-o", "r.png", "--view", view, "--iso", "100"]);
        let l = image(dir.path(), &["las.nii", "-o", "l.png", "--view", view, "--iso", "100"]);
        assert_eq!(r.len(), l.len());
        // identical here; rounding in the flipped index space may move a
        // hit at an edge into the next cell, so a pixel in a thousand may
        // differ by more than a level (a mirrored image differs everywhere)
        let off = r.chunks(3).zip(l.chunks(3)).filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 1));
        let off = off.count();
        assert!(off <= r.len() / 3 / 1000, "{view}: RAS and LAS copies differ by more than a level in {off} pixels");
    }
    let left = image(dir.path(), &["ras.nii", "-o", "l.png", "--view", "left", "--iso", "100"]);
    let right = image(dir.path(), &["ras.nii", "-o", "r.png", "--view", "right", "--iso", "100"]);
    let differ = left.chunks(3).zip(right.chunks(3)).filter(|(a, b)| a != b).count();
    assert!(differ > left.len() / 3 / 20, "left and right differ in {differ} pixels only");
}

/// The small block on the right-anterior-superior corner is the nearest
/// thing to the eye from the right, the front and the top (its face 3 or 2
/// units before the cube's): where the pixels of that face land tells which
/// way the image is turned.
#[test]
fn the_named_views_follow_the_ras_world() {
    let dir = tempfile::tempdir().unwrap();
    ras(dir.path());
    // (view, block right of the centre column, block above the centre row)
    for (view, right_half, top_half) in [("right", true, true), ("front", false, true), ("top", true, true)] {
        let o = render(dir.path(), &["ras.nii", "-o", "v.png", "--view", view, "--iso", "100", "--depth", "d.npy"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let depth = read_npy_f32(&dir.path().join("d.npy"));
        let nearest = depth.iter().copied().fold(f32::INFINITY, f32::min);
        let face: Vec<usize> = (0..depth.len()).filter(|&i| depth[i] < nearest + 1.0).collect();
        let mean = |f: fn(usize) -> usize| face.iter().map(|&i| f(i) as f64).sum::<f64>() / face.len() as f64;
        let (col, row) = (mean(|i| i % 96), mean(|i| i / 96));
        assert!(face.len() > 20, "{view}: {} pixels", face.len());
        assert!((col - 48.0).abs() > 4.0 && (row - 48.0).abs() > 4.0, "{view}: block at column {col}, row {row}");
        assert_eq!((col > 48.0, row < 48.0), (right_half, top_half), "{view}: block at column {col}, row {row}");
    }
}

#[test]
fn camera_flags_override_a_scene_files_camera() {
    let dir = tempfile::tempdir().unwrap();
    write_ball(dir.path());
    std::fs::write(dir.path().join("s.toml"), SCENE).unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--eye", "10,-40,20"], "eye = [10.0, -40.0, 20.0]\nlook_at = [7.5, 7.5, 7.5]"),
        (
            &["--eye", "10,-40,20", "--look-at", "7,8,6.5", "--up", "0,1,1", "--fov", "35"],
            "eye = [10.0, -40.0, 20.0]\nlook_at = [7.0, 8.0, 6.5]\nup = [0.0, 1.0, 1.0]\nfov = 35.0",
        ),
        (&["--look-at", "9,7.5,7.5"], "eye = [40.0, -30.0, 30.0]\nlook_at = [9.0, 7.5, 7.5]"),
    ];
    let plain = image(dir.path(), &["s.toml", "-o", "plain.png", "--width", "48"]);
    for (flags, camera) in cases {
        let mut args = vec!["s.toml", "-o", "flags.png", "--width", "48"];
        args.extend_from_slice(flags);
        let flagged = image(dir.path(), &args);
        let written = SCENE.replace("eye = [40.0, -30.0, 30.0]\nlook_at = [7.5, 7.5, 7.5]", camera);
        std::fs::write(dir.path().join("t.toml"), written).unwrap();
        let want = image(dir.path(), &["t.toml", "-o", "want.png", "--width", "48"]);
        assert!(flagged == want, "{flags:?}: not the image of the scene with that camera");
        assert!(flagged != plain, "{flags:?}: the flags changed nothing");
    }
    // --view replaces the camera with the view framing the surfaces (here at
    // the scene's own field of view, 40°)
    let scene = dsr::scene::load_scene(&dir.path().join("s.toml")).unwrap();
    let (lo, hi) = dsr::scene::scene_surface_bounds(&scene).unwrap();
    let cam = dsr::scene::view_camera(dsr::scene::View::Left, lo, hi, 40.0).unwrap();
    let camera = format!(
        "eye = {:?}\nlook_at = {:?}\nup = [0.0, 0.0, 1.0]\nfov = 40.0",
        cam.eye().to_array(),
        cam.look_at().to_array()
    );
    let written = SCENE.replace("eye = [40.0, -30.0, 30.0]\nlook_at = [7.5, 7.5, 7.5]", &camera);
    std::fs::write(dir.path().join("t.toml"), written).unwrap();
    let want = image(dir.path(), &["t.toml", "-o", "want.png", "--width", "48"]);
    let flagged = image(dir.path(), &["s.toml", "-o", "flags.png", "--width", "48", "--view", "left", "--fov", "40"]);
    assert!(flagged == want, "--view left: not the image of the scene with the left view's camera");
}

#[test]
fn a_quick_look_of_a_raw_file_takes_its_layout_flags() {
    let dir = tempfile::tempdir().unwrap();
    write_ball(dir.path());
    let rgb = image(dir.path(), &["ball.raw", "-o", "b.png", "--dims", "16,16,16", "--dtype", "u8", "--iso", "100"]);
    // a ball in its box's bounding sphere covers at most about a fifth
    assert!(covered(&rgb) > 0.1, "{:.2}", covered(&rgb));
    // a colour of its own
    let red = image(
        dir.path(),
        &["ball.raw", "-o", "r.png", "--dims", "16,16,16", "--dtype", "u8", "--iso", "100", "--color", "1,0,0"],
    );
    assert!(red != rgb);
}

#[test]
fn bad_quick_look_and_camera_flags_exit_2_with_one_line_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    write_ball(dir.path());
    ras(dir.path());
    std::fs::write(dir.path().join("s.toml"), SCENE).unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["ras.nii", "--eye", "1,2"], "--eye: expected X,Y,Z (three finite numbers separated by commas), got \"1,2\""),
        (&["s.toml", "--look-at", "a,b,c"], "--look-at: expected X,Y,Z"),
        (&["s.toml", "--eye", "1e31,0,0"], "--eye [1e31, 0.0, 0.0] must be finite and within ±1e30"),
        (&["s.toml", "--up", "0,0,0"], "--up [0.0, 0.0, 0.0] must be a finite, non-zero vector"),
        (&["ras.nii", "--fov", "180"], "--fov: expected degrees in (0, 180), got \"180\""),
        (&["s.toml", "--fov", "wide"], "--fov: expected degrees in (0, 180)"),
        (
            &["ras.nii", "--view", "sideways"],
            "--view: unknown view \"sideways\"; expected one of: front, back, left, right, top, bottom, iso",
        ),
        (&["ras.nii", "--iso", "nan"], "--iso: expected a finite number, got \"nan\""),
        (&["ras.nii", "--color", "1,2,3"], "--color: expected R,G,B (three numbers in [0, 1]), got \"1,2,3\""),
        (&["s.toml", "--iso", "5"], "--iso and --color apply to a quick look of a volume file, not to the scene"),
        (&["s.toml", "--dims", "16,16,16", "--dtype", "u8"], "--dims, --dtype and --endian apply to raw volume files"),
        (&["ball.raw"], "ball.raw: raw volumes need dims and dtype"),
        (&["ball.raw", "--dims", "16,16", "--dtype", "u8"], "--dims needs three numbers NX,NY,NZ, got 2"),
        (&["s.toml", "--eye", "7.5,7.5,7.5"], "eye = [7.5, 7.5, 7.5]: camera eye and look_at are the same point"),
        (&["ras.nii", "--view", "top", "--up", "0,0,1"], "up = [0.0, 0.0, 1.0]: camera up vector is parallel"),
        (&["missing.nii"], "missing.nii"),
    ];
    let mut failures = Vec::new();
    for (args, want) in cases {
        let mut all = args.to_vec();
        all.extend(["-o", "out.png"]);
        let o = render(dir.path(), &all);
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        if o.status.code() != Some(2) || !err.contains(want) || err.trim().lines().count() != 1 {
            failures.push(format!("{args:?}: exit {:?}, stderr {err:?}, wanted {want:?}", o.status.code()));
        }
        if dir.path().join("out.png").exists() {
            failures.push(format!("{args:?}: an output was written"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
