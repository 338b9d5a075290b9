//! The cheap reject before the exact test's root search
//! (`intersect::cell`, the cubic's Bernstein bound over the span): images (colour, depth,
//! normals) are the same to the bit with it and without it, on noisy
//! volumes, grazing views, no-data cells, fast shadows and a translucent
//! surface.

use crate::common::*;
use dsr::intersect::Method;
use dsr::math::DVec3;
use dsr::scene::{Camera, Light, Projection, ShadowMode, Transform};
use dsr::{render_scene, Control};

/// [`noisy_balls`] seen by `camera`, exact intersection, shadows `shadows`.
fn noisy_scene(camera: Camera, nan: bool, shadows: ShadowMode) -> dsr::Scene {
    let light = Light::Point { position: DVec3::new(45.0, -35.0, 50.0), color: DVec3::ONE };
    let mut s = one_surface_scene(noisy_balls(nan), Transform::default(), 0.0, camera, vec![light], 48, 40);
    s.settings.intersection = Method::Exact;
    s.settings.shadows = shadows;
    s
}

/// Renders `s` with the reject on and off; asserts colour, depth and
/// normals are identical and something was hit.
fn same_with_and_without(label: &str, s: &dsr::Scene) {
    assert_eq!(s.settings.intersection, Method::Exact, "{label}: the reject is part of the exact test");
    let mut without = s.clone();
    without.settings.intersection = Method::ExactWithoutReject;
    let off = render_scene(&without, &Control::default()).unwrap();
    let on = render_scene(s, &Control::default()).unwrap();
    let differ = on.image.pixels.iter().zip(&off.image.pixels).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{label}: {differ} pixels differ");
    assert!(on.depth.iter().zip(&off.depth).all(|(a, b)| a.to_bits() == b.to_bits()), "{label}: depth differs");
    assert_eq!(on.normals, off.normals, "{label}: normals differ");
    assert_eq!(on.stats.cell_tests, off.stats.cell_tests, "{label}: other cells tested");
    assert!(off.stats.primary_hits > 0, "{label}: nothing seen");
}

#[test]
fn images_are_bit_identical_with_and_without_the_cheap_reject() {
    let centre = DVec3::new(10.0, 8.0, 9.0);
    let ortho = |eye: DVec3, look: DVec3, h: f64| {
        Camera::new(eye, look, DVec3::Z, Projection::Orthographic { ortho_height: h }).unwrap()
    };
    let cameras = [
        ("outside", perspective(DVec3::new(60.0, -30.0, 40.0), centre, 35.0)),
        ("close", perspective(DVec3::new(25.0, -12.0, 20.0), centre, 70.0)),
        ("eye inside a ball", perspective(DVec3::new(13.0, 11.0, 12.0), DVec3::new(3.0, 3.0, 3.0), 90.0)),
        // grazing: rays nearly parallel to a grid plane and to an axis
        ("grazing a plane", perspective(DVec3::new(10.0, -60.0, 9.02), DVec3::new(10.0, 8.0, 9.0), 30.0)),
        ("along an axis", ortho(DVec3::new(10.0, 8.0, 80.0), DVec3::new(10.0001, 8.0002, 0.0), 24.0)),
    ];
    for (name, cam) in cameras {
        for shadows in [ShadowMode::Off, ShadowMode::Fast] {
            same_with_and_without(&format!("{name}, {shadows:?}"), &noisy_scene(cam, false, shadows));
        }
        same_with_and_without(&format!("{name}, NaN"), &noisy_scene(cam, true, ShadowMode::Fast));
        // translucent: every crossing along the ray (`cell_crossings`)
        let mut s = noisy_scene(cam, false, ShadowMode::Fast);
        s.surfaces[0].opacity = 0.5;
        same_with_and_without(&format!("{name}, translucent"), &s);
    }
}
