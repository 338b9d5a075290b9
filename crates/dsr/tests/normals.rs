//! Normals on quantised data (issue 17): every estimate against the
//! analytic gradient of a u8-quantised sum of Gaussians, no flipped
//! normals, and no dark speckles on an MRI-like folded, noisy, quantised
//! volume with shadows off and on. Every field is built here.

use std::sync::Arc;

use dsr::math::{DVec3, Ray};
use dsr::scene::{Camera, Light, Projection, RenderSettings, Scene, ShadowMode, Surface, Transform, Volume};
use dsr::shade::{Material, NormalMethod};
use dsr::{render_scene, Control, Grid, Prepared};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn unit_vector(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.next() * 2.0 - 1.0, self.next() * 2.0 - 1.0, self.next() * 2.0 - 1.0);
            if v.length() > 0.1 && v.length() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

fn scene(grid: Grid, iso: f64, camera: Camera, lights: Vec<Light>, size: u32) -> Scene {
    Scene {
        width: size,
        height: size,
        samples: 1,
        antialias: dsr::scene::Antialias::Grid,
        background: DVec3::ZERO,
        camera,
        lights,
        settings: RenderSettings::default(),
        volumes: vec![Volume::new("v", Arc::new(grid), &Transform::default()).unwrap()],
        surfaces: vec![Surface { volume: 0, iso, material: Material::default(), texture: None, opacity: 1.0 }],
        planes: vec![],
        clips: vec![],
        slices: vec![],
    }
}

/// Gaussians (centre, sigma, amplitude): with iso 20 on the integer-rounded
/// field, the surface's gradient is 2.5-4.5 grey levels per voxel (the same
/// field as `examples/accuracy.rs normals`).
const BLOBS: [([f64; 3], f64, f64); 5] = [
    ([30.0, 36.0, 36.0], 14.0, 24.0),
    ([26.0, 30.0, 31.0], 9.0, 55.0),
    ([40.0, 33.0, 33.0], 8.0, 45.0),
    ([33.0, 41.0, 24.0], 7.0, 40.0),
    ([31.0, 24.0, 42.0], 6.0, 32.0),
];

fn gaussians(p: DVec3) -> (f64, DVec3) {
    let (mut v, mut g) = (0.0, DVec3::ZERO);
    for (c, s, a) in BLOBS {
        let d = p - DVec3::from(c);
        let e = a * (-d.length_squared() / (2.0 * s * s)).exp();
        v += e;
        g -= d * (e / (s * s));
    }
    (v, g)
}

fn quantised_gaussians() -> Grid {
    Grid::from_fn([64; 3], [1.0; 3], [0.0; 3], |i, j, k| {
        gaussians(DVec3::new(i as f64, j as f64, k as f64)).0.round().clamp(0.0, 255.0) as f32
    })
    .unwrap()
}

/// Mean, 95th percentile and maximum of `e`.
fn stats(mut e: Vec<f64>) -> (f64, f64, f64) {
    e.sort_by(f64::total_cmp);
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    (mean, e[e.len() * 95 / 100], e[e.len() - 1])
}

/// The angle (degrees) between each hit's normal and the analytic outward
/// normal at the hit, over random rays from outside.
fn normal_errors(method: NormalMethod, rays: usize) -> Vec<f64> {
    let centre = DVec3::splat(32.0);
    let cam =
        Camera::new(DVec3::new(150.0, -90.0, 110.0), centre, DVec3::Z, Projection::Perspective { fov_y_radians: 0.6 })
            .unwrap();
    let mut s = scene(quantised_gaussians(), 20.0, cam, vec![], 4);
    s.settings.normals = method;
    let prep = Prepared::new(&s).unwrap();
    let mut rng = Rng(17);
    let mut errs = vec![];
    for _ in 0..rays {
        let d = rng.unit_vector();
        let target = centre + (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 36.0;
        let ray = Ray::new(target - d * 100.0, d);
        let Some(h) = prep.intersect(&ray, 0.0, f64::INFINITY) else { continue };
        assert!(h.normal.dot(d) <= 0.0, "{method:?}: a normal faces away from the ray at {}", h.point);
        let truth = -gaussians(h.point).1.normalize();
        errs.push(h.normal.dot(truth).clamp(-1.0, 1.0).acos().to_degrees());
    }
    assert!(errs.len() > rays / 3, "{} hits of {rays}", errs.len());
    errs
}

#[test]
fn smooth_normals_meet_the_accuracy_targets_on_a_quantised_field() {
    let (mean, p95, max) = stats(normal_errors(NormalMethod::Smooth, 6000));
    assert!(mean <= 1.0 && p95 <= 2.5, "smooth: mean {mean:.2}°, p95 {p95:.2}°, max {max:.1}°");
    let (c_mean, c_p95, _) = stats(normal_errors(NormalMethod::Central, 6000));
    assert!(
        c_mean > 1.5 * mean && c_p95 > 1.5 * p95,
        "central {c_mean:.2}°/{c_p95:.2}° vs smooth {mean:.2}°/{p95:.2}°"
    );
}

#[test]
fn no_mode_has_a_hit_normal_more_than_45_degrees_off_the_analytic_gradient() {
    for m in [NormalMethod::Central, NormalMethod::Trilinear, NormalMethod::Smooth] {
        let (mean, p95, max) = stats(normal_errors(m, 6000));
        assert!(max <= 45.0, "{m:?}: max {max:.1}° (mean {mean:.2}°, p95 {p95:.2}°)");
    }
}

/// An MRI-like volume: a folded ("gyri and sulci") ball, grey matter
/// around 110 against 20 outside, a 2-voxel soft edge, noise of ±4 grey
/// levels and quantised to integers, 80³.
fn folded_brain() -> Grid {
    let c = DVec3::splat(39.5);
    let mut h = 0x9e37_79b9_7f4a_7c15u64;
    Grid::from_fn([80; 3], [1.0; 3], [0.0; 3], |i, j, k| {
        let p = DVec3::new(i as f64, j as f64, k as f64) - c;
        let r = p.length().max(1e-9);
        // folds: smooth on the sphere (no poles), some 5 to 9 voxels deep
        let u = p / r * 5.0;
        let fold =
            1.5 * (u.x.sin() + (u.y + 1.0).sin() + (u.z + 2.0).sin()) + 1.2 * (1.7 * u.x + u.y - 0.8 * u.z).sin();
        let v = 65.0 + 45.0 * ((28.0 + fold - r) / 2.0).tanh();
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        let noise = ((h >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 8.0;
        (v + noise).round().clamp(0.0, 255.0) as f32
    })
    .unwrap()
}

/// Pixels more than 40 grey levels (sRGB, mean of the channels) darker than
/// the median of their 3×3 neighbourhood, all nine hit; and the hit pixels.
fn speckles(s: &Scene) -> (usize, usize) {
    let out = render_scene(s, &Control::default()).unwrap();
    let (w, h) = (s.width as usize, s.height as usize);
    let rgb = out.image.to_srgb8();
    if let Ok(p) = std::env::var("NORMALS_DEBUG_PNG") {
        out.image
            .write_png(std::path::Path::new(&format!("{p}-{:?}-{:?}.png", s.settings.normals, s.settings.shadows)))
            .unwrap();
    }
    let grey: Vec<f64> = rgb.chunks(3).map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0).collect();
    let hit: Vec<bool> = out.depth.iter().map(|d| d.is_finite()).collect();
    let mut count = 0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let mut n = [0.0; 9];
            let mut all = true;
            for (q, (dy, dx)) in (0..3).flat_map(|a| (0..3).map(move |b| (a, b))).enumerate() {
                let i = (y + dy - 1) * w + x + dx - 1;
                all &= hit[i];
                n[q] = grey[i];
            }
            n.sort_by(f64::total_cmp);
            if all && grey[y * w + x] < n[4] - 40.0 {
                count += 1;
            }
        }
    }
    (count, hit.iter().filter(|&&b| b).count())
}

#[test]
fn an_mri_like_volume_has_at_most_one_speckle_per_10000_hit_pixels() {
    let c = DVec3::splat(39.5);
    let eye = c + DVec3::new(90.0, -70.0, 50.0);
    let cam = Camera::new(eye, c, DVec3::Z, Projection::Perspective { fov_y_radians: 0.62 }).unwrap();
    let lights = vec![
        Light::Point { position: eye, color: DVec3::splat(0.6) },
        Light::Directional { direction: DVec3::new(-0.3, 0.8, -0.5), color: DVec3::splat(0.7) },
    ];
    let base = scene(folded_brain(), 65.0, cam, lights, 200);
    for normals in [NormalMethod::Central, NormalMethod::Smooth] {
        for shadows in [ShadowMode::Off, ShadowMode::Fast] {
            let mut s = base.clone();
            s.settings.normals = normals;
            s.settings.shadows = shadows;
            let (n, hits) = speckles(&s);
            eprintln!("{normals:?} {shadows:?}: {n} speckles in {hits}");
            assert!(hits > 10_000, "{hits} hit pixels");
            assert!(n * 10_000 <= hits, "{normals:?}, shadows {shadows:?}: {n} speckles in {hits} hit pixels");
        }
    }
}

/// A linear-method hit lies on the chord through a cell, where the
/// interpolant's own gradient can point the other way: the shading normal
/// takes its side from the crossing, so it agrees with the exact method's
/// normal at the same pixel but in a few (on real 8-bit data, the hydrogen atom at iso
/// 20, framed: before, a few hundred pixels along its silhouettes were
/// shaded with a mirrored normal, as dark speckles).
#[test]
fn linear_hits_on_the_hydrogen_atom_are_shaded_from_the_side_they_are_seen() {
    use dsr::intersect::Method;
    let path = crate::common::repo_root().join("examples/hydrogen_framed.toml");
    let mut s = dsr::scene::load_scene(&path).unwrap();
    let (w, h) = (1024, 1024);
    (s.width, s.height) = (w, h);
    let exact = render_scene(&s, &Control::default()).unwrap();
    s.settings.intersection = Method::Linear;
    let linear = render_scene(&s, &Control::default()).unwrap();
    let (mut both, mut opposed) = (0, 0);
    for i in 0..(w * h) as usize {
        if (linear.depth[i] - exact.depth[i]).abs() < 1.0 {
            both += 1;
            let [a, b] = [&linear, &exact].map(|o| DVec3::from(o.normals[i].map(f64::from)));
            opposed += usize::from(a.dot(b) < 0.0);
        }
    }
    assert!(both > 250_000, "{both} pixels where both hit the same surface");
    // 299 before the crossing gave the side, 68 since (where the chord's
    // hit is a cell away from the exact one, the two estimates may differ)
    assert!(opposed <= 100, "{opposed} of {both} linear normals oppose the exact ones");
}
