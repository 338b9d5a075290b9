//! `dsr info --labels`, label volumes in scene files and `--antialias`, end
//! to end: the output, and one error line with status 2 for bad input.
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, repo, write_ball};
use std::process::Output;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit status 2, one `error:` line containing `want`, nothing on stdout.
fn assert_refused(o: &Output, want: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.lines().count(), 1, "one line: {e}");
    assert!(e.contains(want), "{e:?} lacks {want:?}");
    assert!(o.stdout.is_empty());
}

#[test]
fn info_labels_lists_each_label_of_the_example_with_its_count() {
    let data = repo().join("examples/data/labels_48x48x48_uint8.raw.gz");
    let o = dsr().args(["info", "--labels", "--dims", "48,48,48", "--dtype", "u8"]).arg(&data).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<(i64, u64)> = out
        .lines()
        .skip(2)
        .map(|l| {
            let mut f = l.split_whitespace().map(|x| x.parse::<u64>().unwrap());
            (f.next().unwrap() as i64, f.next().unwrap())
        })
        .collect();
    assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), vec![0, 1, 2, 3], "{out}");
    assert_eq!(rows.iter().map(|r| r.1).sum::<u64>(), 48 * 48 * 48);
    assert!(out.starts_with(&format!("{}: 4 labels\n", data.display())), "{out}");
}

#[test]
fn info_labels_of_a_scene_lists_every_volume() {
    let o = dsr().args(["info", "--labels"]).arg(repo().join("examples/labels.toml")).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    for v in ["volume \"seg\": 4 labels", "volume \"skin\": 2 labels", "volume \"ring\": 2 labels"] {
        assert!(out.contains(v), "{out}");
    }
}

#[test]
fn info_labels_refuses_non_integer_data() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.raw");
    std::fs::write(&f, [0.0f32, 0.5, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0].map(f32::to_le_bytes).concat()).unwrap();
    let o = dsr().args(["info", "--labels", "--dims", "2,2,2", "--dtype", "f32"]).arg(&f).output().unwrap();
    assert_refused(&o, "f.raw: not a label map: sample (1, 0, 0) is 0.5, not an integer");
    // and a scene whose volume is not a label map names the volume
    write_ball(dir.path());
    let scene = dir.path().join("s.toml");
    std::fs::write(
        &scene,
        "[volumes.ball]\nfile = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"f32\"\n[[surfaces]]\nvolume = \"ball\"\niso = 0.0\n",
    )
    .unwrap();
    // ball.raw is u8 data: read as f32 it is the wrong size, an error of its own
    let o = dsr().args(["info", "--labels"]).arg(&scene).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    std::fs::write(
        &scene,
        "[volumes.ball]\nimplicit = { type = \"sphere\", center = [0, 0, 0], radius = 1.0 }\n\
         bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 8\n[[surfaces]]\nvolume = \"ball\"\niso = 0.0\n",
    )
    .unwrap();
    let o = dsr().args(["info", "--labels"]).arg(&scene).output().unwrap();
    assert_refused(&o, "s.toml: volume \"ball\": not a label map: sample (0, 0, 0)");
}

#[test]
fn bad_label_keys_and_antialias_modes_are_refused_with_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(repo().join("examples/data/labels_48x48x48_uint8.raw.gz"), dir.path().join("seg.raw.gz")).unwrap();
    let head =
        "[image]\nwidth = 16\nheight = 16\n[volumes.seg]\nfile = \"seg.raw.gz\"\ndims = [48, 48, 48]\ndtype = \"u8\"\n";
    let tail = "[[surfaces]]\nvolume = \"x\"\niso = 0.5\n";
    let out = dir.path().join("out.png");
    let cases = [
        (
            "labels = { volume = \"sag\", value = 1 }",
            "line 8, column 1: volumes.x: labels.volume: unknown volume \"sag\"",
        ),
        (
            "labels = { volume = \"seg\", value = 2.5 }",
            "volumes.x: labels (of volume \"seg\"): label 2.5 is not an integer",
        ),
        ("labels = { volume = \"x\", value = 1 }", "volumes.x.labels.volume = \"x\": a cycle of label volumes"),
    ];
    for (keys, want) in cases {
        let scene = dir.path().join("s.toml");
        std::fs::write(&scene, format!("{head}[volumes.x]\n{keys}\n{tail}")).unwrap();
        let o = dsr().arg("render").arg(&scene).arg("-o").arg(&out).arg("--quiet").output().unwrap();
        assert_refused(&o, want);
        assert!(!out.exists());
    }
    // an absent label: a warning, and the render goes on
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, format!("{head}[volumes.x]\nlabels = {{ volume = \"seg\", value = 7 }}\n{tail}")).unwrap();
    let o = dsr().arg("render").arg(&scene).arg("-o").arg(&out).arg("--quiet").output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: ") && stderr(&o).contains("label 7 does not occur in volume \"seg\""));
    assert!(out.exists());
    std::fs::remove_file(&out).unwrap();
    // an unknown antialias mode, on the command line and in the scene
    std::fs::write(&scene, format!("{head}[volumes.x]\nlabels = {{ volume = \"seg\", value = 1 }}\n{tail}")).unwrap();
    let o = dsr().arg("render").arg(&scene).arg("-o").arg(&out).args(["--antialias", "smart"]).output().unwrap();
    assert_refused(&o, "--antialias: unknown antialias mode \"smart\"; expected one of: grid, adaptive");
    std::fs::write(&scene, format!("[image]\nantialias = \"smart\"\n{}", &head[8..])).unwrap();
    let o = dsr().arg("render").arg(&scene).arg("-o").arg(&out).output().unwrap();
    assert_refused(&o, "s.toml: line 2, column 13: unknown variant `smart`, expected `grid` or `adaptive`");
    assert!(!out.exists());
}

#[test]
fn an_adaptive_render_writes_its_image_and_counts_refined_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let (out, stats) = (dir.path().join("a.png"), dir.path().join("a.json"));
    let o = dsr()
        .arg("render")
        .arg(repo().join("examples/labels.toml"))
        .arg("-o")
        .arg(&out)
        .args(["--width", "64", "--height", "64", "--samples", "3", "--antialias", "adaptive", "--quiet", "--stats"])
        .arg(&stats)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let refined = s["refined_pixels"].as_u64().unwrap();
    assert!(refined > 0 && refined < 64 * 64);
    let full = s["fully_refined_pixels"].as_u64().unwrap();
    assert!(full <= refined);
    assert_eq!(s["primary_rays"].as_u64().unwrap(), 64 * 64 + 4 * refined + 4 * full);
}
