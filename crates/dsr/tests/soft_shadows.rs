//! Soft shadows (sphere lights, suns) and ambient occlusion against their
//! closed forms, and the properties the hard shadows have: fast = naive,
//! the same image for any thread count, today's image at radius 0.

use crate::common::{field, one_surface_scene, perspective, repo_root};
use dsr::math::DVec3;
use dsr::render::{render_scene, Control, RenderOutput};
use dsr::scene::{AmbientOcclusion, Camera, Light, Plane, Projection, RenderSettings, Scene, ShadowMode, Transform};
use dsr::shade::Material;

fn render(s: &Scene) -> RenderOutput {
    render_scene(s, &Control::default()).unwrap()
}

/// White, diffuse only: a pixel is `cos θ × transmittance` (no ambient).
fn diffuse_white() -> Material {
    Material { color: DVec3::ONE, ambient: 0.0, diffuse: 1.0, specular: 0.0, shininess: 1.0, reflectivity: 0.0 }
}

/// Ambient only: a pixel is the ambient visibility.
fn ambient_white() -> Material {
    Material { color: DVec3::ONE, ambient: 1.0, diffuse: 0.0, specular: 0.0, shininess: 1.0, reflectivity: 0.0 }
}

fn scene_of(camera: Camera, lights: Vec<Light>, planes: Vec<Plane>, w: u32, h: u32) -> Scene {
    Scene {
        width: w,
        height: h,
        samples: 1,
        antialias: dsr::scene::Antialias::Grid,
        background: DVec3::ZERO,
        camera,
        lights,
        settings: RenderSettings::default(),
        volumes: vec![],
        surfaces: vec![],
        planes,
        clips: vec![],
        slices: vec![],
    }
}

// The penumbra set-up: a floor at z = 0, a square occluder at height
// H_OCC covering x <= 0 (its edge along y at x = 0), and a sphere light of
// radius R at (X_L, 0, H_L), above the occluder, so the penumbra falls on
// the floor at x > 0, where an orthographic camera from above sees it.
const H_OCC: f64 = 40.0;
const H_L: f64 = 100.0;
const X_L: f64 = -30.0;
const R: f64 = 10.0;
/// The floor from x = 0 to X_SPAN, in WIDTH columns.
const X_SPAN: f64 = 40.0;
const WIDTH: u32 = 160;
const ROWS: u32 = 8;

fn penumbra_scene(light: Light) -> Scene {
    let centre = DVec3::new(0.5 * X_SPAN, 0.0, 0.0);
    let height = X_SPAN * ROWS as f64 / WIDTH as f64;
    let camera =
        Camera::new(centre + DVec3::Z * 60.0, centre, DVec3::Y, Projection::Orthographic { ortho_height: height })
            .unwrap();
    let floor = Plane::new(DVec3::ZERO, DVec3::Z, None, diffuse_white(), None).unwrap();
    let occluder =
        Plane::new(DVec3::new(-50.0, 0.0, H_OCC), DVec3::Z, Some((100.0, 100.0)), diffuse_white(), None).unwrap();
    scene_of(camera, vec![light], vec![floor, occluder], WIDTH, ROWS)
}

/// Per column: the floor's transmittance (the soft render over the
/// unshadowed one, mean over the rows) and the column's x.
fn lit_profile(mut s: Scene) -> Vec<(f64, f64)> {
    let soft = render(&s);
    s.settings.shadows = ShadowMode::Off;
    let off = render(&s);
    (0..WIDTH)
        .map(|x| {
            let lit: f64 = (0..ROWS)
                .map(|y| {
                    let i = (y * WIDTH + x) as usize;
                    f64::from(soft.image.pixels[i][0]) / f64::from(off.image.pixels[i][0])
                })
                .sum::<f64>()
                / ROWS as f64;
            ((x as f64 + 0.5) / WIDTH as f64 * X_SPAN, lit)
        })
        .collect()
}

/// Signed distance of the light's centre from the plane through the
/// occluder's edge and the floor point (x, 0, 0), positive on the lit side.
fn centre_offset(x: f64) -> f64 {
    (H_OCC * X_L + x * (H_L - H_OCC)) / (H_OCC * H_OCC + x * x).sqrt()
}

/// The visible fraction of a disc of radius 1 whose centre is `u` from a
/// straight edge (`u = 1`: wholly visible, `-1`: hidden): the light's
/// disc, seen from the floor point, cut by the occluder's edge.
fn visible_fraction(u: f64) -> f64 {
    let u = u.clamp(-1.0, 1.0);
    1.0 - (u.acos() - u * (1.0 - u * u).sqrt()) / std::f64::consts::PI
}

/// The x where `f` (increasing) crosses `level`, by linear interpolation.
fn crossing(profile: &[(f64, f64)], level: f64) -> f64 {
    let i = profile.iter().position(|&(_, l)| l >= level).unwrap();
    let ((x0, l0), (x1, l1)) = (profile[i - 1], profile[i]);
    x0 + (level - l0) / (l1 - l0) * (x1 - x0)
}

/// The penumbra of a sphere light behind a straight edge: its full width
/// is where the plane through the edge and the floor point cuts the
/// sphere, `|centre_offset(x)| < R`, which solves to
/// `w = 2 h R sqrt(x_L² + k² − R²) / (k² − R²)` (h the occluder's height, k
/// the light's height above it; for a small light, similar triangles' `2 R
/// h / k` across the ray through the edge, over the cosine of its slant). The profile across it is the
/// visible part of the light's disc. Measured: the floor's transmittance
/// per column.
#[test]
fn a_sphere_lights_penumbra_has_the_width_and_profile_of_the_geometry() {
    let k = H_L - H_OCC;
    let w = 2.0 * H_OCC * R * (X_L * X_L + k * k - R * R).sqrt() / (k * k - R * R);
    // similar triangles along the ray through the edge (2 R h / k across
    // it), stretched on the floor by 1 / cos of the ray's slant
    let similar_triangles = 2.0 * R * H_OCC / k * ((X_L * X_L + k * k).sqrt() / k);
    assert!((w / similar_triangles - 1.0).abs() < 0.02, "{w} {similar_triangles}");
    let light = Light::sphere(DVec3::new(X_L, 0.0, H_L), R, DVec3::ONE, 1.0).unwrap();
    let mut s = penumbra_scene(light);
    s.settings.light_samples = 256;
    let profile = lit_profile(s);
    // the profile, pixel by pixel
    let mut worst: f64 = 0.0;
    for &(x, lit) in &profile {
        worst = worst.max((lit - visible_fraction(centre_offset(x) / R)).abs());
    }
    assert!(worst < 0.02, "the profile is {worst} from the disc's");
    // the full width: the columns neither wholly lit nor wholly dark
    let partial: Vec<f64> = profile.iter().filter(|&&(_, l)| l > 0.0 && l < 1.0).map(|&(x, _)| x).collect();
    let pixel = X_SPAN / WIDTH as f64;
    let measured = partial.last().unwrap() - partial.first().unwrap() + pixel;
    assert!((measured / w - 1.0).abs() < 0.10, "penumbra {measured} wide, the geometry says {w}");
    // the 10 %–90 % width, against the disc's (0.713 w: 2 × the u where 10 % shows)
    let u10 = (0..100_000).map(|i| i as f64 / 100_000.0).find(|&u| visible_fraction(-u) <= 0.1).unwrap();
    let w10_90 = crossing(&profile, 0.9) - crossing(&profile, 0.1);
    assert!((w10_90 / (u10 * w) - 1.0).abs() < 0.10, "10-90 width {w10_90}, predicted {}", u10 * w);
    eprintln!(
        "penumbra: full {measured:.3} vs {w:.3} ({:+.1} %), 10-90 {w10_90:.3} vs {:.3}, worst pixel {worst:.4}",
        100.0 * (measured / w - 1.0),
        u10 * w
    );
}

/// Doubling the light's radius doubles the penumbra (nearly: the width is
/// `2 h R sqrt(x_L² + k² − R²) / (k² − R²)`), and a point light's shadow
/// edge sits at the middle of it, one column wide.
#[test]
fn the_penumbra_grows_with_the_radius_about_the_hard_edge() {
    let widths: Vec<f64> = [5.0, 10.0]
        .iter()
        .map(|&r| {
            let mut s = penumbra_scene(Light::sphere(DVec3::new(X_L, 0.0, H_L), r, DVec3::ONE, 1.0).unwrap());
            s.settings.light_samples = 64;
            let p = lit_profile(s);
            crossing(&p, 0.9) - crossing(&p, 0.1)
        })
        .collect();
    assert!((widths[1] / widths[0] - 2.0).abs() < 0.15, "{widths:?}");
    let hard = lit_profile(penumbra_scene(Light::point(DVec3::new(X_L, 0.0, H_L), DVec3::ONE, 1.0).unwrap()));
    let partial = hard.iter().filter(|&&(_, l)| l > 0.0 && l < 1.0).count();
    assert_eq!(partial, 0, "a point light's shadow is hard");
    let edge = crossing(&hard, 0.5);
    let x_edge = -H_OCC * X_L / (H_L - H_OCC);
    assert!((edge - x_edge).abs() <= X_SPAN / WIDTH as f64, "{edge} {x_edge}");
}

/// A sun's penumbra: the edge seen from the floor cuts its disc of angular
/// radius α; straight above the edge the width is `2 h tan α`.
#[test]
fn a_suns_penumbra_is_twice_the_height_times_the_tangent_of_its_radius() {
    let angle: f64 = 20.0;
    // travelling down and towards +x, so the shadow edge falls at x = h tan β
    let beta: f64 = 30f64.to_radians();
    let sun = Light::sun(DVec3::new(beta.sin(), 0.0, -beta.cos()), angle, DVec3::ONE, 1.0).unwrap();
    let mut s = penumbra_scene(sun);
    s.settings.light_samples = 256;
    let p = lit_profile(s);
    let alpha = (0.5 * angle).to_radians();
    // the floor points where the edge's plane touches the disc: directions at β ± α
    let w = H_OCC * ((beta + alpha).tan() - (beta - alpha).tan());
    let partial: Vec<f64> = p.iter().filter(|&&(_, l)| l > 0.0 && l < 1.0).map(|&(x, _)| x).collect();
    let measured = partial.last().unwrap() - partial.first().unwrap() + X_SPAN / WIDTH as f64;
    assert!((measured / w - 1.0).abs() < 0.10, "sun penumbra {measured} wide, the geometry says {w}");
    let mid = crossing(&p, 0.5);
    assert!((mid - H_OCC * beta.tan()).abs() < 0.5, "{mid}");
}

/// `radius = 0`, `angle = 0` in a scene file are the hard lights: the same
/// image, pixel for pixel, for any `light_samples`.
#[test]
fn zero_radius_and_zero_angle_render_todays_hard_shadows() {
    let base = std::fs::read_to_string(repo_root().join("examples/hydrogen_shadows.toml")).unwrap();
    let load = |text: &str| {
        let desc = dsr::scene::desc::SceneDesc::parse(text, "s.toml".as_ref()).unwrap();
        let mut s =
            dsr::scene::desc::build_scene(desc, text, "s.toml".as_ref(), &repo_root().join("examples")).unwrap();
        s.width = 64;
        s.height = 48;
        s
    };
    let hard = render(&load(&base));
    let soft_keys = base
        .replace("[[lights]]\n", "[[lights]]\nradius = 0.0\n")
        .replace("[render]\n", "[render]\nlight_samples = 9\n");
    assert!(soft_keys.contains("radius = 0.0") && soft_keys.contains("light_samples = 9"));
    let zero = render(&load(&soft_keys));
    assert_eq!(hard.image, zero.image);
    assert_eq!(hard.stats, zero.stats);

    let sun = "[camera]\neye = [300, -200, 250]\nlook_at = [63.5, 63.5, 63.5]\n[render]\nlight_samples = 4\n\
               [[lights]]\ntype = \"directional\"\ndirection = [-1, 1, -1]\n";
    let sun_body = format!("{sun}{}", &base[base.find("[volumes").unwrap()..]);
    let a = render(&load(&sun_body));
    let b = render(&load(&sun_body.replace("direction = [-1, 1, -1]\n", "direction = [-1, 1, -1]\nangle = 0\n")));
    assert_eq!(a.image, b.image);
}

// A sphere of radius A resting on the floor at the origin.
const A: f64 = 10.0;

fn sphere_on_floor(opacity: f64, ao: AmbientOcclusion) -> Scene {
    let grid = field([27, 27, 26], [1.0; 3], [-13.0, -13.0, -2.0], |p| A - (p - DVec3::new(0.0, 0.0, A)).length());
    let camera =
        Camera::new(DVec3::new(0.0, 0.0, 80.0), DVec3::ZERO, DVec3::Y, Projection::Orthographic { ortho_height: 64.0 })
            .unwrap();
    let mut s = one_surface_scene(grid, Transform::default(), 0.0, camera, vec![], 128, 128);
    s.surfaces[0].opacity = opacity;
    s.planes.push(Plane::new(DVec3::ZERO, DVec3::Z, None, ambient_white(), None).unwrap());
    s.settings.ambient_occlusion = Some(ao);
    s
}

/// The mean floor value in the ring `rho0 <= ρ < rho1` about the contact
/// point (pixels of 0.5 world units), and the closed form's mean there.
fn ring(out: &RenderOutput, rho0: f64, rho1: f64, closed_form: impl Fn(f64) -> f64) -> (f64, f64) {
    let (mut got, mut want, mut n) = (0.0, 0.0, 0);
    for y in 0..128 {
        for x in 0..128 {
            let (px, py) = ((x as f64 + 0.5) * 0.5 - 32.0, 32.0 - (y as f64 + 0.5) * 0.5);
            let rho = (px * px + py * py).sqrt();
            if rho >= rho0 && rho < rho1 {
                got += f64::from(out.image.pixels[y * 128 + x][0]);
                want += closed_form(rho);
                n += 1;
            }
        }
    }
    (got / n as f64, want / n as f64)
}

/// Ambient occlusion of the floor by a sphere resting on it: the sphere
/// lies wholly above every floor point's horizon, so the cosine-weighted
/// fraction of the hemisphere it covers is its form factor, `(a / D)³`
/// with `D` the distance to its centre (`D² = ρ² + a²`): 0.35 at the
/// sphere's rim as seen from above (ρ = a), 0.03 at ρ = 3a.
#[test]
fn ambient_occlusion_darkens_the_floor_around_a_resting_sphere_as_its_form_factor() {
    let out = render(&sphere_on_floor(1.0, AmbientOcclusion { samples: 256, distance: 1000.0 }));
    let form_factor = |rho: f64| (A / (rho * rho + A * A).sqrt()).powi(3);
    let (near, near_want) = ring(&out, 10.5, 12.0, |r| 1.0 - form_factor(r));
    let (far, far_want) = ring(&out, 28.0, 31.0, |r| 1.0 - form_factor(r));
    eprintln!("AO near {near:.4} (closed form {near_want:.4}), far {far:.4} ({far_want:.4})");
    assert!((near - near_want).abs() < 0.02, "near the contact: {near} against {near_want}");
    assert!((far - far_want).abs() < 0.02, "far from it: {far} against {far_want}");
    // the contact ring is darker by more than a fifth of the ambient light
    assert!(far - near > 0.2, "{near} {far}");
    assert_eq!(out.stats.ao_rays % 256, 0);
    assert!(out.stats.ao_rays >= 256 * 128 * 128 / 2);
    assert_eq!(out.stats.shadow_rays, 0, "no lights: no shadow rays");
}

/// A translucent sphere keeps (1 − α)² of each ray through it (two
/// crossings): the occlusion is `(1 − (1 − α)²)` of the opaque one's.
/// Points with no occluder within the distance shade exactly as without AO.
#[test]
fn translucent_occluders_attenuate_ao_and_unoccluded_points_are_unchanged() {
    let out = render(&sphere_on_floor(0.5, AmbientOcclusion { samples: 256, distance: 1000.0 }));
    let form_factor = |rho: f64| (A / (rho * rho + A * A).sqrt()).powi(3);
    let (near, want) = ring(&out, 10.5, 12.0, |r| 1.0 - 0.75 * form_factor(r));
    assert!((near - want).abs() < 0.02, "{near} against {want}");

    // within 2 units, nothing occludes the floor beyond ρ = 14
    let short = render(&sphere_on_floor(1.0, AmbientOcclusion { samples: 16, distance: 2.0 }));
    let mut s = sphere_on_floor(1.0, AmbientOcclusion { samples: 16, distance: 2.0 });
    s.settings.ambient_occlusion = None;
    let none = render(&s);
    let (far, _) = ring(&short, 14.0, 31.0, |_| 0.0);
    assert_eq!(far, 1.0);
    let (far_none, _) = ring(&none, 14.0, 31.0, |_| 0.0);
    assert_eq!(far_none, 1.0);
}

/// Fast and naive shadows agree with area lights and ambient occlusion
/// too (with and without the depth bound, which the hard light keeps).
#[test]
fn fast_equals_naive_with_soft_shadows_and_ao() {
    let mut s = crate::images::load_example("hydrogen_shadows.toml");
    s.width = 64;
    s.height = 64;
    s.settings.light_samples = 4;
    s.settings.ambient_occlusion = Some(AmbientOcclusion { samples: 4, distance: 30.0 });
    let hard = s.lights[0];
    let Light::Point { position, .. } = hard else { panic!("a point light") };
    s.lights.push(Light::sphere(position + DVec3::new(-150.0, 80.0, 0.0), 25.0, DVec3::splat(0.5), 1.0).unwrap());
    s.lights.push(Light::sun(DVec3::new(0.3, -0.2, -1.0), 8.0, DVec3::splat(0.3), 1.0).unwrap());
    let st = crate::images::assert_fast_equals_naive(s, "hydrogen, soft");
    assert!(st.ao_rays > 0 && st.shadow_occluded_interior > 0, "{st:?}");
}

/// The sample points come from the pixel, so soft shadows and AO give the
/// same image and counters on 1, 2 and 3 threads, in grid and adaptive
/// anti-aliasing.
#[test]
fn soft_shadows_and_ao_are_identical_for_any_thread_count() {
    let grid = crate::common::sphere_field(24, DVec3::splat(11.5), 8.0);
    let lights = vec![Light::sphere(DVec3::new(40.0, -30.0, 50.0), 6.0, DVec3::ONE, 1.0).unwrap()];
    let cam = perspective(DVec3::new(50.0, -40.0, 30.0), DVec3::splat(11.5), 40.0);
    let mut s = one_surface_scene(grid, Transform::default(), 0.0, cam, lights, 48, 40);
    s.planes.push(Plane::new(DVec3::new(0.0, 0.0, 3.0), DVec3::Z, None, Material::default(), None).unwrap());
    s.settings.light_samples = 5;
    s.settings.ambient_occlusion = Some(AmbientOcclusion { samples: 6, distance: 12.0 });
    for (samples, aa) in
        [(1, dsr::scene::Antialias::Grid), (2, dsr::scene::Antialias::Grid), (3, dsr::scene::Antialias::Adaptive)]
    {
        s.samples = samples;
        s.antialias = aa;
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| render(&s))
        };
        let (a, b, c) = (run(1), run(2), run(3));
        assert_eq!(a.image, b.image, "{samples} {aa:?}");
        assert_eq!(a.image, c.image, "{samples} {aa:?}");
        assert_eq!(a.stats, b.stats);
        assert!(a.stats.ao_rays > 0);
    }
}
