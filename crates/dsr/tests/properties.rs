//! Property tests (proptest): DDA tiling, and finite pixels for random
//! cameras and volumes.

use crate::common::*;
use dsr::math::{DVec3, Ray};
use dsr::scene::{Light, Transform};
use dsr::traverse::Dda;
use proptest::prelude::*;

fn vec3(r: std::ops::Range<f64>) -> impl Strategy<Value = DVec3> {
    (r.clone(), r.clone(), r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn dda_cells_are_face_adjacent_and_tile_the_interval(o in vec3(-4.0..12.0), d in vec3(-1.0..1.0), dims in (1usize..9, 1usize..9, 1usize..9)) {
        prop_assume!(d.length() > 1e-6);
        let dims = [dims.0, dims.1, dims.2];
        let ray = Ray::new(o, d);
        if let Some(dda) = Dda::new(&ray, dims, 0.0, f64::INFINITY) {
            let spans: Vec<_> = dda.collect();
            prop_assert!(!spans.is_empty());
            for w in spans.windows(2) {
                prop_assert_eq!(w[0].t_exit, w[1].t_enter);
                let step: usize = (0..3).map(|a| w[0].cell[a].abs_diff(w[1].cell[a])).sum();
                prop_assert_eq!(step, 1);
            }
            for s in &spans {
                prop_assert!(s.t_exit >= s.t_enter);
                prop_assert!((0..3).all(|a| s.cell[a] < dims[a]));
            }
        }
    }

    #[test]
    fn no_nan_or_inf_pixel_for_random_cameras_and_volumes(
        eye in vec3(-20.0..30.0),
        seed in any::<u64>(),
        dims in (2usize..7, 2usize..7, 2usize..7),
        iso in 0.0f64..1.0,
        exact in any::<bool>(),
    ) {
        let mut rng = Rng(seed);
        let dims = [dims.0, dims.1, dims.2];
        // quantised values so the iso often equals sample values
        let grid = dsr::Grid::from_fn(dims, [1.0; 3], [0.0; 3], |_, _, _| ((rng.next() * 4.0).floor() / 4.0) as f32).unwrap();
        let look = DVec3::new(1.0, 1.0, 1.0);
        prop_assume!((eye - look).length() > 1e-3 && (eye - look).normalize().cross(DVec3::Z).length() > 1e-3);
        let cam = perspective(eye, look, 50.0);
        let lights = vec![Light::Point { position: DVec3::new(3.0, -8.0, 9.0), color: DVec3::ONE }];
        let mut s = one_surface_scene(grid, Transform::default(), (iso * 4.0).round() / 4.0, cam, lights, 12, 10);
        s.surfaces[0].material.reflectivity = 0.5;
        if exact { s.settings.intersection = dsr::intersect::Method::Exact; }
        let out = dsr::render_scene(&s, &dsr::Control::default()).unwrap();
        prop_assert!(out.image.pixels.iter().flatten().all(|c| c.is_finite()));
        prop_assert!(out.depth.iter().all(|d| !d.is_nan()));
        prop_assert!(out.normals.iter().flatten().all(|c| c.is_finite()));
    }
}
