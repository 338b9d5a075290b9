//! Issue 15, classes 1, 2, 3 and the scene side of 9: hostile numbers in a
//! scene file and on the command line. Each bad input exits with status 2
//! and one error line naming the scene file, the key and the line, writes
//! nothing, and never panics or overflows the stack; extreme but legal
//! values render.
#![allow(clippy::unwrap_used)]

mod common;

use common::dsr;

use std::path::Path;

/// A small implicit ball (no data file needed) with `volume` keys added to
/// its table and `rest` after it.
fn scene(volume: &str, rest: &str) -> String {
    format!(
        "[image]\nwidth = 16\nheight = 12\n\n[volumes.ball]\n\
         implicit = {{ type = \"sphere\", center = [0, 0, 0], radius = 1.0 }}\n\
         bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 10\n{volume}\n\
         [[surfaces]]\nvolume = \"ball\"\niso = 0.0\n{rest}"
    )
}

/// Renders `text` as `s.toml` with `args`; (status, stderr, whether an output exists).
fn render(dir: &Path, text: &str, args: &[&str]) -> (Option<i32>, String, bool) {
    let path = dir.join("s.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out.png");
    let _ = std::fs::remove_file(&out);
    let o = dsr().arg("render").arg(&path).arg("-o").arg(&out).arg("--quiet").args(args).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned(), out.exists())
}

/// A `[[lights]]` table of `kind` with `keys`.
fn light(kind: &str, keys: &str) -> String {
    format!("[[lights]]\ntype = \"{kind}\"\n{keys}\n")
}

/// (name, scene text, what the one error line must contain).
fn bad_scenes() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let two_mirrors = "[render]\nmax_depth = 4000000000\n[[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\n\
                       reflectivity = 1.0\n[[planes]]\npoint = [0, 0, 2]\nnormal = [0, 0, -1]\nreflectivity = 1.0\n";
    vec![
        // class 1: the automatic camera
        ("huge scale", scene("transform = { scale = 1e308 }\n", ""), vec!["line 5", "volumes.ball", "transform"]),
        ("huge spacing", scene("spacing = [1e307, 1e307, 1e307]\n", ""), vec!["line 5", "volumes.ball", "spacing"]),
        ("huge origin", scene("origin = [1e308, 0, 0]\n", ""), vec!["line 5", "volumes.ball", "origin"]),
        ("NaN rotate", scene("transform = { rotate = [nan, 0, 0] }\n", ""), vec!["line 5", "transform.rotate", "NaN"]),
        ("infinite rotate", scene("transform = { rotate = [0, inf, 0] }\n", ""), vec!["line 5", "transform.rotate"]),
        (
            "tiny volume far from the origin",
            scene("spacing = [1e-30, 1e-30, 1e-30]\norigin = [1000, 0, 0]\n", ""),
            vec!["automatic camera", "too small to frame", "[camera]"],
        ),
        ("voxel below the limit", scene("spacing = [1e-31, 1e-31, 1e-31]\n", ""), vec!["line 5", "voxel", "1e-30"]),
        // class 2: every vector and scalar
        ("NaN translate", scene("transform = { translate = [nan, 0, 0] }\n", ""), vec!["transform.translate"]),
        ("far translate", scene("transform = { translate = [0, 0, 1e31] }\n", ""), vec!["transform.translate", "1e30"]),
        (
            "NaN plane point",
            scene("", "[[planes]]\npoint = [nan, 0, 0]\nnormal = [0, 0, 1]\n"),
            vec!["line 13", "planes[0]: point"],
        ),
        (
            "zero plane normal",
            scene("", "[[planes]]\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n"),
            vec!["line 13", "planes[0]: normal"],
        ),
        (
            "NaN checker colour",
            scene(
                "",
                "[[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\nchecker = { color = [nan, 0, 0], tile = 1 }\n",
            ),
            vec!["line 13", "planes[0]: checker.color"],
        ),
        (
            "infinite checker tile",
            scene(
                "",
                "[[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\nchecker = { color = [0, 0, 0], tile = inf }\n",
            ),
            vec!["line 13", "checker.tile"],
        ),
        (
            "huge plane size",
            scene("", "[[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\nsize = [1e300, 1]\n"),
            vec!["planes[0]: size"],
        ),
        (
            "zero light direction",
            scene("", "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n"),
            vec!["line 13", "lights[0].direction"],
        ),
        (
            "far light",
            scene("", "[[lights]]\ntype = \"point\"\nposition = [1e300, 0, 0]\n"),
            vec!["line 13", "lights[0].position"],
        ),
        (
            "huge intensity",
            scene("", "[[lights]]\ntype = \"point\"\nposition = [5, 5, 5]\nintensity = 1e300\n"),
            vec!["lights[0]", "intensity"],
        ),
        (
            "far camera",
            scene("", "[camera]\neye = [1e300, -1e300, 1e300]\nlook_at = [0, 0, 0]\n"),
            vec!["line 13", "camera eye", "1e30"],
        ),
        (
            "NaN camera up",
            scene("", "[camera]\neye = [5, -5, 5]\nlook_at = [0, 0, 0]\nup = [0, nan, 1]\n"),
            vec!["line 13", "camera up"],
        ),
        (
            "infinite ortho height",
            scene(
                "",
                "[camera]\nprojection = \"orthographic\"\neye = [5, -5, 5]\nlook_at = [0, 0, 0]\northo_height = inf\n",
            ),
            vec!["line 13", "ortho_height"],
        ),
        (
            "negative background",
            scene("", "").replace("height = 12", "height = 12\nbackground = [-1, 0, 0]"),
            vec!["line 4, column 14", "image.background"],
        ),
        ("huge ambient", scene("", "ambient = 1e300\n"), vec!["surfaces[0]", "ambient"]),
        ("NaN colour", scene("", "color = [nan, 1, 1]\n"), vec!["surfaces[0]", "color"]),
        // class 3: mirrors and max_depth
        ("max_depth above the limit", scene("", two_mirrors), vec!["line 14, column 13", "max_depth", "100"]),
        // class 9: the scene side
        (
            "samples out of range",
            scene("", "").replace("height = 12", "height = 12\nsamples = 100"),
            vec!["line 4, column 11", "samples", "1..=64"],
        ),
        // issue 17: soft shadows and ambient occlusion
        (
            "negative light radius",
            scene("", &light("point", "position = [3, 3, 3]\nradius = -1")),
            vec!["line 13", "lights[0].radius"],
        ),
        (
            "NaN light radius",
            scene("", &light("point", "position = [3, 3, 3]\nradius = nan")),
            vec!["line 13", "lights[0].radius"],
        ),
        (
            "sun angle 180",
            scene("", &light("directional", "direction = [0, 0, -1]\nangle = 180")),
            vec!["line 13", "lights[0].angle", "[0, 180)"],
        ),
        (
            "negative sun angle",
            scene("", &light("directional", "direction = [0, 0, -1]\nangle = -1")),
            vec!["line 13", "lights[0].angle"],
        ),
        (
            "radius on a directional light",
            scene("", &light("directional", "direction = [0, 0, -1]\nradius = 1")),
            vec!["line 13", "lights[0].radius", "angle"],
        ),
        (
            "light_samples zero",
            scene("", "[render]\nlight_samples = 0\n"),
            vec!["line 14, column 17", "light_samples = 0", "1..=1024"],
        ),
        (
            "light_samples huge",
            scene("", "[render]\nlight_samples = 1000000\n"),
            vec!["line 14", "light_samples = 1000000", "1..=1024"],
        ),
        (
            "AO samples zero",
            scene("", "[render]\nambient_occlusion = { samples = 0, distance = 1 }\n"),
            vec!["line 14", "ambient_occlusion.samples = 0"],
        ),
        (
            "AO distance zero",
            scene("", "[render]\nambient_occlusion = { distance = 0 }\n"),
            vec!["line 14", "ambient_occlusion.distance 0"],
        ),
        (
            "AO distance negative",
            scene("", "[render]\nambient_occlusion = { distance = -2 }\n"),
            vec!["line 14", "ambient_occlusion.distance -2"],
        ),
        (
            "AO distance NaN",
            scene("", "[render]\nambient_occlusion = { distance = nan }\n"),
            vec!["line 14", "ambient_occlusion.distance NaN"],
        ),
        (
            "AO distance infinite",
            scene("", "[render]\nambient_occlusion = { distance = inf }\n"),
            vec!["line 14", "ambient_occlusion.distance inf"],
        ),
        (
            "AO unknown key",
            scene("", "[render]\nambient_occlusion = { distance = 1, rays = 4 }\n"),
            vec!["line 14", "rays", "samples", "distance"],
        ),
        (
            "unknown light key",
            scene("", &light("point", "position = [3, 3, 3]\nradios = 1")),
            vec!["line 16", "radios", "radius", "angle"],
        ),
        (
            "too large implicit resolution",
            scene("", "").replace("resolution = 10", "resolution = 100000"),
            vec!["line 5", "volumes.ball.resolution = 100000", "--max-memory"],
        ),
    ]
}

#[test]
fn hostile_numbers_are_refused_with_one_line_naming_file_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, expect) in bad_scenes() {
        let (code, err, written) = render(dir.path(), &text, &[]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(!written, "{name}: an output was written");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: not one line: {err}");
        assert!(err.starts_with("dsr: error: ") && err.contains("s.toml"), "{name}: {err}");
        for e in expect {
            assert!(err.contains(e), "{name}: {err:?} lacks {e:?}");
        }
        assert!(!err.contains("panicked") && !err.contains("overflow"), "{name}: {err}");
    }
}

/// Extreme but legal: two facing perfect mirrors at the `max_depth`
/// limit, vectors too long to normalise directly, a tiny volume framed by
/// the automatic camera.
#[test]
fn extreme_but_legal_numbers_render() {
    let dir = tempfile::tempdir().unwrap();
    let mirrors = "reflectivity = 0.5\n[render]\nmax_depth = 100\n[[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\n\
                   reflectivity = 1.0\n[[planes]]\npoint = [0, 0, 2]\nnormal = [1e308, 1e308, -1e308]\nreflectivity = 1.0\n\
                   [[lights]]\ntype = \"directional\"\ndirection = [1e308, -1e308, -1e308]\n";
    for (name, text) in [
        ("facing mirrors", scene("", mirrors)),
        ("tiny volume", scene("spacing = [1e-30, 1e-30, 1e-30]\norigin = [0, 0, 0]\n", "")),
    ] {
        let (code, err, written) = render(dir.path(), &text, &[]);
        assert_eq!(code, Some(0), "{name}: {err}");
        assert!(written && !err.contains("no camera ray hit"), "{name}: {err}");
    }
}

#[test]
fn threads_are_capped_at_four_per_core() {
    let dir = tempfile::tempdir().unwrap();
    for n in ["0", "100000"] {
        let (code, err, written) = render(dir.path(), &scene("", ""), &["--threads", n]);
        assert_eq!(code, Some(2), "--threads {n}: {err}");
        assert!(err.contains("--threads") && !written, "--threads {n}: {err}");
    }
    let (code, err, _) = render(dir.path(), &scene("", ""), &["--threads", "100000"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("threads per core"), "{err}");
    let (code, err, written) = render(dir.path(), &scene("", ""), &["--threads", "2"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(written);
}
