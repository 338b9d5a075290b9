//! `dsr render SCENE -o OUT.png`, and `dsr render VOLUME -o OUT.png` (a
//! quick look, [`dsr::scene::quick`]).

use crate::args::RenderArgs;
use crate::progress;
use anyhow::{bail, Context};
use dsr::math::DVec3;
use dsr::output::{check_distinct, check_output, StagedOutputs};
use dsr::scene::desc::load_scene_with_warnings;
use dsr::scene::{change_camera, check, load_quick_scene, CameraChange, QuickLook, Scene, View};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

pub fn run(a: &RenderArgs, cancel: &AtomicBool) -> anyhow::Result<()> {
    if a.scheduler.is_some() {
        return crate::cluster::run("render");
    }
    let outputs = outputs(a);
    check_outputs(&outputs, &[&a.input])?;
    if let Some(n) = a.threads {
        if n == 0 {
            bail!("--threads must be at least 1");
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("setting up the thread pool")?;
    }
    let t0 = Instant::now();
    let (mut scene, warnings) = load(a, cancel)?;
    // Now that the scene's volumes and meshes are known: none is an output.
    let read = dsr::input::files_read();
    check_outputs(&outputs, &read.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    a.size.apply(&mut scene);
    if let Some(m) = &a.antialias {
        scene.antialias = m.parse().context("--antialias")?;
    }
    if let Some(m) = &a.intersection {
        scene.settings.intersection = m.parse().context("--intersection")?;
    }
    if let Some(s) = &a.shadows {
        scene.settings.shadows = s.parse().context("--shadows")?;
    }
    if let Some(b) = &a.shadow_bound {
        scene.settings.shadow_bound = b.parse().context("--shadow-bound")?;
    }
    let load_s = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    let prep = dsr::Prepared::new(&scene)?;
    let preprocess_s = t1.elapsed().as_secs_f64();

    let t2 = Instant::now();
    let tiles = (scene.width.div_ceil(dsr::render::TILE) * scene.height.div_ceil(dsr::render::TILE)) as u64;
    let pb = progress::bar(tiles, a.quiet, "rendering");
    let progress = |done: u64, _total: u64| pb.set_position(done);
    let out = dsr::render(&prep, &dsr::Control { cancel: Some(cancel), progress: Some(&progress), first_pass: None })?;
    pb.finish_and_clear();
    let render_s = t2.elapsed().as_secs_f64();
    // an empty image is written all the same (exit 0), with a word why
    for w in &out.warnings {
        eprintln!("warning: {w}");
    }

    // Every output to its temporary file, then all renamed, or none.
    let mut staged = StagedOutputs::new(Some(cancel));
    out.image.stage_png(&mut staged, &a.output)?;
    let (w, h) = (scene.width as u64, scene.height as u64);
    if let Some(p) = &a.depth {
        dsr::io::stage_npy_f32(&mut staged, p, &[h, w], &out.depth)?;
    }
    if let Some(p) = &a.normals {
        let flat: Vec<f32> = out.normals.iter().flatten().copied().collect();
        dsr::io::stage_npy_f32(&mut staged, p, &[h, w, 3], &flat)?;
    }
    if let Some(p) = &a.stats {
        let mut v = serde_json::to_value(out.stats)?;
        if let Some(m) = v.as_object_mut() {
            m.insert("load_s".into(), load_s.into());
            m.insert("preprocess_s".into(), preprocess_s.into());
            m.insert("render_s".into(), render_s.into());
            m.insert("width".into(), w.into());
            m.insert("height".into(), h.into());
            m.insert("threads".into(), rayon::current_num_threads().into());
            let (t, i): (u64, u64) =
                (0..scene.surfaces.len()).map(|s| prep.classes(s).counts()).fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
            m.insert("transverse_cells".into(), t.into());
            m.insert("interior_cells".into(), i.into());
        }
        let text = serde_json::to_string_pretty(&v)?;
        staged.stage(p, |f| f.write_all(text.as_bytes()).map_err(|e| dsr::Error::io(p, e)))?;
    }
    staged.commit()?;
    Ok(())
}

/// The scene file, or the quick look of the volume file, with the camera
/// flags applied.
fn load(a: &RenderArgs, cancel: &AtomicBool) -> anyhow::Result<(Scene, Vec<String>)> {
    let view = a.view.as_deref().map(|v| v.parse::<View>().context("--view")).transpose()?;
    let change = CameraChange {
        eye: a.eye.as_deref().map(|s| position("--eye", s)).transpose()?,
        look_at: a.look_at.as_deref().map(|s| position("--look-at", s)).transpose()?,
        up: a.up.as_deref().map(|s| direction("--up", s)).transpose()?,
        fov_degrees: a.fov.as_deref().map(fov).transpose()?,
    };
    let is_scene = a.input.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if !is_scene {
        let q = QuickLook {
            iso: a.surface.iso.as_deref().map(iso).transpose()?,
            color: a.surface.color.as_deref().map(color).transpose()?,
            view,
            camera: change,
            load: a.choice.options(a.raw.layout()?),
        };
        return Ok(load_quick_scene(&a.input, &q, cancel)?);
    }
    if a.surface.given() {
        bail!(
            "--iso and --color apply to a quick look of a volume file, not to the scene {} (it sets them in [[surfaces]])",
            a.input.display()
        );
    }
    if a.raw.given() {
        bail!("--dims, --dtype and --endian apply to raw volume files, not to the scene {}", a.input.display());
    }
    if a.choice.given() {
        bail!(
            "--series, --level, --channel, --time and --array apply to a quick look of a volume file, not to the \
             scene {} (it sets them in [volumes.NAME])",
            a.input.display()
        );
    }
    let (mut scene, mut warnings) = load_scene_with_warnings(&a.input, cancel)?;
    if view.is_some() || !change.is_empty() {
        warnings.extend(change_camera(&mut scene, view, &change)?);
    }
    Ok((scene, warnings))
}

/// `X,Y,Z` of the flag `flag`: three finite numbers.
fn vector(flag: &str, s: &str) -> anyhow::Result<DVec3> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let numbers: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite())).collect();
    match numbers.as_deref() {
        Some(&[x, y, z]) => Ok(DVec3::new(x, y, z)),
        _ => bail!("{flag}: expected X,Y,Z (three finite numbers separated by commas), got {s:?}"),
    }
}

/// A position flag: within the world limit.
fn position(flag: &str, s: &str) -> anyhow::Result<DVec3> {
    let p = vector(flag, s)?;
    check::position(flag, p).map_err(anyhow::Error::msg)
}

/// A direction flag: not zero.
fn direction(flag: &str, s: &str) -> anyhow::Result<DVec3> {
    let d = vector(flag, s)?;
    check::direction(flag, d).map_err(anyhow::Error::msg)?;
    Ok(d)
}

/// `--fov DEGREES`: in (0, 180).
fn fov(s: &str) -> anyhow::Result<f64> {
    match s.trim().parse::<f64>() {
        Ok(d) if d > 0.0 && d < 180.0 => Ok(d),
        _ => bail!("--fov: expected degrees in (0, 180), got {s:?}"),
    }
}

/// `--iso V`: a finite number.
pub(crate) fn iso(s: &str) -> anyhow::Result<f64> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => bail!("--iso: expected a finite number, got {s:?}"),
    }
}

/// `--color R,G,B`: linear RGB components in [0, 1].
pub(crate) fn color(s: &str) -> anyhow::Result<[f64; 3]> {
    let bad = || anyhow::anyhow!("--color: expected R,G,B (three numbers in [0, 1]), got {s:?}");
    let c = vector("--color", s).map_err(|_| bad())?;
    if c.cmpge(DVec3::ZERO).all() && c.cmple(DVec3::ONE).all() {
        Ok(c.to_array())
    } else {
        Err(bad())
    }
}

/// Every output path with the extension its writer produces.
fn outputs(a: &RenderArgs) -> Vec<(&Path, &'static str)> {
    [(Some(&a.output), ".png"), (a.depth.as_ref(), ".npy"), (a.normals.as_ref(), ".npy"), (a.stats.as_ref(), ".json")]
        .into_iter()
        .filter_map(|(p, ext)| p.map(|p| (p.as_path(), ext)))
        .collect()
}

/// Refuses, before rendering, an output whose folder is missing, whose
/// extension its writer does not produce, that is a folder, a device, a FIFO
/// or read-only, that is one of `inputs`, or that two outputs share.
fn check_outputs(outputs: &[(&Path, &str)], inputs: &[&Path]) -> anyhow::Result<()> {
    for &(path, ext) in outputs {
        check_output(path, &[ext], inputs)?;
    }
    check_distinct(&outputs.iter().map(|&(p, _)| p).collect::<Vec<_>>())?;
    Ok(())
}
