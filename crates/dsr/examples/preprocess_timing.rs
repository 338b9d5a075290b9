//! Times the pre-processing of a generated volume: the cell classes for an
//! isovalue and the min/max blocks (what `Prepared::new` does per surface
//! and volume), medians of several runs in one process.
//!
//! `cargo run --release -p dsr --example preprocess_timing -- [N] [RUNS] [WHAT]`
//! (default 512³, 5 runs; `WHAT`: `both` (default), `classify`, `blocks`
//! or `none`, to count the instructions of one part under callgrind
//! against a run that only generates the grid). The field is a sphere shell with ripples: about
//! 3% of the cells transverse, as on a scanned object.

use dsr::classify::{CellClasses, MinMaxBlocks};
use dsr::Grid;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map(|a| a.parse()).transpose()?.unwrap_or(512);
    let runs: usize = args.get(1).map(|a| a.parse()).transpose()?.unwrap_or(5);
    let what = args.get(2).map_or("both", String::as_str);
    let (do_classify, do_blocks) = (matches!(what, "both" | "classify"), matches!(what, "both" | "blocks"));
    let c = (n - 1) as f32 / 2.0;
    let grid = Grid::from_fn([n; 3], [1.0; 3], [0.0; 3], |i, j, k| {
        let (x, y, z) = (i as f32 - c, j as f32 - c, k as f32 - c);
        let r = (x * x + y * y + z * z).sqrt();
        100.0 - (r - 0.3 * n as f32).abs() * 8.0 + 5.0 * (0.2 * x).sin() * (0.3 * y).cos()
    })?;
    let iso = 50.0;
    let (mut classify, mut blocks) = (vec![0.0], vec![0.0]);
    let mut transverse = 0;
    for _ in 0..runs {
        if do_classify {
            let t = Instant::now();
            let cls = CellClasses::try_new(&grid, iso)?;
            classify.push(t.elapsed().as_secs_f64());
            transverse = cls.counts().0;
        }
        if do_blocks {
            let t = Instant::now();
            let b = MinMaxBlocks::new(&grid);
            blocks.push(t.elapsed().as_secs_f64());
            std::hint::black_box(b);
        }
    }
    if do_classify {
        classify.remove(0);
    }
    if do_blocks {
        blocks.remove(0);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (mc, mb) = (median(&mut classify), median(&mut blocks));
    println!(
        "{n}^3 runs {runs} threads {}: classify {mc:.4} s, blocks {mb:.4} s, total {:.4} s ({transverse} transverse cells)",
        rayon::current_num_threads(),
        mc + mb
    );
    Ok(())
}
