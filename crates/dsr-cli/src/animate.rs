//! `dsr animate SCENE.toml -o OUT`: a turntable (`--orbit N`), an isovalue
//! sweep (`--iso-sweep A:B:N`) or the scene's `[[keyframes]]` at `--fps`,
//! to a PNG sequence (`frames/%04d.png`), a GIF or an MP4 (ffmpeg).
//!
//! The frames come from [`dsr::scene::animation`] (the Python package's
//! too), each rendered as `dsr render` renders the scene with that frame's
//! camera and surface values; the cell classes are kept between frames
//! ([`dsr::PrepCache`]), so an orbit classifies once. With `--scheduler`
//! the work goes to a Dask cluster through the Python package
//! ([`crate::cluster`]).

use crate::args::parse_threads;
use crate::progress;
use anyhow::{bail, Context};
use clap::Args;
use dsr::output::check_output;
use dsr::scene::animation::{frames, Motion};
use dsr::video::{frame_path, FrameWriter, VideoFormat};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Frames of a PNG sequence written so far (for the message on Ctrl-C).
pub static FRAMES_WRITTEN: AtomicUsize = AtomicUsize::new(0);

/// `dsr animate`.
#[derive(Args, Debug)]
#[command(after_help = "Motions (one of): --orbit N, --iso-sweep A:B:N, or the scene's [[keyframes]] (the default). \
Frame k of an animation is the image `dsr render` gives for the scene with that frame's camera and surface values. \
A PNG sequence keeps the frames finished before a Ctrl-C (and no partial one); a GIF or MP4 is written whole or \
not at all. MP4 needs ffmpeg on PATH (or DSR_FFMPEG).")]
pub struct AnimateArgs {
    /// The scene file (.toml).
    pub scene: PathBuf,
    /// Output: a PNG sequence pattern (frames/%04d.png), out.gif or out.mp4.
    #[arg(short, long)]
    pub output: PathBuf,
    /// A turntable: N frames of one full turn about the camera's up axis through its look-at point.
    #[arg(long, value_name = "N")]
    pub orbit: Option<u32>,
    /// With --orbit: the eye's elevation in degrees above the plane normal to up [default: the camera's].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub elevation: Option<f64>,
    /// The first surface's isovalue from A to B in N frames (both ends included).
    #[arg(long, value_name = "A:B:N", allow_hyphen_values = true)]
    pub iso_sweep: Option<String>,
    /// Frames per second: the keyframes' sampling, and the GIF's or MP4's playback rate.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f64,
    /// Overrides of [image] width, height and samples.
    #[command(flatten)]
    pub size: crate::args::ImageSizeArgs,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Render on a Dask cluster: the scheduler's address (tcp://HOST:8786), through the Python
    /// package (pip install './bindings/python[dask]'; DSR_PYTHON names its python).
    #[arg(long, value_name = "URL")]
    pub scheduler: Option<String>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

impl AnimateArgs {
    /// The motion the flags ask for (`None`: the scene's keyframes).
    fn motion(&self) -> anyhow::Result<Motion> {
        if self.orbit.is_some() && self.iso_sweep.is_some() {
            bail!("give one of --orbit and --iso-sweep, not both");
        }
        if self.elevation.is_some() && self.orbit.is_none() {
            bail!("--elevation applies to --orbit");
        }
        if !(self.fps > 0.0 && self.fps.is_finite()) {
            bail!("--fps: expected a positive number, got {}", self.fps);
        }
        if let Some(n) = self.orbit {
            return Ok(Motion::Orbit { frames: n, elevation_degrees: self.elevation });
        }
        if let Some(s) = &self.iso_sweep {
            return iso_sweep(s);
        }
        Ok(Motion::Keyframes { fps: self.fps })
    }
}

/// `--iso-sweep A:B:N`.
fn iso_sweep(s: &str) -> anyhow::Result<Motion> {
    let bad = || anyhow::anyhow!("--iso-sweep: expected A:B:N (two finite isovalues and a frame count), got {s:?}");
    let parts: Vec<&str> = s.split(':').map(str::trim).collect();
    let [a, b, n] = parts[..] else { return Err(bad()) };
    let number = |v: &str| v.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(bad);
    let frames = n.parse::<u32>().ok().filter(|&n| n >= 1).ok_or_else(bad)?;
    Ok(Motion::IsoSweep { from: number(a)?, to: number(b)?, frames })
}

pub fn run(a: &AnimateArgs, cancel: &AtomicBool) -> anyhow::Result<()> {
    if a.scheduler.is_some() {
        return crate::cluster::run("animate");
    }
    let motion = a.motion()?;
    if !a.scene.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        bail!("{}: dsr animate takes a scene file (.toml)", a.scene.display());
    }
    // Where the frames go: checked before anything is rendered.
    let format = VideoFormat::of(&a.output)?;
    let first = match format {
        VideoFormat::PngSequence => frame_path(&a.output, 0)?,
        _ => a.output.clone(),
    };
    let ext = match format {
        VideoFormat::PngSequence => ".png",
        VideoFormat::Gif => ".gif",
        VideoFormat::Mp4 => ".mp4",
    };
    check_output(&first, &[ext], &[&a.scene])?;
    let ffmpeg = if format == VideoFormat::Mp4 {
        Some(find_ffmpeg().ok_or_else(|| anyhow::anyhow!("{}: {}", a.output.display(), dsr::video::NO_FFMPEG))?)
    } else {
        None
    };
    if let Some(n) = a.threads {
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("setting up the thread pool")?;
    }

    let (mut scene, keyframes, warnings) = dsr::scene::load_scene_with_keyframes(&a.scene, cancel)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    a.size.apply(&mut scene);
    scene.validate()?;
    if matches!(motion, Motion::Keyframes { .. }) && keyframes.is_empty() {
        bail!("{}: the scene has no [[keyframes]]: give --orbit N or --iso-sweep A:B:N", a.scene.display());
    }
    let frames = frames(&scene, &keyframes, &motion)?;
    // no frame replaces a file the scene reads
    let read = dsr::input::files_read();
    let inputs: Vec<&Path> = read.iter().map(PathBuf::as_path).collect();
    check_output(&first, &[ext], &inputs)?;

    let mut writer = FrameWriter::create(&a.output, scene.width, scene.height, a.fps, ffmpeg.as_deref())?;
    let pb = progress::bar(frames.len() as u64, a.quiet, "frames");
    let mut cache = dsr::PrepCache::default();
    let mut warned = BTreeSet::new();
    for (k, frame) in frames.iter().enumerate() {
        if cancel.load(Ordering::Relaxed) {
            return Err(dsr::Error::Cancelled.into());
        }
        let mut s = scene.clone();
        frame.apply(&mut s);
        let prep = dsr::Prepared::with_cache(&s, &mut cache).with_context(|| format!("frame {k}"))?;
        let out = dsr::render(&prep, &dsr::Control { cancel: Some(cancel), progress: None, first_pass: None })?;
        for w in out.warnings {
            if warned.insert(w.clone()) {
                pb.suspend(|| eprintln!("warning: frame {k}: {w}"));
            }
        }
        writer.add(k, &out.image)?;
        if format == VideoFormat::PngSequence {
            FRAMES_WRITTEN.store(k + 1, Ordering::Relaxed);
        }
        pb.inc(1);
    }
    writer.finish()?;
    pb.finish_and_clear();
    Ok(())
}

/// The ffmpeg to encode MP4s with: `$DSR_FFMPEG`, else `ffmpeg` on `PATH`.
fn find_ffmpeg() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("DSR_FFMPEG").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join("ffmpeg")).find(|p| p.is_file())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn iso_sweeps_parse_or_name_the_flag() {
        assert_eq!(iso_sweep("-1:2.5:10").unwrap(), Motion::IsoSweep { from: -1.0, to: 2.5, frames: 10 });
        for bad in ["1:2", "1:2:0", "a:2:3", "1:inf:3", "1:2:3:4"] {
            assert!(iso_sweep(bad).unwrap_err().to_string().starts_with("--iso-sweep: expected A:B:N"), "{bad}");
        }
    }
}
