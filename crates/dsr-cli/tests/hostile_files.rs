//! Hostile files and signals (issue 15, classes 4, 6, 7 and 8): special
//! files as inputs and outputs, outputs that are inputs or each other,
//! read-only outputs, and SIGINT / SIGTERM during the render and during the
//! writes. Every refusal is exit status 2 with one line naming the path,
//! nothing written and no input changed; every signal is 130 or 143 with no
//! temporary file left.
#![cfg(unix)]
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, repo, write_ball};

use std::os::unix::fs::{FileTypeExt as _, PermissionsExt as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A scene over `VOLUME` (replaced by the caller), 40×30 pixels.
const SCENE: &str = r#"
[image]
width = 40
height = 30

[camera]
eye = [40.0, -30.0, 30.0]
look_at = [7.5, 7.5, 7.5]

[volumes.ball]
VOLUME

[[surfaces]]
volume = "ball"
iso = 100.0
"#;

const RAW_BALL: &str = "file = \"ball.raw\"\ndims = [16, 16, 16]\ndtype = \"u8\"";

fn scene(dir: &Path, name: &str, volume: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, SCENE.replace("VOLUME", volume)).unwrap();
    p
}

fn mkfifo(p: &Path) {
    assert!(Command::new("mkfifo").arg(p).status().unwrap().success());
}

/// Runs `cmd`, failing the test (and killing it) if it runs past 30 s:
/// a hang is the bug these tests look for.
fn run_bounded(cmd: &mut Command) -> Output {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(30) {
            child.kill().unwrap();
            panic!("{cmd:?} still running after 30 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Asserts exit status 2 and one error line containing every `want`.
fn assert_refused(o: &Output, want: &[&str], what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "{what}: {err}");
    for w in want {
        assert!(lines[0].contains(w), "{what}: wanted {w:?} in {err}");
    }
    assert!(!err.contains(".dsr-") && !err.contains("panicked"), "{what}: {err}");
}

/// `p` as a string that lives to the end of the test (leaked: tests only).
fn s(p: &Path) -> &'static str {
    Box::leak(p.to_str().unwrap().to_string().into_boxed_str())
}

#[test]
fn fifo_inputs_are_refused_at_once_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_ball(d);
    for name in ["pipe.toml", "pipe.raw", "pipe.nrrd", "pipe.obj", "data.raw"] {
        mkfifo(&d.join(name));
    }
    // a detached NRRD header whose data file is a FIFO
    std::fs::write(
        d.join("v.nhdr"),
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: data.raw\n",
    )
    .unwrap();
    let fifo_volume = scene(d, "fifo_volume.toml", "file = \"pipe.raw\"\ndims = [2, 2, 2]\ndtype = \"u8\"");
    let fifo_nrrd = scene(d, "fifo_nrrd.toml", "file = \"pipe.nrrd\"");
    let fifo_data = scene(d, "fifo_data.toml", "file = \"v.nhdr\"");
    let fifo_mesh = scene(d, "fifo_mesh.toml", "mesh = \"pipe.obj\"");
    let out = d.join("out.png");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["render", s(&d.join("pipe.toml")), "-o", s(&out)], "pipe.toml"),
        (vec!["render", s(&fifo_volume), "-o", s(&out)], "pipe.raw"),
        (vec!["render", s(&fifo_nrrd), "-o", s(&out)], "pipe.nrrd"),
        (vec!["render", s(&fifo_data), "-o", s(&out)], "data.raw"),
        (vec!["render", s(&fifo_mesh), "-o", s(&out)], "pipe.obj"),
        (vec!["voxelise", s(&d.join("pipe.obj")), "-o", s(&d.join("v.nrrd"))], "pipe.obj"),
        (vec!["info", s(&d.join("pipe.nrrd"))], "pipe.nrrd"),
        (vec!["info", s(&d.join("pipe.raw")), "--dims", "2,2,2", "--dtype", "u8"], "pipe.raw"),
    ];
    let before = names(d);
    for (args, path) in cases {
        let o = run_bounded(dsr().args(&args));
        assert_refused(&o, &[path, "is a FIFO (named pipe), not a regular file"], &format!("{args:?}"));
        assert_eq!(names(d), before, "{args:?}: something was written");
    }
}

#[test]
fn device_inputs_are_refused_instead_of_read_without_end() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.obj")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.nrrd")).unwrap();
    // NRRD data files of /dev/zero with a huge line or byte skip
    for (name, skip) in [("lines.nhdr", "line skip: 1000000000000"), ("bytes.nhdr", "byte skip: 1000000000000000")] {
        let header =
            format!("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n{skip}\ndata file: /dev/zero\n");
        std::fs::write(d.join(name), header).unwrap();
    }
    let lines = scene(d, "lines.toml", "file = \"lines.nhdr\"");
    let bytes = scene(d, "bytes.toml", "file = \"bytes.nhdr\"");
    let mesh = scene(d, "mesh.toml", "mesh = \"zero.obj\"");
    let out = d.join("out.png");
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (vec!["render", "/dev/zero", "-o", s(&out)], "/dev/zero", "character device"),
        (vec!["render", s(&lines), "-o", s(&out)], "/dev/zero", "character device"),
        (vec!["render", s(&mesh), "-o", s(&out)], "zero.obj", "character device"),
        (vec!["render", s(&bytes), "-o", s(&out)], "/dev/zero", "character device"),
        (vec!["info", s(&d.join("bytes.nhdr"))], "/dev/zero", "character device"),
        (vec!["info", s(&d.join("zero.nrrd"))], "zero.nrrd", "character device"),
        (vec!["info", "/dev/null", "--dims", "2,2,2", "--dtype", "u8"], "/dev/null", "character device"),
        (vec!["voxelise", s(&d.join("zero.obj")), "-o", s(&d.join("v.nrrd"))], "zero.obj", "character device"),
        (vec!["voxelise", s(d), "-o", s(&d.join("v.nrrd"))], "", "unknown mesh format"),
    ];
    let before = names(d);
    for (args, path, want) in cases {
        let o = run_bounded(dsr().args(&args));
        assert_refused(&o, &[path, want], &format!("{args:?}"));
        assert_eq!(names(d), before, "{args:?}: something was written");
    }
    // a folder with a mesh's name
    std::fs::create_dir(d.join("dir.obj")).unwrap();
    let o = run_bounded(dsr().args(["voxelise", s(&d.join("dir.obj")), "-o", s(&d.join("v.nrrd"))]));
    assert_refused(&o, &["dir.obj", "is a folder, not a file"], "folder mesh");
}

#[test]
fn huge_skips_in_gzip_data_are_refused_by_the_file_length() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 8 samples, gzip-compressed: a few dozen bytes that cannot hold a 10^15-byte skip
    let gz = flate2_free_gzip(&[7u8; 8]);
    std::fs::write(d.join("data.gz"), &gz).unwrap();
    let header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\nbyte skip: 1000000000000000\ndata file: data.gz\n";
    std::fs::write(d.join("v.nhdr"), header).unwrap();
    let o = run_bounded(dsr().args(["info", s(&d.join("v.nhdr"))]));
    assert_refused(&o, &["data.gz", "more than the", "gzip data can hold"], "nrrd gzip byte skip");
    // a raw.gz whose header_bytes no gzip file of its size can hold
    std::fs::write(d.join("ball.raw.gz"), &gz).unwrap();
    let sc =
        scene(d, "s.toml", "file = \"ball.raw.gz\"\ndims = [2, 2, 2]\ndtype = \"u8\"\nheader_bytes = 1000000000000");
    let o = run_bounded(dsr().args(["render", s(&sc), "-o", s(&d.join("o.png"))]));
    assert_refused(&o, &["ball.raw.gz", "gzip data can hold"], "raw.gz header_bytes");
    assert!(!d.join("o.png").exists());
}

/// `data` as a gzip file with one stored (uncompressed) deflate block, so
/// the test needs no compression crate.
fn flate2_free_gzip(data: &[u8]) -> Vec<u8> {
    let mut v = vec![0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 255];
    let n = data.len() as u16;
    v.push(1); // final stored block
    v.extend(n.to_le_bytes());
    v.extend((!n).to_le_bytes());
    v.extend(data);
    v.extend(crc32(data).to_le_bytes());
    v.extend((data.len() as u32).to_le_bytes());
    v
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0xEDB8_8320 } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn oversized_scene_file_is_refused_naming_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.toml");
    let f = std::fs::File::create(&p).unwrap();
    f.set_len(17 << 20).unwrap(); // sparse: no time or disk to make
    let o = run_bounded(dsr().args(["render", s(&p), "-o", s(&dir.path().join("o.png"))]));
    assert_refused(&o, &["big.toml", "scene file is 17.0 MiB, more than the limit of 16.0 MiB"], "big scene");
}

#[test]
fn outputs_that_are_inputs_by_any_name_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ball = write_ball(d);
    let sc = scene(d, "s.toml", RAW_BALL);
    // the ball through a symbolic and a hard link with an output's extension
    std::os::unix::fs::symlink(&ball, d.join("sym.png")).unwrap();
    std::fs::hard_link(&ball, d.join("hard.npy")).unwrap();
    std::fs::hard_link(&sc, d.join("scene.png")).unwrap();
    // a detached header whose data file is hard-linked as a .json
    std::fs::write(d.join("data.raw"), [1u8; 8]).unwrap();
    std::fs::hard_link(d.join("data.raw"), d.join("data.json")).unwrap();
    std::fs::write(
        d.join("v.nhdr"),
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: data.raw\n",
    )
    .unwrap();
    let nhdr = scene(d, "n.toml", "file = \"v.nhdr\"");
    let o = |n: &str| d.join(n).to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["render".into(), s(&sc).into(), "-o".into(), o("sym.png")], "sym.png"),
        (vec!["render".into(), s(&sc).into(), "-o".into(), o("scene.png")], "scene.png"),
        (vec!["render".into(), s(&sc).into(), "-o".into(), o("o.png"), "--depth".into(), o("hard.npy")], "hard.npy"),
        (
            vec!["render".into(), s(&nhdr).into(), "-o".into(), o("o.png"), "--stats".into(), o("data.json")],
            "data.json",
        ),
    ];
    let before = names(d);
    let sums: Vec<Vec<u8>> =
        ["ball.raw", "s.toml", "data.raw"].iter().map(|n| std::fs::read(d.join(n)).unwrap()).collect();
    for (args, path) in cases {
        let out = run_bounded(dsr().args(&args));
        assert_refused(&out, &[path, "the output is the input file"], &format!("{args:?}"));
        assert_eq!(names(d), before, "{args:?}: something was written");
    }
    let after: Vec<Vec<u8>> =
        ["ball.raw", "s.toml", "data.raw"].iter().map(|n| std::fs::read(d.join(n)).unwrap()).collect();
    assert!(sums == after, "an input changed");
    // voxelise onto its own mesh through a link
    let mesh = d.join("m.obj");
    std::fs::copy(repo().join("testdata/meshes/cube.obj"), &mesh).unwrap();
    std::fs::hard_link(&mesh, d.join("m.nrrd")).unwrap();
    let out = run_bounded(dsr().args(["voxelise", s(&mesh), "-o", &o("m.nrrd"), "--quiet"]));
    assert_refused(&out, &["m.nrrd", "the output is the input file"], "voxelise onto its mesh");
    assert_eq!(std::fs::read(&mesh).unwrap(), std::fs::read(repo().join("testdata/meshes/cube.obj")).unwrap());
}

#[test]
fn outputs_that_are_one_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_ball(d);
    let sc = scene(d, "s.toml", RAW_BALL);
    std::fs::write(d.join("a.npy"), b"previous").unwrap();
    std::fs::hard_link(d.join("a.npy"), d.join("b.npy")).unwrap();
    let o = |n: &str| d.join(n).to_str().unwrap().to_string();
    let dot = format!("{}/./x.npy", s(d));
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--depth".into(), o("x.npy"), "--normals".into(), dot.clone()], "./x.npy"),
        (vec!["--depth".into(), o("a.npy"), "--normals".into(), o("b.npy")], "b.npy"),
    ];
    for (extra, path) in cases {
        let mut cmd = dsr();
        cmd.args(["render", s(&sc), "-o", &o("o.png")]).args(&extra);
        let out = run_bounded(&mut cmd);
        assert_refused(&out, &[path, "given as two outputs", "each output needs its own file"], &format!("{extra:?}"));
        assert_eq!(names(d), ["a.npy", "b.npy", "ball.raw", "s.toml"], "{extra:?}");
    }
    // --depth naming -o's file: its extension already says it cannot be
    let out = run_bounded(dsr().args(["render", s(&sc), "-o", &o("o.png"), "--depth", &o("o.png")]));
    assert_refused(&out, &["o.png", "supported: .npy"], "--depth = -o");
    assert_eq!(std::fs::read(d.join("a.npy")).unwrap(), b"previous");
}

#[test]
fn read_only_special_and_folder_outputs_are_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_ball(d);
    let sc = scene(d, "s.toml", RAW_BALL);
    let mesh = repo().join("testdata/meshes/cube.obj");
    // read-only by mode: refused even as root, who could write it
    let ro = d.join("ro.png");
    std::fs::write(&ro, b"keep").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    let ro_vol = d.join("ro.nrrd");
    std::fs::write(&ro_vol, b"keep").unwrap();
    std::fs::set_permissions(&ro_vol, std::fs::Permissions::from_mode(0o444)).unwrap();
    mkfifo(&d.join("fifo.png"));
    mkfifo(&d.join("fifo.nrrd"));
    std::os::unix::fs::symlink("/dev/null", d.join("null.png")).unwrap();
    std::os::unix::fs::symlink("/dev/null", d.join("null.nrrd")).unwrap();
    std::fs::create_dir(d.join("folder.png")).unwrap();
    std::fs::create_dir(d.join("folder.nrrd")).unwrap();
    let o = |n: &str| d.join(n).to_str().unwrap().to_string();
    let render = |out: &str| vec!["render".to_string(), s(&sc).into(), "-o".into(), out.into(), "--quiet".into()];
    let voxelise = |out: &str| vec!["voxelise".to_string(), s(&mesh).into(), "-o".into(), out.into(), "--quiet".into()];
    let cases: Vec<(Vec<String>, &str, &str)> = vec![
        (render(&o("ro.png")), "ro.png", "is read-only"),
        (voxelise(&o("ro.nrrd")), "ro.nrrd", "is read-only"),
        (render(&o("fifo.png")), "fifo.png", "is a FIFO (named pipe), not a regular file"),
        (voxelise(&o("fifo.nrrd")), "fifo.nrrd", "is a FIFO (named pipe), not a regular file"),
        (render(&o("null.png")), "null.png", "is a character device, not a regular file"),
        (voxelise(&o("null.nrrd")), "null.nrrd", "is a character device, not a regular file"),
        (render(&o("folder.png")), "folder.png", "is a folder"),
        (voxelise(&o("folder.nrrd")), "folder.nrrd", "is a folder"),
        (
            vec!["render".into(), s(&sc).into(), "-o".into(), o("ok.png"), "--stats".into(), o("fifo.png")],
            "fifo.png",
            "supported: .json",
        ),
    ];
    let before = names(d);
    for (args, path, want) in cases {
        let out = run_bounded(dsr().args(&args));
        assert_refused(&out, &[path, want], &format!("{args:?}"));
        assert_eq!(names(d), before, "{args:?}: something was written");
    }
    assert_eq!(std::fs::read(&ro).unwrap(), b"keep");
    assert_eq!(std::fs::read(&ro_vol).unwrap(), b"keep");
    assert!(std::fs::symlink_metadata(d.join("fifo.png")).unwrap().file_type().is_fifo());
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    assert!(std::fs::symlink_metadata(d.join("null.png")).unwrap().file_type().is_symlink());
}

#[test]
fn an_output_through_a_symbolic_link_replaces_its_target_and_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_ball(d);
    let sc = scene(d, "s.toml", RAW_BALL);
    std::fs::create_dir(d.join("real")).unwrap();
    std::fs::write(d.join("real/t.png"), b"old").unwrap();
    std::os::unix::fs::symlink("real/t.png", d.join("link.png")).unwrap();
    let out = run_bounded(dsr().args(["render", s(&sc), "-o", s(&d.join("link.png")), "--quiet"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::symlink_metadata(d.join("link.png")).unwrap().file_type().is_symlink());
    assert!(std::fs::read(d.join("real/t.png")).unwrap().starts_with(b"\x89PNG"));
    assert_eq!(names(&d.join("real")), ["t.png"], "no temporary file left");
}

/// Waits until `count` temporary `.dsr-*.tmp` files have appeared in `dir`
/// (the write phase has begun), or `child` has exited.
fn wait_for_temporaries(child: &mut Child, dir: &Path, count: usize) {
    let t0 = Instant::now();
    loop {
        let temps = names(dir).iter().filter(|n| n.starts_with(".dsr-")).count();
        if temps >= count || child.try_wait().unwrap().is_some() {
            return;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no temporary file after 60 s");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn kill(child: &Child, signal: &str) {
    assert!(Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap().success());
}

/// A scene whose camera looks away from the volume: the render is quick,
/// and the outputs of a large image take long to write.
fn empty_scene(dir: &Path) -> PathBuf {
    write_ball(dir);
    let text = SCENE.replace("VOLUME", RAW_BALL).replace("look_at = [7.5, 7.5, 7.5]", "look_at = [80.0, -60.0, 60.0]");
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_signal_during_the_writes_cancels_them_all_and_leaves_nothing() {
    for (signal, code) in [("-INT", 130), ("-TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let sc = empty_scene(d);
        std::fs::write(d.join("o.png"), b"previous").unwrap();
        let mut child = dsr()
            .args(["render", s(&sc), "-o", s(&d.join("o.png")), "--width", "3000", "--height", "3000"])
            .args(["--depth", s(&d.join("d.npy")), "--normals", s(&d.join("n.npy")), "--quiet"])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // the PNG is staged and the depth is being written: all or nothing
        wait_for_temporaries(&mut child, d, 2);
        kill(&child, signal);
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{signal}: {err}");
        assert!(err.contains("cancelled") && err.contains("nothing was written"), "{signal}: {err}");
        assert_eq!(names(d), ["ball.raw", "o.png", "s.toml"], "{signal}: left behind");
        assert_eq!(std::fs::read(d.join("o.png")).unwrap(), b"previous", "{signal}");
    }
}

#[test]
fn sigterm_during_a_render_exits_143_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big.png");
    let scene = repo().join("examples/hydrogen_shadows.toml");
    let child = dsr()
        .args(["render", s(&scene), "-o", s(&out), "--width", "6000", "--height", "6000", "--samples", "4", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(700));
    kill(&child, "-TERM");
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(143), "{err}");
    assert!(err.contains("cancelled (SIGTERM)"), "{err}");
    assert!(names(dir.path()).is_empty(), "nothing left behind");
}

#[test]
fn a_signal_during_a_volume_write_leaves_no_temporary() {
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let out = d.join("cube.nrrd");
        let mut child = dsr()
            .args(["voxelise", s(&repo().join("testdata/meshes/cube.obj")), "-o", s(&out)])
            .args(["--resolution", "320", "--quiet"])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_temporaries(&mut child, d, 1);
        kill(&child, signal);
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{signal}: {err}");
        assert!(names(d).is_empty(), "{signal}: left behind: {:?}", names(d));
    }
}
