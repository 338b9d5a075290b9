//! Samples kept in the file's type (issue 20): a u8, i16 or u16 file loads
//! into a grid of that type, and renders bit for bit like the same values
//! given as `f32`, in every intersection method, normal estimate and shadow
//! mode.

use crate::common::*;
use dsr::intersect::Method;
use dsr::io::{load_volume, DType, RawDesc};
use dsr::math::DVec3;
use dsr::scene::{Light, ShadowMode, Transform};
use dsr::shade::NormalMethod;
use dsr::{render_scene, Control, Grid};

const N: usize = 24;

/// A bumpy sphere on an `N`³ grid, rounded to integers in `[lo, hi]`.
fn values(lo: f64, hi: f64) -> Vec<f64> {
    let c = (N as f64 - 1.0) / 2.0;
    let mut v = Vec::with_capacity(N * N * N);
    for k in 0..N {
        for j in 0..N {
            for i in 0..N {
                let p = DVec3::new(i as f64, j as f64, k as f64) - DVec3::splat(c);
                let f = 1.0 - p.length() / (0.4 * N as f64) + 0.1 * (p.x * 0.7).sin() * (p.y * 0.5).cos();
                v.push((lo + (hi - lo) * f.clamp(0.0, 1.0)).round());
            }
        }
    }
    v
}

/// A render's pixels, depth and normals.
type Render = (Vec<[f32; 3]>, Vec<f32>, Vec<[f32; 3]>);

/// The image, depth and normals of `grid` at `iso`, in each setting.
fn renders(grid: Grid, iso: f64) -> Vec<Render> {
    let c = (N as f64 - 1.0) / 2.0;
    let cam = perspective(DVec3::new(c + 40.0, c - 25.0, c + 20.0), DVec3::splat(c), 35.0);
    let lights = vec![Light::Point { position: DVec3::new(c + 30.0, c - 40.0, c + 50.0), color: DVec3::ONE }];
    let mut s = one_surface_scene(grid, Transform::default(), iso, cam, lights, 48, 48);
    let mut out = Vec::new();
    for (method, normals, shadows) in [
        (Method::Exact, NormalMethod::Central, ShadowMode::Fast),
        (Method::Linear, NormalMethod::Smooth, ShadowMode::Naive),
        (Method::Exact, NormalMethod::Trilinear, ShadowMode::Off),
    ] {
        s.settings.intersection = method;
        s.settings.normals = normals;
        s.settings.shadows = shadows;
        let r = render_scene(&s, &Control::default()).unwrap();
        out.push((r.image.pixels.clone(), r.depth.clone(), r.normals.clone()));
    }
    out
}

#[test]
fn integer_files_keep_their_type_and_render_as_f32() {
    let dir = tempfile::tempdir().unwrap();
    for (dtype, lo, hi) in [(DType::U8, 0.0, 255.0), (DType::I16, -30000.0, 30000.0), (DType::U16, 0.0, 65535.0)] {
        let v = values(lo, hi);
        let bytes: Vec<u8> = match dtype {
            DType::U8 => v.iter().map(|&x| x as u8).collect(),
            DType::I16 => v.iter().flat_map(|&x| (x as i16).to_le_bytes()).collect(),
            _ => v.iter().flat_map(|&x| (x as u16).to_le_bytes()).collect(),
        };
        let path = dir.path().join(format!("blob_{dtype}.raw"));
        std::fs::write(&path, bytes).unwrap();
        let native = load_volume(&path, Some(&RawDesc::new([N; 3], dtype))).unwrap();
        assert_eq!(native.dtype(), dtype);
        let f32s = Grid::new([N; 3], v.iter().map(|&x| x as f32).collect(), [1.0; 3], [0.0; 3]).unwrap();
        assert_eq!(f32s.dtype(), DType::F32);
        assert_eq!(native, f32s, "{dtype}: the same values");
        // between two integers, and on one (a surface through samples)
        for iso in [(lo + hi) / 2.0 + 0.5, (lo + hi) / 2.0 + 0.0] {
            let a = renders(native.clone(), iso);
            let b = renders(f32s.clone(), iso);
            assert!(a[0].1.iter().any(|d| d.is_finite()), "{dtype}: nothing hit");
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                let bits = |p: &Vec<[f32; 3]>| p.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&x.0), bits(&y.0), "{dtype} iso {iso} setting {k}: pixels");
                assert_eq!(
                    x.1.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
                    y.1.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
                    "{dtype} iso {iso} setting {k}: depth"
                );
                assert_eq!(bits(&x.2), bits(&y.2), "{dtype} iso {iso} setting {k}: normals");
            }
        }
    }
}

#[test]
fn grids_built_from_integer_samples_keep_them() {
    let g = Grid::from_samples([2, 1, 1], vec![3u16, 65535], [1.0; 3], [0.0; 3]).unwrap();
    assert_eq!((g.dtype(), g.get(1, 0, 0), g.nan_count()), (DType::U16, 65535.0, 0));
    assert_eq!(g.value_range(), (3.0, 65535.0));
    assert_eq!(&g.data()[..], &[3.0, 65535.0]);
    let g = Grid::from_samples([1, 1, 2], vec![-7i16, 9], [1.0; 3], [0.0; 3]).unwrap();
    assert_eq!((g.dtype(), g.into_data()), (DType::I16, vec![-7.0, 9.0]));
    assert!(Grid::from_samples([2, 2, 1], vec![0u8; 3], [1.0; 3], [0.0; 3]).is_err());
}

#[test]
fn readers_keep_the_types_a_grid_stores() {
    let third = repo_root().join("testdata/thirdparty");
    for name in ["BallBinary30x30x30.nrrd", "BallBinary30x30x30_gz.nrrd", "BallBinary30x30x30.nhdr"] {
        let g = load_volume(&third.join("pynrrd").join(name), None).unwrap();
        assert_eq!(g.dtype(), DType::I16, "{name}: NRRD type short");
    }
    // a type a grid does not keep (i32): converted to f32
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("i32.raw");
    std::fs::write(&path, [5i32, -6].iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()).unwrap();
    let g = load_volume(&path, Some(&RawDesc::new([2, 1, 1], DType::I32))).unwrap();
    assert_eq!((g.dtype(), &g.data()[..]), (DType::F32, &[5.0, -6.0][..]));
}
