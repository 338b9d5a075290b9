//! Closed-form images and image-level invariants: shading, shadows,
//! mirrors, fast = naive shadows, determinism, no self-shadowing acne.

use crate::common::*;
use dsr::intersect::Method;
use dsr::math::{DVec3, Ray};
use dsr::scene::{Camera, Light, Plane, Projection, ShadowBound, ShadowMode, Transform};
use dsr::shade::Material;
use dsr::{render_scene, Control, Prepared};

fn ortho_down(centre: DVec3, height: f64) -> Camera {
    Camera::new(centre + DVec3::Z * 50.0, centre, DVec3::Y, Projection::Orthographic { ortho_height: height }).unwrap()
}

fn matte(color: DVec3) -> Material {
    Material { color, ambient: 0.1, diffuse: 0.7, specular: 0.0, shininess: 1.0, reflectivity: 0.0 }
}

#[test]
fn lit_plane_field_is_ambient_plus_kd_cos_theta() {
    // f = 4.5 - z: a flat surface at z = 4.5, seen from above, lit at 60° from the normal
    let grid = field([12, 12, 10], [1.0; 3], [0.0; 3], |p| 4.5 - p.z);
    let theta = 60f64.to_radians();
    let dir = -DVec3::new(theta.sin(), 0.0, theta.cos());
    let mut s = one_surface_scene(
        grid,
        Transform::default(),
        0.0,
        ortho_down(DVec3::new(5.5, 5.5, 4.5), 6.0),
        vec![Light::Directional { direction: dir, color: DVec3::ONE }],
        16,
        16,
    );
    s.surfaces[0].material = matte(DVec3::new(1.0, 0.5, 0.25));
    for method in [Method::Linear, Method::Exact] {
        s.settings.intersection = method;
        let out = render_scene(&s, &Control::default()).unwrap();
        let want = DVec3::new(1.0, 0.5, 0.25) * (0.1 + 0.7 * theta.cos());
        for p in &out.image.pixels {
            assert!((DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) - want).length() < 1e-5, "{p:?} vs {want:?}");
        }
        for d in &out.depth {
            assert!((*d as f64 - 50.0).abs() < 1e-4, "depth {d}");
        }
    }
}

/// A floor plane with a slab volume between it and an overhead light.
fn slab_over_floor() -> dsr::Scene {
    // slab occupying z in [4.5, 9.5] (positive inside), x, y over the whole grid
    let grid = field([20, 20, 14], [1.0; 3], [0.0; 3], |p| 2.5 - (p.z - 7.0).abs());
    let mut s = one_surface_scene(
        grid,
        Transform::default(),
        0.0,
        ortho_down(DVec3::new(9.5, 9.5, 0.0), 30.0),
        vec![Light::Point { position: DVec3::new(9.5, 9.5, 40.0), color: DVec3::ONE }],
        24,
        24,
    );
    s.camera = Camera::new(
        DVec3::new(9.5, 9.5, 3.0),
        DVec3::new(9.5, 9.5, 0.0),
        DVec3::Y,
        Projection::Orthographic { ortho_height: 30.0 },
    )
    .unwrap();
    s.planes.push(Plane::new(DVec3::ZERO, DVec3::Z, None, matte(DVec3::new(0.8, 0.8, 0.8)), None).unwrap());
    s
}

#[test]
fn slab_between_plane_and_light_leaves_exactly_ambient() {
    for mode in [ShadowMode::Fast, ShadowMode::Naive] {
        let mut s = slab_over_floor();
        s.settings.shadows = mode;
        let out = render_scene(&s, &Control::default()).unwrap();
        let (w, h) = (s.width, s.height);
        // the pixels right under the slab's middle
        let ambient = (0.8f64 * 0.1) as f32;
        for y in h / 2 - 2..h / 2 + 2 {
            for x in w / 2 - 2..w / 2 + 2 {
                let p = out.image.get(x, y);
                assert_eq!(p, [ambient; 3], "{mode:?} pixel ({x},{y})");
            }
        }
        if mode == ShadowMode::Fast {
            assert!(out.stats.shadow_occluded_interior > 0, "the slab's interior cells should decide");
        }
        // with shadows off the same pixels are lit
        s.settings.shadows = ShadowMode::Off;
        let lit = render_scene(&s, &Control::default()).unwrap();
        assert!(lit.image.get(w / 2, h / 2)[0] > ambient + 0.1);
    }
}

#[test]
fn mirror_facing_the_background_is_exactly_the_background() {
    let grid = sphere_field(9, DVec3::splat(4.0), 2.0);
    let mut s = one_surface_scene(
        grid,
        Transform::default(),
        0.0,
        ortho_down(DVec3::new(100.0, 100.0, 0.0), 10.0),
        vec![Light::Point { position: DVec3::new(100.0, 100.0, 30.0), color: DVec3::ONE }],
        16,
        16,
    );
    let mirror =
        Material { color: DVec3::ZERO, ambient: 0.0, diffuse: 0.0, specular: 0.0, shininess: 1.0, reflectivity: 1.0 };
    s.planes.push(Plane::new(DVec3::new(100.0, 100.0, 0.0), DVec3::Z, Some((50.0, 50.0)), mirror, None).unwrap());
    let out = render_scene(&s, &Control::default()).unwrap();
    let bg = s.background.as_vec3().to_array();
    assert!(out.image.pixels.iter().all(|p| *p == bg));
    assert!(out.stats.reflection_rays > 0);
}

#[test]
fn max_depth_zero_equals_no_reflectivity() {
    let mut s = slab_over_floor();
    s.planes[0].material.reflectivity = 0.6;
    s.surfaces[0].material.reflectivity = 0.4;
    s.settings.max_depth = 0;
    let a = render_scene(&s, &Control::default()).unwrap();
    s.planes[0].material.reflectivity = 0.0;
    s.surfaces[0].material.reflectivity = 0.0;
    s.settings.max_depth = 10;
    let b = render_scene(&s, &Control::default()).unwrap();
    assert_eq!(a.image, b.image);
    assert_eq!(a.stats.reflection_rays, 0);
}

pub(crate) fn load_example(name: &str) -> dsr::Scene {
    dsr::scene::desc::load_scene(&repo_root().join("examples").join(name)).unwrap()
}

/// Fast shadows, with the light-space bound and without, against naive
/// ones; returns the statistics of the fast render with the bound.
pub(crate) fn assert_fast_equals_naive(mut s: dsr::Scene, label: &str) -> dsr::RenderStats {
    s.settings.shadows = ShadowMode::Naive;
    let naive = render_scene(&s, &Control::default()).unwrap();
    s.settings.shadows = ShadowMode::Fast;
    let runs = [ShadowBound::Off, ShadowBound::On].map(|mode| {
        s.settings.shadow_bound = mode;
        let fast = render_scene(&s, &Control::default()).unwrap();
        let differ = fast.image.pixels.iter().zip(&naive.image.pixels).filter(|(a, b)| a != b).count();
        assert_eq!(differ, 0, "{label}, bound {mode:?}: {differ} pixels differ between fast and naive shadows");
        assert_eq!(fast.stats.shadow_rays, naive.stats.shadow_rays);
        fast.stats
    });
    assert!(runs[1].shadow_bound_boxes > 0, "{label}: the bound was not built");
    let st = runs[1];
    assert_eq!(
        st.shadow_rays,
        st.shadow_occluded_plane
            + st.shadow_occluded_interior
            + st.shadow_occluded_shell
            + st.shadow_lit_empty
            + st.shadow_exact_tests,
        "{label}: shadow-ray outcomes must partition the rays"
    );
    st
}

#[test]
fn fast_shadows_equal_naive_on_hydrogen_and_skip_most_exact_tests() {
    for method in [Method::Linear, Method::Exact] {
        let mut s = load_example("hydrogen_shadows.toml");
        s.width = 96;
        s.height = 96;
        s.settings.intersection = method;
        let st = assert_fast_equals_naive(s, "hydrogen");
        assert!(st.shadow_exact_tests * 4 < st.shadow_rays, "{st:?}");
    }
}

#[test]
fn fast_shadows_equal_naive_on_a_ct_head_and_a_noisy_volume() {
    let mut s = load_example("head_mirrors.toml");
    s.width = 80;
    s.height = 80;
    s.settings.max_depth = 2;
    assert_fast_equals_naive(s, "head");

    let mut rng = Rng(99);
    let noisy = dsr::Grid::from_fn([24, 20, 22], [1.0; 3], [0.0; 3], |_, _, _| rng.next() as f32).unwrap();
    let cam = perspective(DVec3::new(60.0, -30.0, 40.0), DVec3::new(11.5, 9.5, 10.5), 35.0);
    let lights = vec![
        Light::Point { position: DVec3::new(40.0, -40.0, 60.0), color: DVec3::splat(0.6) },
        Light::Directional { direction: DVec3::new(-1.0, 0.5, -0.7).normalize(), color: DVec3::splat(0.5) },
    ];
    for method in [Method::Linear, Method::Exact] {
        let mut s = one_surface_scene(noisy.clone(), Transform::default(), 0.7, cam, lights.clone(), 64, 64);
        s.settings.intersection = method;
        assert_fast_equals_naive(s, "noisy");
    }
}

#[test]
fn image_is_identical_for_any_thread_count() {
    let mut s = load_example("hydrogen_shadows.toml");
    s.width = 64;
    s.height = 48;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render_scene(&s, &Control::default()).unwrap())
    };
    let (a, b, c) = (run(1), run(2), run(3));
    assert_eq!(a.image, b.image);
    assert_eq!(a.image, c.image);
    assert_eq!(a.stats, c.stats);
}

#[test]
fn lit_convex_surface_has_no_self_shadowing_speckles() {
    let grid = sphere_field(33, DVec3::splat(16.0), 11.0);
    for method in [Method::Linear, Method::Exact] {
        let lights = vec![Light::Point { position: DVec3::new(60.0, -40.0, 50.0), color: DVec3::ONE }];
        let mut s = one_surface_scene(
            grid.clone(),
            Transform::default(),
            0.0,
            perspective(DVec3::new(70.0, -20.0, 30.0), DVec3::splat(16.0), 30.0),
            lights,
            64,
            64,
        );
        s.settings.intersection = method;
        s.settings.shadows = ShadowMode::Off;
        let off = render_scene(&s, &Control::default()).unwrap();
        s.settings.shadows = ShadowMode::Fast;
        let on = render_scene(&s, &Control::default()).unwrap();
        let speckles = off.image.pixels.iter().zip(&on.image.pixels).filter(|(a, b)| a != b).count();
        assert_eq!(speckles, 0, "{method:?}: {speckles} pixels self-shadowed on a convex sphere");
    }
}

#[test]
fn rays_spawned_from_a_closed_surface_do_not_rehit_it_at_their_origin() {
    let (c, r) = (DVec3::splat(16.0), 11.0);
    let grid = sphere_field(33, c, r);
    for method in [Method::Linear, Method::Exact] {
        let mut s = one_surface_scene(
            grid.clone(),
            Transform::default(),
            0.0,
            perspective(DVec3::new(70.0, 0.0, 0.0), c, 30.0),
            vec![],
            4,
            4,
        );
        s.settings.intersection = method;
        let prep = Prepared::new(&s).unwrap();
        let mut rng = Rng(5);
        let mut tested = 0;
        for _ in 0..2000 {
            let dir = rng.unit_vector();
            let ray = Ray::new(c - dir * 40.0 + (DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5) * 14.0, dir);
            let Some(h) = prep.intersect(&ray, 0.0, f64::INFINITY) else { continue };
            // mirror reflection and random outward directions: a sphere is convex
            let refl = ray.dir - 2.0 * ray.dir.dot(h.normal) * h.normal;
            let mut outward = rng.unit_vector();
            if outward.dot(h.normal) < 0.0 {
                outward = -outward;
            }
            for d in [refl, outward] {
                let spawned = Ray::new(prep.spawn_point(&ray, f64::INFINITY).unwrap(), d);
                if let Some(again) = prep.intersect(&spawned, 0.0, f64::INFINITY) {
                    panic!("{method:?}: spawned ray re-hit the sphere at t = {}", again.t);
                }
                tested += 1;
            }
        }
        assert!(tested > 500);
    }
}

#[test]
fn headlight_never_shadows_what_the_eye_sees_on_real_data() {
    // with the only light at the eye, every shadow ray retraces a view ray,
    // so shadows must change nothing: any difference is self-shadowing acne
    for method in [Method::Linear, Method::Exact] {
        let mut s = load_example("hydrogen.toml");
        s.width = 96;
        s.height = 96;
        // one ray per pixel: adaptive refinement would follow any speckle
        s.samples = 1;
        s.antialias = dsr::scene::Antialias::Grid;
        s.settings.intersection = method;
        s.lights = vec![Light::Point { position: s.camera.eye(), color: DVec3::ONE }];
        s.settings.shadows = ShadowMode::Off;
        let off = render_scene(&s, &Control::default()).unwrap();
        s.settings.shadows = ShadowMode::Fast;
        let on = render_scene(&s, &Control::default()).unwrap();
        let acne = off.image.pixels.iter().zip(&on.image.pixels).filter(|(a, b)| a != b).count();
        // the exact method has none; the paper's linear method can misplace a
        // hit in a grazing silhouette cell (a missed double crossing), which
        // leaves a rare speckle there: allow 0.1% of the image for it
        let allowed = if method == Method::Exact { 0 } else { off.image.pixels.len() / 1000 };
        assert!(acne <= allowed, "{method:?}: {acne} speckles (allowed {allowed})");
    }
}

#[test]
fn texture_colours_the_surface_through_the_colormap() {
    use dsr::colormap::Colormap;
    use dsr::scene::{Texture, Volume};
    let grid = sphere_field(17, DVec3::splat(8.0), 5.0);
    let cam = perspective(DVec3::new(40.0, -10.0, 20.0), DVec3::splat(8.0), 30.0);
    let lights = vec![Light::Point { position: DVec3::new(40.0, -30.0, 40.0), color: DVec3::ONE }];
    let mut textured = one_surface_scene(grid.clone(), Transform::default(), 0.0, cam, lights.clone(), 32, 32);
    // a second field on its own, coarser grid, constant at 3.0; range [1, 5] maps it to the middle
    let temp = dsr::Grid::new([5, 5, 5], vec![3.0; 125], [4.0; 3], [0.0; 3]).unwrap();
    textured.volumes.push(Volume::new("t", std::sync::Arc::new(temp), &Transform::default()).unwrap());
    let map = Colormap::from_name("magma").unwrap();
    textured.surfaces[0].texture = Some(Texture { volume: 1, colormap: map, range: (1.0, 5.0) });
    let mut plain = one_surface_scene(grid, Transform::default(), 0.0, cam, lights, 32, 32);
    plain.surfaces[0].material.color = map.lookup(0.5);
    let a = render_scene(&textured, &Control::default()).unwrap();
    let b = render_scene(&plain, &Control::default()).unwrap();
    assert_eq!(a.image, b.image);
    assert_ne!(a.image.get(16, 16), [0.1, 0.1, 0.14], "the sphere is in view");
}

#[test]
fn two_placed_volumes_shadow_each_other() {
    use dsr::scene::{Surface, Volume};
    let grid = std::sync::Arc::new(sphere_field(17, DVec3::splat(8.0), 6.0));
    // B sits below A; the light is straight above A, so A shadows the top of B
    let cam = perspective(DVec3::new(60.0, -50.0, 10.0), DVec3::new(8.0, 8.0, -10.0), 40.0);
    let light = vec![Light::Point { position: DVec3::new(8.0, 8.0, 60.0), color: DVec3::ONE }];
    let mut s = one_surface_scene((*grid).clone(), Transform::default(), 0.0, cam, light, 64, 64);
    let below = Transform { translate: DVec3::new(0.0, 0.0, -20.0), ..Transform::default() };
    s.volumes.push(Volume::new("b", grid, &below).unwrap());
    s.surfaces.push(Surface { volume: 1, ..s.surfaces[0].clone() });
    let st = assert_fast_equals_naive(s.clone(), "two volumes");
    assert!(st.shadow_occluded_interior > 0, "A's interior cells should shadow B: {st:?}");
    // the top of B (world point (8, 8, -6)) is in A's shadow: ambient only
    s.settings.shadows = ShadowMode::Fast;
    let prep = Prepared::new(&s).unwrap();
    let down = Ray::new(DVec3::new(8.3, 8.2, -5.0), -DVec3::Z);
    let h = prep.intersect(&down, 0.0, f64::INFINITY).unwrap();
    assert_eq!(h.surface, Some(1));
    assert!((h.point.z + 6.0).abs() < 0.2, "{:?}", h.point);
    assert!(prep.occluded(
        &Ray::new(prep.spawn_point(&down, f64::INFINITY).unwrap(), DVec3::new(8.0, 8.0, 60.0) - h.point),
        1.0,
        Some(1)
    ));
}

#[test]
fn empty_space_skipping_changes_no_pixel() {
    for (file, iso_shift) in [("hydrogen_shadows.toml", 0.0), ("head_mirrors.toml", 0.0), ("hydrogen.toml", 55.0)] {
        let mut s = load_example(file);
        s.width = 80;
        s.height = 80;
        s.settings.max_depth = 3;
        // without the camera bound, whose spans are short enough here to be
        // walked cell by cell: the blocks are what is tested
        s.settings.camera_bound = ShadowBound::Off;
        s.surfaces[0].iso += iso_shift;
        for method in [Method::Linear, Method::Exact] {
            s.settings.intersection = method;
            s.settings.skip_empty = true;
            let on = render_scene(&s, &Control::default()).unwrap();
            s.settings.skip_empty = false;
            let off = render_scene(&s, &Control::default()).unwrap();
            let differ = on
                .image
                .pixels
                .iter()
                .zip(&off.image.pixels)
                .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| (x - y).abs() > 1e-4))
                .count();
            assert_eq!(differ, 0, "{file} {method:?}: {differ} pixels differ");
            assert!(on.stats.cells_visited < off.stats.cells_visited, "{file}: skipping should visit fewer cells");
            assert!(on.stats.blocks_skipped > 0, "{file} {method:?}: no block skipped");
        }
    }
}
