//! Shared helpers: analytic fields, scenes built in code, and the one
//! image-comparison helper.
#![allow(dead_code)]

use dsr::math::DVec3;
use dsr::scene::{Camera, Light, Projection, RenderSettings, Scene, Surface, Transform, Volume};
use dsr::shade::Material;
use dsr::Grid;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// Grid of `f(world position)` with the given spacing and origin.
pub fn field(dims: [usize; 3], spacing: [f64; 3], origin: [f64; 3], f: impl Fn(DVec3) -> f64) -> Grid {
    Grid::from_fn(dims, spacing, origin, |i, j, k| {
        let p = DVec3::from(origin) + DVec3::new(i as f64, j as f64, k as f64) * DVec3::from(spacing);
        f(p) as f32
    })
    .unwrap()
}

/// Positive-inside sphere distance field `r - |p - c|`.
pub fn sphere_field(n: usize, c: DVec3, r: f64) -> Grid {
    field([n; 3], [1.0; 3], [0.0; 3], |p| r - (p - c).length())
}

/// A scene of one surface on `grid`, seen by `camera`, lit by `lights`.
pub fn one_surface_scene(
    grid: Grid,
    transform: Transform,
    iso: f64,
    camera: Camera,
    lights: Vec<Light>,
    w: u32,
    h: u32,
) -> Scene {
    let vol = Volume::new("v", Arc::new(grid), &transform).unwrap();
    Scene {
        width: w,
        height: h,
        samples: 1,
        antialias: dsr::scene::Antialias::Grid,
        background: DVec3::new(0.1, 0.1, 0.14),
        camera,
        lights,
        settings: RenderSettings::default(),
        volumes: vec![vol],
        surfaces: vec![Surface { volume: 0, iso, material: Material::default(), texture: None, opacity: 1.0 }],
        planes: vec![],
        clips: vec![],
        slices: vec![],
    }
}

/// A perspective camera.
pub fn perspective(eye: DVec3, look_at: DVec3, fov_degrees: f64) -> Camera {
    Camera::new(eye, look_at, DVec3::Z, Projection::Perspective { fov_y_radians: fov_degrees.to_radians() }).unwrap()
}

/// Deterministic pseudo-random numbers in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn unit_vector(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.next() * 2.0 - 1.0, self.next() * 2.0 - 1.0, self.next() * 2.0 - 1.0);
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// Tolerance of [`assert_image_close`].
#[derive(Clone, Copy, Debug)]
pub struct Tol {
    /// Largest per-channel difference (0..255) a pixel may have and still pass.
    pub channel: u8,
    /// Fraction of pixels allowed to fail.
    pub max_failing_fraction: f64,
}

impl Default for Tol {
    fn default() -> Self {
        Self { channel: 2, max_failing_fraction: 0.002 }
    }
}

/// The one golden-image helper: compares an sRGB8 render with
/// `testdata/golden/NAME.png`. `UPDATE_GOLDEN=1` rewrites the golden file;
/// on failure `actual.png` and `diff.png` go to `target/golden-failures/NAME/`.
pub fn assert_image_close(name: &str, img: &dsr::Image, tol: Tol) {
    let golden = repo_root().join("testdata/golden").join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        img.write_png(&golden).unwrap();
        return;
    }
    let (w, h, want) = dsr::image::read_png_srgb8(&golden)
        .unwrap_or_else(|e| panic!("missing golden image ({e}); run with UPDATE_GOLDEN=1 to create it"));
    assert_eq!((w, h), (img.width, img.height), "{name}: size differs from golden");
    let got = img.to_srgb8();
    let mut failing = 0usize;
    let mut diff = vec![0u8; got.len()];
    for p in 0..(w * h) as usize {
        let d = (0..3).map(|c| got[3 * p + c].abs_diff(want[3 * p + c])).max().unwrap();
        if d > tol.channel {
            failing += 1;
        }
        for c in 0..3 {
            diff[3 * p + c] = d.saturating_mul(8);
        }
    }
    let allowed = (tol.max_failing_fraction * (w * h) as f64).floor() as usize;
    if failing > allowed {
        let dir = repo_root().join("target/golden-failures").join(name);
        std::fs::create_dir_all(&dir).unwrap();
        img.write_png(&dir.join("actual.png")).unwrap();
        let d = dsr::Image {
            width: w,
            height: h,
            pixels: diff.chunks_exact(3).map(|p| [p[0], p[1], p[2]].map(|v| (v as f32 / 255.0).powf(2.2))).collect(),
        };
        d.write_png(&dir.join("diff.png")).unwrap();
        panic!(
            "{name}: {failing} pixels differ by more than {} (allowed {allowed}); see {}",
            tol.channel,
            dir.display()
        );
    }
}

/// Four noisy balls (transverse cells in their shells, exterior cells
/// between them), one of them cut by the grid's face at x = 3 (interior
/// cells on the face), on a 22×18×20 grid with uneven spacing and an offset
/// origin, so index and world space differ; `nan`: a slab of samples is NaN
/// (no-data cells). Surface at iso 0.
pub fn noisy_balls(nan: bool) -> Grid {
    let balls = [
        (DVec3::new(8.0, 3.0, 6.0), 3.5),
        (DVec3::new(13.0, 11.0, 12.0), 4.0),
        (DVec3::new(7.0, 12.0, 14.0), 2.5),
        (DVec3::new(3.5, 9.0, 5.0), 3.0),
    ];
    let (spacing, origin) = (DVec3::new(0.7, 1.1, 0.9), DVec3::new(3.0, -2.0, 1.0));
    let mut rng = Rng(7);
    Grid::from_fn([22, 18, 20], spacing.to_array(), origin.to_array(), |i, j, k| {
        let p = origin + DVec3::new(i as f64, j as f64, k as f64) * spacing;
        let ball = balls.iter().map(|(c, r)| r - (p - *c).length()).fold(f64::NEG_INFINITY, f64::max);
        if nan && (12..14).contains(&i) && j < 9 {
            return f32::NAN;
        }
        (ball + 0.8 * (rng.next() - 0.5)) as f32
    })
    .unwrap()
}
