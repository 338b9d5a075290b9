//! `dsr animate`: PNG sequences, GIF and MP4 outputs, frames identical to
//! `dsr render` with the frame's camera, and the bad-input messages.
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, write_ball, BALL_SCENE};
use std::path::Path;

fn scene_in(dir: &Path, extra: &str) -> std::path::PathBuf {
    write_ball(dir);
    let scene = dir.join("s.toml");
    std::fs::write(&scene, format!("{BALL_SCENE}{extra}")).unwrap();
    scene
}

fn run_ok(args: &[&str]) -> String {
    let o = dsr().args(args).output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn run_err(args: &[&str]) -> String {
    let o = dsr().args(args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn orbit_frames_are_the_renders_of_their_cameras() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_in(dir.path(), "");
    std::fs::create_dir(dir.path().join("frames")).unwrap();
    let pattern = dir.path().join("frames/%04d.png");
    run_ok(&["animate", scene.to_str().unwrap(), "-o", pattern.to_str().unwrap(), "--orbit", "4", "--quiet"]);
    let names: Vec<String> = {
        let mut v: Vec<String> = std::fs::read_dir(dir.path().join("frames"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names, ["0000.png", "0001.png", "0002.png", "0003.png"]);
    // frame k is `dsr render` with frame k's eye (the core's orbit maths)
    let s = dsr::scene::load_scene(&scene).unwrap();
    let cams = dsr::scene::animation::orbit(&s.camera, 4, None).unwrap();
    for k in [0, 1, 3] {
        let e = cams[k].eye();
        let still = dir.path().join(format!("still{k}.png"));
        run_ok(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            still.to_str().unwrap(),
            "--quiet",
            "--eye",
            &format!("{},{},{}", e.x, e.y, e.z),
        ]);
        let frame = std::fs::read(dir.path().join(format!("frames/{k:04}.png"))).unwrap();
        assert_eq!(frame, std::fs::read(&still).unwrap(), "frame {k}");
    }
    let f0 = std::fs::read(dir.path().join("frames/0000.png")).unwrap();
    let f1 = std::fs::read(dir.path().join("frames/0001.png")).unwrap();
    assert_ne!(f0, f1, "the camera turns");
}

#[test]
fn a_gif_has_every_frame_at_the_image_size() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_in(dir.path(), "");
    let out = dir.path().join("sweep.gif");
    run_ok(&[
        "animate",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--iso-sweep",
        "60:140:5",
        "--fps",
        "10",
    ]);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(&out).unwrap()).unwrap();
    assert_eq!((d.width(), d.height()), (40, 30));
    let mut n = 0;
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height, f.delay), (40, 30, 10));
        n += 1;
    }
    assert_eq!(n, 5);
}

#[test]
fn keyframes_give_time_times_fps_frames() {
    let dir = tempfile::tempdir().unwrap();
    let keys = "\n[[keyframes]]\ntime = 0\n\n[[keyframes]]\ntime = 1.5\neye = [-40.0, -30.0, 30.0]\n\
                surfaces = [{ surface = 0, iso = 80.0 }]\n";
    let scene = scene_in(dir.path(), keys);
    let pattern = dir.path().join("k%d.png");
    run_ok(&["animate", scene.to_str().unwrap(), "-o", pattern.to_str().unwrap(), "--fps", "4", "--quiet"]);
    // t = 0, 0.25, ..., 1.5
    for k in 0..7 {
        assert!(dir.path().join(format!("k{k}.png")).is_file(), "frame {k}");
    }
    assert!(!dir.path().join("k7.png").exists());
    // a still render checks the table too
    let bad = scene_in(dir.path(), "\n[[keyframes]]\ntime = 1\n[[keyframes]]\ntime = 0\n");
    let e = run_err(&["render", bad.to_str().unwrap(), "-o", dir.path().join("x.png").to_str().unwrap()]);
    assert!(e.contains("keyframes[1].time = 0 must be after keyframes[0].time = 1"), "{e}");
}

#[test]
fn an_mp4_opens_with_the_right_frames_and_size() {
    let Some(ffprobe) = ["/usr/bin/ffprobe", "/usr/local/bin/ffprobe"].into_iter().find(|p| Path::new(p).is_file())
    else {
        eprintln!("skipped: ffprobe/ffmpeg not installed");
        return;
    };
    if std::process::Command::new("ffmpeg").arg("-version").output().is_err() {
        eprintln!("skipped: ffmpeg not on PATH");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_in(dir.path(), "");
    let out = dir.path().join("turn.mp4");
    run_ok(&["animate", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--orbit", "6", "--quiet"]);
    let o = std::process::Command::new(ffprobe)
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args(["-show_entries", "stream=width,height,nb_read_frames", "-of", "csv=p=0"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "40,30,6");
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(!names.iter().any(|n| n.to_string_lossy().ends_with(".tmp")), "{names:?}");
}

#[test]
fn bad_animations_are_refused_with_one_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_in(dir.path(), "");
    let s = scene.to_str().unwrap();
    let out = |n: &str| dir.path().join(n).to_str().unwrap().to_owned();
    let e = run_err(&["animate", s, "-o", &out("a.gif")]);
    assert!(e.contains("has no [[keyframes]]: give --orbit N or --iso-sweep A:B:N"), "{e}");
    let e = run_err(&["animate", s, "-o", &out("a.avi"), "--orbit", "3"]);
    assert!(e.contains("expected a PNG sequence pattern (frames/%04d.png), a .gif or an .mp4"), "{e}");
    let e = run_err(&["animate", s, "-o", &out("a.png"), "--orbit", "3"]);
    assert!(e.contains("needs one %d or %04d"), "{e}");
    let e = run_err(&["animate", s, "-o", &out("a.gif"), "--orbit", "3", "--iso-sweep", "1:2:3"]);
    assert!(e.contains("give one of --orbit and --iso-sweep"), "{e}");
    let e = run_err(&["animate", s, "-o", &out("a.gif"), "--orbit", "3", "--elevation", "95"]);
    assert!(e.contains("elevation 95 degrees must be in (-90, 90)"), "{e}");
    let e = run_err(&["animate", s, "-o", &out("nofolder/%d.png"), "--orbit", "3"]);
    assert!(e.contains("nofolder"), "{e}");
    // an MP4 without ffmpeg: one line naming what to install
    let o = dsr()
        .args(["animate", s, "-o", &out("a.mp4"), "--orbit", "3"])
        .env("PATH", "")
        .env_remove("DSR_FFMPEG")
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("needs ffmpeg") && e.contains("apt-get install ffmpeg"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    let mut left: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    assert_eq!(left, ["ball.raw", "s.toml"]);
}

#[test]
fn ctrl_c_keeps_the_finished_frames_and_no_partial_one() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_in(dir.path(), "");
    let pattern = dir.path().join("f%04d.png");
    let child = dsr()
        .args(["animate", scene.to_str().unwrap(), "-o", pattern.to_str().unwrap(), "--orbit", "100000"])
        .args(["--width", "200", "--height", "150", "--quiet"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !dir.path().join("f0002.png").exists() {
        assert!(t0.elapsed().as_secs() < 120, "no frames after 120 s");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("finished frames were kept, no partial one"), "{err}");
    let mut frames = 0;
    for e in std::fs::read_dir(dir.path()).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "left behind: {name}");
        if name.starts_with('f') {
            let (w, h, _) = dsr::image::read_png_srgb8(&dir.path().join(&name)).unwrap();
            assert_eq!((w, h), (200, 150), "{name} is whole");
            frames += 1;
        }
    }
    assert!(frames >= 3, "{frames}");
}
