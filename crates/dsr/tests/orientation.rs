//! World placement by a file's full affine (issue 14): files with a flipped,
//! rotated or oblique orientation, written here byte by byte with their
//! own header conventions, must render exactly like the same samples stored
//! RAS+ with an axis-aligned affine (placed, for rotations, by the scene
//! transform): the same silhouette, and depths within 1e-4 of a voxel.

use std::path::Path;

use dsr::math::{DAffine3, DMat3, DVec3};
use dsr::scene::{Light, Transform};
use dsr::{render_scene, Control, Grid};
use glam::DQuat;

use crate::common::{one_surface_scene, perspective};

const N: usize = 24;

/// Two spheres of different sizes, off-centre on every axis: any flip or
/// rotation of the placement changes the picture. Positive inside.
fn value(p: DVec3) -> f32 {
    let a = 6.0 - (p - DVec3::new(10.0, 12.0, 11.0)).length();
    let b = 3.5 - (p - DVec3::new(16.0, 8.0, 12.5)).length();
    a.max(b) as f32
}

/// The reference: samples of [`value`] at `spacing * index`, axis-aligned (RAS).
fn reference(spacing: [f64; 3]) -> Grid {
    Grid::from_fn([N; 3], spacing, [0.0; 3], |i, j, k| {
        value(DVec3::from(spacing) * DVec3::new(i as f64, j as f64, k as f64))
    })
    .unwrap()
}

/// The samples of `g` with the axes in `flip` reversed, x fastest.
fn flipped_samples(g: &Grid, flip: [bool; 3]) -> Vec<f32> {
    let at = |i: usize, f: bool| if f { N - 1 - i } else { i };
    let mut out = Vec::with_capacity(N * N * N);
    for k in 0..N {
        for j in 0..N {
            for i in 0..N {
                out.push(g.get(at(i, flip[0]), at(j, flip[1]), at(k, flip[2])));
            }
        }
    }
    out
}

/// `world_from_index` of a file storing the reference's samples with the
/// axes in `flip` reversed, placed at `world_from_ref` (the reference's own
/// world map).
fn flipped_affine(world_from_ref: DAffine3, flip: [bool; 3]) -> DAffine3 {
    let n = (N - 1) as f64;
    let sign = DVec3::from(flip.map(|f| if f { -1.0 } else { 1.0 }));
    let shift = DVec3::from(flip.map(|f| if f { n } else { 0.0 }));
    world_from_ref * DAffine3::from_mat3_translation(DMat3::from_diagonal(sign), shift)
}

/// Renders `grid` placed by `transform`: depth per pixel (inf on a miss).
fn depth(grid: Grid, transform: &Transform) -> Vec<f32> {
    let camera = perspective(DVec3::new(60.0, -45.0, 50.0), DVec3::new(12.0, 11.0, 11.5), 16.0);
    let light = Light::Directional { direction: DVec3::new(-1.0, 0.5, -0.7).normalize(), color: DVec3::ONE };
    let scene = one_surface_scene(grid, *transform, 0.0, camera, vec![light], 72, 72);
    render_scene(&scene, &Control::default()).unwrap().depth
}

/// Same silhouette, depths within 1e-4 voxel, and something seen.
fn assert_same_depths(name: &str, got: &[f32], want: &[f32], voxel: f64) {
    let hits = want.iter().filter(|d| d.is_finite()).count();
    assert!(hits > 500, "{name}: only {hits} pixels hit");
    for (p, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.is_finite(), w.is_finite(), "{name}: silhouette differs at pixel {p}: {g} vs {w}");
        if w.is_finite() {
            assert!(((g - w) as f64).abs() <= 1e-4 * voxel, "{name}: pixel {p}: depth {g} vs {w}");
        }
    }
}

/// A NIfTI-1 header (348 bytes + 4 extension bytes), float32 little endian,
/// written field by field from the standard's offsets.
fn nifti_bytes(
    pixdim: [f32; 4],
    qform: Option<([f32; 3], [f32; 3])>,
    sform: Option<DAffine3>,
    data: &[f32],
) -> Vec<u8> {
    let mut b = vec![0u8; 352];
    let mut put = |at: usize, bytes: &[u8]| b[at..at + bytes.len()].copy_from_slice(bytes);
    put(0, &348i32.to_le_bytes());
    for (i, d) in [3i16, N as i16, N as i16, N as i16, 1, 1, 1, 1].iter().enumerate() {
        put(40 + 2 * i, &d.to_le_bytes());
    }
    put(70, &16i16.to_le_bytes()); // float32
    put(72, &32i16.to_le_bytes());
    for (i, p) in pixdim.iter().enumerate() {
        put(76 + 4 * i, &p.to_le_bytes());
    }
    put(108, &352f32.to_le_bytes());
    if let Some((bcd, offset)) = qform {
        put(252, &1i16.to_le_bytes());
        for (i, v) in bcd.iter().chain(&offset).enumerate() {
            put(256 + 4 * i, &v.to_le_bytes());
        }
    }
    if let Some(a) = sform {
        put(254, &2i16.to_le_bytes());
        for r in 0..3 {
            let row = [a.matrix3.x_axis[r], a.matrix3.y_axis[r], a.matrix3.z_axis[r], a.translation[r]];
            for (c, v) in row.iter().enumerate() {
                put(280 + 16 * r + 4 * c, &(*v as f32).to_le_bytes());
            }
        }
    }
    put(344, b"n+1\0");
    b.extend(data.iter().flat_map(|v| v.to_le_bytes()));
    b
}

fn load(dir: &Path, name: &str, bytes: &[u8]) -> Grid {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    dsr::io::load_volume(&p, None).unwrap()
}

#[test]
fn las_nifti_renders_like_the_ras_reference_not_mirrored() {
    let dir = tempfile::tempdir().unwrap();
    let r = reference([1.0; 3]);
    let flip = [true, false, false];
    let affine = flipped_affine(r.physical_from_index(), flip);
    let g = load(dir.path(), "las.nii", &nifti_bytes([1.0; 4], None, Some(affine), &flipped_samples(&r, flip)));
    assert_eq!(g.orientation(), "LAS");
    let want = depth(r.clone(), &Transform::default());
    assert_same_depths("LAS", &depth(g.clone(), &Transform::default()), &want, 1.0);
    // and it really is a different picture from ignoring the orientation
    let mut ignored = g;
    ignored.axis_aligned();
    assert_ne!(depth(ignored, &Transform::default()), want);
}

#[test]
fn lps_nrrd_renders_like_the_ras_reference() {
    let dir = tempfile::tempdir().unwrap();
    let r = reference([1.0; 3]);
    let flip = [true, true, false];
    let ras = flipped_affine(r.physical_from_index(), flip);
    // in LPS coordinates x and y are negated
    let lps = DAffine3::from_scale(DVec3::new(-1.0, -1.0, 1.0)) * ras;
    let v = |c: DVec3| format!("({},{},{})", c.x, c.y, c.z);
    let m = lps.matrix3;
    let header = format!(
        "NRRD0004\ntype: float\ndimension: 3\nspace: left-posterior-superior\nsizes: {N} {N} {N}\n\
         space directions: {} {} {}\nkinds: domain domain domain\nendian: little\nencoding: raw\n\
         space origin: {}\n\n",
        v(m.x_axis),
        v(m.y_axis),
        v(m.z_axis),
        v(lps.translation)
    );
    let mut bytes = header.into_bytes();
    bytes.extend(flipped_samples(&r, flip).iter().flat_map(|v| v.to_le_bytes()));
    let g = load(dir.path(), "lps.nrrd", &bytes);
    assert_eq!(g.orientation(), "LPS");
    let want = depth(r, &Transform::default());
    assert_same_depths("LPS", &depth(g, &Transform::default()), &want, 1.0);
}

/// The reference rotated by the scene transform; the file holds the same
/// samples with that rotation in its qform (`quatern_*`, `qoffset_*`).
#[test]
fn qform_rotated_30_degrees_about_z_renders_like_the_transformed_reference() {
    let dir = tempfile::tempdir().unwrap();
    let r = reference([1.0; 3]);
    let t = Transform { rotate_degrees: DVec3::new(0.0, 0.0, 30.0), ..Transform::default() };
    let (lo, hi) = r.world_bounds();
    let world_from_ref = t.matrix(0.5 * (lo + hi)).unwrap() * r.physical_from_index();
    let q = DQuat::from_rotation_z(30f64.to_radians());
    let qoffset = world_from_ref.translation.to_array().map(|v| v as f32);
    let bytes = nifti_bytes([1.0; 4], Some(([q.x as f32, q.y as f32, q.z as f32], qoffset)), None, &r.data());
    let g = load(dir.path(), "rot30.nii", &bytes);
    assert_eq!(g.orientation(), "oblique");
    let want = depth(r, &t);
    assert_same_depths("30° about z", &depth(g, &Transform::default()), &want, 1.0);
}

/// An oblique sform: rotated about all three axes, anisotropic spacing and
/// the j axis stored reversed (an improper matrix no transform can give).
#[test]
fn oblique_sform_renders_like_the_transformed_reference() {
    let dir = tempfile::tempdir().unwrap();
    let spacing = [1.0, 0.8, 1.25];
    let r = reference(spacing);
    let t = Transform { rotate_degrees: DVec3::new(20.0, -35.0, 50.0), ..Transform::default() };
    let (lo, hi) = r.world_bounds();
    let world_from_ref = t.matrix(0.5 * (lo + hi)).unwrap() * r.physical_from_index();
    let flip = [false, true, false];
    let affine = flipped_affine(world_from_ref, flip);
    let pixdim = [1.0, 1.0, 0.8, 1.25];
    let g = load(dir.path(), "oblique.nii", &nifti_bytes(pixdim, None, Some(affine), &flipped_samples(&r, flip)));
    assert_eq!(g.orientation(), "oblique");
    assert!((g.spacing() - DVec3::from(spacing)).abs().max_element() < 1e-6);
    let want = depth(r, &t);
    assert_same_depths("oblique", &depth(g, &Transform::default()), &want, 0.8);
}

/// Written by dsr and read back, a volume keeps its placement (NRRD and NIfTI).
#[test]
fn written_files_load_back_in_the_same_place() {
    let dir = tempfile::tempdir().unwrap();
    let r = reference([1.0; 3]);
    let flip = [true, false, true];
    let rot = DAffine3::from_rotation_y(0.4);
    let mut g = Grid::new([N; 3], flipped_samples(&r, flip), [1.0; 3], [0.0; 3]).unwrap();
    g.set_physical_from_index(flipped_affine(rot * r.physical_from_index(), flip)).unwrap();
    let want = depth(g.clone(), &Transform::default());
    for name in ["w.nrrd", "w.nii.gz"] {
        let p = dir.path().join(name);
        dsr::io::write_volume(&p, &g).unwrap();
        let back = dsr::io::load_volume(&p, None).unwrap();
        assert_same_depths(name, &depth(back, &Transform::default()), &want, 1.0);
    }
}
