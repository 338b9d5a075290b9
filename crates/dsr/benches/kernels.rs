//! Criterion benches of the kernels, on generated inputs (no files needed):
//! the cell DDA, the hierarchical walk, the two cell tests, classification,
//! and primary rays of a whole render. Throughput reads as rays/s or cells/s.
//!
//! `cargo bench -p dsr --bench kernels`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dsr::classify::{CellClasses, MinMaxBlocks};
use dsr::intersect::{first_hit, Field, Method, TraversalStats};
use dsr::math::{DVec3, Ray};
use dsr::scene::{auto_camera, Light, RenderSettings, Scene, Surface, Transform, Volume};
use dsr::shade::Material;
use dsr::traverse::Dda;
use dsr::Grid;
use std::hint::black_box;
use std::sync::Arc;

fn sphere(n: usize) -> Grid {
    let c = (n - 1) as f64 / 2.0;
    Grid::from_fn([n; 3], [1.0; 3], [0.0; 3], |i, j, k| {
        (0.35 * n as f64 - (DVec3::new(i as f64, j as f64, k as f64) - DVec3::splat(c)).length()) as f32
    })
    .expect("grid")
}

fn rays(n: usize, count: usize) -> Vec<Ray> {
    let c = DVec3::splat((n - 1) as f64 / 2.0);
    let mut seed = 5u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let d = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
            let aim = c + (DVec3::new(rnd(), rnd(), rnd()) - 0.5) * n as f64 * 0.8;
            Ray::new(aim - d * 2.0 * n as f64, d)
        })
        .collect()
}

fn bench_traverse(c: &mut Criterion) {
    let mut g = c.benchmark_group("traverse");
    for n in [64usize, 256] {
        let rs = rays(n, 2000);
        let cells: u64 =
            rs.iter().filter_map(|r| Dda::new(r, [n - 1; 3], 0.0, f64::INFINITY)).map(|d| d.count() as u64).sum();
        g.throughput(Throughput::Elements(cells));
        g.bench_with_input(BenchmarkId::new("dda_cells", n), &rs, |b, rs| {
            b.iter(|| {
                rs.iter().filter_map(|r| Dda::new(r, [n - 1; 3], 0.0, f64::INFINITY)).map(|d| d.count()).sum::<usize>()
            })
        });
    }
    g.finish();
}

fn bench_first_hit(c: &mut Criterion) {
    let mut g = c.benchmark_group("first_hit");
    let n = 128;
    let grid = sphere(n);
    let classes = CellClasses::new(&grid, 0.0);
    let blocks = MinMaxBlocks::new(&grid);
    let active = blocks.active_bounds(0.0, grid.cell_dims());
    let rs = rays(n, 4000);
    g.throughput(Throughput::Elements(rs.len() as u64));
    for (label, skip) in [("flat", false), ("blocks", true)] {
        for method in [Method::Linear, Method::Exact] {
            let field = Field { grid: &grid, classes: &classes, blocks: skip.then_some(&blocks), active };
            g.bench_function(format!("{label}/{method:?}"), |b| {
                b.iter(|| {
                    let mut st = TraversalStats::default();
                    rs.iter().filter(|r| first_hit(&field, r, 0.0, f64::INFINITY, method, &mut st).is_some()).count()
                })
            });
        }
    }
    g.finish();
}

fn bench_classify(c: &mut Criterion) {
    let mut g = c.benchmark_group("classify");
    let grid = sphere(128);
    g.throughput(Throughput::Elements((127u64).pow(3)));
    g.bench_function("cell_classes_128", |b| b.iter(|| CellClasses::new(black_box(&grid), 0.0)));
    g.bench_function("minmax_blocks_128", |b| b.iter(|| MinMaxBlocks::new(black_box(&grid))));
    g.finish();
}

fn bench_render(c: &mut Criterion) {
    let mut g = c.benchmark_group("render");
    g.sample_size(10);
    let vol = Volume::new("s", Arc::new(sphere(128)), &Transform::default()).expect("volume");
    let (lo, hi) = vol.world_bounds();
    let mut scene = Scene {
        width: 256,
        height: 256,
        samples: 1,
        antialias: dsr::scene::Antialias::Grid,
        background: DVec3::ZERO,
        camera: auto_camera(lo, hi).expect("the ball is framed"),
        lights: vec![Light::Point { position: DVec3::new(300.0, -200.0, 300.0), color: DVec3::ONE }],
        settings: RenderSettings::default(),
        volumes: vec![vol],
        surfaces: vec![Surface { volume: 0, iso: 0.0, material: Material::default(), texture: None, opacity: 1.0 }],
        planes: vec![],
        clips: vec![],
        slices: vec![],
    };
    g.throughput(Throughput::Elements(256 * 256));
    for (label, shadows) in [
        ("primary", dsr::scene::ShadowMode::Off),
        ("shadows_fast", dsr::scene::ShadowMode::Fast),
        ("shadows_naive", dsr::scene::ShadowMode::Naive),
    ] {
        scene.settings.shadows = shadows;
        let prep = dsr::Prepared::new(&scene).expect("scene");
        g.bench_function(label, |b| b.iter(|| dsr::render(&prep, &dsr::Control::default()).expect("render")));
    }
    g.finish();
}

criterion_group!(benches, bench_traverse, bench_first_hit, bench_classify, bench_render);
criterion_main!(benches);
