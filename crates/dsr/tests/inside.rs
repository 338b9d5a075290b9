//! Seeing inside (issue 16): translucent surfaces composited front to back,
//! shadows through them, clip planes with caps, and slices, against closed
//! forms on analytic fields.

use crate::common::{field, one_surface_scene, sphere_field};
use dsr::colormap::Colormap;
use dsr::math::DVec3;
use dsr::render::{render_scene, Control, RenderOutput};
use dsr::scene::{Camera, Clip, HalfSpace, Light, Plane, Projection, Scene, ShadowMode, Slice, Surface, Transform};
use dsr::shade::Material;

/// An orthographic camera looking down -y at `c`, `h` world units high.
fn ortho_y(c: DVec3, h: f64) -> Camera {
    Camera::new(c - DVec3::Y * 100.0, c, DVec3::Z, Projection::Orthographic { ortho_height: h }).unwrap()
}

/// The world offset from the centre of pixel column or row `i` of 33 in a view 30 units high.
fn offset(i: u32) -> f64 {
    ((i as f64 + 0.5) / 33.0 - 0.5) * 30.0
}

/// A material lit by ambient light only: its colour is `color * 1.0`.
fn flat(color: DVec3) -> Material {
    Material { color, ambient: 1.0, diffuse: 0.0, specular: 0.0, ..Material::default() }
}

fn render(scene: &Scene) -> RenderOutput {
    render_scene(scene, &Control::default()).unwrap()
}

fn centre(out: &RenderOutput) -> DVec3 {
    let (w, h) = (out.image.width, out.image.height);
    DVec3::from(out.image.get(w / 2, h / 2).map(f64::from))
}

fn close(got: DVec3, want: DVec3, what: &str) {
    assert!((got - want).abs().max_element() <= 1.0 / 255.0, "{what}: got {got:?}, want {want:?}");
}

/// A sphere of radius 10 in a 33³ grid, seen orthographically from -y.
fn sphere_scene(alpha: f64, c1: DVec3) -> Scene {
    let c = DVec3::splat(16.0);
    let mut s =
        one_surface_scene(sphere_field(33, c, 10.0), Transform::default(), 0.0, ortho_y(c, 30.0), vec![], 33, 33);
    s.background = DVec3::new(0.1, 0.2, 0.3);
    s.surfaces[0].material = flat(c1);
    s.surfaces[0].opacity = alpha;
    s
}

#[test]
fn a_translucent_sphere_is_seen_twice_over_the_background() {
    let (alpha, c1) = (0.3, DVec3::new(0.9, 0.5, 0.2));
    let s = sphere_scene(alpha, c1);
    let out = render(&s);
    let want = alpha * c1 + (1.0 - alpha) * alpha * c1 + (1.0 - alpha) * (1.0 - alpha) * s.background;
    close(centre(&out), want, "entering and leaving crossings over the background");
    // the depth is the first layer's: the near side of the sphere
    let d = out.depth[(16 * 33 + 16) as usize] as f64;
    assert!((d - 90.0).abs() < 1e-3, "depth {d}");
    assert!(out.stats.primary_hits > 0);
}

#[test]
fn a_translucent_sphere_over_an_opaque_one_shows_both() {
    let (alpha, c1, c2) = (0.4, DVec3::new(0.9, 0.5, 0.2), DVec3::new(0.1, 0.6, 0.9));
    let mut s = sphere_scene(alpha, c1);
    // an inner sphere of radius 5: the same field at iso 5
    s.surfaces.push(Surface { volume: 0, iso: 5.0, material: flat(c2), texture: None, opacity: 1.0 });
    let out = render(&s);
    close(centre(&out), alpha * c1 + (1.0 - alpha) * c2, "translucent shell over an opaque core");
}

#[test]
fn opacity_zero_is_the_scene_without_the_surface_and_one_is_opaque() {
    let (c1, c2) = (DVec3::new(0.9, 0.5, 0.2), DVec3::new(0.1, 0.6, 0.9));
    let inner = |s: &mut Scene| {
        s.surfaces.push(Surface { volume: 0, iso: 5.0, material: Material::default(), texture: None, opacity: 1.0 });
        s.surfaces[1].material.color = c2;
        s.lights = vec![Light::point(DVec3::new(-40.0, -60.0, 50.0), DVec3::ONE, 1.0).unwrap()];
    };
    let mut zero = sphere_scene(0.0, c1);
    inner(&mut zero);
    let mut without = zero.clone();
    without.surfaces.remove(0);
    let (a, b) = (render(&zero), render(&without));
    assert_eq!(a.image.pixels, b.image.pixels);
    assert_eq!(a.depth, b.depth);
    assert_eq!(a.normals, b.normals);
    let mut one = sphere_scene(1.0, c1);
    inner(&mut one);
    let mut almost = one.clone();
    almost.surfaces[1].opacity = 1.0 - 1e-12;
    let (a, b) = (render(&one), render(&almost));
    for (p, q) in a.image.pixels.iter().zip(&b.image.pixels) {
        for c in 0..3 {
            assert!((p[c] - q[c]).abs() < 1e-5, "{p:?} {q:?}");
        }
    }
}

#[test]
fn a_clip_plane_through_a_sphere_caps_the_cut_or_opens_it() {
    // cut off the near half (y < 16, towards the camera): the normal points there
    let c = DVec3::splat(16.0);
    let mut s = sphere_scene(1.0, DVec3::new(0.9, 0.5, 0.2));
    s.clips.push(Clip {
        keep: vec![HalfSpace::new("clips[0]", c, -DVec3::Y).unwrap()],
        volumes: None,
        cap: true,
        cap_texture: None,
    });
    let capped = render(&s);
    // the camera is at y = -84: the cut plane is 100 away
    for (x, y) in [(16u32, 16u32), (10, 16), (16, 22), (20, 12)] {
        let d = capped.depth[(y * 33 + x) as usize] as f64;
        assert!((d - 100.0).abs() < 1e-4, "cap depth {d} at ({x}, {y})");
    }
    s.clips[0].cap = false;
    let open = render(&s);
    let far = |x: f64, z: f64| 100.0 + (100.0 - x * x - z * z).sqrt();
    for (x, y) in [(16u32, 16u32), (12, 16), (16, 21)] {
        let (dx, dz) = (offset(x), offset(y));
        let d = open.depth[(y * 33 + x) as usize] as f64;
        assert!((d - far(dx, dz)).abs() < 0.05, "open depth {d} at ({x}, {y}), want {}", far(dx, dz));
    }
}

#[test]
fn a_cap_is_coloured_by_its_texture_and_a_box_clip_keeps_its_inside() {
    let c = DVec3::splat(16.0);
    let mut s = sphere_scene(1.0, DVec3::new(0.9, 0.5, 0.2));
    // a second field: x itself, coloured gray over [0, 32]
    let ramp = field([33; 3], [1.0; 3], [0.0; 3], |p| p.x);
    s.volumes.push(dsr::scene::Volume::new("ramp", std::sync::Arc::new(ramp), &Transform::default()).unwrap());
    let gray = Colormap::from_name("gray").unwrap();
    s.clips.push(Clip {
        keep: vec![HalfSpace::new("clips[0]", c, -DVec3::Y).unwrap()],
        volumes: Some(vec![0]),
        cap: true,
        cap_texture: Some(dsr::scene::Texture { volume: 1, colormap: gray, range: (0.0, 32.0) }),
    });
    let out = render(&s);
    // ambient 1, no lights: the cap shows the colour map's colour of x
    for x in [10u32, 16, 22] {
        let got = DVec3::from(out.image.get(x, 16).map(f64::from));
        close(got, gray.lookup((16.0 + offset(x)) / 32.0), &format!("cap colour at x = {x}"));
    }
    // a box keeping x, z in [14, 18]: only that square of the sphere is left
    s.clips = vec![Clip {
        keep: Clip::box_keep(DVec3::new(14.0, -100.0, 14.0), DVec3::new(18.0, 100.0, 18.0)),
        volumes: None,
        cap: true,
        cap_texture: None,
    }];
    let out = render(&s);
    let hit = |x: u32, y: u32| out.depth[(y * 33 + x) as usize].is_finite();
    assert!(hit(16, 16) && hit(14, 14) && !hit(12, 16) && !hit(16, 20) && !hit(5, 5));
}

#[test]
fn a_shadow_through_a_translucent_sphere_keeps_one_minus_alpha_squared() {
    let alpha = 0.35;
    let c = DVec3::splat(16.0);
    let mut s = sphere_scene(alpha, DVec3::new(0.9, 0.5, 0.2));
    // a floor under the sphere, lit straight from above: the umbra is under the centre
    let floor = Material { color: DVec3::ONE, ambient: 0.0, diffuse: 1.0, specular: 0.0, ..Material::default() };
    s.planes.push(Plane::new(DVec3::new(0.0, 0.0, 2.0), DVec3::Z, None, floor, None).unwrap());
    s.lights = vec![Light::directional(-DVec3::Z, DVec3::ONE, 1.0).unwrap()];
    // look obliquely at the floor around the sphere
    s.camera = Camera::new(
        DVec3::new(16.0, -60.0, 40.0),
        DVec3::new(16.0, 16.0, 2.0),
        DVec3::Z,
        Projection::Perspective { fov_y_radians: 40f64.to_radians() },
    )
    .unwrap();
    s.width = 96;
    s.height = 96;
    let mut renders = Vec::new();
    for mode in [ShadowMode::Fast, ShadowMode::Naive] {
        s.settings.shadows = mode;
        renders.push(render(&s));
    }
    assert_eq!(renders[0].image.pixels, renders[1].image.pixels, "fast and naive differ");
    assert!(renders[0].stats.shadow_attenuated > 0);
    // find floor pixels (depth beyond the sphere) and the light they get
    let out = &renders[0];
    let cam = &s.camera;
    let (mut umbra, mut lit) = (Vec::new(), Vec::new());
    for y in 0..96 {
        for x in 0..96 {
            let r = cam.ray(x, y, 0.5, 0.5, 96, 96);
            let t = out.depth[(y * 96 + x) as usize] as f64;
            let p = r.origin + r.dir.normalize() * t;
            if !(t.is_finite() && (p.z - 2.0).abs() < 1e-6) {
                continue;
            }
            let v = out.image.get(x, y)[0] as f64;
            let d = ((p.x - c.x).powi(2) + (p.y - c.y).powi(2)).sqrt();
            if d < 8.0 {
                umbra.push(v);
            } else if d > 11.0 {
                lit.push(v);
            }
        }
    }
    assert!(umbra.len() > 20 && lit.len() > 20, "{} {}", umbra.len(), lit.len());
    let want = (1.0 - alpha) * (1.0 - alpha);
    for v in &lit {
        assert!((v - 1.0).abs() < 1e-6, "lit floor {v}");
    }
    for v in &umbra {
        assert!((v - want).abs() < 1e-6, "floor in the umbra {v}, want {want}");
    }
}

#[test]
fn a_thin_translucent_shell_never_shows_one_crossing_without_the_other() {
    // two spheres 0.05 voxel apart, both translucent, ambient only
    let (a, ca, cb) = (0.5, DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 1.0, 0.0));
    let mut s = sphere_scene(a, ca);
    s.surfaces.push(Surface { volume: 0, iso: 0.05, material: flat(cb), texture: None, opacity: a });
    s.width = 128;
    s.height = 128;
    let out = render(&s);
    let b = s.background;
    let over = |layers: &[DVec3]| {
        let (mut c, mut t) = (DVec3::ZERO, 1.0);
        for l in layers {
            c += t * a * *l;
            t *= 1.0 - a;
        }
        c + t * b
    };
    // the valid sequences: both shells in and out, or only the outer one (a graze)
    let valid = [over(&[ca, cb, cb, ca]), over(&[ca, ca]), b];
    let mut both = 0;
    for (i, p) in out.image.pixels.iter().enumerate() {
        let p = DVec3::from(p.map(f64::from));
        let k = valid.iter().position(|v| (p - *v).abs().max_element() <= 1e-4);
        assert!(k.is_some(), "pixel {i}: {p:?} is no valid sequence of crossings");
        both += (k == Some(0)) as usize;
    }
    assert!(both > 1000, "{both}");
}

#[test]
fn a_slice_shows_the_data_through_its_colour_map_inside_the_volume_only() {
    let mut s = sphere_scene(1.0, DVec3::ONE);
    s.surfaces.clear();
    let gray = Colormap::from_name("gray").unwrap();
    // the plane y = 16 of the sphere field (values 10 - r)
    let (point, normal) = Slice::axis_plane(&s.volumes[0], 1, 16.0);
    assert_eq!((point, normal), (DVec3::new(0.0, 16.0, 0.0), DVec3::Y));
    s.slices.push(Slice {
        volume: 0,
        point,
        normal,
        colormap: gray,
        range: (-20.0, 10.0),
        opacity: 1.0,
        lit: false,
        shadows: false,
    });
    let out = render(&s);
    // at the centre the field is 10: the top of the range
    let want = gray.lookup(1.0);
    close(centre(&out), want, "slice at the centre");
    let r = (offset(4).powi(2) + offset(16).powi(2)).sqrt();
    let got = DVec3::from(out.image.get(4, 16).map(f64::from));
    close(got, gray.lookup((10.0 - r + 20.0) / 30.0), "slice off the centre");
    // outside the grid (the camera sees 30 units, the grid spans 32): all hit
    assert!(out.depth.iter().all(|d| d.is_finite()));
    // a translucent slice over the background
    s.slices[0].opacity = 0.25;
    let out = render(&s);
    close(centre(&out), 0.25 * want + 0.75 * s.background, "translucent slice");
}

/// Surfaces, clips and slices in one scene (issue 16 item 4): a translucent
/// skin (radius 10) cut open in front by a capped clip that only it obeys,
/// an opaque brain inside (radius 4), and an opaque slice behind the brain
/// through the centre. Each pixel is one closed form over the layers it
/// crosses.
#[test]
fn a_clipped_translucent_skin_over_a_brain_with_a_slice_composes() {
    let c = DVec3::splat(16.0);
    let (alpha, skin, brain) = (0.5, DVec3::new(0.9, 0.1, 0.1), DVec3::new(0.1, 0.2, 0.9));
    let mut s = sphere_scene(alpha, skin);
    s.volumes.push(
        dsr::scene::Volume::new("brain", std::sync::Arc::new(sphere_field(33, c, 4.0)), &Transform::default()).unwrap(),
    );
    s.surfaces.push(Surface { volume: 1, iso: 0.0, material: flat(brain), texture: None, opacity: 1.0 });
    // removes y < 10 from the skin only
    s.clips.push(Clip {
        keep: vec![HalfSpace::new("clips[0]", DVec3::new(16.0, 10.0, 16.0), -DVec3::Y).unwrap()],
        volumes: Some(vec![0]),
        cap: true,
        cap_texture: None,
    });
    let gray = Colormap::from_name("gray").unwrap();
    let (point, normal) = Slice::axis_plane(&s.volumes[0], 1, 16.0);
    let slice = Slice {
        volume: 0,
        point,
        normal,
        colormap: gray,
        range: (-20.0, 10.0),
        opacity: 1.0,
        lit: false,
        shadows: false,
    };
    s.slices.push(slice.clone());
    let out = render(&s);
    // the slice alone, for its colour at each pixel
    let mut alone = sphere_scene(1.0, DVec3::ONE);
    alone.surfaces.clear();
    alone.slices.push(slice);
    let alone = render(&alone);
    let px = |o: &RenderOutput, x: u32, y: u32| DVec3::from(o.image.get(x, y).map(f64::from));
    // the centre: the cap at y = 10 (the skin's cut face), then the brain
    close(centre(&out), alpha * skin + (1.0 - alpha) * brain, "cap over the brain");
    let d = out.depth[(16 * 33 + 16) as usize] as f64;
    assert!((d - 94.0).abs() < 1e-4, "the first layer is the cap at y = 10: depth {d}");
    // 5 units off the centre (column 21 is 4.5 off, row 16 at 0): the cap
    // (the skin's section at y = 10 has radius 8), the brain missed, then
    // the slice hides the skin's far side
    let x = 22; // 5.45 off the centre
    assert!(offset(x) > 4.5 && offset(x) < 7.5);
    close(px(&out, x, 16), alpha * skin + (1.0 - alpha) * px(&alone, x, 16), "cap over the slice");
    // 9 units off: outside the cut face (radius 8), the skin's near side
    // is kept (y >= 10 there), then the slice
    let x = 26; // 9.09 off
    assert!(offset(x) > 8.2 && offset(x) < 9.9);
    close(px(&out, x, 16), alpha * skin + (1.0 - alpha) * px(&alone, x, 16), "skin over the slice");
}
