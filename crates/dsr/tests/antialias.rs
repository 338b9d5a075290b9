//! Adaptive anti-aliasing (`antialias = "adaptive"`): the same image for any
//! thread count, the full grid's colour where it refines, close to the full
//! grid overall for far fewer rays, and checker floors filtered.

use crate::common::{perspective, sphere_field};
use dsr::math::DVec3;
use dsr::render::{render_scene, Control, RenderOutput};
use dsr::scene::{Antialias, Checker, Light, Plane, Scene, Transform};
use dsr::shade::Material;

/// A ball over a checker floor that reaches the horizon.
fn ball_over_checker(samples: u32, antialias: Antialias, size: u32) -> Scene {
    let grid = sphere_field(24, DVec3::splat(11.5), 8.0);
    let camera = perspective(DVec3::new(60.0, -40.0, 25.0), DVec3::new(11.5, 11.5, 8.0), 40.0);
    let lights = vec![Light::Point { position: DVec3::new(80.0, -60.0, 90.0), color: DVec3::ONE }];
    let mut s = crate::common::one_surface_scene(grid, Transform::default(), 0.0, camera, lights, size, size);
    let floor = Material { color: DVec3::splat(0.8), ..Material::default() };
    let checker = Checker { color: DVec3::new(0.2, 0.2, 0.25), tile: 3.0 };
    s.planes.push(Plane::new(DVec3::new(0.0, 0.0, 2.0), DVec3::Z, None, floor, Some(checker)).unwrap());
    s.samples = samples;
    s.antialias = antialias;
    s
}

fn render_on(threads: usize, s: &Scene) -> RenderOutput {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| render_scene(s, &Control::default()).unwrap())
}

/// Mean absolute difference of two images' 8-bit sRGB codes, in levels.
fn mad(a: &RenderOutput, b: &RenderOutput) -> f64 {
    let (a, b) = (a.image.to_srgb8(), b.image.to_srgb8());
    a.iter().zip(&b).map(|(x, y)| x.abs_diff(*y) as f64).sum::<f64>() / a.len() as f64
}

#[test]
fn adaptive_images_and_counters_are_the_same_for_any_thread_count() {
    let s = ball_over_checker(3, Antialias::Adaptive, 70);
    let one = render_on(1, &s);
    for threads in [2, 3] {
        let many = render_on(threads, &s);
        assert_eq!(one.image.pixels, many.image.pixels, "{threads} threads");
        assert_eq!(one.depth, many.depth);
        assert_eq!(one.stats, many.stats);
    }
    assert!(one.stats.refined_pixels > 0);
}

#[test]
fn adaptive_is_close_to_the_full_grid_for_fewer_rays() {
    let grid1 = render_scene(&ball_over_checker(1, Antialias::Grid, 96), &Control::default()).unwrap();
    let grid3 = render_scene(&ball_over_checker(3, Antialias::Grid, 96), &Control::default()).unwrap();
    let adaptive = render_scene(&ball_over_checker(3, Antialias::Adaptive, 96), &Control::default()).unwrap();
    // this floor's tiles shrink below a pixel, where the 3×3 grid itself
    // still aliases (the filtered floor is smoother than it), so the bar is
    // relative here; docs/benchmarks.md has the README scenes' numbers
    let (m1, ma) = (mad(&grid1, &grid3), mad(&adaptive, &grid3));
    assert!(ma < 0.5 * m1, "adaptive {ma:.3} levels from the 3×3 grid, one ray {m1:.3}");
    let pixels = 96 * 96;
    assert!(adaptive.stats.refined_pixels > 0 && adaptive.stats.refined_pixels < pixels / 2);
    // the centre ray is reused: 4 more rays (the corners) per refined
    // pixel, and 4 more (the edges' middles) where the corners disagree
    let st = adaptive.stats;
    assert!(st.fully_refined_pixels > 0 && st.fully_refined_pixels < st.refined_pixels, "{st:?}");
    assert_eq!(st.primary_rays, pixels + 4 * st.refined_pixels + 4 * st.fully_refined_pixels);
    assert!(adaptive.stats.primary_rays < grid3.stats.primary_rays / 2);
    // depth and normals are the centre ray's, as in grid mode
    assert_eq!(adaptive.depth, grid3.depth);
    assert_eq!(adaptive.normals, grid3.normals);
    assert_eq!(grid3.stats.refined_pixels, 0);
}

/// Without planes nothing is filtered, so a fully refined pixel is the
/// grid's pixel, one refined at its corners only the mean of those four
/// rays and the centre ray, and an unrefined one the one-ray pixel.
#[test]
fn without_planes_each_pixel_is_the_grid_pixel_or_the_one_ray_pixel() {
    let mut scenes = [(1, Antialias::Grid), (3, Antialias::Grid), (3, Antialias::Adaptive)]
        .map(|(s, a)| ball_over_checker(s, a, 48));
    for s in &mut scenes {
        s.planes.clear();
    }
    let [g1, g3, ad] = scenes.map(|s| render_scene(&s, &Control::default()).unwrap());
    let (mut full, mut corners, mut kept) = (0, 0, 0);
    for i in 0..g1.image.pixels.len() {
        let a = ad.image.pixels[i];
        let close = |b: [f32; 3]| (0..3).all(|c| (a[c] - b[c]).abs() <= 1e-6);
        if a == g1.image.pixels[i] {
            kept += 1;
        } else if close(g3.image.pixels[i]) {
            full += 1;
        } else {
            // within the corners' agreement (12 levels) of the centre ray, and rounding
            let (x, y) = (ad.image.to_srgb8(), g1.image.to_srgb8());
            assert!((0..3).all(|c| x[3 * i + c].abs_diff(y[3 * i + c]) <= 13), "pixel {i}: {a:?}");
            corners += 1;
        }
    }
    // (a pixel refined at its corners that all saw the background keeps its value)
    assert_eq!(full, ad.stats.fully_refined_pixels);
    assert!(corners <= ad.stats.refined_pixels - full, "{corners} {:?}", ad.stats);
    assert!(full > 0 && corners > 0 && kept > full + corners, "{full} full, {corners} at the corners, {kept} kept");
    // with one sample per pixel there is nothing to refine or filter
    let mut one = ball_over_checker(1, Antialias::Adaptive, 48);
    one.planes.clear();
    assert_eq!(render_scene(&one, &Control::default()).unwrap().image.pixels, g1.image.pixels);
}

/// The far floor: one ray per pixel point-samples tiles smaller than a
/// pixel (moiré); the filtered floor is close to the 3×3 grid's average.
#[test]
fn the_filtered_checker_floor_does_not_alias_near_the_horizon() {
    let scenes = [(1, Antialias::Grid), (3, Antialias::Grid), (1, Antialias::Adaptive)]
        .map(|(s, a)| ball_over_checker(s, a, 96));
    let [g1, g3, f1] = scenes.map(|s| render_scene(&s, &Control::default()).unwrap());
    // rows just below the horizon (depth finite, far)
    let (w, mut rows) = (96usize, Vec::new());
    for y in 0..96 {
        let far = (0..w).filter(|&x| g1.depth[y * w + x] > 150.0 && g1.depth[y * w + x].is_finite()).count();
        if far == w {
            rows.push(y);
        }
    }
    assert!(rows.len() >= 3, "rows of far floor: {rows:?}");
    let err = |img: &RenderOutput| {
        let (a, b) = (img.image.to_srgb8(), g3.image.to_srgb8());
        rows.iter()
            .flat_map(|&y| (0..3 * w).map(move |c| 3 * w * y + c))
            .map(|i| a[i].abs_diff(b[i]) as f64)
            .sum::<f64>()
            / (rows.len() * 3 * w) as f64
    };
    let (point, filtered) = (err(&g1), err(&f1));
    assert!(
        filtered < 0.5 * point,
        "far floor: filtered {filtered:.2} levels from the 3×3 grid, point-sampled {point:.2}"
    );
}

/// A slice where no surface is: adaptive anti-aliasing draws it wherever
/// the grid loop does (it once drew the background outside the surfaces'
/// footprints and the camera bound's cells).
#[test]
fn adaptive_draws_a_slice_beside_the_surfaces() {
    use dsr::colormap::Colormap;
    use dsr::scene::{Slice, Volume};
    let mut s = ball_over_checker(1, Antialias::Grid, 60);
    s.planes.clear();
    // a second volume beside the ball's, with a slice through it and no surface
    let beside = Transform { translate: DVec3::new(0.0, 30.0, 0.0), ..Transform::default() };
    let grid = sphere_field(24, DVec3::splat(11.5), 8.0);
    s.volumes.push(Volume::new("beside", std::sync::Arc::new(grid), &beside).unwrap());
    let (point, normal) = Slice::axis_plane(&s.volumes[1], 2, 11.5);
    let colormap = Colormap::from_name("gray").unwrap();
    s.slices.push(Slice {
        volume: 1,
        point,
        normal,
        colormap,
        range: (-10.0, 10.0),
        opacity: 1.0,
        lit: false,
        shadows: false,
    });
    s.camera = perspective(DVec3::new(40.0, 0.0, 60.0), DVec3::new(11.5, 28.0, 11.5), 45.0);
    let seen = |o: &RenderOutput| o.depth.iter().filter(|d| d.is_finite()).count();
    let mut ball_only = s.clone();
    ball_only.slices.clear();
    let ball = seen(&render_scene(&ball_only, &Control::default()).unwrap());
    let grid_out = render_scene(&s, &Control::default()).unwrap();
    assert!(seen(&grid_out) > ball + 300, "the slice is in view: {} pixels hit, {ball} without it", seen(&grid_out));
    s.antialias = Antialias::Adaptive;
    let adaptive = render_scene(&s, &Control::default()).unwrap();
    // one ray per pixel either way: the same pixels hit, at the same depths
    assert_eq!(seen(&adaptive), seen(&grid_out));
    assert!(adaptive.depth.iter().zip(&grid_out.depth).all(|(a, b)| a.to_bits() == b.to_bits()));
}
