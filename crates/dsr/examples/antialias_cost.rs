//! Measures adaptive anti-aliasing against the full grid: for each scene,
//! renders `samples = 1` (grid), `samples = S` (grid) and `samples = S`
//! (adaptive), alternating, on one thread, and prints the median render time
//! of each (render only: no loading, classification or PNG encoding), the
//! ratio adaptive / one-sample, the share of refined pixels and the mean
//! absolute difference of the 8-bit sRGB images against the `S` grid (in
//! levels, over every channel of every pixel; the target is ≤ 1).
//!
//! `cargo run --release -p dsr --example antialias_cost -- [--size N] [--runs R] [--samples S] SCENE.toml...`
//!
//! `--only grid1|grid|adaptive SCENE.toml` renders that one mode once and
//! prints nothing else, for instruction counts of the render alone:
//! `valgrind --tool=callgrind --toggle-collect='dsr::render::render' target/release/examples/antialias_cost --only adaptive SCENE.toml`.

use dsr::render::{render, Control, Prepared};
use dsr::scene::desc::load_scene;
use dsr::scene::{Antialias, Scene};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1).peekable();
    let (mut size, mut runs, mut samples, mut only) = (None::<u32>, 5usize, 3u32, None::<String>);
    let mut scenes = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--size" => size = Some(args.next().ok_or("--size N")?.parse()?),
            "--runs" => runs = args.next().ok_or("--runs R")?.parse()?,
            "--samples" => samples = args.next().ok_or("--samples S")?.parse()?,
            "--only" => only = Some(args.next().ok_or("--only grid1|grid|adaptive")?),
            _ => scenes.push(a),
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    if only.is_none() {
        println!("scene | size | grid 1 (s) | grid {samples} (s) | adaptive {samples} (s) | adaptive / grid 1 | grid {samples} / grid 1 | refined | MAD grid 1 | MAD adaptive");
    }
    for path in scenes {
        let mut base = load_scene(std::path::Path::new(&path))?;
        if let Some(n) = size {
            // keep the aspect: the longer side is n
            let f = n as f64 / base.width.max(base.height) as f64;
            base.width = ((base.width as f64 * f).round() as u32).max(1);
            base.height = ((base.height as f64 * f).round() as u32).max(1);
        }
        let variant = |s: u32, aa: Antialias| -> Scene {
            let mut sc = base.clone();
            sc.samples = s;
            sc.antialias = aa;
            sc
        };
        if let Some(m) = &only {
            let scene = match m.as_str() {
                "grid1" => variant(1, Antialias::Grid),
                "grid" => variant(samples, Antialias::Grid),
                "adaptive" => variant(samples, Antialias::Adaptive),
                _ => return Err(format!("--only {m}: expected grid1, grid or adaptive").into()),
            };
            let prep = Prepared::new(&scene)?;
            pool.install(|| render(&prep, &Control::default()))?;
            continue;
        }
        let modes =
            [variant(1, Antialias::Grid), variant(samples, Antialias::Grid), variant(samples, Antialias::Adaptive)];
        let preps: Vec<Prepared> = modes.iter().map(Prepared::new).collect::<Result<_, _>>()?;
        let mut times = vec![Vec::new(); 3];
        let mut outs = [None, None, None];
        pool.install(|| -> Result<(), dsr::Error> {
            for _ in 0..runs {
                for (i, p) in preps.iter().enumerate() {
                    let t = Instant::now();
                    let out = render(p, &Control::default())?;
                    times[i].push(t.elapsed().as_secs_f64());
                    outs[i] = Some(out);
                }
            }
            Ok(())
        })?;
        let med: Vec<f64> = times
            .iter_mut()
            .map(|t| {
                t.sort_by(f64::total_cmp);
                t[t.len() / 2]
            })
            .collect();
        let srgb: Vec<Vec<u8>> = outs.iter().flatten().map(|o| o.image.to_srgb8()).collect();
        let mad =
            |a: &[u8], b: &[u8]| a.iter().zip(b).map(|(x, y)| x.abs_diff(*y) as f64).sum::<f64>() / a.len() as f64;
        let adaptive = outs[2].as_ref().ok_or("no render")?;
        let refined = adaptive.stats.refined_pixels as f64 / (base.width * base.height) as f64;
        println!(
            "{path} | {}x{} | {:.4} | {:.4} | {:.4} | {:.2} | {:.2} | {:.1}% | {:.3} | {:.3}",
            base.width,
            base.height,
            med[0],
            med[1],
            med[2],
            med[2] / med[0],
            med[1] / med[0],
            100.0 * refined,
            mad(&srgb[0], &srgb[1]),
            mad(&srgb[2], &srgb[1]),
        );
    }
    Ok(())
}
