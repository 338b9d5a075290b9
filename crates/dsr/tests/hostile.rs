//! Hostile but valid scenes (issue 15, class 2): extreme values that the
//! numeric rules of `dsr::scene::check` accept (tiny and huge spacing and
//! scale, far cameras, grazing lights, facing perfect mirrors at the
//! `max_depth` limit, vectors too long to normalise directly, the largest
//! colours and coefficients) render at small sizes in every shadow mode
//! with no non-finite value in the colour, depth or normal buffers, and
//! (where the object is in view) with the object in the image.

use dsr::scene::desc::{build_scene, SceneDesc};
use dsr::scene::ShadowMode;
use dsr::{render_scene, Control};
use std::path::Path;

/// An implicit ball of radius 1 in `[-1.5, 1.5]³` at 12 samples, with
/// `volume_extra` keys on the volume and `rest` after it.
fn scene_text(volume_extra: &str, rest: &str) -> String {
    format!(
        "[image]\nwidth = 12\nheight = 10\n\n[volumes.ball]\n\
         implicit = {{ type = \"sphere\", center = [0, 0, 0], radius = 1.0 }}\n\
         bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 12\n{volume_extra}\n\
         [[surfaces]]\nvolume = \"ball\"\niso = 0.0\n{rest}"
    )
}

const MIRRORS: &str = "reflectivity = 0.5\n[render]\nmax_depth = 100\n\
    [[planes]]\npoint = [0, 0, -2]\nnormal = [0, 0, 1]\nreflectivity = 1.0\n\
    [[planes]]\npoint = [0, 0, 2]\nnormal = [0, 0, -1]\nreflectivity = 1.0\n";

/// (name, volume keys, other keys, whether the ball must be seen).
const CASES: &[(&str, &str, &str, bool)] = &[
    ("tiny spacing, automatic camera", "spacing = [1e-30, 1e-30, 1e-30]\norigin = [0, 0, 0]\n", "", true),
    ("tiny spacing and scale", "spacing = [1e-15, 1e-15, 1e-15]\norigin = [-5.5e-15, -5.5e-15, -5.5e-15]\ntransform = { scale = 1e-15 }\n", "", true),
    ("huge spacing", "spacing = [1e25, 1e25, 1e25]\n", "", true),
    ("huge scale, far translation", "transform = { scale = 1e20, translate = [-5e29, 0, 0], rotate = [1e6, -720, 45] }\n", "", true),
    (
        "far camera, narrow view",
        "",
        "[camera]\neye = [1e29, -1e29, 1e29]\nlook_at = [0, 0, 0]\nfov = 1e-9\n",
        false,
    ),
    (
        "orthographic camera, tiny view",
        "spacing = [1e-25, 1e-25, 1e-25]\norigin = [0, 0, 0]\n",
        "[camera]\nprojection = \"orthographic\"\neye = [5e-24, -5e-24, 5e-24]\nlook_at = [5e-25, 5e-25, 5e-25]\northo_height = 2e-24\n",
        true,
    ),
    (
        "grazing directional light over a checker floor",
        "",
        "[[lights]]\ntype = \"directional\"\ndirection = [1, 0, -1e-12]\n\
         [[planes]]\npoint = [0, 0, -1.2]\nnormal = [0, 0, 1]\nchecker = { color = [0.1, 0.1, 0.1], tile = 1e-20 }\n",
        true,
    ),
    (
        "vectors too long to normalise directly",
        "",
        "[camera]\neye = [6, -6, 6]\nlook_at = [0, 0, 0]\nup = [1e308, 1e308, 1e308]\n\
         [[lights]]\ntype = \"directional\"\ndirection = [-1e308, 1e308, -1e308]\n\
         [[lights]]\ntype = \"point\"\nposition = [1e30, -1e30, 1e30]\n\
         [[planes]]\npoint = [0, 0, -1.2]\nnormal = [1e-320, 0, 1e-320]\nsize = [1e30, 1e-30]\n",
        true,
    ),
    (
        "the largest colours, coefficients and intensities",
        "",
        "color = [1e6, 1e6, 1e6]\nambient = 1e6\ndiffuse = 1e6\nspecular = 1e6\nshininess = 1e6\n\
         [image]\nbackground = [1e6, 0, 1e6]\n\
         [[lights]]\ntype = \"point\"\nposition = [5, -5, 5]\ncolor = [1e6, 1e6, 1e6]\nintensity = 1e6\n",
        true,
    ),
    ("facing perfect mirrors at max_depth 100", "", MIRRORS, true),
];

/// Non-finite colours, NaN depths, infinite depths of hits (a non-zero
/// normal) and non-finite normals in `out`.
fn non_finite(out: &dsr::RenderOutput) -> usize {
    let colours = out.image.pixels.iter().flatten().filter(|c| !c.is_finite()).count();
    let depths = out.depth.iter().zip(&out.normals).filter(|(d, n)| d.is_nan() || (d.is_infinite() && **n != [0.0; 3]));
    let normals = out.normals.iter().flatten().filter(|c| !c.is_finite()).count();
    colours + depths.count() + normals
}

#[test]
fn hostile_but_valid_scenes_render_with_no_non_finite_value() {
    for &(name, volume_extra, rest, seen) in CASES {
        // the `[image]` of "largest colours" would clash with the first one
        let text = scene_text(volume_extra, rest).replacen("[image]\nbackground", "background", 1);
        let text = match text.find("background = ") {
            Some(i) if i > 40 => {
                let line_end = i + text[i..].find('\n').unwrap() + 1;
                let bg = text[i..line_end].to_string();
                text.replacen(&bg, "", 1).replacen("height = 10\n", &format!("height = 10\n{bg}"), 1)
            }
            _ => text,
        };
        let path = Path::new("hostile.toml");
        let desc = SceneDesc::parse(&text, path).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        let mut scene = build_scene(desc, &text, path, Path::new(".")).unwrap_or_else(|e| panic!("{name}: {e}"));
        for shadows in [ShadowMode::Fast, ShadowMode::Naive, ShadowMode::Off] {
            scene.settings.shadows = shadows;
            for samples in [1, 2] {
                scene.samples = samples;
                let out = render_scene(&scene, &Control::default()).unwrap();
                assert_eq!(non_finite(&out), 0, "{name}, {shadows:?}, {samples}×{samples}");
                if seen {
                    assert!(out.stats.primary_hits > 0, "{name}, {shadows:?}: the ball is not in the image");
                }
            }
        }
    }
}

/// The automatic camera frames a ball of voxels of 1e-30 world units as it
/// frames one of unit voxels: the same pixels are covered.
#[test]
fn a_tiny_volume_is_framed_like_a_unit_one() {
    let coverage = |extra: &str| {
        let text = scene_text(extra, "[render]\nshadows = \"off\"\n")
            .replace("width = 12\nheight = 10", "width = 40\nheight = 40");
        let path = Path::new("tiny.toml");
        let scene = build_scene(SceneDesc::parse(&text, path).unwrap(), &text, path, Path::new(".")).unwrap();
        let out = render_scene(&scene, &Control::default()).unwrap();
        out.depth.iter().map(|d| d.is_finite()).collect::<Vec<_>>()
    };
    let unit = coverage("spacing = [1, 1, 1]\norigin = [0, 0, 0]\n");
    let tiny = coverage("spacing = [1e-30, 1e-30, 1e-30]\norigin = [0, 0, 0]\n");
    assert!(unit.iter().filter(|&&h| h).count() > 20);
    let differ = unit.iter().zip(&tiny).filter(|(a, b)| a != b).count();
    assert!(differ <= 4, "{differ} pixels differ");
}

/// Found by the `scene_render` fuzz target (its first crash): an
/// orthographic camera at 1e18 with a 2.6e-9 view over a plane through the
/// eye; the default light sits at the eye, so a hit is exactly at the light
/// and the direction towards it was `normalize(0)`, NaN in every pixel. A
/// point at a point light is now lit by nothing from it.
#[test]
fn r15_scene_render_a_hit_at_a_point_light_is_not_nan() {
    let text = "[image]\nwidth = 7\nheight = 8\n\n[camera]\n\
        eye = [9.969379818623468e17, 9.969379818623468e17, 1.0780027751550157e18]\n\
        look_at = [9.969427922257183e17, 0.0, 4.547473508864641e-13]\nfov = 0.0\n\
        up = [6.446095324186274e-10, 3.8421573306132674e-17, 8.57419357728901e-39]\n\
        projection = \"orthographic\"\northo_height = 2.566444168294879e-9\n\n\
        [render]\nshadows = \"off\"\nintersection = \"linear\"\nnormals = \"trilinear\"\nmax_depth = 0\nskip_empty = false\n\n\
        [[planes]]\npoint = [9.969379818623468e17, 9.969379818623468e17, 9.969379818623468e17]\n\
        normal = [2.465190181878868e-32, 2.5735396036452585e-9, 1.4986473692906943e-38]\nreflectivity = 0.0\n";
    let path = Path::new("crash.toml");
    let scene = build_scene(SceneDesc::parse(text, path).unwrap(), text, path, Path::new(".")).unwrap();
    let out = render_scene(&scene, &Control::default()).unwrap();
    assert!(out.stats.primary_hits > 0, "the plane is in view");
    assert_eq!(non_finite(&out), 0);
}

/// Found by the `scene_render` fuzz target (its second crash): a ray that
/// grazes a plane met it 1e41 away, a finite `f64` but an infinite `f32`
/// depth for a hit. Plane hits beyond the world (`FARTHEST_HIT`, 4e30) are
/// misses now.
#[test]
fn r15_scene_render_a_grazing_plane_hit_beyond_the_world_is_a_miss() {
    let text = "[image]\nwidth = 7\nheight = 8\n\n[camera]\n\
        eye = [9.969348207664169e17, 0.0, 0.0]\n\
        look_at = [9.969427922257183e17, 0.0, 4.547473508864641e-13]\nfov = 6.162975822039155e-33\n\
        up = [6.446095324186274e-10, 3.8421573306132674e-17, 8.57419357728901e-39]\n\
        projection = \"orthographic\"\northo_height = 2.566444168294879e-9\n\n\
        [render]\nshadows = \"off\"\n\n\
        [[planes]]\npoint = [9.969379818623468e17, 9.969379818623468e17, 9.969379818623468e17]\n\
        normal = [2.465190181878868e-32, 2.5735396036452585e-9, 1.4986473692906943e-38]\n";
    let path = Path::new("crash.toml");
    let scene = build_scene(SceneDesc::parse(text, path).unwrap(), text, path, Path::new(".")).unwrap();
    let out = render_scene(&scene, &Control::default()).unwrap();
    assert_eq!(non_finite(&out), 0);
    assert!(out.depth.iter().all(|d| d.is_infinite() || (*d as f64) < dsr::scene::plane::FARTHEST_HIT));
}
