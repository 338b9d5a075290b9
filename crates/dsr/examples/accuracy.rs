//! Accuracy study of the two intersection methods (issue 5): on fields
//! whose trilinear interpolant is known, the fraction of rays that miss a
//! surface the interpolant really has, and how far hits are from the true
//! first crossing. Also renders a thin sheet and the Marschner–Lobb signal
//! with both methods, side by side.
//!
//! The reference does not use the cubic solver: in every transverse cell
//! along the ray (only those can hold a crossing) the interpolant is sampled
//! at 256 points, and the first sign change is bisected to 1e-12.
//!
//! ```sh
//! cargo run --release -p dsr --example accuracy [-- OUT_DIR]
//! ```

use dsr::classify::CellClasses;
use dsr::intersect::Method;
use dsr::math::{DVec3, Ray};
use dsr::scene::{Camera, Light, Projection, RenderSettings, Scene, Surface, Transform, Volume};
use dsr::shade::Material;
use dsr::traverse::Dda;
use dsr::volume::sample::{cell_corners, trilinear};
use dsr::{Grid, Prepared};
use std::sync::Arc;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn scene(grid: Grid, iso: f64, method: Method, cam: Camera, w: u32) -> Scene {
    Scene {
        width: w,
        height: w,
        samples: 1,
        antialias: dsr::scene::Antialias::Grid,
        background: DVec3::new(0.1, 0.1, 0.14),
        camera: cam,
        lights: vec![Light::Point { position: cam.eye(), color: DVec3::ONE }],
        settings: RenderSettings { intersection: method, ..RenderSettings::default() },
        volumes: vec![Volume::new("f", Arc::new(grid), &Transform::default()).expect("valid volume")],
        surfaces: vec![Surface { volume: 0, iso, material: Material::default(), texture: None }],
        planes: vec![],
    }
}

/// The true first crossing of the interpolant along `ray` (unit direction, index space).
fn reference(grid: &Grid, classes: &CellClasses, ray: &Ray) -> Option<f64> {
    let iso = classes.iso();
    for s in Dda::new(ray, classes.cell_dims(), 0.0, f64::INFINITY)? {
        if !classes.is_transverse(classes.cell_index(s.cell)) {
            continue;
        }
        let v = cell_corners(grid, s.cell);
        let c = DVec3::new(s.cell[0] as f64, s.cell[1] as f64, s.cell[2] as f64);
        let f = |t: f64| trilinear(&v, (ray.at(t) - c).clamp(DVec3::ZERO, DVec3::ONE)) - iso;
        let n = 256;
        let mut a = s.t_enter;
        let mut fa = f(a);
        for k in 1..=n {
            let b = s.t_enter + (s.t_exit - s.t_enter) * k as f64 / n as f64;
            let fb = f(b);
            if (fa > 0.0) != (fb > 0.0) {
                let (mut lo, mut hi) = (a, b);
                for _ in 0..60 {
                    let m = 0.5 * (lo + hi);
                    if (f(m) > 0.0) == (fa > 0.0) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            a = b;
            fa = fb;
        }
    }
    None
}

struct Row {
    field: &'static str,
    method: Method,
    rays_with_surface: usize,
    missed: usize,
    wrong_crossing: usize,
    max_err: f64,
    mean_err: f64,
}

fn study(name: &'static str, grid: &Grid, iso: f64, rays: usize, rows: &mut Vec<Row>) {
    let classes = CellClasses::new(grid, iso);
    let dims = grid.dims();
    let size = DVec3::new(dims[0] as f64 - 1.0, dims[1] as f64 - 1.0, dims[2] as f64 - 1.0);
    let cam = Camera::new(size * 2.0, size * 0.5, DVec3::Z, Projection::Perspective { fov_y_radians: 0.6 })
        .expect("valid camera");
    let mut rng = Rng(2024);
    let mut ray_set = Vec::with_capacity(rays);
    for _ in 0..rays {
        let d = loop {
            let v = DVec3::new(rng.next() * 2.0 - 1.0, rng.next() * 2.0 - 1.0, rng.next() * 2.0 - 1.0);
            if v.length() > 0.1 && v.length() <= 1.0 {
                break v.normalize();
            }
        };
        let target = DVec3::new(rng.next(), rng.next(), rng.next()) * size;
        ray_set.push(Ray::new(target - d * size.length(), d));
    }
    let truth: Vec<Option<f64>> = ray_set.iter().map(|r| reference(grid, &classes, r)).collect();
    for method in [Method::Linear, Method::Exact] {
        let s = scene(grid.clone(), iso, method, cam, 4);
        let prep = Prepared::new(&s).expect("valid scene");
        let (mut with, mut missed, mut wrong, mut max_err, mut sum) = (0, 0, 0, 0f64, 0f64);
        for (r, t) in ray_set.iter().zip(&truth) {
            let Some(t) = *t else { continue };
            with += 1;
            match prep.intersect(r, 0.0, f64::INFINITY) {
                None => missed += 1,
                Some(h) => {
                    let e = (h.t - t).abs();
                    if e > 0.5 {
                        // found a later crossing, having missed the first
                        wrong += 1;
                    } else {
                        max_err = max_err.max(e);
                        sum += e;
                    }
                }
            }
        }
        let hits = (with - missed - wrong).max(1);
        rows.push(Row {
            field: name,
            method,
            rays_with_surface: with,
            missed,
            wrong_crossing: wrong,
            max_err,
            mean_err: sum / hits as f64,
        });
    }
}

fn marschner_lobb(n: usize) -> Grid {
    // Marschner & Lobb 1994: f_M = 6, alpha = 0.25, on [-1, 1]^3
    let (fm, alpha) = (6.0, 0.25);
    Grid::from_fn([n; 3], [1.0; 3], [0.0; 3], |i, j, k| {
        let p = |a: usize| 2.0 * a as f64 / (n - 1) as f64 - 1.0;
        let (x, y, z) = (p(i), p(j), p(k));
        let r = (x * x + y * y).sqrt();
        let rho_r = (2.0 * std::f64::consts::PI * fm * (std::f64::consts::PI * r / 2.0).cos()).cos();
        ((1.0 - (std::f64::consts::PI * z / 2.0).sin() + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha))) as f32
    })
    .expect("valid grid")
}

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "docs/images".into());
    let mut rows = vec![];
    let mut rng = Rng(7);
    let random = Grid::from_fn([16, 16, 16], [1.0; 3], [0.0; 3], |_, _, _| rng.next() as f32).expect("valid grid");
    study("random cells 16³", &random, 0.5, 20_000, &mut rows);
    let ml41 = marschner_lobb(41);
    study("Marschner–Lobb 41³", &ml41, 0.5, 20_000, &mut rows);
    let ml128 = marschner_lobb(128);
    study("Marschner–Lobb 128³", &ml128, 0.5, 5_000, &mut rows);
    let sphere = Grid::from_fn([33; 3], [1.0; 3], [0.0; 3], |i, j, k| {
        (10.0 - ((i as f64 - 16.0).powi(2) + (j as f64 - 16.0).powi(2) + (k as f64 - 16.0).powi(2)).sqrt()) as f32
    })
    .expect("valid grid");
    study("sphere distance 33³", &sphere, 0.0, 20_000, &mut rows);
    // a sheet thinner than a cell: a Gaussian ridge of sigma 0.3 cells across a tilted plane
    let sheet = Grid::from_fn([32, 32, 32], [1.0; 3], [0.0; 3], |i, j, k| {
        let d = (i as f64 * 0.3 + j as f64 * 0.2 + k as f64 * 0.93) / (0.09f64 + 0.04 + 0.8649).sqrt() - 16.0;
        (-(d * d) / (2.0 * 0.3 * 0.3)).exp() as f32
    })
    .expect("valid grid");
    study("thin sheet 32³ (σ = 0.3 cell)", &sheet, 0.5, 20_000, &mut rows);

    println!(
        "| field | method | rays with a crossing | missed | later crossing | max error (cells) | mean error (cells) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {:?} | {} | {} ({:.2}%) | {} ({:.2}%) | {:.2e} | {:.2e} |",
            r.field,
            r.method,
            r.rays_with_surface,
            r.missed,
            100.0 * r.missed as f64 / r.rays_with_surface.max(1) as f64,
            r.wrong_crossing,
            100.0 * r.wrong_crossing as f64 / r.rays_with_surface.max(1) as f64,
            r.max_err,
            r.mean_err
        );
    }

    // side-by-side images
    for (name, grid, iso, eye) in
        [("sheet", &sheet, 0.5, DVec3::new(60.0, -30.0, 40.0)), ("ml41", &ml41, 0.5, DVec3::new(70.0, -50.0, 60.0))]
    {
        let centre = DVec3::splat((grid.dims()[0] - 1) as f64 / 2.0);
        let cam =
            Camera::new(eye, centre, DVec3::Z, Projection::Perspective { fov_y_radians: 0.75 }).expect("valid camera");
        for method in [Method::Linear, Method::Exact] {
            let mut s = scene(grid.clone(), iso, method, cam, 320);
            s.lights = vec![Light::Point { position: eye + DVec3::new(20.0, -40.0, 60.0), color: DVec3::ONE }];
            let img = dsr::render_scene(&s, &dsr::Control::default()).expect("render").image;
            let path = std::path::Path::new(&out).join(format!("{name}_{}.png", format!("{method:?}").to_lowercase()));
            img.write_png(&path).expect("write png");
            eprintln!("wrote {}", path.display());
        }
    }
}
