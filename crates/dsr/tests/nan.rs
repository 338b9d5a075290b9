//! NaN means "no data" (issue 14): a sphere whose right half is NaN renders
//! as an open half sphere, with no surface on the cut, no NaN or infinite
//! pixel and no speckles, in every intersection method, with and without
//! empty-space skipping, and with fast shadows identical to naive ones; a
//! NaN texture value keeps the material colour; and an empty render says so.

use crate::common::*;
use dsr::colormap::Colormap;
use dsr::intersect::Method;
use dsr::math::DVec3;
use dsr::scene::{Light, ShadowBound, ShadowMode, Texture, Transform, Volume};
use dsr::shade::Material;
use dsr::{render_scene, Control, Prepared};
use std::sync::Arc;

const C: DVec3 = DVec3::new(16.0, 16.0, 16.0);
const R: f64 = 10.0;
/// Samples with x above this are NaN: the data ends at x = 16.
const CUT_X: f64 = 16.5;

/// The sphere `R - |p - C|` on a 33³ grid, NaN for x > `CUT_X`.
fn half_sphere() -> dsr::Grid {
    let g = field([33; 3], [1.0; 3], [0.0; 3], |p| if p.x > CUT_X { f64::NAN } else { R - (p - C).length() });
    assert_eq!(g.nan_count(), 16 * 33 * 33);
    g
}

/// The first `t` where `ray` meets the sphere at a point with data (x at
/// most 16), and whether the pixel is clear-cut: no crossing near the cut
/// and no grazing ray.
fn expected_hit(ray: &dsr::math::Ray) -> (Option<f64>, bool) {
    let oc = ray.origin - C;
    let b = oc.dot(ray.dir);
    let disc = b * b - (oc.length_squared() - R * R);
    if disc <= 0.0 {
        return (None, disc < -4.0);
    }
    let (t1, t2) = (-b - disc.sqrt(), -b + disc.sqrt());
    let near_cut = [t1, t2].iter().any(|&t| (15.0..=17.5).contains(&ray.at(t).x));
    let t = [t1, t2].into_iter().find(|&t| ray.at(t).x <= 16.0);
    (t, !near_cut && t2 - t1 > 1.5)
}

fn scene(method: Method, skip_empty: bool, shadows: ShadowMode) -> dsr::Scene {
    // looking into the open half from the NaN side, a little from above
    let cam = perspective(DVec3::new(62.0, 30.0, 34.0), C, 30.0);
    let lights = vec![Light::Point { position: DVec3::new(70.0, -10.0, 60.0), color: DVec3::ONE }];
    let mut s = one_surface_scene(half_sphere(), Transform::default(), 0.0, cam, lights, 64, 64);
    s.settings.intersection = method;
    s.settings.skip_empty = skip_empty;
    s.settings.shadows = shadows;
    s.settings.shadow_bound = ShadowBound::On;
    s
}

#[test]
fn a_nan_half_sphere_ends_cleanly_at_the_nan_boundary() {
    for method in [Method::Linear, Method::Exact] {
        for skip_empty in [true, false] {
            let s = scene(method, skip_empty, ShadowMode::Fast);
            let out = render_scene(&s, &Control::default()).unwrap();
            let at = format!("{method:?}, skip_empty {skip_empty}");
            assert!(out.warnings.is_empty(), "{at}: {:?}", out.warnings);
            assert!(out.image.pixels.iter().flatten().all(|c| c.is_finite()), "{at}: a non-finite pixel");
            let (mut clear, mut inner) = (0, 0);
            for py in 0..s.height {
                for px in 0..s.width {
                    let i = (py * s.width + px) as usize;
                    let (d, n) = (out.depth[i], DVec3::from(out.normals[i].map(f64::from)));
                    assert!(!d.is_nan() && n.is_finite(), "{at}: pixel {px},{py}");
                    let ray = s.camera.ray(px, py, 0.5, 0.5, s.width, s.height);
                    if d.is_finite() {
                        assert!((n.length() - 1.0).abs() < 1e-4, "{at}: pixel {px},{py} normal {n}");
                        // never on the cut: only cells with data hold the surface
                        let p = ray.at(d as f64);
                        assert!(p.x <= 16.0 + 1e-3, "{at}: pixel {px},{py} hit at {p}, past the data");
                    }
                    let (want, clear_cut) = expected_hit(&ray);
                    if !clear_cut {
                        continue;
                    }
                    clear += 1;
                    match want {
                        Some(t) => {
                            assert!((d as f64 - t).abs() < 0.5, "{at}: pixel {px},{py} depth {d}, sphere at {t}");
                            // beyond the centre: the far wall, seen from inside
                            inner += (t > (C - ray.origin).length()) as u32;
                        }
                        None => assert!(d.is_infinite(), "{at}: pixel {px},{py} depth {d}, the sphere is missed"),
                    }
                }
            }
            // most pixels are clear-cut, and many see the inside of the far wall through the cut
            assert!(clear > 2000 && inner > 300, "{at}: {clear} clear-cut pixels, {inner} on the inner wall");
        }
    }
}

#[test]
fn fast_shadows_equal_naive_shadows_next_to_nan() {
    for method in [Method::Linear, Method::Exact] {
        for skip_empty in [true, false] {
            let fast = render_scene(&scene(method, skip_empty, ShadowMode::Fast), &Control::default()).unwrap();
            let naive = render_scene(&scene(method, skip_empty, ShadowMode::Naive), &Control::default()).unwrap();
            let at = format!("{method:?}, skip_empty {skip_empty}");
            assert_eq!(fast.image.pixels, naive.image.pixels, "{at}");
            assert_eq!(fast.depth, naive.depth, "{at}");
            // the fast test decided most rays without the exact test
            let st = fast.stats;
            assert!(st.shadow_rays > 1000, "{at}: {st:?}");
            assert!(st.shadow_occluded_interior + st.shadow_lit_empty > 0, "{at}: {st:?}");
        }
    }
    // and without the light-space depth bound
    let mut s = scene(Method::Linear, true, ShadowMode::Fast);
    s.settings.shadow_bound = ShadowBound::Off;
    let fast = render_scene(&s, &Control::default()).unwrap();
    let naive = render_scene(&scene(Method::Linear, true, ShadowMode::Naive), &Control::default()).unwrap();
    assert_eq!(fast.image.pixels, naive.image.pixels);
}

/// A plane inside the solid, seen and lit through the cut: its shadow rays
/// reach the light through interior cells and then the NaN half, with no
/// transverse cell on the way (so the light-space depth bound must count
/// the no-data cells, or fast shadows would call them lit).
#[test]
fn fast_shadows_equal_naive_shadows_on_a_plane_inside_the_cut_solid() {
    for method in [Method::Linear, Method::Exact] {
        let with_plane = |shadows| {
            let mut s = scene(method, true, shadows);
            let plane = dsr::scene::Plane::new(
                DVec3::new(12.0, 16.0, 16.0),
                DVec3::X,
                Some((14.0, 14.0)),
                Material::default(),
                None,
            )
            .unwrap();
            s.planes.push(plane);
            render_scene(&s, &Control::default()).unwrap()
        };
        let (fast, naive) = (with_plane(ShadowMode::Fast), with_plane(ShadowMode::Naive));
        assert!(fast.stats.shadow_bound_boxes > 0);
        assert_eq!(fast.image.pixels, naive.image.pixels, "{method:?}");
    }
}

/// Random shadow rays through the half sphere: the fast test and the full
/// search agree on every one, from inside, outside and through the NaN half.
#[test]
fn occlusion_queries_agree_next_to_nan() {
    let fast = scene(Method::Exact, true, ShadowMode::Fast);
    let naive = scene(Method::Exact, true, ShadowMode::Naive);
    let (pf, pn) = (Prepared::new(&fast).unwrap(), Prepared::new(&naive).unwrap());
    let mut rng = Rng(5);
    let mut blocked = 0;
    for _ in 0..3000 {
        let o = DVec3::new(rng.next() * 40.0 - 4.0, rng.next() * 40.0 - 4.0, rng.next() * 40.0 - 4.0);
        let ray = dsr::math::Ray::new(o, rng.unit_vector());
        let t_max = rng.next() * 50.0;
        let (a, b) = (pf.occluded(&ray, t_max, None), pn.occluded(&ray, t_max, None));
        assert_eq!(a, b, "ray from {o} along {} to {t_max}", ray.dir);
        blocked += a as u32;
    }
    assert!(blocked > 150 && blocked < 2850, "{blocked}");
}

#[test]
fn a_nan_texture_value_keeps_the_material_colour() {
    let sphere = field([33; 3], [1.0; 3], [0.0; 3], |p| R - (p - C).length());
    let tex = field([33; 3], [1.0; 3], [0.0; 3], |p| if p.x > CUT_X { f64::NAN } else { 0.5 });
    let cam = perspective(DVec3::new(16.0, -40.0, 16.0), C, 30.0);
    // no lights: each pixel is the ambient term of the base colour
    let mut s = one_surface_scene(sphere, Transform::default(), 0.0, cam, vec![], 48, 48);
    s.volumes.push(Volume::new("tex", Arc::new(tex), &Transform::default()).unwrap());
    let material = Material { color: DVec3::new(0.0, 1.0, 0.0), ..Material::default() };
    let texture = Texture { volume: 1, colormap: Colormap::from_name("gray").unwrap(), range: (0.0, 1.0) };
    s.surfaces[0] = dsr::scene::Surface { volume: 0, iso: 0.0, material, texture: Some(texture), opacity: 1.0 };
    let out = render_scene(&s, &Control::default()).unwrap();
    let (mut green, mut grey) = (0, 0);
    for py in 0..s.height {
        for px in 0..s.width {
            let i = (py * s.width + px) as usize;
            if !out.depth[i].is_finite() {
                continue;
            }
            let p = s.camera.ray(px, py, 0.5, 0.5, s.width, s.height).at(out.depth[i] as f64);
            let [r, g, b] = out.image.pixels[i];
            if p.x > CUT_X + 1.0 {
                assert!(r == 0.0 && b == 0.0 && g > 0.0, "pixel {px},{py} at {p}: {r} {g} {b}");
                green += 1;
            } else if p.x < 15.5 {
                assert!(r > 0.0 && r == g && g == b, "pixel {px},{py} at {p}: {r} {g} {b}");
                grey += 1;
            }
        }
    }
    assert!(green > 100 && grey > 100, "{green} {grey}");
}

#[test]
fn an_isovalue_outside_the_finite_range_and_a_render_that_sees_nothing_are_reported() {
    let cam = perspective(DVec3::new(62.0, 30.0, 34.0), C, 30.0);
    for (iso, want) in [(11.0, "at or above the largest finite sample"), (-40.0, "below the smallest finite sample")] {
        let s = one_surface_scene(half_sphere(), Transform::default(), iso, cam, vec![], 16, 16);
        let prep = Prepared::new(&s).unwrap();
        let w = prep.warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("surfaces[0]: isovalue") && w[0].contains(want) && w[0].contains("\"v\""), "{w:?}");
        let out = dsr::render(&prep, &Control::default()).unwrap();
        assert_eq!(out.warnings, vec![w[0].clone(), dsr::render::NO_HITS_WARNING.to_string()]);
    }
    // every sample NaN
    let none = dsr::Grid::new([4, 4, 4], vec![f32::NAN; 64], [1.0; 3], [0.0; 3]).unwrap();
    let s = one_surface_scene(none, Transform::default(), 0.0, cam, vec![], 8, 8);
    let w = Prepared::new(&s).unwrap().warnings();
    assert!(w.len() == 1 && w[0].contains("no finite sample"), "{w:?}");
    // a good surface the camera looks away from
    let away = perspective(DVec3::new(62.0, 30.0, 34.0), DVec3::new(100.0, 30.0, 34.0), 30.0);
    let s = one_surface_scene(half_sphere(), Transform::default(), 0.0, away, vec![], 16, 16);
    let out = render_scene(&s, &Control::default()).unwrap();
    assert_eq!(out.warnings, vec![dsr::render::NO_HITS_WARNING.to_string()]);
    assert_eq!(out.stats.primary_hits, 0);
}
