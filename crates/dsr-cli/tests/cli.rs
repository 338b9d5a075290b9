//! End-to-end tests of the `dsr` binary: a real render, and the bad-input
//! suite (exit status 2, one clear message naming the file and problem, no
//! output file left behind).
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, repo, write_ball, BALL_SCENE as GOOD_SCENE};

use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn render_writes_png_stats_depth_and_normals() {
    let dir = tempfile::tempdir().unwrap();
    write_ball(dir.path());
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, GOOD_SCENE).unwrap();
    let out = dir.path().join("out.png");
    let st = dir.path().join("stats.json");
    let depth = dir.path().join("depth.npy");
    let normals = dir.path().join("normals.npy");
    let o = dsr()
        .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet", "--stats"])
        .arg(&st)
        .arg("--depth")
        .arg(&depth)
        .arg("--normals")
        .arg(&normals)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (w, h, rgb) = dsr::image::read_png_srgb8(&out).unwrap();
    assert_eq!((w, h), (40, 30));
    let centre = &rgb[3 * (15 * 40 + 20)..3 * (15 * 40 + 20) + 3];
    let corner = &rgb[0..3];
    assert_ne!(centre, corner, "the ball should cover the centre");
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&st).unwrap()).unwrap();
    for key in [
        "load_s",
        "preprocess_s",
        "render_s",
        "width",
        "height",
        "primary_rays",
        "cells_visited",
        "shadow_rays",
        "shadow_occluded_interior",
        "shadow_lit_empty",
        "shadow_exact_tests",
    ] {
        assert!(stats.get(key).is_some(), "stats lack {key}");
    }
    assert_eq!(stats["primary_rays"], 1200);
    // .npy: float32 (30, 40) and (30, 40, 3); header then data
    let d = std::fs::read(&depth).unwrap();
    assert_eq!(&d[..6], b"\x93NUMPY");
    let header = String::from_utf8_lossy(&d[10..128]);
    assert!(header.contains("(30, 40,") && !header.contains("(30, 40, 3") && header.contains("<f4"), "{header}");
    let n = std::fs::read(&normals).unwrap();
    assert!(String::from_utf8_lossy(&n[10..128]).contains("(30, 40, 3"));
}

#[test]
fn shadow_bound_flag_changes_the_work_not_the_image() {
    let dir = tempfile::tempdir().unwrap();
    write_ball(dir.path());
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, GOOD_SCENE).unwrap();
    let run = |mode: &str| {
        let (out, st) = (dir.path().join(format!("{mode}.png")), dir.path().join(format!("{mode}.json")));
        let o = dsr()
            .args([
                "render",
                scene.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--quiet",
                "--shadows",
                "fast",
                "--shadow-bound",
                mode,
                "--stats",
            ])
            .arg(&st)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&st).unwrap()).unwrap();
        (
            std::fs::read(&out).unwrap(),
            stats["shadow_bound_boxes"].as_u64().unwrap(),
            stats["shadow_rays"].as_u64().unwrap(),
        )
    };
    let (on, off) = (run("on"), run("off"));
    assert!(on.1 > 0 && off.1 == 0, "boxes: on {}, off {}", on.1, off.1);
    assert!(on.2 > 0 && on.2 == off.2, "shadow rays: {} and {}", on.2, off.2);
    assert_eq!(on.0, off.0, "the bound must not change the image");
}

#[test]
fn same_bytes_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    write_ball(dir.path());
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, GOOD_SCENE).unwrap();
    let mut outs = vec![];
    for t in ["1", "2"] {
        let out = dir.path().join(format!("o{t}.png"));
        let o = dsr()
            .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--threads", t])
            .output()
            .unwrap();
        assert!(o.status.success());
        outs.push(std::fs::read(out).unwrap());
    }
    assert_eq!(outs[0], outs[1]);
}

#[test]
fn info_prints_dims_range_and_a_suggested_iso() {
    let p = repo().join("examples/data/hydrogen_atom_128x128x128_uint8.raw");
    let o = dsr().args(["info", p.to_str().unwrap(), "--dims", "128,128,128", "--dtype", "u8"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("128 x 128 x 128"), "{text}");
    assert!(text.contains("suggested iso"), "{text}");
    assert!(text.contains("0 .. 250"), "{text}");
}

#[test]
fn info_prints_the_affine_orientation_and_world_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("lps.nrrd");
    let header = "NRRD0004\ntype: uchar\ndimension: 3\nspace: left-posterior-superior\nsizes: 2 3 4\n\
                  space directions: (0.5,0,0) (0,2,0) (0,0,3)\nspace origin: (10,20,30)\nencoding: raw\n\n";
    let mut bytes = header.as_bytes().to_vec();
    bytes.extend([0u8; 24]);
    std::fs::write(&p, bytes).unwrap();
    let o = dsr().args(["info", p.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("orientation: LPS"), "{text}");
    assert!(text.contains("[   -0.500000     0.000000     0.000000   -10.000000]"), "{text}");
    assert!(text.contains("world bounds: (-10.5 -24 30) .. (-10 -20 39)"), "{text}");
}

#[test]
fn too_large_error_carries_the_cli_hint() {
    let p = repo().join("examples/data/hydrogen_atom_128x128x128_uint8.raw");
    let o = dsr()
        .args(["--max-memory", "1", "info", p.to_str().unwrap(), "--dims", "128,128,128", "--dtype", "u8"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("hydrogen_atom_128x128x128_uint8.raw"), "{err}");
    assert!(err.trim_end().ends_with("but the limit is 1.0 MiB (raise it with --max-memory)"), "{err}");
    assert_eq!(err.matches("--max-memory").count(), 1, "{err}");
}

/// One bad input: how to make it, and words the error must contain.
struct Bad {
    name: &'static str,
    /// Edits the good scene text (or returns a replacement).
    scene: fn(&str) -> String,
    /// Writes extra files into the folder.
    setup: fn(&Path),
    extra_args: &'static [&'static str],
    expect: &'static [&'static str],
}

fn no_setup(_: &Path) {}

/// The good scene reading `v.nrrd` instead of the raw ball.
fn nrrd_scene(s: &str) -> String {
    s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "file = \"v.nrrd\"")
}

/// The good scene reading `v.npy` instead of the raw ball.
fn npy_scene(s: &str) -> String {
    s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "file = \"v.npy\"")
}

/// Writes `v.nrrd` with the given header fields and a few data bytes.
fn nrrd(dir: &Path, fields: &str) {
    std::fs::write(dir.join("v.nrrd"), format!("NRRD0004\n{fields}\n\u{1}\u{2}\u{3}")).unwrap();
}

/// Writes `v.npy` (format 1.0) with the given header dict and data.
fn npy(dir: &Path, header: &str, data: &[u8]) {
    let mut h = header.to_string();
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend((h.len() as u16).to_le_bytes());
    b.extend(h.as_bytes());
    b.extend(data);
    std::fs::write(dir.join("v.npy"), b).unwrap();
}

fn cases() -> Vec<Bad> {
    vec![
        Bad {
            name: "unknown key",
            scene: |s| s.replace("width = 40", "widht = 40"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "line 3", "widht"],
        },
        Bad {
            name: "unknown dtype",
            scene: |s| s.replace("\"u8\"", "\"u9\""),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "u9", "u8"],
        },
        Bad {
            name: "unknown volume",
            scene: |s| s.replace("volume = \"ball\"", "volume = \"balll\""),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "line", "balll", "ball"],
        },
        Bad {
            name: "missing data file",
            scene: |s| s.replace("ball.raw", "nothere.raw"),
            setup: no_setup,
            extra_args: &[],
            expect: &["nothere.raw"],
        },
        Bad {
            name: "dims disagree with size",
            scene: |s| s.replace("dims = [16, 16, 16]", "dims = [16, 16, 17]"),
            setup: no_setup,
            extra_args: &[],
            expect: &["ball.raw", "bytes"],
        },
        Bad {
            name: "dims overflow",
            scene: |s| s.replace("dims = [16, 16, 16]", "dims = [18446744073709551615, 16, 16]"),
            setup: no_setup,
            extra_args: &[],
            expect: &["ball.raw"],
        },
        Bad {
            name: "dims too large for memory",
            scene: |s| s.replace("dims = [16, 16, 16]", "dims = [100000, 100000, 100000]"),
            setup: no_setup,
            extra_args: &[],
            expect: &["ball.raw", "bytes"],
        },
        Bad {
            // NaN means no data and loads; infinity is refused, naming the file
            name: "infinite samples",
            scene: |s| s.replace("ball.raw", "inf.raw").replace("\"u8\"", "\"f32\""),
            setup: |d| {
                let mut v: Vec<u8> = Vec::new();
                for i in 0..16 * 16 * 16 {
                    let x: f32 = match i {
                        50 => f32::NAN,
                        100 => f32::NEG_INFINITY,
                        _ => 1.0,
                    };
                    v.extend(x.to_le_bytes());
                }
                std::fs::write(d.join("inf.raw"), v).unwrap();
            },
            extra_args: &[],
            expect: &["inf.raw", "sample (4, 6, 0) is -inf"],
        },
        Bad {
            name: "zero up vector",
            scene: |s| s.replace("look_at = [7.5, 7.5, 7.5]", "look_at = [7.5, 7.5, 7.5]\nup = [0.0, 0.0, 0.0]"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "up", "zero"],
        },
        Bad {
            name: "up parallel to view",
            scene: |s| s.replace("look_at = [7.5, 7.5, 7.5]", "look_at = [40.0, -30.0, 0.0]"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "parallel"],
        },
        Bad {
            name: "zero-size image",
            scene: |s| s.replace("width = 40", "width = 0"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "image size"],
        },
        Bad {
            name: "zero width override",
            scene: |s| s.to_string(),
            setup: no_setup,
            extra_args: &["--width", "0"],
            expect: &["image size"],
        },
        Bad {
            name: "reflectivity out of range",
            scene: |s| s.replace("iso = 100.0", "iso = 100.0\nreflectivity = 1.5"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "reflectivity", "[0, 1]"],
        },
        Bad {
            name: "zero plane normal",
            scene: |s| format!("{s}\n[[planes]]\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "planes[0]", "normal"],
        },
        Bad {
            name: "texture names a missing volume",
            scene: |s| s.replace("iso = 100.0", "iso = 100.0\ntexture = { volume = \"temp\" }"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "texture", "temp"],
        },
        Bad {
            name: "unknown colormap",
            scene: |s| s.replace("iso = 100.0", "iso = 100.0\ntexture = { volume = \"ball\", colormap = \"jet\" }"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "jet", "viridis"],
        },
        Bad {
            name: "zero transform scale",
            scene: |s| s.replace("dtype = \"u8\"", "dtype = \"u8\"\ntransform = { scale = 0.0 }"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "scale"],
        },
        Bad {
            name: "unknown enum value",
            scene: |s| format!("[render]\nintersection = \"cubic\"\n{s}"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "line 2", "cubic", "linear", "exact"],
        },
        Bad {
            name: "unknown intersection override",
            scene: |s| s.to_string(),
            setup: no_setup,
            extra_args: &["--intersection", "cubic"],
            expect: &["cubic", "linear", "exact"],
        },
        Bad {
            name: "unknown shadow bound override",
            scene: |s| s.to_string(),
            setup: no_setup,
            extra_args: &["--shadow-bound", "maybe"],
            expect: &["--shadow-bound", "maybe", "auto", "on", "off"],
        },
        Bad {
            name: "unknown shadow bound",
            scene: |s| format!("[render]\nshadow_bound = \"always\"\n{s}"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "line 2", "always", "auto"],
        },
        Bad {
            name: "negative spacing",
            scene: |s| s.replace("dtype = \"u8\"", "dtype = \"u8\"\nspacing = [1.0, -1.0, 1.0]"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "spacing"],
        },
        Bad {
            name: "directory instead of data file",
            scene: |s| s.replace("ball.raw", "adir"),
            setup: |d| std::fs::create_dir(d.join("adir")).unwrap(),
            extra_args: &[],
            expect: &["adir"],
        },
        Bad {
            name: "not TOML",
            scene: |_| "this is [not toml".to_string(),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "line 1"],
        },
        Bad {
            name: "point light without position",
            scene: |s| s.replace("position = [50.0, -40.0, 60.0]", ""),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "lights[0]", "position"],
        },
        Bad {
            name: "orthographic without height",
            scene: |s| s.replace("[camera]", "[camera]\nprojection = \"orthographic\""),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "ortho_height"],
        },
        Bad {
            name: "samples zero",
            scene: |s| s.replace("height = 30", "height = 30\nsamples = 0"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "samples"],
        },
        Bad {
            name: "header claims 10^15 voxels",
            scene: |s| s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "file = \"huge.nrrd\""),
            setup: |d| {
                std::fs::write(
                    d.join("huge.nrrd"),
                    "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n0123",
                )
                .unwrap()
            },
            extra_args: &[],
            expect: &["huge.nrrd", "limit", "(raise it with --max-memory)"],
        },
        Bad {
            name: "NRRD with an unknown type",
            scene: |s| nrrd_scene(s),
            setup: |d| nrrd(d, "type: complex\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"),
            extra_args: &[],
            expect: &["v.nrrd", "complex"],
        },
        Bad {
            name: "NRRD of dimension 2",
            scene: |s| nrrd_scene(s),
            setup: |d| nrrd(d, "type: uchar\ndimension: 2\nsizes: 2 2\nencoding: raw\n"),
            extra_args: &[],
            expect: &["v.nrrd", "dimension"],
        },
        Bad {
            name: "NRRD sizes disagree with dimension",
            scene: |s| nrrd_scene(s),
            setup: |d| nrrd(d, "type: uchar\ndimension: 3\nsizes: 2 2\nencoding: raw\n"),
            extra_args: &[],
            expect: &["v.nrrd", "sizes"],
        },
        Bad {
            name: "NRRD unknown encoding",
            scene: |s| nrrd_scene(s),
            setup: |d| nrrd(d, "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n"),
            extra_args: &[],
            expect: &["v.nrrd", "bzip2"],
        },
        Bad {
            name: "NRRD truncated data",
            scene: |s| nrrd_scene(s),
            setup: |d| nrrd(d, "type: short\ndimension: 3\nsizes: 4 4 4\nencoding: raw\nendian: little\n"),
            extra_args: &[],
            expect: &["v.nrrd"],
        },
        Bad {
            name: "NRRD zero spacing",
            scene: |s| nrrd_scene(s),
            setup: |d| nrrd(d, "type: uchar\ndimension: 3\nsizes: 2 2 2\nspacings: 1 0 1\nencoding: raw\n"),
            extra_args: &[],
            expect: &["v.nrrd", "spacing"],
        },
        Bad {
            name: "NRRD bad magic",
            scene: |s| nrrd_scene(s),
            setup: |d| std::fs::write(d.join("v.nrrd"), "NOPE0004\ntype: uchar\n\n").unwrap(),
            extra_args: &[],
            expect: &["v.nrrd"],
        },
        Bad {
            name: "detached header names a missing data file",
            scene: |s| s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "file = \"v.nhdr\""),
            setup: |d| {
                std::fs::write(
                    d.join("v.nhdr"),
                    "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: gone.raw\n",
                )
                .unwrap()
            },
            extra_args: &[],
            expect: &["gone.raw"],
        },
        Bad {
            name: "npy with a bad magic",
            scene: |s| npy_scene(s),
            setup: |d| std::fs::write(d.join("v.npy"), b"not an npy file at all").unwrap(),
            extra_args: &[],
            expect: &["v.npy"],
        },
        Bad {
            name: "npy of 2 dimensions",
            scene: |s| npy_scene(s),
            setup: |d| npy(d, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", &[0u8; 16]),
            extra_args: &[],
            expect: &["v.npy", "3"],
        },
        Bad {
            name: "npy of booleans",
            scene: |s| npy_scene(s),
            setup: |d| npy(d, "{'descr': '|b1', 'fortran_order': False, 'shape': (2, 2, 2), }", &[0u8; 8]),
            extra_args: &[],
            expect: &["v.npy"],
        },
        Bad {
            name: "npy truncated data",
            scene: |s| npy_scene(s),
            setup: |d| npy(d, "{'descr': '<f4', 'fortran_order': False, 'shape': (4, 4, 4), }", &[0u8; 20]),
            extra_args: &[],
            expect: &["v.npy"],
        },
        Bad {
            name: "npy with inf samples",
            scene: |s| npy_scene(s),
            setup: |d| {
                let mut b = Vec::new();
                for i in 0..8 {
                    b.extend(if i == 3 { f32::INFINITY } else { 0.0f32 }.to_le_bytes());
                }
                npy(d, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 2), }", &b)
            },
            extra_args: &[],
            expect: &["v.npy", "inf"],
        },
        Bad {
            name: "NIfTI truncated header",
            scene: |s| s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "file = \"v.nii\""),
            setup: |d| std::fs::write(d.join("v.nii"), [92u8, 1, 0, 0, 0, 0]).unwrap(),
            extra_args: &[],
            expect: &["v.nii"],
        },
        Bad {
            name: "gzip raw that is not gzip",
            scene: |s| s.replace("ball.raw", "bad.raw.gz"),
            setup: |d| std::fs::write(d.join("bad.raw.gz"), b"plain bytes, no gzip header here").unwrap(),
            extra_args: &[],
            expect: &["bad.raw.gz"],
        },
        Bad {
            name: "empty data file",
            scene: |s| s.replace("ball.raw", "empty.raw"),
            setup: |d| std::fs::write(d.join("empty.raw"), b"").unwrap(),
            extra_args: &[],
            expect: &["empty.raw", "bytes"],
        },
        Bad {
            name: "unknown file extension",
            scene: |s| s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "file = \"v.xyz\""),
            setup: |d| std::fs::write(d.join("v.xyz"), b"??").unwrap(),
            extra_args: &[],
            expect: &["v.xyz", ".nrrd"],
        },
        Bad {
            name: "unknown key in [render]",
            scene: |s| format!("[render]\nshadow = \"fast\"\n{s}"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "line 2", "shadow"],
        },
        Bad {
            name: "unknown light type",
            scene: |s| s.replace("type = \"point\"", "type = \"spot\""),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "spot", "point"],
        },
        Bad {
            name: "negative diffuse",
            scene: |s| s.replace("iso = 100.0", "iso = 100.0\ndiffuse = -0.5"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "diffuse"],
        },
        Bad {
            name: "NaN iso",
            scene: |s| s.replace("iso = 100.0", "iso = nan"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "iso"],
        },
        Bad {
            name: "fov out of range",
            scene: |s| s.replace("look_at = [7.5, 7.5, 7.5]", "look_at = [7.5, 7.5, 7.5]\nfov = 200.0"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "fov"],
        },
        Bad {
            name: "two data sources",
            scene: |s| s.replace("dtype = \"u8\"", "dtype = \"u8\"\nmesh = \"m.obj\""),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "exactly one"],
        },
        Bad {
            name: "mesh volume with a missing mesh",
            scene: |s| s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "mesh = \"gone.stl\""),
            setup: no_setup,
            extra_args: &[],
            expect: &["gone.stl"],
        },
        Bad {
            name: "blobs without bounds",
            scene: |s| {
                s.replace(
                    "file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"",
                    "blobs = [{ center = [0, 0, 0], radius = 1.0 }]",
                )
            },
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "bounds"],
        },
        Bad {
            name: "unknown CSG op",
            scene: |s| format!("{s}\n[volumes.c]\ncsg = {{ op = \"xor\", a = \"ball\", b = \"ball\" }}\n"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "xor"],
        },
        // the TOML parser names the line and column but not the key here
        Bad {
            name: "spacing override of the wrong length",
            scene: |s| s.replace("dtype = \"u8\"", "dtype = \"u8\"\nspacing = [1.0, 1.0]"),
            setup: no_setup,
            extra_args: &[],
            expect: &["s.toml", "line 18", "length 3"],
        },
        Bad {
            name: "raw volume that is really a NIfTI",
            scene: |s| s.to_string(),
            setup: |d| {
                let mut nii = vec![0u8; 352];
                nii[0..4].copy_from_slice(&348i32.to_le_bytes());
                nii[344..348].copy_from_slice(b"n+1\0");
                nii.resize(352 + 16 * 16 * 16, 0);
                std::fs::write(d.join("ball.raw"), nii).unwrap();
            },
            extra_args: &[],
            expect: &["ball.raw", "NIfTI-1", "name it .nii"],
        },
        Bad {
            name: "NRRD data longer than its samples",
            scene: nrrd_scene,
            setup: |d| nrrd(d, "type: uchar\ndimension: 3\nsizes: 2 1 1\nencoding: raw\n"),
            extra_args: &[],
            expect: &["v.nrrd", "1 more than the 2 bytes of samples", "byte skip: -1"],
        },
        Bad {
            name: "malformed OBJ mesh",
            scene: |s| s.replace("file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"", "mesh = \"m.obj\""),
            setup: |d| std::fs::write(d.join("m.obj"), "usemtl\nv 0 0 0\nv 1 0 0\nv 0 1 \\\n 0\nf 1 2 7\n").unwrap(),
            extra_args: &[],
            expect: &["m.obj", "line 6", "vertex 7"],
        },
        Bad {
            name: "depth output in a missing folder",
            scene: |s| s.to_string(),
            setup: no_setup,
            extra_args: &["--depth", "/nonexistent-dsr-dir/d.png"],
            expect: &["/nonexistent-dsr-dir/d.png", "does not exist"],
        },
        Bad {
            name: "1x1x1 volume",
            scene: |s| s.replace("ball.raw", "one.raw").replace("dims = [16, 16, 16]", "dims = [1, 1, 1]"),
            setup: |d| std::fs::write(d.join("one.raw"), [7u8]).unwrap(),
            extra_args: &[],
            expect: &["s.toml", "at least 2 samples"],
        },
    ]
}

#[test]
fn bad_inputs_exit_2_with_a_clear_message_and_write_nothing() {
    let mut failures = vec![];
    for case in cases() {
        let dir = tempfile::tempdir().unwrap();
        write_ball(dir.path());
        (case.setup)(dir.path());
        let scene = dir.path().join("s.toml");
        std::fs::write(&scene, (case.scene)(GOOD_SCENE)).unwrap();
        let out = dir.path().join("out.png");
        let o = dsr()
            .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()])
            .args(case.extra_args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        if o.status.code() != Some(2) {
            failures.push(format!("{}: exit {:?}, stderr {err}", case.name, o.status.code()));
            continue;
        }
        if err.contains("panicked") {
            failures.push(format!("{}: panic: {err}", case.name));
        }
        for want in case.expect {
            if !err.contains(want) {
                failures.push(format!("{}: message lacks {want:?}: {err}", case.name));
            }
        }
        if err.trim().lines().count() != 1 {
            failures.push(format!("{}: not one line: {err}", case.name));
        }
        if out.exists() {
            failures.push(format!("{}: output was written", case.name));
        }
        let leftovers: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with(".dsr-"))
            .collect();
        if !leftovers.is_empty() {
            failures.push(format!("{}: temporary files left", case.name));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad inputs mishandled:\n{}",
        failures.len(),
        cases().len(),
        failures.join("\n")
    );
}

#[test]
fn missing_scene_and_non_utf8_scene_and_directory_scene() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.png");
    let missing = dir.path().join("missing.toml");
    let bin = dir.path().join("bin.toml");
    std::fs::write(&bin, [0xff, 0xfe, 0x00, 0x41]).unwrap();
    for (scene, want) in [(missing.clone(), "missing.toml"), (bin.clone(), "UTF-8"), (dir.path().to_path_buf(), "")] {
        let o = dsr().args(["render"]).arg(&scene).arg("-o").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{scene:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{err}");
        assert!(!out.exists());
    }
}

#[test]
fn failed_render_keeps_an_existing_output_file() {
    let dir = tempfile::tempdir().unwrap();
    write_ball(dir.path());
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, GOOD_SCENE.replace("iso = 100.0", "iso = 100.0\nreflectivity = 2.0")).unwrap();
    let out = dir.path().join("out.png");
    std::fs::write(&out, b"previous").unwrap();
    let o = dsr().args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&out).unwrap(), b"previous");
}

#[test]
fn ctrl_c_cancels_a_long_render_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big.png");
    let scene = repo().join("examples/hydrogen_shadows.toml");
    // far too much work to finish before the signal arrives
    let child = dsr()
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            "6000",
            "--height",
            "6000",
            "--samples",
            "4",
            "--quiet",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cancelled"));
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing left behind");
}

#[test]
fn voxelise_writes_a_volume_that_renders() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = repo().join("testdata/meshes/cube.obj");
    for ext in ["nrrd", "npy", "raw.gz"] {
        let out = dir.path().join(format!("cube.{ext}"));
        let o = dsr()
            .args(["voxelise", mesh.to_str().unwrap(), "-o", out.to_str().unwrap(), "--resolution", "24", "--quiet"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{ext}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(out.exists());
    }
    let info = dsr().args(["info", dir.path().join("cube.nrrd").to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(text.contains("24 x 24 x 24"), "{text}");
    // an open mesh voxelises with a warning
    let open = repo().join("testdata/meshes/cube_open.obj");
    let out = dir.path().join("open.nrrd");
    let o = dsr()
        .args(["voxelise", open.to_str().unwrap(), "-o", out.to_str().unwrap(), "--resolution", "16"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning"), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn voxelise_bad_inputs_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.obj");
    std::fs::write(&empty, "").unwrap();
    let nan = dir.path().join("nan.off");
    std::fs::write(&nan, "OFF\n3 1 0\n0 0 0\nnan 1 0\n0 0 1\n3 0 1 2\n").unwrap();
    let trunc = dir.path().join("trunc.stl");
    std::fs::write(&trunc, [0u8; 90]).unwrap();
    let lines = dir.path().join("lines.obj");
    std::fs::write(&lines, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n").unwrap();
    let cube = repo().join("testdata/meshes/cube.obj");
    let cases: Vec<(PathBuf, Vec<&str>, &str)> = vec![
        (empty.clone(), vec![], "empty.obj"),
        (nan.clone(), vec![], "nan.off"),
        (trunc.clone(), vec![], "trunc.stl"),
        (lines.clone(), vec![], "lines.obj"),
        (cube.clone(), vec!["--resolution", "0"], "resolution"),
        (cube.clone(), vec!["--resolution", "100000"], "voxelised grid"),
        (dir.path().join("missing.ply"), vec![], "missing.ply"),
    ];
    for (mesh, extra, want) in cases {
        let out = dir.path().join("out.nrrd");
        let o = dsr()
            .args(["voxelise", mesh.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"])
            .args(&extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{mesh:?} {extra:?}: {err}");
        assert!(err.contains(want), "{mesh:?} {extra:?}: {err}");
        assert!(!err.contains("panicked"));
        assert!(!out.exists());
    }
}

#[test]
fn scene_with_an_open_mesh_warns() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    let mesh = repo().join("testdata/meshes/cube_open.obj");
    std::fs::write(&scene, format!("[image]\nwidth = 16\nheight = 16\n[volumes.m]\nmesh = {:?}\nresolution = 16\n[[surfaces]]\nvolume = \"m\"\niso = 0.0\n", mesh.to_str().unwrap())).unwrap();
    let out = dir.path().join("o.png");
    let o = dsr().args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: "), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn r14_bad_output_paths_are_refused_up_front_naming_the_given_path() {
    let dir = tempfile::tempdir().unwrap();
    // No ball.raw: a refusal that names the output came before any loading.
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, GOOD_SCENE).unwrap();
    let mesh = dir.path().join("m.nrrd"); // a "mesh" whose name is a volume extension
    std::fs::write(&mesh, "v 0 0 0\n").unwrap();
    let d = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let s = d("s.toml");
    let cases: Vec<(Vec<String>, String, &str)> = vec![
        (vec!["render".into(), s.clone(), "-o".into(), d("out.jpg")], d("out.jpg"), "supported: .png"),
        (vec!["render".into(), s.clone(), "-o".into(), d("gone/out.png")], d("gone/out.png"), "folder"),
        (
            vec!["render".into(), s.clone(), "-o".into(), d("out.png"), "--stats".into(), d("s.toml")],
            d("s.toml"),
            "supported: .json",
        ),
        (vec!["render".into(), s.clone(), "-o".into(), d("s.toml")], d("s.toml"), "supported: .png"),
        (vec!["render".into(), s.clone(), "-o".into(), d(".")], d("."), "is a folder"),
        (
            vec![
                "render".into(),
                s.clone(),
                "-o".into(),
                d("o.png"),
                "--depth".into(),
                d("x.npy"),
                "--normals".into(),
                d("x.npy"),
            ],
            d("x.npy"),
            "two outputs",
        ),
        (vec!["voxelise".into(), d("m.nrrd"), "-o".into(), d("m.nrrd")], d("m.nrrd"), "is the input file"),
        (vec!["voxelise".into(), d("m.nrrd"), "-o".into(), d("v.jpg")], d("v.jpg"), "supported: .npy"),
        (vec!["voxelise".into(), d("m.nrrd"), "-o".into(), d("no/v.nrrd")], d("no/v.nrrd"), "does not exist"),
    ];
    for (args, path, want) in cases {
        let o = dsr().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(&path) && err.contains(want), "{args:?}: {err}");
        assert!(!err.contains(".dsr-") && !err.contains("ball.raw"), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        let mut names: Vec<String> =
            std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
        names.sort();
        assert_eq!(names, ["m.nrrd", "s.toml"], "{args:?}: something was written");
    }
    // output == input with a matching extension (the scene itself named .png)
    let png_scene = dir.path().join("scene.png");
    std::fs::write(&png_scene, GOOD_SCENE).unwrap();
    let o = dsr().arg("render").arg(&png_scene).arg("-o").arg(dir.path().join("./scene.png")).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is the input file"), "{err}");
    assert_eq!(std::fs::read_to_string(&png_scene).unwrap(), GOOD_SCENE);
}

/// `ball.raw` as f32 with every sample of x >= 8 NaN (no data), and the scene over it.
fn write_nan_ball(dir: &Path) -> String {
    let raw = std::fs::read(write_ball(dir)).unwrap();
    let mut v: Vec<u8> = Vec::new();
    for (n, &b) in raw.iter().enumerate() {
        let x = if n % 16 >= 8 { f32::NAN } else { b as f32 };
        v.extend(x.to_le_bytes());
    }
    std::fs::write(dir.join("nan.raw"), v).unwrap();
    GOOD_SCENE.replace("ball.raw", "nan.raw").replace("\"u8\"", "\"f32\"")
}

fn render_in(dir: &Path, scene: &str) -> std::process::Output {
    let p = dir.join("s.toml");
    std::fs::write(&p, scene).unwrap();
    let out = dir.join("o.png");
    let _ = std::fs::remove_file(&out);
    let o = dsr().args(["render", p.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"]).output().unwrap();
    assert!(o.status.success() && out.exists(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn nan_samples_render_and_info_counts_them() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_nan_ball(dir.path());
    let o = render_in(dir.path(), &scene);
    assert_eq!(String::from_utf8_lossy(&o.stderr), "", "a render that sees the half ball says nothing");
    let raw = dir.path().join("nan.raw");
    let o = dsr().args(["info", raw.to_str().unwrap(), "--dims", "16,16,16", "--dtype", "f32"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("NaN:      2048 samples"), "{text}");
    assert!(text.contains("range:    0 .. 178"), "{text}");
}

#[test]
fn an_empty_render_warns_on_stderr_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_nan_ball(dir.path());
    // an isovalue above every finite sample: the surface and the image are empty
    let o = render_in(dir.path(), &scene.replace("iso = 100.0", "iso = 250.0"));
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with(
            "warning: surfaces[0]: isovalue 250 is at or above the largest finite sample 178 of volume \"ball\""
        ),
        "{err}"
    );
    assert_eq!(lines[1], "warning: no camera ray hit a surface or plane: the image is background only");
    // a camera that looks away from a good surface
    let o = render_in(dir.path(), &scene.replace("look_at = [7.5, 7.5, 7.5]", "look_at = [80.0, -100.0, 60.0]"));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr).trim_end(),
        "warning: no camera ray hit a surface or plane: the image is background only"
    );
}

/// The memory budget counts what a render holds together: two 100³ volumes
/// (3.8 MiB each as f32) fit one at a time in 6 MiB, not both.
#[test]
fn the_memory_budget_counts_every_volume_of_a_render_together() {
    let dir = tempfile::tempdir().unwrap();
    // f32 samples: a grid keeps them as 4 bytes each (u8 ones as 1)
    let samples: Vec<u8> = vec![7.0f32; 100 * 100 * 100].iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(dir.path().join("big.raw"), samples).unwrap();
    let one = GOOD_SCENE.replace(
        "file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"",
        "file = \"big.raw\"\ndims = [100, 100, 100]\ndtype = \"f32\"",
    );
    let two = format!("{one}\n[volumes.second]\nfile = \"big.raw\"\ndims = [100, 100, 100]\ndtype = \"f32\"\n");
    let render_in = |scene: &str, mib: &str| {
        let p = dir.path().join("s.toml");
        std::fs::write(&p, scene).unwrap();
        let out = dir.path().join("o.png");
        let _ = std::fs::remove_file(&out);
        let o =
            dsr().args(["--max-memory", mib, "render"]).arg(&p).arg("-o").arg(&out).arg("--quiet").output().unwrap();
        (o, out.exists())
    };
    let render = |scene: &str| render_in(scene, "6");
    // in 4 MiB the volume loads (3.8 MiB), but its cell classes do not fit beside it
    let (o, written) = render_in(&one, "4");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!written && err.contains("cell classes") && err.contains("already held"), "{err}");
    let (o, written) = render(&one);
    assert!(o.status.success() && written, "{}", String::from_utf8_lossy(&o.stderr));
    let (o, written) = render(&two);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!written);
    assert!(err.contains("big.raw") && err.contains("already held") && err.contains("limit is 6.0 MiB"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
