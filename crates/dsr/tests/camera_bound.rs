//! The camera bound (`render::camera_bound`): camera rays start and end
//! their surface searches at a per-pixel bound of the cells that are not
//! exterior, and the image (colour, depth, normals) is the same to the bit
//! as without it, for eyes outside and inside the volume, orthographic
//! cameras, clip planes, placed volumes, NaN, anti-aliasing and shadows.

use crate::common::*;
use dsr::colormap::Colormap;
use dsr::math::{DVec3, Ray};
use dsr::render::camera_bound::CameraBound;
use dsr::render::RenderOutput;
use dsr::scene::{Antialias, Camera, Clip, HalfSpace, Light, Projection, ShadowBound, ShadowMode, Slice, Transform};
use dsr::traverse::Dda;
use dsr::{render_scene, Control, Prepared};

/// [`noisy_balls`] seen by `camera`, placed by `transform`, with a point light.
fn noisy_scene(camera: Camera, transform: Transform, nan: bool) -> dsr::Scene {
    let grid = noisy_balls(nan);
    let light = Light::Point { position: DVec3::new(45.0, -35.0, 50.0), color: DVec3::ONE };
    one_surface_scene(grid, transform, 0.0, camera, vec![light], 40, 36)
}

/// Renders `s` with the camera bound on and off; asserts the images,
/// depths and normals are identical and the bound was built; returns the
/// two outputs (on, off).
fn same_with_and_without(label: &str, s: &mut dsr::Scene) -> (RenderOutput, RenderOutput) {
    s.settings.camera_bound = ShadowBound::On;
    let on = render_scene(s, &Control::default()).unwrap();
    s.settings.camera_bound = ShadowBound::Off;
    let off = render_scene(s, &Control::default()).unwrap();
    let differ = on.image.pixels.iter().zip(&off.image.pixels).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{label}: {differ} pixels differ");
    assert!(on.depth.iter().zip(&off.depth).all(|(a, b)| a.to_bits() == b.to_bits()), "{label}: depth differs");
    assert_eq!(on.normals, off.normals, "{label}: normals differ");
    assert!(on.stats.camera_bound_boxes > 0, "{label}: no bound built");
    assert_eq!(off.stats.camera_bound_boxes, 0);
    assert!(off.stats.primary_hits > 0, "{label}: nothing seen");
    (on, off)
}

fn cameras() -> Vec<(&'static str, Camera)> {
    let ortho = |eye: DVec3, look: DVec3, h: f64| {
        Camera::new(eye, look, DVec3::Z, Projection::Orthographic { ortho_height: h }).unwrap()
    };
    let centre = DVec3::new(10.0, 8.0, 9.0);
    vec![
        ("outside", perspective(DVec3::new(60.0, -30.0, 40.0), centre, 35.0)),
        ("outside, close", perspective(DVec3::new(25.0, -12.0, 20.0), centre, 70.0)),
        // between the balls, inside the grid's box
        ("eye inside the box", perspective(DVec3::new(12.0, 4.0, 4.0), DVec3::new(8.0, 14.0, 14.0), 80.0)),
        // inside the ball at (13, 11, 12): camera rays start in the solid
        ("eye inside a ball", perspective(DVec3::new(13.0, 11.0, 12.0), DVec3::new(3.0, 3.0, 3.0), 90.0)),
        ("orthographic outside", ortho(DVec3::new(60.0, -30.0, 40.0), centre, 30.0)),
        // the image plane cuts the grid
        ("orthographic plane inside", ortho(DVec3::new(11.0, 6.0, 9.0), DVec3::new(0.0, 20.0, 10.0), 24.0)),
    ]
}

#[test]
fn images_are_bit_identical_with_and_without_the_camera_bound() {
    for (name, cam) in cameras() {
        for method in [dsr::intersect::Method::Exact, dsr::intersect::Method::Linear] {
            let mut s = noisy_scene(cam, Transform::default(), false);
            s.settings.intersection = method;
            s.settings.shadows = ShadowMode::Off;
            let (on, off) = same_with_and_without(&format!("{name}, {method:?}"), &mut s);
            if name.starts_with("outside") {
                // the bound must save work where the eye is outside
                assert!(on.stats.cells_visited < off.stats.cells_visited, "{name}: {:?}", on.stats);
            }
        }
    }
}

#[test]
fn bit_identical_with_clips_placement_nan_shadows_and_antialiasing() {
    let centre = DVec3::new(10.0, 8.0, 9.0);
    let rotated =
        Transform { rotate_degrees: DVec3::new(20.0, -35.0, 50.0), scale: 1.3, translate: DVec3::new(2.0, -1.0, 0.5) };
    for (name, cam) in cameras() {
        // a clip plane through the balls, capped
        let mut s = noisy_scene(cam, Transform::default(), false);
        s.clips.push(Clip {
            keep: vec![HalfSpace::new("clips[0]", centre, DVec3::new(0.6, -0.7, 0.3)).unwrap()],
            volumes: None,
            cap: true,
            cap_texture: None,
        });
        same_with_and_without(&format!("{name}, clip"), &mut s);
        // a rotated, scaled volume
        let mut s = noisy_scene(cam, rotated, false);
        same_with_and_without(&format!("{name}, rotated"), &mut s);
        // no-data cells
        let mut s = noisy_scene(cam, Transform::default(), true);
        same_with_and_without(&format!("{name}, NaN"), &mut s);
        // fast shadows, a floor, 2x2 samples on the grid, then adaptive
        let mut s = noisy_scene(cam, Transform::default(), false);
        s.settings.shadows = ShadowMode::Fast;
        let floor = dsr::scene::Plane::new(DVec3::new(0.0, 0.0, 0.5), DVec3::Z, None, Default::default(), None);
        s.planes.push(floor.unwrap());
        s.samples = 2;
        same_with_and_without(&format!("{name}, shadows, floor, 2x2"), &mut s);
        s.samples = 3;
        s.antialias = Antialias::Adaptive;
        same_with_and_without(&format!("{name}, adaptive"), &mut s);
        // an opaque slice through the grid, where no surface is too
        // (adaptive anti-aliasing once drew background there: issue 20)
        for antialias in [Antialias::Grid, Antialias::Adaptive] {
            let mut s = noisy_scene(cam, Transform::default(), false);
            let (point, normal) = Slice::axis_plane(&s.volumes[0], 2, 9.5);
            let colormap = Colormap::from_name("magma").unwrap();
            let slice = Slice {
                volume: 0,
                point,
                normal,
                colormap,
                range: (-1.0, 1.0),
                opacity: 1.0,
                lit: true,
                shadows: false,
            };
            s.slices.push(slice);
            s.antialias = antialias;
            same_with_and_without(&format!("{name}, slice, {antialias:?}"), &mut s);
        }
    }
}

/// The bound's own promise, ray by ray: before `lo` and after `hi` a
/// camera ray through the pixel (anywhere in it) meets only exterior cells.
#[test]
fn before_and_after_the_bound_a_camera_ray_meets_only_exterior_cells() {
    for (name, cam) in cameras() {
        let mut s = noisy_scene(cam, Transform::default(), false);
        s.settings.camera_bound = ShadowBound::On;
        let (checked, empty) = only_exterior_outside_the_bound(name, &s);
        assert!(checked > 1000, "{name}: {checked} cells checked");
        if name.starts_with("outside") {
            assert!(empty > 100, "{name}: {empty} empty pixels");
        }
    }
}

/// Where a cell spans many pixels, single cells are rasterised instead of
/// groups of 2³: more boxes, the same image, the same promise ray by ray.
#[test]
fn large_cells_are_rasterised_one_by_one_with_the_same_image() {
    let centre = DVec3::new(10.0, 8.0, 9.0);
    let cam = perspective(DVec3::new(25.0, -12.0, 20.0), centre, 70.0);
    let mut small = noisy_scene(cam, Transform::default(), false);
    let (on_small, _) = same_with_and_without("40 x 36", &mut small);
    // eight times the pixels across: a cell at the grid's centre is some
    // eight pixels wide (at 40 x 36, one)
    let mut large = noisy_scene(cam, Transform::default(), false);
    (large.width, large.height) = (320, 288);
    let (on_large, _) = same_with_and_without("320 x 288", &mut large);
    // about four transverse cells to a group: well over twice the boxes
    let (b_small, b_large) = (on_small.stats.camera_bound_boxes, on_large.stats.camera_bound_boxes);
    assert!(b_large > 2 * b_small, "boxes: {b_small} at 40 x 36, {b_large} at 320 x 288");
    large.settings.camera_bound = ShadowBound::On;
    let (checked, _) = only_exterior_outside_the_bound("320 x 288", &large);
    assert!(checked > 10_000, "{checked} cells checked");
}

/// Walks three random camera rays per pixel of `s` before and after its
/// camera bound and asserts they meet only exterior cells; returns the
/// cells checked and the pixels the bound says are empty.
fn only_exterior_outside_the_bound(name: &str, s: &dsr::Scene) -> (usize, usize) {
    let prep = Prepared::new(s).unwrap();
    let bound = CameraBound::build(&prep).unwrap();
    let (classes, to_index) = (prep.classes(0), *s.volumes[0].index_from_world());
    let cd = classes.cell_dims();
    let mut rng = Rng(5);
    let (mut checked, mut empty) = (0, 0);
    for y in 0..s.height {
        for x in 0..s.width {
            let (lo, hi) = bound.span(x, y);
            empty += usize::from(bound.is_empty(x, y));
            for _ in 0..3 {
                let ray: Ray = s.camera.ray(x, y, rng.next(), rng.next(), s.width, s.height);
                let r = ray.transformed(&to_index);
                let parts = if lo > hi { vec![(0.0, f64::INFINITY)] } else { vec![(0.0, lo), (hi, f64::INFINITY)] };
                for (t0, t1) in parts.into_iter().filter(|(t0, t1)| t1 > t0) {
                    let Some(dda) = Dda::new(&r, cd, t0, t1) else { continue };
                    for span in dda {
                        let idx = classes.cell_index(span.cell);
                        assert!(
                            !classes.is_transverse_or_no_data(idx) && !classes.is_interior(idx),
                            "{name}: pixel ({x}, {y}) cell {:?} at t {} outside [{lo}, {hi}]",
                            span.cell,
                            span.t_enter
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    (checked, empty)
}
