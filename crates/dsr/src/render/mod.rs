//! Rendering: the stages after loading, in the order a ray meets them
//! (Jones 1997, sections 3 to 5).
//!
//! * [`prepared`]: the per-isovalue pre-processing (cell classes, min/max
//!   blocks) every later stage reads;
//! * [`light_depth`]: per light, a bound that shortens fast shadow rays;
//! * [`tracer`]: one ray: nearest hit, shading, shadows ([`shadow`]),
//!   reflections; [`query`] exposes the same searches to other callers;
//! * this module: the image loop (bands of tiles across all cores, pixel
//!   footprint culling, supersampling) and its [`Control`] hooks;
//!   [`antialias`]: the adaptive loop (`antialias = "adaptive"`);
//! * [`sampling`]: the deterministic sample points of soft shadows and
//!   ambient occlusion;
//! * [`stats`]: the work counters.
//!
//! # Determinism
//! Every pixel is computed independently from the scene alone (the sample
//! points of area lights and ambient occlusion are hashed from the pixel
//! and sub-sample, see [`sampling`]), and the statistics are integer sums,
//! so the image and the counters are bit-for-bit identical for any thread
//! count.

pub mod antialias;
pub mod camera_bound;
mod clipping;
pub mod composite;
pub mod light_depth;
pub mod prepared;
pub mod query;
pub mod sampling;
pub mod shadow;
pub mod stats;
pub mod tracer;

pub use prepared::{PrepCache, Prepared};
pub use query::SceneHit;
pub use stats::RenderStats;

use crate::image::Image;
use crate::math::DVec3;
use crate::scene::{Antialias, Scene, ShadowBound, ShadowMode};
use crate::{Error, Result};
use camera_bound::CameraBound;
use light_depth::LightDepth;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use tracer::{Tracer, ALL_SURFACES};

/// Edge length of the square tiles the image is split into.
pub const TILE: u32 = 16;

/// The result of a render.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// Linear-RGB image.
    pub image: Image,
    /// Distance along each pixel-centre ray to the first hit (world units;
    /// `inf` where the ray misses), row-major.
    pub depth: Vec<f32>,
    /// World-space unit normal at that hit, facing the camera (zero on a miss).
    pub normals: Vec<[f32; 3]>,
    /// Work counters.
    pub stats: RenderStats,
    /// Why the image may be empty, one sentence each, for the caller to show
    /// (the CLI prints `warning: ...` lines, Python raises `UserWarning`s):
    /// [`Prepared::warnings`], then [`NO_HITS_WARNING`] if no camera ray hit
    /// anything. Empty for a render that saw something.
    pub warnings: Vec<String>,
}

/// The warning of a render in which no camera ray hit a surface or plane.
pub const NO_HITS_WARNING: &str = "no camera ray hit a surface or plane: the image is background only";

/// Cancellation and progress hooks for a render.
#[derive(Default, Clone, Copy)]
pub struct Control<'a> {
    /// Set to `true` (from any thread) to stop the render with [`Error::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// Called with (tiles done, tiles in all) after each tile, from worker threads.
    pub progress: Option<&'a (dyn Fn(u64, u64) + Sync)>,
    /// Adaptive anti-aliasing with `samples > 1` only: called once, on the
    /// calling thread, with the image of the first pass (one ray per pixel
    /// centre) before the refinement starts; the viewer shows it as a
    /// preview.
    pub first_pass: Option<&'a (dyn Fn(&Image) + Sync)>,
}

/// Renders the prepared scene.
///
/// # Errors
/// [`Error::Cancelled`] if `control.cancel` was set.
pub fn render(prep: &Prepared, control: &Control) -> Result<RenderOutput> {
    let scene = prep.scene();
    render_window(prep, Window { x0: 0, y0: 0, width: scene.width, height: scene.height }, control)
}

/// A rectangle of an image: `width` × `height` pixels from column `x0`,
/// row `y0` (row 0 at the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

/// Renders the pixels of `window` of the scene's full image (a tile of a
/// poster rendered on its own): every pixel is the one [`render`] gives
/// there, bit for bit, since each pixel's rays, sample seeds and culling
/// depend on its position in the full image only, and adaptive
/// anti-aliasing computes the first pass one pixel beyond the window to
/// compare the window's edge pixels with their neighbours. The output's
/// image, depth and normals are the window's; the work counters count the
/// rays cast for it (the border's included).
///
/// # Errors
/// [`Error::InvalidInput`] for an empty window or one not inside the
/// image; [`Error::Cancelled`] if `control.cancel` was set.
pub fn render_window(prep: &Prepared, window: Window, control: &Control) -> Result<RenderOutput> {
    let scene = prep.scene();
    let Window { x0, y0, width: w, height: h } = window;
    if w == 0
        || h == 0
        || x0.checked_add(w).is_none_or(|x1| x1 > scene.width)
        || y0.checked_add(h).is_none_or(|y1| y1 > scene.height)
    {
        return Err(Error::invalid(format!(
            "window {w}x{h} at ({x0}, {y0}) must be non-empty and inside the {}x{} image",
            scene.width, scene.height
        )));
    }
    let footprints: Vec<Option<[f64; 4]>> = (0..scene.surfaces.len()).map(|si| prep.footprint(si)).collect();
    // built per render, as the light bound below: part of the render time
    let camera = match scene.settings.camera_bound {
        ShadowBound::On => true,
        ShadowBound::Off => false,
        ShadowBound::Auto => camera_bound::worth_building(prep),
    }
    .then(|| CameraBound::build(prep))
    .flatten();
    let visible = Visible { footprints, camera };
    // built per render, so its cost is part of the render time
    let build = scene.settings.shadows == ShadowMode::Fast
        && match scene.settings.shadow_bound {
            ShadowBound::On => true,
            ShadowBound::Off => false,
            ShadowBound::Auto => light_depth::worth_building(prep, &visible.footprints),
        };
    let light_depth: Vec<Option<LightDepth>> =
        if build { scene.lights.iter().map(|l| LightDepth::build(prep, l)).collect() } else { Vec::new() };
    let (pixels, depth, normals, mut stats) = if scene.antialias == Antialias::Adaptive {
        antialias::render(prep, window, control, &visible, &light_depth)?
    } else {
        render_grid(prep, window, control, &visible, &light_depth)?
    };
    stats.shadow_bound_boxes = light_depth.iter().flatten().map(|b| b.boxes).sum();
    stats.camera_bound_boxes = visible.camera.as_ref().map_or(0, |b| b.boxes);
    let mut warnings = prep.warnings();
    if stats.primary_hits == 0 {
        warnings.push(NO_HITS_WARNING.to_string());
    }
    Ok(RenderOutput { image: Image { width: w, height: h, pixels }, depth, normals, stats, warnings })
}

/// The surfaces a camera ray through a continuous pixel position can meet,
/// from each surface's footprint on the image ([`Prepared::footprint`]),
/// and with the camera bound, where along the ray.
pub(crate) struct Visible {
    footprints: Vec<Option<[f64; 4]>>,
    camera: Option<CameraBound>,
}

/// The `t` interval of a camera ray's surface searches without a camera bound.
pub(crate) const FULL_SPAN: (f64, f64) = (0.0, f64::INFINITY);

impl Visible {
    /// The mask of the surfaces a camera ray through continuous pixel
    /// position (x, y) can meet; a mask holds 64 surfaces, so a scene with
    /// more is not culled (unless the camera bound says none is met).
    #[inline]
    fn mask(&self, x: f64, y: f64) -> u64 {
        if let Some(b) = &self.camera {
            // a position on the image (the positions are inside it)
            if b.is_empty(x as u32, y as u32) {
                return 0;
            }
        }
        if self.footprints.len() > 64 {
            return ALL_SURFACES;
        }
        self.footprints.iter().enumerate().fold(0, |m, (si, f)| match f {
            Some([fx0, fy0, fx1, fy1]) if !(x >= *fx0 && x <= *fx1 && y >= *fy0 && y <= *fy1) => m,
            _ => m | 1 << si,
        })
    }

    /// The `t` interval over which camera rays through pixel `(x, y)` may
    /// meet a surface ([`CameraBound::span`]; all of it without the bound).
    #[inline]
    fn span(&self, x: u32, y: u32) -> (f64, f64) {
        self.camera.as_ref().map_or(FULL_SPAN, |b| b.span(x, y))
    }
}

/// Renders every pixel of `window` with `samples²` rays (`antialias = "grid"`).
fn render_grid(
    prep: &Prepared,
    window: Window,
    control: &Control,
    visible: &Visible,
    light_depth: &[Option<LightDepth>],
) -> Result<antialias::Buffers> {
    let Window { x0: wx0, y0: wy0, width: w, height: h } = window;
    let tiles_x = w.div_ceil(TILE);
    let n_tiles = (tiles_x * h.div_ceil(TILE)) as u64;
    let done = AtomicU64::new(0);
    let n = (w * h) as usize;
    // every element is written below; zeroed memory costs nothing until then
    let mut pixels = vec![[0f32; 3]; n];
    let mut depth = vec![0f32; n];
    let mut normals = vec![[0f32; 3]; n];
    // bands of TILE rows in parallel, each a row of tiles, written in place
    let band = (TILE * w) as usize;
    let results: Vec<Result<RenderStats>> = pixels
        .par_chunks_mut(band)
        .zip(depth.par_chunks_mut(band))
        .zip(normals.par_chunks_mut(band))
        .enumerate()
        .map(|(by, ((rgb, dep), nor))| {
            let y0 = by as u32 * TILE;
            let mut out = Band { width: w, x0: wx0, y0: wy0 + y0, rgb, depth: dep, normals: nor };
            let mut tracer = Tracer::new(prep, light_depth);
            let th = TILE.min(h - y0);
            for tx in 0..tiles_x {
                if control.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    return Err(Error::Cancelled);
                }
                render_tile(&mut tracer, visible, &mut out, wx0 + tx * TILE, TILE.min(w - tx * TILE), th);
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(p) = control.progress {
                    p(d, n_tiles);
                }
            }
            Ok(tracer.stats)
        })
        .collect();
    let mut stats = RenderStats::default();
    for r in results {
        stats += r?;
    }
    Ok((pixels, depth, normals, stats))
}

/// The outputs of one band of `TILE` rows of a window `width` pixels wide
/// whose first column is `x0`, starting at image row `y0`.
struct Band<'a> {
    width: u32,
    x0: u32,
    y0: u32,
    rgb: &'a mut [[f32; 3]],
    depth: &'a mut [f32],
    normals: &'a mut [[f32; 3]],
}

impl Band<'_> {
    #[inline]
    fn set(&mut self, x: u32, y: u32, color: DVec3, t: f64, normal: DVec3) {
        // the scene's numeric rules (`scene::check`) keep every value finite:
        // a colour, a hit's distance and normal (a miss's distance is infinite)
        debug_assert!(color.as_vec3().is_finite(), "pixel ({x}, {y}): colour {color:?} is not finite");
        debug_assert!(
            (t == f64::INFINITY || (t as f32).is_finite()) && normal.as_vec3().is_finite(),
            "pixel ({x}, {y}): depth {t} with normal {normal:?}"
        );
        let i = ((y - self.y0) * self.width + x - self.x0) as usize;
        self.rgb[i] = color.as_vec3().to_array();
        self.depth[i] = t as f32;
        self.normals[i] = normal.as_vec3().to_array();
    }
}

/// Renders the `tw` × `th` pixels from image column `x0` of `out`'s band.
fn render_tile(tracer: &mut Tracer, visible: &Visible, out: &mut Band, x0: u32, tw: u32, th: u32) {
    let scene = tracer.scene();
    let s = scene.samples;
    let no_planes = scene.planes.is_empty() && scene.slices.is_empty();
    let mask = |x: f64, y: f64| visible.mask(x, y);
    for y in out.y0..out.y0 + th {
        for x in x0..x0 + tw {
            let centre_mask = mask(x as f64 + 0.5, y as f64 + 0.5);
            if s == 1 {
                if centre_mask == 0 && no_planes {
                    // nothing to meet: the ray need not even be made
                    tracer.stats.primary_rays += 1;
                    out.set(x, y, scene.background, f64::INFINITY, DVec3::ZERO);
                } else {
                    let centre = scene.camera.ray(x, y, 0.5, 0.5, scene.width, scene.height);
                    tracer.seed_ray(sampling::ray_seed(x, y, 0));
                    let (c, (t, normal)) = tracer.primary_in(&centre, centre_mask, visible.span(x, y));
                    out.set(x, y, c, t, normal);
                }
            } else {
                let mut sum = DVec3::ZERO;
                for sy in 0..s {
                    for sx in 0..s {
                        let (ox, oy) = ((sx as f64 + 0.5) / s as f64, (sy as f64 + 0.5) / s as f64);
                        let r = scene.camera.ray(x, y, ox, oy, scene.width, scene.height);
                        tracer.seed_ray(sampling::ray_seed(x, y, sy * s + sx));
                        let m = mask(x as f64 + ox, y as f64 + oy);
                        sum += tracer.primary_in(&r, m, visible.span(x, y)).0;
                    }
                }
                sum /= (s * s) as f64;
                let centre = scene.camera.ray(x, y, 0.5, 0.5, scene.width, scene.height);
                let (t, normal) = tracer.geometry(&centre, centre_mask);
                out.set(x, y, sum, t, normal);
            }
        }
    }
}

/// Convenience: prepares and renders `scene`.
///
/// # Errors
/// As [`Prepared::new`] and [`render`].
pub fn render_scene(scene: &Scene, control: &Control) -> Result<RenderOutput> {
    render(&Prepared::new(scene)?, control)
}
