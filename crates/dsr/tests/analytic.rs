//! Volumes with known answers: linear fields (reproduced exactly by trilinear
//! interpolation), sphere and torus distance fields, and nasty rays.

use crate::common::*;
use dsr::intersect::Method;
use dsr::math::{DVec3, Ray};
use dsr::scene::{Light, NormalMethod, Transform};
use dsr::Prepared;

const METHODS: [Method; 2] = [Method::Linear, Method::Exact];

fn light() -> Vec<Light> {
    vec![Light::Directional { direction: -DVec3::Z, color: DVec3::ONE }]
}

/// f(q) = d0 - n·q in the grid's own coordinates; checks hit t and normal
/// against the analytic plane for rays in many directions.
fn check_linear_field(
    spacing: [f64; 3],
    origin: [f64; 3],
    transform: Transform,
    method: Method,
    normals: NormalMethod,
) {
    let n_plane = DVec3::new(0.3, -0.5, 0.8).normalize();
    let dims = [9, 10, 11];
    let lo = DVec3::from(origin);
    let hi = lo + DVec3::new(8.0, 9.0, 10.0) * DVec3::from(spacing);
    let centre = 0.5 * (lo + hi);
    let d0 = n_plane.dot(centre) + 0.37 * spacing[0];
    let grid = field(dims, spacing, origin, |q| d0 - n_plane.dot(q));
    let cam = perspective(DVec3::new(100.0, 0.0, 0.0), DVec3::ZERO, 30.0);
    let mut scene = one_surface_scene(grid, transform, 0.0, cam, light(), 4, 4);
    scene.settings.intersection = method;
    scene.settings.normals = normals;
    let prep = Prepared::new(&scene).unwrap();
    let vol = &scene.volumes[0];
    let m = *vol.world_from_index() * vol.grid().physical_from_index().inverse(); // world from physical
    let m_inv = m.inverse();
    let box_world_lo = vol.world_bounds().0;
    let box_world_hi = vol.world_bounds().1;
    let world_centre = 0.5 * (box_world_lo + box_world_hi);
    let extent = (box_world_hi - box_world_lo).length();
    let mut rng = Rng(7);
    let (mut hits, mut misses) = (0, 0);
    for _ in 0..400 {
        let dir = rng.unit_vector();
        let target = world_centre + (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * extent * 0.5;
        let ray = Ray::new(target - dir * extent * 2.0, dir);
        // analytic crossing in grid coordinates
        let (qo, qd) = (m_inv.transform_point3(ray.origin), m_inv.transform_vector3(ray.dir));
        let denom = n_plane.dot(qd);
        if denom.abs() < 1e-3 {
            continue;
        }
        let t = (d0 - n_plane.dot(qo)) / denom;
        let q = qo + qd * t;
        let idx = (q - DVec3::from(origin)) / DVec3::from(spacing);
        let margin = 0.01;
        let inside_box = (0..3).all(|a| idx[a] > margin && idx[a] < (dims[a] - 1) as f64 - margin);
        let outside_box = (0..3).any(|a| idx[a] < -margin || idx[a] > (dims[a] - 1) as f64 + margin);
        let got = prep.intersect(&ray, 0.0, f64::INFINITY);
        if inside_box {
            let h = got.unwrap_or_else(|| panic!("missed the plane at index {idx:?} ({method:?})"));
            assert!((h.t - t).abs() < 1e-5 * extent, "t {} vs {t} ({method:?})", h.t);
            let mut want_n = (m_inv.matrix3.transpose() * n_plane).normalize();
            if want_n.dot(ray.dir) > 0.0 {
                want_n = -want_n;
            }
            assert!((h.normal - want_n).length() < 1e-5, "normal {:?} vs {want_n:?}", h.normal);
            hits += 1;
        } else if outside_box {
            // the crossing is outside the grid: the box portion is on one side
            assert!(got.is_none(), "spurious hit at t {} ({method:?})", got.unwrap().t);
            misses += 1;
        }
    }
    assert!(hits > 50 && misses > 20, "hits {hits} misses {misses}");
}

#[test]
fn linear_field_is_exact_for_both_methods_and_normals() {
    for method in METHODS {
        for normals in [NormalMethod::Central, NormalMethod::Trilinear] {
            check_linear_field([1.0; 3], [0.0; 3], Transform::default(), method, normals);
        }
    }
}

#[test]
fn linear_field_is_exact_under_anisotropic_spacing_offset_and_transform() {
    let t =
        Transform { translate: DVec3::new(5.0, -3.0, 2.0), rotate_degrees: DVec3::new(20.0, -35.0, 50.0), scale: 1.7 };
    for method in METHODS {
        check_linear_field([1.0, 1.0, 2.0], [-4.0, 10.0, 3.5], Transform::default(), method, NormalMethod::Central);
        check_linear_field([0.5, 2.0, 1.25], [1.0, 2.0, 3.0], t, method, NormalMethod::Central);
    }
}

fn sphere_scene(method: Method) -> dsr::Scene {
    let grid = sphere_field(33, DVec3::splat(16.0), 10.0);
    let mut s = one_surface_scene(
        grid,
        Transform::default(),
        0.0,
        perspective(DVec3::new(60.0, 16.0, 16.0), DVec3::splat(16.0), 30.0),
        light(),
        8,
        8,
    );
    s.settings.intersection = method;
    s
}

/// Analytic ray–sphere entry parameter for a unit direction.
fn sphere_t(ray: &Ray, c: DVec3, r: f64) -> Option<f64> {
    let oc = ray.origin - c;
    let b = oc.dot(ray.dir);
    let disc = b * b - (oc.length_squared() - r * r);
    (disc >= 0.0).then(|| -b - disc.sqrt()).filter(|t| *t > 0.0)
}

#[test]
fn sphere_hits_match_analytic_distance() {
    for method in METHODS {
        let scene = sphere_scene(method);
        let prep = Prepared::new(&scene).unwrap();
        let mut rng = Rng(11);
        let (c, r) = (DVec3::splat(16.0), 10.0);
        let mut worst: f64 = 0.0;
        for _ in 0..500 {
            let dir = rng.unit_vector();
            let aim = c + (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 16.0;
            let ray = Ray::new(aim - dir * 40.0, dir);
            match (sphere_t(&ray, c, r), prep.intersect(&ray, 0.0, f64::INFINITY)) {
                (Some(t), Some(h)) => {
                    let n_true = (ray.at(t) - c).normalize();
                    // grazing rays: the interpolant differs from the sphere, and the linear method misses double crossings in grazing
                    // cells (documented); judge its accuracy off the silhouette
                    if n_true.dot(ray.dir).abs() > 0.3 {
                        worst = worst.max((h.t - t).abs());
                    }
                    assert!(h.normal.dot(n_true) > 0.99, "normal off: {:?} vs {n_true:?}", h.normal);
                }
                (None, None) => {}
                // grazing rays: within a fraction of a voxel of the silhouette
                (Some(t), None) | (None, Some(dsr::render::SceneHit { t, .. })) => {
                    let closest = (c - ray.origin).dot(ray.dir);
                    let dist = (ray.at(closest) - c).length();
                    assert!(
                        (dist - r).abs() < 0.25,
                        "hit/miss disagreement far from the silhouette: dist {dist}, t {t}"
                    );
                }
            }
        }
        assert!(worst < 0.1, "{method:?}: worst |t - t_exact| = {worst} voxels");
    }
}

#[test]
fn rays_that_miss_return_no_hit() {
    let scene = sphere_scene(Method::Exact);
    let prep = Prepared::new(&scene).unwrap();
    for ray in [
        Ray::new(DVec3::new(-10.0, 0.5, 0.5), DVec3::X), // along the box edge region, far from sphere
        Ray::new(DVec3::new(16.0, 16.0, 60.0), DVec3::new(1.0, 0.0, 0.0)), // above the box
        Ray::new(DVec3::new(60.0, 16.0, 16.0), DVec3::X), // pointing away
    ] {
        assert!(prep.intersect(&ray, 0.0, f64::INFINITY).is_none(), "{ray:?}");
    }
}

#[test]
fn nasty_rays_axis_aligned_negative_zero_inside_and_grazing() {
    for method in METHODS {
        let scene = sphere_scene(method);
        let prep = Prepared::new(&scene).unwrap();
        // exactly along grid lines through sample points, with -0.0 components
        for dir in [DVec3::new(1.0, -0.0, -0.0), DVec3::new(-1.0, 0.0, -0.0), DVec3::new(-0.0, -0.0, 1.0)] {
            let ray = Ray::new(DVec3::splat(16.0) - dir * 40.0, dir);
            let h = prep.intersect(&ray, 0.0, f64::INFINITY).expect("axis-aligned ray must hit");
            assert!((h.t - 30.0).abs() < 0.05, "{dir:?}: t = {}", h.t);
        }
        // starting inside the volume and inside the sphere: hits it from inside
        let ray = Ray::new(DVec3::new(16.0, 16.0, 18.0), DVec3::Z);
        let h = prep.intersect(&ray, 0.0, f64::INFINITY).expect("ray from inside must hit");
        assert!((h.t - 8.0).abs() < 0.05, "t = {}", h.t);
        assert!(h.normal.dot(DVec3::Z) < 0.0, "normal faces the ray");
        // grazing the box along an edge and a face: no hit, no panic
        for ray in [
            Ray::new(DVec3::new(-5.0, 0.0, 0.0), DVec3::X),
            Ray::new(DVec3::new(-5.0, 32.0, 10.0), DVec3::X),
            Ray::new(DVec3::new(-1.0, -1.0, -1.0), DVec3::ONE.normalize()),
        ] {
            let h = prep.intersect(&ray, 0.0, f64::INFINITY);
            if let Some(h) = h {
                assert!(h.t.is_finite() && h.normal.is_finite());
            }
        }
    }
}

#[test]
fn ray_in_a_face_at_exactly_the_iso_value_gives_finite_results() {
    // f = 5 - z on integer samples; the ray runs in the plane z = 5 where f == iso
    let grid = field([8, 8, 11], [1.0; 3], [0.0; 3], |p| 5.0 - p.z);
    for method in METHODS {
        let mut s = one_surface_scene(
            grid.clone(),
            Transform::default(),
            0.0,
            perspective(DVec3::new(30.0, 3.5, 5.0), DVec3::new(0.0, 3.5, 5.0), 30.0),
            light(),
            16,
            16,
        );
        s.settings.intersection = method;
        let prep = Prepared::new(&s).unwrap();
        let ray = Ray::new(DVec3::new(-3.0, 3.5, 5.0), DVec3::X);
        if let Some(h) = prep.intersect(&ray, 0.0, f64::INFINITY) {
            assert!(h.t.is_finite() && h.normal.is_finite() && (h.normal.length() - 1.0).abs() < 1e-9);
        }
        let out = dsr::render_scene(&s, &dsr::Control::default()).unwrap();
        assert!(out.image.pixels.iter().flatten().all(|c| c.is_finite()));
    }
}

#[test]
fn torus_hits_lie_on_the_torus_and_nothing_is_skipped() {
    let (c, big_r, small_r) = (DVec3::splat(20.0), 11.0, 4.0);
    let sdf = |p: DVec3| {
        let q = p - c;
        let ring = (q.x * q.x + q.y * q.y).sqrt() - big_r;
        small_r - (ring * ring + q.z * q.z).sqrt()
    };
    let grid = field([41; 3], [1.0; 3], [0.0; 3], sdf);
    let scene = one_surface_scene(
        grid,
        Transform::default(),
        0.0,
        perspective(DVec3::new(80.0, 20.0, 40.0), c, 30.0),
        light(),
        8,
        8,
    );
    let prep = Prepared::new(&scene).unwrap();
    let mut rng = Rng(3);
    let mut hits = 0;
    for _ in 0..400 {
        let dir = rng.unit_vector();
        let aim = c + (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 24.0;
        let ray = Ray::new(aim - dir * 60.0, dir);
        if let Some(h) = prep.intersect(&ray, 0.0, f64::INFINITY) {
            hits += 1;
            assert!(sdf(h.point).abs() < 0.1, "hit {:?} is {} off the torus", h.point, sdf(h.point));
            // no point before the hit is clearly inside
            let steps = 400;
            for k in 0..steps {
                let p = ray.at(h.t * k as f64 / steps as f64);
                assert!(sdf(p) < 0.1, "skipped the torus at {p:?}");
            }
        }
    }
    assert!(hits > 50, "only {hits} hits");
}

#[test]
fn exact_finds_a_thin_sheet_the_linear_method_misses() {
    // one cell whose interpolant, along a diagonal ray, rises above iso and
    // falls back below it between the same-signed entry and exit values
    let mut data = vec![0f32; 8];
    for (bit, v) in [0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0].iter().enumerate() {
        data[bit] = *v;
    }
    let grid = dsr::Grid::new([2, 2, 2], data, [1.0; 3], [0.0; 3]).unwrap();
    let ray = Ray::new(DVec3::new(-1.0, -1.0, 0.2), DVec3::new(1.0, 1.0, 0.0).normalize());
    let f = |s: f64| dsr::volume::sample::value_at(&grid, DVec3::new(s, s, 0.2));
    let iso = 0.5 * (f(0.0).max(f(1.0)) + f(0.5));
    assert!(f(0.0) < iso && f(1.0) < iso && f(0.5) > iso);
    let mut found = [false; 2];
    for (i, method) in METHODS.iter().enumerate() {
        let mut s = one_surface_scene(
            grid.clone(),
            Transform::default(),
            iso,
            perspective(DVec3::new(5.0, 5.0, 5.0), DVec3::splat(0.5), 30.0),
            light(),
            4,
            4,
        );
        s.settings.intersection = *method;
        let prep = Prepared::new(&s).unwrap();
        found[i] = prep.intersect(&ray, 0.0, f64::INFINITY).is_some();
    }
    assert_eq!(found, [false, true], "linear should miss the double crossing, exact should find it");
}

#[test]
fn exact_hits_lie_on_the_interpolants_surface_to_1e5_of_a_cell() {
    let mut rng = Rng(21);
    let grid = dsr::Grid::from_fn([12, 12, 12], [1.0; 3], [0.0; 3], |_, _, _| rng.next() as f32).unwrap();
    let mut s = one_surface_scene(
        grid.clone(),
        Transform::default(),
        0.5,
        perspective(DVec3::splat(40.0), DVec3::splat(5.5), 30.0),
        light(),
        4,
        4,
    );
    s.settings.intersection = Method::Exact;
    let prep = Prepared::new(&s).unwrap();
    let mut checked = 0;
    for _ in 0..3000 {
        let dir = rng.unit_vector();
        let ray = Ray::new(
            DVec3::splat(5.5) + (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 8.0 - dir * 30.0,
            dir,
        );
        if let Some(h) = prep.intersect(&ray, 0.0, f64::INFINITY) {
            // distance to the interpolant's isosurface ~ |f - iso| / |grad f|
            let p = h.point;
            let (c, u) = dsr::volume::sample::locate(&grid, p);
            let v = dsr::volume::sample::cell_corners(&grid, c);
            let f = dsr::volume::sample::trilinear(&v, u) - 0.5;
            let g = dsr::volume::sample::trilinear_gradient(&v, u).length();
            if g > 1e-3 {
                assert!(f.abs() / g < 1e-5, "hit {p:?} is {} cells off the surface", f.abs() / g);
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn scene_file_csg_of_implicit_volumes() {
    // a unit ball minus a smaller ball around its +x pole, both voxelised
    // from the scene file, combined on the first one's grid
    let text = r#"
[image]
width = 8
height = 8
[camera]
eye = [10.0, 0.0, 0.0]
look_at = [0.0, 0.0, 0.0]
[volumes.a]
implicit = { type = "sphere", center = [0.0, 0.0, 0.0], radius = 1.0 }
bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]
resolution = 61
[volumes.b]
implicit = { type = "sphere", center = [1.0, 0.0, 0.0], radius = 0.5 }
bounds = [[0.0, -1.0, -1.0], [2.0, 1.0, 1.0]]
resolution = 41
[volumes.cut]
csg = { op = "difference", a = "a", b = "b" }
[[surfaces]]
volume = "cut"
iso = 0.0
"#;
    let path = std::path::Path::new("csg.toml");
    let desc = dsr::scene::desc::SceneDesc::parse(text, path).unwrap();
    let scene = dsr::scene::desc::build_scene(desc, text, path, std::path::Path::new(".")).unwrap();
    let prep = Prepared::new(&scene).unwrap();
    // along -x from +10: the ball alone would be hit at x = 1; the cut moves it to x = 0.5
    let h = prep.intersect(&Ray::new(DVec3::new(10.0, 0.0, 0.0), -DVec3::X), 0.0, f64::INFINITY).unwrap();
    assert!((h.point.x - 0.5).abs() < 0.05, "{:?}", h.point);
    // off the cut, the ball's own surface: along -y from +10 at x = -0.5
    let h = prep.intersect(&Ray::new(DVec3::new(-0.5, 10.0, 0.0), -DVec3::Y), 0.0, f64::INFINITY).unwrap();
    assert!((h.point.y - (1.0f64 - 0.25).sqrt()).abs() < 0.05, "{:?}", h.point);
    // a CSG volume naming a missing operand is refused with its name
    let bad = text.replace("b = \"b\"", "b = \"nope\"");
    let desc = dsr::scene::desc::SceneDesc::parse(&bad, path).unwrap();
    let e = dsr::scene::desc::build_scene(desc, &bad, path, std::path::Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("nope") && e.contains("volumes.cut"), "{e}");
}

#[test]
fn r1_surface_lying_on_a_plane_of_samples_has_no_holes() {
    // a voxelised cube at 128: its faces lie exactly on sample planes, where
    // rounding once put a transverse cell's exit value on the outside and the
    // next, interior, cell was skipped, so 0.8% of rays went straight through
    let mesh = dsr::mesh::shapes::cuboid(DVec3::splat(-1.0), DVec3::splat(1.0));
    let opts = dsr::voxelise::VoxeliseOptions { resolution: 128, ..Default::default() };
    let v = dsr::voxelise::voxelise(&mesh, &opts, &std::sync::atomic::AtomicBool::new(false), &|_, _| {}).unwrap();
    for method in METHODS {
        for skip in [true, false] {
            let mut s = one_surface_scene(
                v.grid.clone(),
                Transform::default(),
                0.0,
                perspective(DVec3::new(8.0, -5.0, 4.0), DVec3::ZERO, 30.0),
                light(),
                4,
                4,
            );
            s.settings.intersection = method;
            s.settings.skip_empty = skip;
            let prep = Prepared::new(&s).unwrap();
            let mut rng = Rng(99);
            for _ in 0..1500 {
                let d = rng.unit_vector();
                let aim = (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 1.0;
                let ray = Ray::new(aim - d * 7.0, d);
                let h = prep.intersect(&ray, 0.0, f64::INFINITY);
                let h = h.unwrap_or_else(|| panic!("{method:?} skip={skip}: ray {ray:?} went through the cube"));
                assert!((h.point.abs().max_element() - 1.0).abs() < 1e-3, "{:?}", h.point);
            }
        }
    }
}
