//! Times `render` of a scene file several times in one process and prints
//! the median and the fastest (seconds), so a change to the render loop can
//! be judged without process start-up, loading or PNG encoding.
//!
//! `cargo run --release -p dsr --example render_timing -- SCENE.toml [SIZE] [RUNS] [SHADOWS] [BOUND]`
//! (`SHADOWS`: off, fast or naive; `BOUND`: the shadow bound, auto, on or off).

use dsr::render::{render, Control, Prepared};
use dsr::scene::desc::load_scene;
use dsr::scene::{ShadowBound, ShadowMode};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.first().ok_or("usage: render_timing SCENE.toml [SIZE] [RUNS] [off|fast|naive] [auto|on|off]")?;
    let mut scene = load_scene(std::path::Path::new(path))?;
    if let Some(n) = args.get(1) {
        let n: u32 = n.parse()?;
        (scene.width, scene.height) = (n, n);
    }
    let runs: usize = args.get(2).map(|r| r.parse()).transpose()?.unwrap_or(7);
    if let Some(m) = args.get(3) {
        scene.settings.shadows = m.parse::<ShadowMode>()?;
    }
    if let Some(b) = args.get(4) {
        scene.settings.shadow_bound = b.parse::<ShadowBound>()?;
    }
    let prep = Prepared::new(&scene)?;
    let mut times = Vec::with_capacity(runs);
    let mut stats = None;
    for _ in 0..runs {
        let t = Instant::now();
        let out = render(&prep, &Control::default())?;
        times.push(t.elapsed().as_secs_f64());
        stats = Some(out.stats);
    }
    times.sort_by(f64::total_cmp);
    let coverage = stats.map_or(0.0, |s| s.primary_hits as f64 / s.primary_rays.max(1) as f64);
    let rays = stats.map_or(0, |s| s.primary_rays);
    println!(
        "{}x{} runs {} threads {} median {:.4} s min {:.4} s  {:.2} M primary rays/s  coverage {:.1}%  {:?}",
        scene.width,
        scene.height,
        runs,
        rayon::current_num_threads(),
        times[runs / 2],
        times[0],
        rays as f64 / times[runs / 2] / 1e6,
        100.0 * coverage,
        stats
    );
    Ok(())
}
