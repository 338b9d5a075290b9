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
//! The `normals` study (issue 17): on a u8-quantised sum of Gaussians,
//! the angle between each normal estimate at a hit and the analytic
//! gradient there, and the cost of each estimate.
//!
//! ```sh
//! cargo run --release -p dsr --example accuracy [-- OUT_DIR]
//! cargo run --release -p dsr --example accuracy -- normals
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
        surfaces: vec![Surface { volume: 0, iso, material: Material::default(), texture: None, opacity: 1.0 }],
        planes: vec![],
        clips: vec![],
        slices: vec![],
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
    if std::env::args().nth(1).as_deref() == Some("normals") {
        return normals::study();
    }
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

/// The normals study: estimates against the analytic gradient.
mod normals {
    use super::*;
    use dsr::shade::surface::shading_normal;
    use dsr::shade::NormalMethod;
    use dsr::volume::sample::{bspline_gradient, interpolated_gradient, locate, smooth_gradient, trilinear_gradient};
    use std::time::Instant;

    /// Gaussians (centre, sigma, amplitude) of the field; iso 20 on a field
    /// quantised to integers: the surface's gradient is about 1-5 levels/voxel.
    pub const BLOBS: [([f64; 3], f64, f64); 5] = [
        ([30.0, 36.0, 36.0], 14.0, 24.0),
        ([26.0, 30.0, 31.0], 9.0, 55.0),
        ([40.0, 33.0, 33.0], 8.0, 45.0),
        ([33.0, 41.0, 24.0], 7.0, 40.0),
        ([31.0, 24.0, 42.0], 6.0, 32.0),
    ];
    pub const ISO: f64 = 20.0;

    fn analytic(p: DVec3) -> (f64, DVec3) {
        let (mut v, mut g) = (0.0, DVec3::ZERO);
        for (c, s, a) in BLOBS {
            let d = p - DVec3::from(c);
            let e = a * (-d.length_squared() / (2.0 * s * s)).exp();
            v += e;
            g -= d * (e / (s * s));
        }
        (v, g)
    }

    pub fn quantised() -> Grid {
        Grid::from_fn([64; 3], [1.0; 3], [0.0; 3], |i, j, k| {
            analytic(DVec3::new(i as f64, j as f64, k as f64)).0.round().clamp(0.0, 255.0) as f32
        })
        .expect("valid grid")
    }

    /// A separable filtered gradient at every corner of the cell (derivative
    /// taps `d` along the axis, smoothing taps `w` across), interpolated.
    fn filtered(grid: &Grid, c: [usize; 3], u: DVec3, d: &[f64], w: &[f64]) -> DVec3 {
        let r = (d.len() / 2) as isize;
        let dims = grid.dims();
        let at = |i: isize, j: isize, k: isize| {
            let cl = |x: isize, n: usize| x.clamp(0, n as isize - 1) as usize;
            grid.get(cl(i, dims[0]), cl(j, dims[1]), cl(k, dims[2])) as f64
        };
        let corner = |i: isize, j: isize, k: isize| {
            let mut g = DVec3::ZERO;
            for a in -r..=r {
                for b in -r..=r {
                    for e in -r..=r {
                        let v = at(i + a, j + b, k + e);
                        let (ia, ib, ie) = ((a + r) as usize, (b + r) as usize, (e + r) as usize);
                        g += DVec3::new(d[ia] * w[ib] * w[ie], w[ia] * d[ib] * w[ie], w[ia] * w[ib] * d[ie]) * v;
                    }
                }
            }
            g
        };
        let mut g = [DVec3::ZERO; 8];
        for (bit, gi) in g.iter_mut().enumerate() {
            let (i, j, k) = (c[0] + (bit & 1), c[1] + ((bit >> 1) & 1), c[2] + (bit >> 2));
            *gi = corner(i as isize, j as isize, k as isize);
        }
        let lerp = |a: DVec3, b: DVec3, t: f64| a + (b - a) * t;
        let y0 = lerp(lerp(g[0], g[1], u.x), lerp(g[2], g[3], u.x), u.y);
        let y1 = lerp(lerp(g[4], g[5], u.x), lerp(g[6], g[7], u.x), u.y);
        lerp(y0, y1, u.z)
    }

    const SOBEL_D: [f64; 3] = [-0.5, 0.0, 0.5];
    const SOBEL_W: [f64; 3] = [0.25, 0.5, 0.25];
    // Farid and Simoncelli 2004, 5-tap derivative and prefilter
    const FARID_D: [f64; 5] = [-0.104550, -0.292315, 0.0, 0.292315, 0.104550];
    const FARID_W: [f64; 5] = [0.030320, 0.249724, 0.439911, 0.249724, 0.030320];

    fn stats(mut e: Vec<f64>) -> (f64, f64, f64) {
        e.sort_by(f64::total_cmp);
        let mean = e.iter().sum::<f64>() / e.len().max(1) as f64;
        let p95 = e[((e.len() as f64 * 0.95) as usize).min(e.len() - 1)];
        (mean, p95, *e.last().unwrap_or(&0.0))
    }

    pub fn study() {
        let grid = quantised();
        let centre = DVec3::splat(32.0);
        let cam = Camera::new(
            DVec3::new(150.0, -90.0, 110.0),
            centre,
            DVec3::Z,
            Projection::Perspective { fov_y_radians: 0.6 },
        )
        .expect("valid camera");
        let s = scene(grid.clone(), ISO, Method::Exact, cam, 4);
        let prep = Prepared::new(&s).expect("valid scene");
        // random rays from outside towards the blobs
        let mut rng = Rng(17);
        let mut hits = vec![];
        while hits.len() < 40_000 {
            let d = loop {
                let v = DVec3::new(rng.next() * 2.0 - 1.0, rng.next() * 2.0 - 1.0, rng.next() * 2.0 - 1.0);
                if v.length() > 0.1 && v.length() <= 1.0 {
                    break v.normalize();
                }
            };
            let target = centre + (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 36.0;
            let ray = Ray::new(target - d * 100.0, d);
            if let Some(h) = prep.intersect(&ray, 0.0, f64::INFINITY) {
                hits.push((ray, h.point));
            }
        }
        let gmag: Vec<f64> = hits.iter().map(|(_, p)| analytic(*p).1.length()).collect();
        let (gm, _, gmax) = stats(gmag.clone());
        let mut gs = gmag;
        gs.sort_by(f64::total_cmp);
        println!(
            "{} hits; |grad f| at the hits: p5 {:.2}, mean {:.2}, p95 {:.2}, max {:.2} levels/voxel",
            hits.len(),
            gs[gs.len() / 20],
            gm,
            gs[gs.len() * 19 / 20],
            gmax
        );
        type Est<'a> = (&'a str, Box<dyn Fn([usize; 3], DVec3) -> DVec3 + 'a>);
        let g = &grid;
        let estimates: Vec<Est> = vec![
            ("central (interpolated central differences)", Box::new(|c, u| interpolated_gradient(g, c, u))),
            ("trilinear (the interpolant's gradient)", Box::new(|c, u| trilinear_gradient(&cell_corners(g, c), u))),
            ("tricubic B-spline derivative (4³)", Box::new(|c, u| bspline_gradient(g, c, u).1)),
            ("3³ separable (Sobel) at corners, interpolated", Box::new(|c, u| filtered(g, c, u, &SOBEL_D, &SOBEL_W))),
            ("5³ separable (Farid) at corners, interpolated", Box::new(|c, u| filtered(g, c, u, &FARID_D, &FARID_W))),
            ("smooth: the same 5³ filter, as one separable 6³ pass", Box::new(|c, u| smooth_gradient(g, c, u).1)),
        ];
        println!("| estimate | mean (°) | p95 (°) | max (°) | > 45° | ns per normal |");
        println!("|---|---|---|---|---|---|");
        let located: Vec<_> = hits.iter().map(|(r, p)| (r, *p, locate(g, *p))).collect();
        for (name, est) in &estimates {
            let t0 = Instant::now();
            let mut sink = DVec3::ZERO;
            for _ in 0..5 {
                for (_, _, (c, u)) in &located {
                    sink += est(*c, *u);
                }
            }
            let ns = t0.elapsed().as_secs_f64() * 1e9 / (5 * located.len()) as f64;
            std::hint::black_box(sink);
            let errs: Vec<f64> = located
                .iter()
                .map(|(r, p, (c, u))| {
                    let g_geo = trilinear_gradient(&cell_corners(g, *c), *u);
                    // exact hits from outside: the gradient's side is the crossing's
                    let n = shading_normal(est(*c, *u), g_geo, r.dir, g_geo.dot(r.dir) > 0.0);
                    let truth = -analytic(*p).1.normalize();
                    n.dot(truth).clamp(-1.0, 1.0).acos().to_degrees()
                })
                .collect();
            let over = errs.iter().filter(|&&e| e > 45.0).count();
            let (mean, p95, max) = stats(errs);
            println!("| {name} | {mean:.2} | {p95:.2} | {max:.1} | {over} | {ns:.0} |");
        }
        // the renderer's own normals, through the scene setting
        for m in [NormalMethod::Central, NormalMethod::Trilinear, NormalMethod::Smooth] {
            let mut s = s.clone();
            s.settings.normals = m;
            let prep = Prepared::new(&s).expect("valid scene");
            let errs: Vec<f64> = hits
                .iter()
                .filter_map(|(r, p)| {
                    let h = prep.intersect(r, 0.0, f64::INFINITY)?;
                    Some(h.normal.dot(-analytic(*p).1.normalize()).clamp(-1.0, 1.0).acos().to_degrees())
                })
                .collect();
            let (mean, p95, max) = stats(errs);
            println!("renderer, normals = {m:?}: mean {mean:.2}°, p95 {p95:.2}°, max {max:.1}°");
        }
    }
}
