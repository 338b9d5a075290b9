//! Structure-aware scene fuzzer: an arbitrary scene (image, camera, lights,
//! implicit or blob volumes with transforms, surfaces (opaque or
//! translucent), planes, clips (with or without caps), slices, render
//! settings; numbers drawn from the whole `f32` range, NaN and infinities
//! included) is written as TOML, loaded and, if it is accepted, rendered at
//! most 8×8 under a 64 MiB memory budget. Checks: no panic, and an accepted
//! scene renders with no non-finite pixel, no NaN depth and no non-finite
//! normal.
#![no_main]
use std::fmt::Write as _;
use std::sync::Once;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    width: u8,
    height: u8,
    samples: u8,
    camera: Option<CameraIn>,
    lights: Vec<LightIn>,
    volumes: Vec<VolumeIn>,
    surfaces: Vec<SurfaceIn>,
    planes: Vec<PlaneIn>,
    clips: Vec<ClipIn>,
    slices: Vec<SliceIn>,
    shadows: u8,
    intersection: bool,
    normals: u8,
    max_depth: u8,
    skip_empty: bool,
    terminator_offset: bool,
    adaptive: bool,
    light_samples: u8,
    ambient_occlusion: Option<(u8, f32)>,
}

#[derive(Arbitrary, Debug)]
struct CameraIn {
    eye: [f32; 3],
    look_at: [f32; 3],
    up: Option<[f32; 3]>,
    fov: f32,
    ortho: Option<f32>,
}

#[derive(Arbitrary, Debug)]
struct LightIn {
    point: bool,
    at: [f32; 3],
    color: [f32; 3],
    intensity: f32,
    /// `radius` of a point light or `angle` of a directional one.
    size: Option<f32>,
}

#[derive(Arbitrary, Debug)]
enum Shape {
    Sphere { center: [f32; 3], radius: f32 },
    Torus { center: [f32; 3], major: f32, minor: f32 },
    Gyroid { scale: f32, thickness: f32 },
    Blob { center: [f32; 3], radius: f32, strength: f32, threshold: f32 },
}

#[derive(Arbitrary, Debug)]
struct VolumeIn {
    shape: Shape,
    lo: [f32; 3],
    hi: [f32; 3],
    resolution: u8,
    translate: [f32; 3],
    rotate: [f32; 3],
    scale: f32,
    spacing: Option<[f32; 3]>,
    origin: Option<[f32; 3]>,
}

#[derive(Arbitrary, Debug)]
struct SurfaceIn {
    volume: u8,
    iso: f32,
    color: [f32; 3],
    reflectivity: f32,
    shininess: f32,
    opacity: Option<f32>,
}

#[derive(Arbitrary, Debug)]
struct ClipIn {
    point: [f32; 3],
    normal: [f32; 3],
    keep_box: bool,
    cap: bool,
    cap_texture: bool,
}

#[derive(Arbitrary, Debug)]
struct SliceIn {
    volume: u8,
    axis: Option<(u8, f32)>,
    point: [f32; 3],
    normal: [f32; 3],
    opacity: f32,
    lit: bool,
    shadows: bool,
}

#[derive(Arbitrary, Debug)]
struct PlaneIn {
    point: [f32; 3],
    normal: [f32; 3],
    size: Option<[f32; 2]>,
    tile: Option<f32>,
    reflectivity: f32,
}

/// A TOML float (TOML spells the special values `nan`, `inf`, `-inf`).
fn num(v: f32) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{:?}", v as f64)
    }
}

fn vec3(v: [f32; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

fn toml(input: &Input) -> String {
    let mut s = String::new();
    let (w, h) = (input.width % 8 + 1, input.height % 8 + 1);
    let _ = writeln!(
        s,
        "[image]\nwidth = {w}\nheight = {h}\nsamples = {}\nantialias = \"{}\"\n",
        input.samples % 3 + 1,
        if input.adaptive { "adaptive" } else { "grid" }
    );
    if let Some(c) = &input.camera {
        let _ = writeln!(s, "[camera]\neye = {}\nlook_at = {}\nfov = {}", vec3(c.eye), vec3(c.look_at), num(c.fov));
        if let Some(up) = c.up {
            let _ = writeln!(s, "up = {}", vec3(up));
        }
        if let Some(o) = c.ortho {
            let _ = writeln!(s, "projection = \"orthographic\"\northo_height = {}", num(o));
        }
        s.push('\n');
    }
    let shadows = ["off", "fast", "naive"][input.shadows as usize % 3];
    let _ = writeln!(
        s,
        "[render]\nshadows = \"{shadows}\"\nintersection = \"{}\"\nnormals = \"{}\"\nmax_depth = {}\nskip_empty = {}\n\
         terminator_offset = {}\n",
        if input.intersection { "exact" } else { "linear" },
        ["central", "trilinear", "smooth"][input.normals as usize % 3],
        input.max_depth % 12,
        input.skip_empty,
        input.terminator_offset
    );
    // few samples: the render must stay small
    let _ = writeln!(s, "light_samples = {}", input.light_samples % 5);
    if let Some((n, d)) = input.ambient_occlusion {
        let _ = writeln!(s, "ambient_occlusion = {{ samples = {}, distance = {} }}", n % 5, num(d));
    }
    s.push('\n');
    for l in input.lights.iter().take(3) {
        let (kind, key) = if l.point { ("point", "position") } else { ("directional", "direction") };
        let _ = writeln!(
            s,
            "[[lights]]\ntype = \"{kind}\"\n{key} = {}\ncolor = {}\nintensity = {}\n",
            vec3(l.at),
            vec3(l.color),
            num(l.intensity)
        );
        if let Some(size) = l.size {
            let _ = writeln!(s, "{} = {}\n", if l.point { "radius" } else { "angle" }, num(size));
        }
    }
    let volumes: Vec<&VolumeIn> = input.volumes.iter().take(2).collect();
    for (i, v) in volumes.iter().enumerate() {
        let _ = writeln!(s, "[volumes.v{i}]");
        match &v.shape {
            Shape::Sphere { center, radius } => {
                let _ = writeln!(
                    s,
                    "implicit = {{ type = \"sphere\", center = {}, radius = {} }}",
                    vec3(*center),
                    num(*radius)
                );
            }
            Shape::Torus { center, major, minor } => {
                let _ = writeln!(
                    s,
                    "implicit = {{ type = \"torus\", center = {}, major = {}, minor = {} }}",
                    vec3(*center),
                    num(*major),
                    num(*minor)
                );
            }
            Shape::Gyroid { scale, thickness } => {
                let _ = writeln!(
                    s,
                    "implicit = {{ type = \"gyroid\", scale = {}, thickness = {} }}",
                    num(*scale),
                    num(*thickness)
                );
            }
            Shape::Blob { center, radius, strength, threshold } => {
                let _ = writeln!(
                    s,
                    "blobs = [{{ center = {}, radius = {}, strength = {} }}]\nthreshold = {}",
                    vec3(*center),
                    num(*radius),
                    num(*strength),
                    num(*threshold)
                );
            }
        }
        let _ = writeln!(s, "bounds = [{}, {}]\nresolution = {}", vec3(v.lo), vec3(v.hi), v.resolution % 24 + 2);
        let _ = writeln!(
            s,
            "transform = {{ translate = {}, rotate = {}, scale = {} }}",
            vec3(v.translate),
            vec3(v.rotate),
            num(v.scale)
        );
        if let Some(sp) = v.spacing {
            let _ = writeln!(s, "spacing = {}", vec3(sp));
        }
        if let Some(o) = v.origin {
            let _ = writeln!(s, "origin = {}", vec3(o));
        }
        s.push('\n');
    }
    if !volumes.is_empty() {
        for surf in input.surfaces.iter().take(3) {
            let _ = writeln!(
                s,
                "[[surfaces]]\nvolume = \"v{}\"\niso = {}\ncolor = {}\nreflectivity = {}\nshininess = {}\n",
                surf.volume as usize % volumes.len(),
                num(surf.iso),
                vec3(surf.color),
                num(surf.reflectivity),
                num(surf.shininess)
            );
            if let Some(o) = surf.opacity {
                let _ = writeln!(s, "opacity = {}\n", num(o));
            }
        }
        for c in input.clips.iter().take(2) {
            if c.keep_box {
                let _ = writeln!(s, "[[clips]]\nbox = {{ min = {}, max = {} }}", vec3(c.point), vec3(c.normal));
            } else {
                let _ = writeln!(s, "[[clips]]\npoint = {}\nnormal = {}", vec3(c.point), vec3(c.normal));
            }
            let _ = writeln!(s, "cap = {}", c.cap);
            if c.cap_texture {
                let _ = writeln!(s, "cap_texture = {{ volume = \"v0\", colormap = \"gray\" }}");
            }
            s.push('\n');
        }
        for sl in input.slices.iter().take(2) {
            let _ = writeln!(s, "[[slices]]\nvolume = \"v{}\"", sl.volume as usize % volumes.len());
            match sl.axis {
                Some((a, i)) => {
                    let _ = writeln!(s, "axis = \"{}\"\nindex = {}", ["x", "y", "z"][a as usize % 3], num(i));
                }
                None => {
                    let _ = writeln!(s, "point = {}\nnormal = {}", vec3(sl.point), vec3(sl.normal));
                }
            }
            let _ = writeln!(s, "opacity = {}\nlit = {}\nshadows = {}\n", num(sl.opacity), sl.lit, sl.shadows);
        }
    }
    for p in input.planes.iter().take(2) {
        let _ = writeln!(
            s,
            "[[planes]]\npoint = {}\nnormal = {}\nreflectivity = {}",
            vec3(p.point),
            vec3(p.normal),
            num(p.reflectivity)
        );
        if let Some([a, b]) = p.size {
            let _ = writeln!(s, "size = [{}, {}]", num(a), num(b));
        }
        if let Some(t) = p.tile {
            let _ = writeln!(s, "checker = {{ color = [0.2, 0.2, 0.2], tile = {} }}", num(t));
        }
        s.push('\n');
    }
    s
}

static BUDGET: Once = Once::new();

fuzz_target!(|input: Input| {
    BUDGET.call_once(|| dsr::limits::set_max_memory(64 << 20));
    let text = toml(&input);
    if std::env::var_os("DSR_FUZZ_PRINT").is_some() {
        eprintln!("{text}");
    }
    let path = std::path::Path::new("fuzz.toml");
    let Ok(desc) = dsr::scene::desc::SceneDesc::parse(&text, path) else { return };
    let Ok(scene) = dsr::scene::build_scene(desc, &text, path, std::path::Path::new(".")) else { return };
    let Ok(out) = dsr::render_scene(&scene, &dsr::Control::default()) else { return };
    assert!(out.image.pixels.iter().flatten().all(|c| c.is_finite()), "non-finite pixel:\n{text}");
    assert!(out.depth.iter().all(|d| !d.is_nan()), "NaN depth:\n{text}");
    assert!(out.normals.iter().flatten().all(|n| n.is_finite()), "non-finite normal:\n{text}");
});
