//! The light-space depth bound that shortens fast shadow rays: past its
//! walk limit a shadow ray meets only exterior cells, and shadows with it
//! are pixel-identical to the naive search.

use crate::common::*;
use dsr::math::{DVec3, Ray};
use dsr::render::light_depth::LightDepth;
use dsr::scene::{Light, ShadowBound, ShadowMode, Transform};
use dsr::traverse::Dda;
use dsr::{render_scene, Control, Prepared};

/// [`noisy_balls`] (no NaN) lit by `lights`, 48² pixels.
fn noisy_scene(lights: Vec<Light>) -> dsr::Scene {
    noisy_scene_of(lights, 48)
}

/// [`noisy_scene`] at `n`² pixels: from 320² on, a cell is more than 8
/// camera rays across, and the bounds rasterise single cells, not groups.
fn noisy_scene_of(lights: Vec<Light>, n: u32) -> dsr::Scene {
    let grid = noisy_balls(false);
    let cam = perspective(DVec3::new(60.0, -30.0, 40.0), DVec3::new(10.0, 8.0, 9.0), 35.0);
    one_surface_scene(grid, Transform::default(), 0.0, cam, lights, n, n)
}

#[test]
fn past_the_walk_limit_a_shadow_ray_meets_only_exterior_cells() {
    let lights = [
        Light::Point { position: DVec3::new(45.0, -35.0, 50.0), color: DVec3::ONE },
        Light::Point { position: DVec3::new(10.0, 8.0, -30.0), color: DVec3::ONE },
        // beyond the face that cuts a ball
        Light::Point { position: DVec3::new(-40.0, 9.0, 5.0), color: DVec3::ONE },
        Light::Directional { direction: DVec3::new(-1.0, 0.5, -0.7).normalize(), color: DVec3::ONE },
    ];
    // groups of cells at 48², single cells at 320² (more than twice the boxes)
    let mut boxes = Vec::new();
    for n in [48, 320] {
        let s = noisy_scene_of(lights.to_vec(), n);
        boxes.push(walk_limits_leave_only_exterior_cells(&s, &lights));
    }
    assert!(boxes[1] > 2 * boxes[0], "boxes: {boxes:?}");
}

/// Checks 4000 random shadow rays per light of `s` past their walk limits;
/// returns the boxes the bounds rasterised.
fn walk_limits_leave_only_exterior_cells(s: &dsr::Scene, lights: &[Light]) -> u64 {
    let prep = Prepared::new(s).unwrap();
    let (classes, to_index) = (prep.classes(0), *s.volumes[0].index_from_world());
    let cd = classes.cell_dims();
    let mut rng = Rng(3);
    let mut boxes = 0;
    for light in lights {
        let bound = LightDepth::build(&prep, light).expect("every light here lies outside the volume");
        boxes += bound.boxes;
        let (mut cut, mut checked) = (0, 0);
        for _ in 0..4000 {
            // origins in and around the grid's world box [3, 17.7] x [-2, 16.7] x [1, 18.1]
            let p = DVec3::new(rng.next() * 20.0 + 0.5, rng.next() * 24.0 - 5.0, rng.next() * 22.0 - 1.0);
            let sample = light.sample(p);
            let (ray, t_max) = (Ray::new(p, sample.to_light), sample.t_max);
            let t_walk = bound.walk_limit(&ray, t_max);
            assert!((0.0..=t_max).contains(&t_walk), "{t_walk}");
            if t_walk < t_max {
                cut += 1;
            }
            let Some(dda) = Dda::new(&ray.transformed(&to_index), cd, t_walk, t_max) else { continue };
            for span in dda.filter(|s| s.t_exit > s.t_enter) {
                let idx = classes.cell_index(span.cell);
                assert!(
                    !classes.is_transverse(idx) && !classes.is_interior(idx),
                    "{light:?} from {p}: cell {:?} at t {} past the limit {t_walk}",
                    span.cell,
                    span.t_enter
                );
                checked += 1;
            }
        }
        // the bound must actually shorten rays, and leave cells to check
        assert!(cut > 2000 && checked > 1000, "{light:?}: {cut} rays cut, {checked} cells checked");
    }
    boxes
}

#[test]
fn no_bound_for_a_point_light_among_the_surfaces() {
    let s = noisy_scene(vec![]);
    let prep = Prepared::new(&s).unwrap();
    let inside = Light::Point { position: DVec3::new(10.0, 8.0, 9.0), color: DVec3::ONE };
    assert!(LightDepth::build(&prep, &inside).is_none());
}

#[test]
fn shadows_with_the_bound_equal_the_naive_search() {
    let lights = vec![
        Light::Point { position: DVec3::new(40.0, -40.0, 60.0), color: DVec3::splat(0.5) },
        // among the surfaces: no bound for this one, the others keep theirs
        Light::Point { position: DVec3::new(10.0, 8.0, 9.0), color: DVec3::splat(0.3) },
        Light::Directional { direction: DVec3::new(-1.0, 0.5, -0.7).normalize(), color: DVec3::splat(0.5) },
    ];
    for (method, n) in [
        (dsr::intersect::Method::Linear, 48),
        (dsr::intersect::Method::Exact, 48),
        // single cells in the bound
        (dsr::intersect::Method::Exact, 320),
    ] {
        let mut s = noisy_scene_of(lights.clone(), n);
        s.settings.intersection = method;
        s.settings.shadows = ShadowMode::Naive;
        let naive = render_scene(&s, &Control::default()).unwrap();
        s.settings.shadows = ShadowMode::Fast;
        for mode in [ShadowBound::On, ShadowBound::Off] {
            s.settings.shadow_bound = mode;
            let fast = render_scene(&s, &Control::default()).unwrap();
            let differ = fast.image.pixels.iter().zip(&naive.image.pixels).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "{method:?} {mode:?} {n}²: {differ} pixels differ from naive shadows");
            assert_eq!(fast.stats.shadow_bound_boxes > 0, mode == ShadowBound::On, "{:?}", fast.stats);
        }
    }
}

#[test]
fn auto_builds_the_bound_for_large_images_only() {
    let mut s = dsr::scene::desc::load_scene(&repo_root().join("examples/hydrogen_shadows.toml")).unwrap();
    assert_eq!(s.settings.shadow_bound, ShadowBound::Auto);
    let mut built = |n: u32| {
        (s.width, s.height) = (n, n);
        render_scene(&s, &Control::default()).unwrap().stats.shadow_bound_boxes > 0
    };
    // hydrogen has some 22,500 transverse cells: too many to pay at 64²
    // (about 1,500 shadow rays), few enough at 512²
    assert!(!built(64));
    assert!(built(512));
}
