//! Tests of the mesh voxeliser: layout, distances, signs and warnings.
#![allow(clippy::unwrap_used)]

use super::testutil::Lcg;
use super::*;
use crate::mesh::shapes::{cuboid, torus, uv_sphere};
use crate::mesh::unit_cube;

fn run(mesh: &TriMesh, resolution: usize) -> Voxelised {
    let opts = VoxeliseOptions { resolution, ..Default::default() };
    voxelise(mesh, &opts, &AtomicBool::new(false), &|_, _| {}).unwrap()
}

/// Trilinear sample of the grid at world point `p` (inside the grid).
fn sample(g: &Grid, p: DVec3) -> f64 {
    let q = (p - g.origin()) / g.spacing();
    let [nx, ny, nz] = g.dims();
    let i = (q.x.floor() as usize).min(nx - 2);
    let j = (q.y.floor() as usize).min(ny - 2);
    let k = (q.z.floor() as usize).min(nz - 2);
    let (fx, fy, fz) = (q.x - i as f64, q.y - j as f64, q.z - k as f64);
    let mut v = 0.0;
    for c in 0..8 {
        let (di, dj, dk) = (c & 1, (c >> 1) & 1, (c >> 2) & 1);
        let w = (if di == 1 { fx } else { 1.0 - fx })
            * (if dj == 1 { fy } else { 1.0 - fy })
            * (if dk == 1 { fz } else { 1.0 - fz });
        v += w * g.get(i + di, j + dj, k + dk) as f64;
    }
    v
}

/// World position of sample `(i, j, k)`.
fn at(g: &Grid, i: usize, j: usize, k: usize) -> DVec3 {
    g.origin() + g.spacing() * DVec3::new(i as f64, j as f64, k as f64)
}

#[test]
fn layout_fits_the_mesh_with_padding() {
    let l = Layout::new((DVec3::new(-1.0, 0.0, 2.0), DVec3::new(3.0, 1.0, 2.5)), 21, 2).unwrap();
    assert!((l.spacing - 4.0 / 16.0).abs() < 1e-12);
    assert_eq!(l.dims, [21, 9, 7]);
    assert!((l.origin - DVec3::new(-1.5, -0.5, 1.5)).length() < 1e-12);
    assert!(Layout::new((DVec3::ZERO, DVec3::ONE), 1, 0).is_err());
    assert!(Layout::new((DVec3::ZERO, DVec3::ONE), 5, 2).is_err());
    assert!(Layout::new((DVec3::ONE, DVec3::ONE), 64, 2).is_err());
    assert!(Layout::new((DVec3::ZERO, DVec3::ONE), usize::MAX, usize::MAX / 2).is_err());
    assert!(Layout::new((DVec3::ZERO, DVec3::ONE), 64, usize::MAX).is_err());
}

#[test]
fn bad_options_are_refused() {
    let cube = unit_cube();
    let cancel = AtomicBool::new(false);
    for opts in [
        VoxeliseOptions { resolution: 0, ..Default::default() },
        VoxeliseOptions { resolution: 1, ..Default::default() },
        VoxeliseOptions { band_voxels: f64::NAN, ..Default::default() },
        VoxeliseOptions { band_voxels: 0.0, ..Default::default() },
    ] {
        assert!(matches!(voxelise(&cube, &opts, &cancel, &|_, _| {}), Err(Error::InvalidInput(_))));
    }
    for resolution in [1 << 20, usize::MAX / 2, usize::MAX] {
        let huge = VoxeliseOptions { resolution, ..Default::default() };
        assert!(voxelise(&cube, &huge, &cancel, &|_, _| {}).is_err());
    }
    let bad = TriMesh { positions: vec![DVec3::ZERO], triangles: vec![[0, 0, 5]] };
    assert!(voxelise(&bad, &VoxeliseOptions::default(), &cancel, &|_, _| {}).is_err());
}

#[test]
fn cancel_and_progress() {
    let cube = unit_cube();
    let opts = VoxeliseOptions { resolution: 16, ..Default::default() };
    let r = voxelise(&cube, &opts, &AtomicBool::new(true), &|_, _| {});
    assert!(matches!(r, Err(Error::Cancelled)));
    let calls = AtomicU64::new(0);
    let last_total = AtomicU64::new(0);
    let v = voxelise(&cube, &opts, &AtomicBool::new(false), &|_, total| {
        calls.fetch_add(1, Ordering::Relaxed);
        last_total.store(total, Ordering::Relaxed);
    })
    .unwrap();
    let nz = v.grid.dims()[2] as u64;
    assert_eq!(calls.into_inner(), 2 * nz);
    assert_eq!(last_total.into_inner(), 2 * nz);
    assert!(v.warnings.is_empty(), "{:?}", v.warnings);
}

#[test]
fn cube_field_is_the_exact_box_distance_in_the_band() {
    let lo = DVec3::new(-0.3, 0.2, 1.0);
    let hi = lo + DVec3::new(1.0, 0.7, 0.4);
    let v = run(&cuboid(lo, hi), 40);
    let g = &v.grid;
    let h = g.spacing().x;
    let band = 3.0 * h;
    let [nx, ny, nz] = g.dims();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = at(g, i, j, k);
                // Signed distance to a box, positive inside.
                let q = (p - 0.5 * (lo + hi)).abs() - 0.5 * (hi - lo);
                let outside = q.max(DVec3::ZERO).length() + q.max_element().min(0.0);
                let expected = (-outside).clamp(-band, band);
                let got = g.get(i, j, k) as f64;
                assert!((got - expected).abs() < 1e-5, "({i},{j},{k}): {got} vs {expected}");
            }
        }
    }
}

/// Signs at random samples agree with the exact winding number, which
/// agrees with the analytic signed distance `sd` (positive inside) where
/// `|sd| > tol` (the mesh's faces may deviate from the analytic surface).
fn check_signs(mesh: &TriMesh, resolution: usize, sd: impl Fn(DVec3) -> f64, tol: f64, seed: u64) {
    let v = run(mesh, resolution);
    let g = &v.grid;
    let mut rng = Lcg(seed);
    let (mut checked, mut inside) = (0, 0);
    while checked < 1000 {
        let [i, j, k] = g.dims().map(|n| (rng.next_f64() * n as f64) as usize);
        let p = at(g, i, j, k);
        let d = sd(p);
        if d.abs() <= tol {
            continue;
        }
        let w = winding_number(mesh, p);
        assert_eq!(w > 0.5, d > 0.0, "winding {w} disagrees with analytic distance {d} at {p}");
        let value = g.get(i, j, k);
        assert_eq!(value > 0.0, d > 0.0, "sign at {p}: value {value}, analytic {d}");
        checked += 1;
        inside += usize::from(d > 0.0);
    }
    assert!(inside > 50 && inside < 950, "{inside} of 1000 inside");
}

fn box_sd(lo: DVec3, hi: DVec3) -> impl Fn(DVec3) -> f64 {
    move |p| {
        let q = (p - 0.5 * (lo + hi)).abs() - 0.5 * (hi - lo);
        -(q.max(DVec3::ZERO).length() + q.max_element().min(0.0))
    }
}

#[test]
fn signs_are_right_for_closed_meshes() {
    let c = DVec3::new(0.5, -1.0, 2.0);
    let size = DVec3::new(2.0, 1.0, 1.5);
    check_signs(&cuboid(c, c + size), 32, box_sd(c, c + size), 1e-9, 1);
    // UV sphere: faces are chords, up to r (1 - cos(π/24)) inside the sphere.
    let sphere = uv_sphere(c, 1.5, 24, 48);
    check_signs(&sphere, 40, |p| 1.5 - (p - c).length(), 0.02, 2);
    let torus_mesh = torus(c, 2.0, 0.6, 64, 24);
    let torus_sd = |p: DVec3| {
        let q = p - c;
        0.6 - (q.truncate().length() - 2.0).hypot(q.z)
    };
    check_signs(&torus_mesh, 48, torus_sd, 0.03, 3);
}

#[test]
fn every_sample_sign_matches_exact_winding_for_a_torus() {
    let mesh = torus(DVec3::ZERO, 1.0, 0.35, 32, 12);
    let v = run(&mesh, 28);
    let g = &v.grid;
    let [nx, ny, nz] = g.dims();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let w = winding_number(&mesh, at(g, i, j, k));
                let value = g.get(i, j, k);
                if value != 0.0 {
                    assert_eq!(value > 0.0, w > 0.5, "({i},{j},{k}) w={w} value={value}");
                }
            }
        }
    }
}

#[test]
fn flipped_triangle_and_small_hole_keep_signs_away_from_the_defect() {
    let c = DVec3::ZERO;
    let mut sphere = uv_sphere(c, 1.0, 32, 64);
    let flipped = 500;
    let defect_flip = sphere.corners(flipped).iter().sum::<DVec3>() / 3.0;
    sphere.triangles[flipped].swap(1, 2);
    let hole = 1500;
    let defect_hole = sphere.corners(hole).iter().sum::<DVec3>() / 3.0;
    sphere.triangles.remove(hole);
    let v = run(&sphere, 48);
    assert!(v.warnings.iter().any(|w| w.contains("not closed: 3 boundary edges")), "{:?}", v.warnings);
    let g = &v.grid;
    let h = g.spacing().x;
    let [nx, ny, nz] = g.dims();
    let mut wrong = 0;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = at(g, i, j, k);
                let r = p.length();
                let near_defect = (p - defect_flip).length() < 3.0 * h || (p - defect_hole).length() < 3.0 * h;
                if near_defect || (r - 1.0).abs() < 0.02 {
                    continue;
                }
                if (g.get(i, j, k) > 0.0) != (r < 1.0) {
                    wrong += 1;
                }
            }
        }
    }
    assert_eq!(wrong, 0);
}

#[test]
fn open_mesh_signs_match_exact_winding_everywhere() {
    // A sphere with a wide hole and a flipped patch: the regions away from
    // the surface are mixed, so blocks and single samples are signed by
    // winding numbers bounded through the unbalanced edges.
    let mut sphere = uv_sphere(DVec3::new(0.1, 0.0, -0.2), 1.0, 16, 32);
    sphere.triangles.drain(0..96); // rings 1-3 around the north pole
    for t in 300..310 {
        sphere.triangles[t].swap(1, 2);
    }
    let v = run(&sphere, 36);
    let g = &v.grid;
    let [nx, ny, nz] = g.dims();
    let (mut checked, mut wrong) = (0, 0);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let w = winding_number(&sphere, at(g, i, j, k));
                let value = g.get(i, j, k);
                if (w - 0.5).abs() < 0.06 || value == 0.0 {
                    continue; // on the cap, where the fast winding number may differ
                }
                checked += 1;
                if (value > 0.0) != (w > 0.5) {
                    wrong += 1;
                }
            }
        }
    }
    assert!(checked > nx * ny * nz / 2);
    assert_eq!(wrong, 0, "{wrong} of {checked} samples have the wrong sign");
}

#[test]
fn small_band_still_signs_every_sample() {
    let c = DVec3::new(0.3, 0.1, 0.0);
    let sphere = uv_sphere(c, 1.0, 24, 48);
    let opts = VoxeliseOptions { resolution: 24, padding: 2, band_voxels: 0.3 };
    let v = voxelise(&sphere, &opts, &AtomicBool::new(false), &|_, _| {}).unwrap();
    let g = &v.grid;
    let h = g.spacing().x as f32;
    let [nx, ny, nz] = g.dims();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = at(g, i, j, k);
                let value = g.get(i, j, k);
                assert!(value.abs() <= 0.3 * h * 1.0001);
                if ((p - c).length() - 1.0).abs() > 0.02 {
                    assert_eq!(value > 0.0, (p - c).length() < 1.0, "({i},{j},{k})");
                }
            }
        }
    }
}

#[test]
fn inside_out_mesh_is_reported() {
    let mut cube = unit_cube();
    for t in &mut cube.triangles {
        t.swap(1, 2);
    }
    let v = run(&cube, 16);
    assert!(v.warnings.iter().any(|w| w.starts_with("mesh is inside out")), "{:?}", v.warnings);
    // Nothing is inside (samples on the surface may round either way).
    assert!(v.grid.value_range().1 < 1e-6);
}

#[test]
fn open_cube_still_voxelises_with_a_warning() {
    let mut open = unit_cube();
    open.triangles.truncate(10); // no +x face
    let v = run(&open, 24);
    assert!(v.warnings.iter().any(|w| w.starts_with("mesh is not closed: 4 boundary edges")), "{:?}", v.warnings);
    // The centre is inside (w = 5/6 there), far outside is outside.
    let g = &v.grid;
    assert!(sample(g, DVec3::splat(0.5)) > 0.0);
    assert!(sample(g, DVec3::new(0.5, 0.5, -0.08)) < 0.0);
}

/// Zero crossings along random lines lie on the analytic surface.
fn crossing_errors(g: &Grid, surface_distance: impl Fn(DVec3) -> f64, seed: u64) -> (f64, f64) {
    let (lo, hi) = g.world_bounds();
    let center = 0.5 * (lo + hi);
    let mut rng = Lcg(seed);
    let (mut max_err, mut sum_err, mut count) = (0.0f64, 0.0, 0);
    let h = g.spacing().x;
    for _ in 0..300 {
        // Lines from the centre outward in random directions.
        let dir = loop {
            let d = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            if d.length() > 0.1 && d.length() <= 1.0 {
                break d.normalize();
            }
        };
        let t_max = ((hi - center) / dir.abs()).min_element() * 0.999;
        let steps = (t_max / (0.05 * h)).ceil() as usize;
        let mut prev = sample(g, center);
        for s in 1..=steps {
            let t = t_max * s as f64 / steps as f64;
            let v = sample(g, center + dir * t);
            if (prev > 0.0) != (v > 0.0) {
                let t0 = t - t_max / steps as f64;
                let tc = t0 + (t - t0) * prev / (prev - v);
                let err = surface_distance(center + dir * tc).abs() / h;
                max_err = max_err.max(err);
                sum_err += err;
                count += 1;
            }
            prev = v;
        }
    }
    assert!(count > 0);
    (max_err, sum_err / count as f64)
}

#[test]
fn zero_crossings_lie_on_the_surface() {
    // Sphere mesh: the field encodes the distance to the mesh itself; the
    // analytic sphere differs from it by the chord gap (0.0012 here).
    let c = DVec3::new(0.2, 0.1, -0.3);
    let sphere = uv_sphere(c, 1.0, 64, 128);
    let tris: Vec<[DVec3; 3]> = (0..sphere.triangles.len()).map(|t| sphere.corners(t)).collect();
    let to_mesh =
        |p: DVec3| tris.iter().map(|t| distance::point_triangle_dist2(p, t)).fold(f64::INFINITY, f64::min).sqrt();
    for resolution in [32, 64] {
        let v = run(&sphere, resolution);
        let (max_err, mean_err) = crossing_errors(&v.grid, to_mesh, 5);
        eprintln!(
            "sphere mesh (8k triangles), resolution {resolution}: zero crossing to mesh: \
             max {max_err:.3} voxel, mean {mean_err:.4} voxel"
        );
        assert!(max_err < 0.1 && mean_err < 0.02, "max {max_err} mean {mean_err}");
        let (max_err, mean_err) = crossing_errors(&v.grid, |p| (p - c).length() - 1.0, 5);
        eprintln!(
            "sphere mesh, resolution {resolution}: zero crossing to analytic sphere: \
             max {max_err:.3} voxel, mean {mean_err:.4} voxel"
        );
    }

    let lo = DVec3::new(-1.0, -0.5, -0.8);
    let hi = DVec3::new(1.0, 0.7, 0.8);
    let v = run(&cuboid(lo, hi), 64);
    let (max_err, mean_err) = crossing_errors(
        &v.grid,
        |p| {
            let q = (p - 0.5 * (lo + hi)).abs() - 0.5 * (hi - lo);
            q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
        },
        6,
    );
    eprintln!("cube, resolution 64: zero crossing to box: max {max_err:.3} voxel, mean {mean_err:.4} voxel");
    // Trilinear interpolation rounds the box's edges and corners a little.
    assert!(max_err < 0.25 && mean_err < 0.02, "max {max_err} mean {mean_err}");
}
