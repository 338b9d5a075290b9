//! End-to-end tests of mesh loading and voxelisation: the committed meshes
//! in `testdata/meshes/`, bad files written at test time, and robustness of
//! every loader against truncated and corrupted input (no panics).
//!
//! Everything here runs offline on committed or generated files; nothing is
//! ignored. Voxelisation timings are not tests: they are measured by
//! `bench/voxelise.sh` on the shared meshes.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use dsr::mesh::{load_mesh, TriMesh};
use dsr::voxelise::{voxelise, winding_number, VoxeliseOptions};
use dsr::Error;
use glam::DVec3;

fn testdata(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/meshes").join(name)
}

fn voxelise_default(mesh: &TriMesh, resolution: usize) -> dsr::voxelise::Voxelised {
    let opts = VoxeliseOptions { resolution, ..Default::default() };
    voxelise(mesh, &opts, &AtomicBool::new(false), &|_, _| {}).expect("voxelise")
}

#[test]
fn committed_meshes_load_with_the_expected_topology() {
    for (name, triangles, closed) in [
        ("cube.obj", 12, true),
        ("cube.stl", 12, true),
        ("cube.ply", 12, true),
        ("tetra.off", 4, true),
        ("cube_open.obj", 10, false),
    ] {
        let mesh = load_mesh(&testdata(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let info = mesh.info();
        assert_eq!((info.triangles, info.closed), (triangles, closed), "{name}");
        assert_eq!(info.bounds, (DVec3::ZERO, DVec3::ONE), "{name}");
    }
}

#[test]
fn all_cube_formats_voxelise_to_the_same_field() {
    let reference = voxelise_default(&load_mesh(&testdata("cube.obj")).unwrap(), 20).grid;
    for name in ["cube.stl", "cube.ply"] {
        let grid = voxelise_default(&load_mesh(&testdata(name)).unwrap(), 20).grid;
        assert_eq!(grid, reference, "{name}");
    }
    // The field is positive at the centre and the surface sits on the cube.
    let h = reference.spacing().x;
    let c = ((DVec3::splat(0.5) - reference.origin()) / h).round();
    assert!(reference.get(c.x as usize, c.y as usize, c.z as usize) > 0.0);
    assert!((reference.origin() - DVec3::splat(-2.0 * h)).length() < 1e-12);
}

#[test]
fn tetrahedron_signs_match_the_analytic_inside_test() {
    let mesh = load_mesh(&testdata("tetra.off")).unwrap();
    let v = voxelise_default(&mesh, 24);
    let g = &v.grid;
    let [nx, ny, nz] = g.dims();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = g.origin() + g.spacing() * DVec3::new(i as f64, j as f64, k as f64);
                let margin = p.min_element().min(1.0 - p.x - p.y - p.z);
                if margin.abs() < 1e-9 {
                    continue; // on a face
                }
                assert_eq!(g.get(i, j, k) > 0.0, margin > 0.0, "({i}, {j}, {k})");
                assert_eq!(winding_number(&mesh, p) > 0.5, margin > 0.0);
            }
        }
    }
}

#[test]
fn open_mesh_warns() {
    let mesh = load_mesh(&testdata("cube_open.obj")).unwrap();
    let v = voxelise_default(&mesh, 16);
    assert!(v.warnings.iter().any(|w| w.starts_with("mesh is not closed: 4 boundary edges")), "{:?}", v.warnings);
}

/// Writes `bytes` to a temporary file called `name` and loads it.
fn load_bytes(name: &str, bytes: &[u8]) -> dsr::Result<TriMesh> {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).expect("write");
    load_mesh(&path)
}

#[test]
fn bad_files_give_errors_naming_the_file() {
    let cases: [(&str, &[u8]); 9] = [
        ("empty.obj", b""),
        ("empty.stl", b""),
        ("blank.ply", b"\n\n"),
        ("empty.off", b""),
        ("lines.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n"),
        ("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
        ("nan.off", b"OFF\n3 1 0\n0 0 0\nNaN 1 0\n0 1 0\n3 0 1 2\n"),
        ("short.stl", &[0u8; 90]),
        ("garbage.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nend_header\n"),
    ];
    for (name, bytes) in cases {
        let e = load_bytes(name, bytes).expect_err(name);
        assert!(matches!(e, Error::Format { .. }), "{name}: {e:?}");
        assert!(e.to_string().contains(name), "{name}: {e}");
    }
}

/// A tiny deterministic generator for the corruption test.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0 >> 33
    }
}

/// Binary STL and binary PLY versions of the unit cube, built here.
fn binary_cubes() -> Vec<(&'static str, Vec<u8>)> {
    let cube = load_mesh(&testdata("cube.obj")).unwrap();
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&(cube.triangles.len() as u32).to_le_bytes());
    for t in &cube.triangles {
        stl.extend_from_slice(&[0u8; 12]);
        for &v in t {
            for c in cube.positions[v as usize].to_array() {
                stl.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        stl.extend_from_slice(&[0u8; 2]);
    }
    let mut ply = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty double x\nproperty double y\n\
         property double z\nelement face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        cube.positions.len(),
        cube.triangles.len()
    )
    .into_bytes();
    for p in &cube.positions {
        for c in p.to_array() {
            ply.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in &cube.triangles {
        ply.push(3);
        for &v in t {
            ply.extend_from_slice(&v.to_le_bytes());
        }
    }
    vec![("cube_bin.stl", stl), ("cube_bin.ply", ply)]
}

#[test]
fn binary_stl_and_ply_load() {
    for (name, bytes) in binary_cubes() {
        let mesh = load_bytes(name, &bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(mesh.triangles.len(), 12, "{name}");
        assert!(mesh.is_closed(), "{name}");
    }
}

#[test]
fn truncated_and_corrupted_files_never_panic() {
    let mut inputs: Vec<(String, Vec<u8>)> = binary_cubes().into_iter().map(|(n, b)| (n.to_string(), b)).collect();
    for name in ["cube.obj", "cube.stl", "cube.ply", "tetra.off", "cube_open.obj"] {
        inputs.push((name.to_string(), std::fs::read(testdata(name)).unwrap()));
    }
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Lcg(42);
    let mut errors = 0;
    for (name, bytes) in &inputs {
        let path = dir.path().join(name);
        for trial in 0..120 {
            let mut b = bytes.clone();
            if trial < 40 {
                // Truncate.
                b.truncate(rng.next() as usize % (bytes.len() + 1));
            } else {
                // Overwrite a few bytes with random or meaningful ones.
                let specials = [b'-', b'9', b'\n', b' ', 0xff, 0, b'e', b'.'];
                for _ in 0..1 + rng.next() % 4 {
                    let at = rng.next() as usize % b.len();
                    b[at] =
                        if rng.next().is_multiple_of(2) { rng.next() as u8 } else { specials[rng.next() as usize % 8] };
                }
            }
            std::fs::write(&path, &b).unwrap();
            match load_mesh(&path) {
                Ok(mesh) => assert!(TriMesh::new(mesh.positions, mesh.triangles).is_ok()),
                Err(e) => {
                    errors += 1;
                    assert!(e.to_string().contains(name.as_str()), "{name}: {e}");
                }
            }
        }
    }
    assert!(errors > 0);
}
