//! The render loop: primary rays per pixel in tiles across all cores, the
//! nearest hit over every surface and plane, Phong shading with shadows,
//! and mirror reflections (Jones 1997, sections 3 and 4).
//!
//! # Determinism
//! Every pixel is computed independently from the scene alone, and the
//! statistics are integer sums, so the image and the counters are
//! bit-for-bit identical for any thread count.
//!
//! # Secondary-ray offset
//! Shadow and reflection rays start off the surface they leave, on the side
//! the incoming ray came from: a hit on a volume surface is first moved onto
//! that side of the interpolant's surface (the paper's linear method can
//! place it slightly inside), then [`SPAWN_OFFSET_VOXELS`] of the volume's
//! smallest voxel edge further along the interpolant's gradient (see
//! [`spawn_origin`]); a plane hit moves [`PLANE_OFFSET_RELATIVE`] of the
//! scene's size along the plane normal. So they do not re-hit the surface at
//! their origin.

pub mod light_depth;
pub mod shadow;

use crate::classify::{CellClasses, MinMaxBlocks};
use crate::image::Image;
use crate::intersect::{first_hit, Field, Hit, Search, TraversalStats};
use crate::math::{box_corners, DAffine3, DVec3, Ray};
use crate::scene::{NormalMethod, Plane, Scene, ShadowBound, ShadowMode};
use crate::shade::{self, Material};
use crate::volume::sample::{cell_corners, interpolated_gradient, trilinear, trilinear_gradient, value_at};
use crate::{Error, Result};
use light_depth::LightDepth;
use rayon::prelude::*;
use shadow::FastShadow;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// Offset of secondary-ray origins from a volume surface, in voxels.
pub const SPAWN_OFFSET_VOXELS: f64 = 1e-2;
/// Offset of secondary-ray origins from a plane, relative to the scene's diagonal.
pub const PLANE_OFFSET_RELATIVE: f64 = 1e-7;
/// Edge length of the square tiles the image is split into.
pub const TILE: u32 = 16;

/// Work counters of one render (all rays, all threads).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RenderStats {
    /// Rays cast from the camera (pixels × samples²).
    pub primary_rays: u64,
    /// Primary rays that hit a surface or plane.
    pub primary_hits: u64,
    /// Cells stepped through by every DDA walk (primary, shadow, reflection).
    pub cells_visited: u64,
    /// Transverse cells in which the surface test ran.
    pub cell_tests: u64,
    /// Empty or full blocks of cells crossed in one step.
    pub blocks_skipped: u64,
    /// Reflection rays cast.
    pub reflection_rays: u64,
    /// Shadow rays cast (towards lights in front of the surface).
    pub shadow_rays: u64,
    /// Shadow rays blocked by a plane.
    pub shadow_occluded_plane: u64,
    /// Shadow rays resolved as occluded by an interior cell (fast test).
    pub shadow_occluded_interior: u64,
    /// Shadow rays blocked by their own surface in the cells around their start.
    pub shadow_occluded_shell: u64,
    /// Shadow rays resolved as lit with no exact test (fast test).
    pub shadow_lit_empty: u64,
    /// Shadow rays that needed the exact surface test (all of them, naive).
    pub shadow_exact_tests: u64,
    /// Boxes of cells rasterised into the lights' depth bounds, which
    /// shorten fast shadow rays (0: no bound was built; see [`light_depth`]).
    pub shadow_bound_boxes: u64,
}

impl RenderStats {
    fn add(&mut self, o: &RenderStats) {
        self.primary_rays += o.primary_rays;
        self.primary_hits += o.primary_hits;
        self.cells_visited += o.cells_visited;
        self.cell_tests += o.cell_tests;
        self.blocks_skipped += o.blocks_skipped;
        self.reflection_rays += o.reflection_rays;
        self.shadow_rays += o.shadow_rays;
        self.shadow_occluded_plane += o.shadow_occluded_plane;
        self.shadow_occluded_interior += o.shadow_occluded_interior;
        self.shadow_occluded_shell += o.shadow_occluded_shell;
        self.shadow_lit_empty += o.shadow_lit_empty;
        self.shadow_exact_tests += o.shadow_exact_tests;
        self.shadow_bound_boxes += o.shadow_bound_boxes;
    }

    fn add_traversal(&mut self, t: TraversalStats) {
        self.cells_visited += t.cells_visited;
        self.cell_tests += t.cell_tests;
        self.blocks_skipped += t.blocks_skipped;
    }
}

/// A scene with its pre-processing done: the cell classes of every surface.
pub struct Prepared<'s> {
    scene: &'s Scene,
    classes: Vec<Arc<CellClasses>>,
    blocks: Vec<Option<MinMaxBlocks>>,
    active: Vec<Option<[DVec3; 2]>>,
    plane_offset: f64,
}

impl<'s> Prepared<'s> {
    /// Classifies the cells of every surface (shared between surfaces with
    /// the same volume and isovalue).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if the scene does not validate.
    pub fn new(scene: &'s Scene) -> Result<Self> {
        scene.validate()?;
        let mut classes: Vec<Arc<CellClasses>> = Vec::with_capacity(scene.surfaces.len());
        for (i, s) in scene.surfaces.iter().enumerate() {
            let shared = scene.surfaces[..i]
                .iter()
                .position(|o| o.volume == s.volume && o.iso == s.iso)
                .map(|j| classes[j].clone());
            classes.push(shared.unwrap_or_else(|| Arc::new(CellClasses::new(scene.volumes[s.volume].grid(), s.iso))));
        }
        let blocks: Vec<Option<MinMaxBlocks>> = scene
            .volumes
            .iter()
            .enumerate()
            .map(|(vi, v)| {
                (scene.settings.skip_empty && scene.surfaces.iter().any(|s| s.volume == vi))
                    .then(|| MinMaxBlocks::new(v.grid()))
            })
            .collect();
        let active = scene
            .surfaces
            .iter()
            .map(|s| {
                let b: &Option<MinMaxBlocks> = &blocks[s.volume];
                b.as_ref().and_then(|b| b.active_bounds(s.iso, scene.volumes[s.volume].grid().cell_dims()))
            })
            .collect();
        let (lo, hi) = scene.world_bounds();
        let plane_offset = PLANE_OFFSET_RELATIVE * (hi - lo).length().max(1.0);
        Ok(Self { scene, classes, blocks, active, plane_offset })
    }

    /// Surface `si`'s grid, cell classes and blocks.
    #[inline]
    pub fn field(&self, si: usize) -> Field<'_> {
        let v = self.scene.surfaces[si].volume;
        Field {
            grid: self.scene.volumes[v].grid(),
            classes: &self.classes[si],
            blocks: self.blocks[v].as_ref(),
            active: self.active[si],
        }
    }

    /// The pixel rectangle outside of which no camera ray meets surface
    /// `si` (see [`crate::scene::Camera::footprint`]): the box around its
    /// non-empty blocks, or the whole grid without blocks, projected.
    /// `None`: no bound (every pixel may see it).
    pub fn footprint(&self, si: usize) -> Option<[f64; 4]> {
        let scene = self.scene;
        let vol = &scene.volumes[scene.surfaces[si].volume];
        // every block is empty for this isovalue: nowhere to be seen
        let Some([lo, hi]) = self.walk_box(si) else {
            return Some([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY]);
        };
        let m = vol.world_from_index();
        let corners = box_corners(lo, hi).map(|c| m.transform_point3(c));
        scene.camera.footprint(&corners, scene.width, scene.height)
    }

    /// The index-space box that rays searching surface `si` walk: the box
    /// around its non-empty blocks, or the whole grid without blocks.
    /// `None`: every block is empty for its isovalue.
    pub fn walk_box(&self, si: usize) -> Option<[DVec3; 2]> {
        let v = self.scene.surfaces[si].volume;
        match &self.blocks[v] {
            Some(_) => self.active[si],
            None => {
                let cd = self.scene.volumes[v].grid().cell_dims();
                Some([DVec3::ZERO, DVec3::new(cd[0] as f64, cd[1] as f64, cd[2] as f64)])
            }
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        self.scene
    }

    /// The first hit of a world-space `ray` with `t` in `(t_min, t_max]`
    /// over every surface and plane, with the unit normal facing the ray.
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<SceneHit> {
        let mut tracer = Tracer::new(self, &[]);
        let (t, target) = tracer.nearest(ray, t_min, t_max, ALL_SURFACES)?;
        let Frame { p: point, n: normal, .. } = tracer.surface_frame(ray, t, &target);
        let (surface, plane) = match target {
            Target::Surface(si, _) => (Some(si), None),
            Target::Plane(pi) => (None, Some(pi)),
        };
        Some(SceneHit { t, point, normal, surface, plane })
    }

    /// Whether the segment `origin + t·dir`, `t` in `(0, t_max)`, is blocked,
    /// by the scene's shadow mode (`own_surface`: the surface the ray leaves).
    pub fn occluded(&self, ray: &Ray, t_max: f64, own_surface: Option<usize>) -> bool {
        let mut tracer = Tracer::new(self, &[]);
        tracer.occluded(ray, t_max, own_surface, None)
    }

    /// The origin for secondary rays leaving a hit (see [`spawn_origin`]).
    pub fn spawn_point(&self, ray: &Ray, t_max: f64) -> Option<DVec3> {
        let mut tracer = Tracer::new(self, &[]);
        let (t, target) = tracer.nearest(ray, 0.0, t_max, ALL_SURFACES)?;
        Some(tracer.surface_frame(ray, t, &target).origin)
    }

    /// The offset of secondary rays from a hit on surface `surface` (world units).
    pub fn spawn_offset(&self, surface: Option<usize>) -> f64 {
        match surface {
            Some(si) => SPAWN_OFFSET_VOXELS * self.scene.volumes[self.scene.surfaces[si].volume].min_spacing_world(),
            None => self.plane_offset,
        }
    }

    /// The cell classes of surface `i`.
    pub fn classes(&self, i: usize) -> &CellClasses {
        &self.classes[i]
    }
}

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
}

/// Cancellation and progress hooks for a render.
#[derive(Default, Clone, Copy)]
pub struct Control<'a> {
    /// Set to `true` (from any thread) to stop the render with [`Error::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// Called with (tiles done, tiles in all) after each tile, from worker threads.
    pub progress: Option<&'a (dyn Fn(u64, u64) + Sync)>,
}

/// A ray's first hit in the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneHit {
    /// Ray parameter.
    pub t: f64,
    /// World-space hit point.
    pub point: DVec3,
    /// Unit normal, facing the ray.
    pub normal: DVec3,
    /// Index of the surface hit, if a surface.
    pub surface: Option<usize>,
    /// Index of the plane hit, if a plane.
    pub plane: Option<usize>,
}

/// What a ray hit first.
#[derive(Clone, Copy, Debug)]
enum Target {
    Surface(usize, Hit),
    Plane(usize),
}

/// What shading needs of a hit.
struct Frame {
    /// The hit point.
    p: DVec3,
    /// Unit shading normal, facing the incoming ray.
    n: DVec3,
    material: Material,
    /// Base colour (material or texture).
    color: DVec3,
    /// Where secondary rays start.
    origin: DVec3,
}

/// The origin of secondary rays from a surface hit at `p`, reached along
/// `dir`, where the interpolant minus iso is `f` and its world gradient `g`.
///
/// The hit is first moved onto the side the ray came from (one Newton step
/// along the gradient: a linear-method hit can lie slightly inside), then
/// `eps` further along the gradient direction. Returns `None` where the
/// gradient vanishes. The correction is capped at half a voxel (`voxel`).
pub fn spawn_origin(p: DVec3, dir: DVec3, f: f64, g: DVec3, eps: f64, voxel: f64) -> Option<DVec3> {
    let len = g.length();
    if len.is_nan() || len <= 0.0 {
        return None;
    }
    let g_hat = g / len;
    // entering the solid (f increasing along the ray): came from outside,
    // so move against the gradient until f <= 0, else along it until f > 0
    let (side, excess) = if dir.dot(g) > 0.0 { (-1.0, f.max(0.0)) } else { (1.0, (-f).max(0.0)) };
    let dist = (excess / len).min(0.5 * voxel) + eps;
    Some(p + g_hat * (side * dist))
}

/// A shaded hit: what a primary ray reports beside its colour.
struct Shaded {
    color: DVec3,
    t: f64,
    normal: DVec3,
}

/// Renders the prepared scene.
///
/// # Errors
/// [`Error::Cancelled`] if `control.cancel` was set.
pub fn render(prep: &Prepared, control: &Control) -> Result<RenderOutput> {
    let scene = prep.scene;
    let (w, h) = (scene.width, scene.height);
    let tiles_x = w.div_ceil(TILE);
    let n_tiles = (tiles_x * h.div_ceil(TILE)) as u64;
    let done = AtomicU64::new(0);
    let footprints: Vec<Option<[f64; 4]>> = (0..scene.surfaces.len()).map(|si| prep.footprint(si)).collect();
    // built per render, so its cost is part of the render time
    let build = scene.settings.shadows == ShadowMode::Fast
        && match scene.settings.shadow_bound {
            ShadowBound::On => true,
            ShadowBound::Off => false,
            ShadowBound::Auto => light_depth::worth_building(prep, &footprints),
        };
    let light_depth: Vec<Option<LightDepth>> =
        if build { scene.lights.iter().map(|l| LightDepth::build(prep, l)).collect() } else { Vec::new() };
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
            let mut out = Band { width: w, y0: by as u32 * TILE, rgb, depth: dep, normals: nor };
            let mut tracer = Tracer::new(prep, &light_depth);
            let th = TILE.min(h - out.y0);
            for tx in 0..tiles_x {
                if control.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    return Err(Error::Cancelled);
                }
                render_tile(&mut tracer, &footprints, &mut out, tx * TILE, TILE.min(w - tx * TILE), th);
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(p) = control.progress {
                    p(d, n_tiles);
                }
            }
            Ok(tracer.stats)
        })
        .collect();
    let mut stats = RenderStats {
        shadow_bound_boxes: light_depth.iter().flatten().map(|b| b.boxes).sum(),
        ..RenderStats::default()
    };
    for r in results {
        stats.add(&r?);
    }
    Ok(RenderOutput { image: Image { width: w, height: h, pixels }, depth, normals, stats })
}

/// The outputs of one band of `TILE` image rows starting at row `y0`.
struct Band<'a> {
    width: u32,
    y0: u32,
    rgb: &'a mut [[f32; 3]],
    depth: &'a mut [f32],
    normals: &'a mut [[f32; 3]],
}

impl Band<'_> {
    #[inline]
    fn set(&mut self, x: u32, y: u32, color: DVec3, t: f64, normal: DVec3) {
        let i = ((y - self.y0) * self.width + x) as usize;
        self.rgb[i] = color.as_vec3().to_array();
        self.depth[i] = t as f32;
        self.normals[i] = normal.as_vec3().to_array();
    }
}

/// Renders the `tw` × `th` pixels from column `x0` of `out`'s band.
fn render_tile(tracer: &mut Tracer, footprints: &[Option<[f64; 4]>], out: &mut Band, x0: u32, tw: u32, th: u32) {
    let scene = tracer.prep.scene;
    let s = scene.samples;
    let no_planes = scene.planes.is_empty();
    // the surfaces a camera ray through continuous pixel position (x, y) can
    // meet; a mask holds 64 surfaces, so a scene with more is not culled
    let visible = |x: f64, y: f64| -> u64 {
        if footprints.len() > 64 {
            return ALL_SURFACES;
        }
        footprints.iter().enumerate().fold(0, |m, (si, f)| match f {
            Some([fx0, fy0, fx1, fy1]) if !(x >= *fx0 && x <= *fx1 && y >= *fy0 && y <= *fy1) => m,
            _ => m | 1 << si,
        })
    };
    for y in out.y0..out.y0 + th {
        for x in x0..x0 + tw {
            let centre_mask = visible(x as f64 + 0.5, y as f64 + 0.5);
            if s == 1 {
                if centre_mask == 0 && no_planes {
                    // nothing to meet: the ray need not even be made
                    tracer.stats.primary_rays += 1;
                    out.set(x, y, scene.background, f64::INFINITY, DVec3::ZERO);
                } else {
                    let centre = scene.camera.ray(x, y, 0.5, 0.5, scene.width, scene.height);
                    let (c, (t, normal)) = tracer.primary(&centre, centre_mask);
                    out.set(x, y, c, t, normal);
                }
            } else {
                let mut sum = DVec3::ZERO;
                for sy in 0..s {
                    for sx in 0..s {
                        let (ox, oy) = ((sx as f64 + 0.5) / s as f64, (sy as f64 + 0.5) / s as f64);
                        let r = scene.camera.ray(x, y, ox, oy, scene.width, scene.height);
                        sum += tracer.primary(&r, visible(x as f64 + ox, y as f64 + oy)).0;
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

/// A `nearest` mask that searches every surface.
const ALL_SURFACES: u64 = u64::MAX;

struct Tracer<'p, 's> {
    prep: &'p Prepared<'s>,
    /// Each surface's field and world-to-index map, looked up once.
    surfaces: Vec<(Field<'p>, DAffine3)>,
    /// Scratch for the fast shadow test's exact pass, reused across rays.
    pending: Vec<shadow::Pending>,
    /// Per light, the depth bound that shortens fast shadow rays (empty: none).
    light_depth: &'p [Option<LightDepth>],
    stats: RenderStats,
}

impl<'p, 's> Tracer<'p, 's> {
    fn new(prep: &'p Prepared<'s>, light_depth: &'p [Option<LightDepth>]) -> Self {
        let scene = prep.scene;
        let surfaces = (0..scene.surfaces.len())
            .map(|si| (prep.field(si), *scene.volumes[scene.surfaces[si].volume].index_from_world()))
            .collect();
        Tracer { prep, surfaces, pending: Vec::new(), light_depth, stats: RenderStats::default() }
    }

    /// Colour of a camera ray, and (distance, normal) of its first hit.
    fn primary(&mut self, ray: &Ray, mask: u64) -> (DVec3, (f64, DVec3)) {
        self.stats.primary_rays += 1;
        match self.trace(ray, 0, mask) {
            Some(s) => {
                self.stats.primary_hits += 1;
                (s.color, (s.t, s.normal))
            }
            None => (self.prep.scene.background, (f64::INFINITY, DVec3::ZERO)),
        }
    }

    /// Distance and normal of the first hit, without shading.
    fn geometry(&mut self, ray: &Ray, mask: u64) -> (f64, DVec3) {
        match self.nearest(ray, 0.0, f64::INFINITY, mask) {
            Some((t, target)) => (t, self.surface_frame(ray, t, &target).n),
            None => (f64::INFINITY, DVec3::ZERO),
        }
    }

    /// The nearest surface or plane along `ray` in `(t_min, t_max]`; only
    /// the surfaces whose bit is set in `mask` are searched (surfaces from
    /// the 65th on always are).
    fn nearest(&mut self, ray: &Ray, t_min: f64, t_max: f64, mask: u64) -> Option<(f64, Target)> {
        let scene = self.prep.scene;
        let method = scene.settings.intersection;
        let mut best: Option<(f64, Target)> = None;
        let mut t_best = t_max;
        let mut trav = TraversalStats::default();
        for (si, (field, to_index)) in self.surfaces.iter().enumerate() {
            if si < 64 && (mask >> si) & 1 == 0 {
                continue;
            }
            let r = ray.transformed(to_index);
            if let Some(hit) = first_hit(field, &r, t_min, t_best, method, &mut trav) {
                t_best = hit.t;
                best = Some((hit.t, Target::Surface(si, hit)));
            }
        }
        self.stats.add_traversal(trav);
        for (pi, p) in scene.planes.iter().enumerate() {
            if let Some(t) = plane_hit(p, ray, t_min, t_best) {
                t_best = t;
                best = Some((t, Target::Plane(pi)));
            }
        }
        best
    }

    /// Hit point, unit normal facing the ray, material, base colour and the
    /// origin for secondary rays.
    fn surface_frame(&self, ray: &Ray, t: f64, target: &Target) -> Frame {
        let scene = self.prep.scene;
        let p = ray.at(t);
        let mut frame = match *target {
            Target::Surface(si, hit) => {
                let s = &scene.surfaces[si];
                let vol = &scene.volumes[s.volume];
                let corners = cell_corners(vol.grid(), hit.cell);
                let g_interp = trilinear_gradient(&corners, hit.local);
                let g_index = match scene.settings.normals {
                    NormalMethod::Central => interpolated_gradient(vol.grid(), hit.cell, hit.local),
                    NormalMethod::Trilinear => g_interp,
                };
                let g = *vol.normal_from_index() * g_index;
                // values above iso are inside: the outward normal is -gradient
                let n = if g.length_squared() > 0.0 { -g.normalize() } else { -ray.dir.normalize() };
                let color = match &s.texture {
                    Some(tex) => {
                        let tv = &scene.volumes[tex.volume];
                        let v = value_at(tv.grid(), tv.index_from_world().transform_point3(p));
                        let (lo, hi) = tex.range;
                        tex.colormap.lookup(if hi != lo { (v - lo) / (hi - lo) } else { 0.5 })
                    }
                    None => s.material.color,
                };
                let eps = SPAWN_OFFSET_VOXELS * vol.min_spacing_world();
                let origin = spawn_origin(
                    p,
                    ray.dir,
                    trilinear(&corners, hit.local) - s.iso,
                    *vol.normal_from_index() * g_interp,
                    eps,
                    vol.min_spacing_world(),
                )
                .unwrap_or(p);
                Frame { p, n, material: s.material, color, origin }
            }
            Target::Plane(pi) => {
                let pl = &scene.planes[pi];
                Frame { p, n: pl.normal, material: pl.material, color: plane_color(pl, p), origin: p }
            }
        };
        if frame.n.dot(ray.dir) > 0.0 {
            frame.n = -frame.n;
        }
        if frame.origin == p {
            frame.origin = p + frame.n
                * self.prep.spawn_offset(match *target {
                    Target::Surface(si, _) => Some(si),
                    Target::Plane(_) => None,
                });
        }
        frame
    }

    /// Traces `ray` recursively; `None` if it hits nothing.
    fn trace(&mut self, ray: &Ray, depth: u32, mask: u64) -> Option<Shaded> {
        let (t, target) = self.nearest(ray, 0.0, f64::INFINITY, mask)?;
        let scene = self.prep.scene;
        let Frame { n, material, color, origin, .. } = self.surface_frame(ray, t, &target);
        let to_eye = -ray.dir.normalize();
        let mut local = shade::ambient(&material, color);
        let own_surface = match target {
            Target::Surface(si, _) => Some(si),
            Target::Plane(_) => None,
        };
        for (li, light) in scene.lights.iter().enumerate() {
            let (to_light, t_max) = light.shadow_direction(origin);
            let l = to_light.normalize();
            if n.dot(l) <= 0.0 {
                continue;
            }
            if scene.settings.shadows != ShadowMode::Off
                && self.occluded(&Ray::new(origin, to_light), t_max, own_surface, Some(li))
            {
                continue;
            }
            local += shade::phong_light(&material, color, n, l, to_eye, light.color());
        }
        let r = material.reflectivity;
        let color = if r > 0.0 && depth < scene.settings.max_depth {
            self.stats.reflection_rays += 1;
            let d = ray.dir.normalize();
            let refl = Ray::new(origin, d - 2.0 * d.dot(n) * n);
            let reflected = self.trace(&refl, depth + 1, ALL_SURFACES).map_or(scene.background, |s| s.color);
            local * (1.0 - r) + reflected * r
        } else {
            local
        };
        Some(Shaded { color, t, normal: n })
    }

    /// Whether anything blocks `ray` for `t` in `(0, t_max)`; `light`: the
    /// light the ray goes to, whose depth bound may shorten the walk.
    fn occluded(&mut self, ray: &Ray, t_max: f64, own_surface: Option<usize>, light: Option<usize>) -> bool {
        self.stats.shadow_rays += 1;
        let scene = self.prep.scene;
        if scene.planes.iter().any(|p| plane_hit(p, ray, 0.0, t_max).is_some_and(|t| t < t_max)) {
            self.stats.shadow_occluded_plane += 1;
            return true;
        }
        let mut trav = TraversalStats::default();
        let result = match scene.settings.shadows {
            ShadowMode::Naive | ShadowMode::Off => {
                self.stats.shadow_exact_tests += 1;
                self.naive_occluded(ray, t_max, &mut trav)
            }
            ShadowMode::Fast => self.fast_occluded(ray, t_max, own_surface, light, &mut trav),
        };
        self.stats.add_traversal(trav);
        result
    }

    /// The naive test over every surface.
    fn naive_occluded(&self, ray: &Ray, t_max: f64, trav: &mut TraversalStats) -> bool {
        let scene = self.prep.scene;
        self.surfaces.iter().any(|(field, to_index)| {
            let r = ray.transformed(to_index);
            shadow::naive_blocked(Search::new(field, &r, scene.settings.intersection, trav), t_max)
        })
    }

    /// The paper's fast test over every surface (see [`shadow`]).
    fn fast_occluded(
        &mut self,
        ray: &Ray,
        t_max: f64,
        own_surface: Option<usize>,
        light: Option<usize>,
        trav: &mut TraversalStats,
    ) -> bool {
        let scene = self.prep.scene;
        let method = scene.settings.intersection;
        // past this, the ray meets exterior cells and empty blocks only
        let t_walk = match light.and_then(|li| self.light_depth.get(li)) {
            Some(Some(bound)) => bound.walk_limit(ray, t_max),
            _ => t_max,
        };
        if t_walk <= 0.0 {
            self.stats.shadow_lit_empty += 1;
            return false;
        }
        // each shadow ray is counted once: by what decided it
        let mut needed_exact = false;
        for si in 0..self.surfaces.len() {
            let (field, to_index) = self.surfaces[si];
            let r = ray.transformed(&to_index);
            let verdict = shadow::fast_test(
                Search::new(&field, &r, method, trav),
                t_walk,
                own_surface == Some(si),
                &mut self.pending,
            );
            match verdict {
                FastShadow::Interior => {
                    self.stats.shadow_occluded_interior += 1;
                    return true;
                }
                FastShadow::ShellHit => {
                    self.stats.shadow_occluded_shell += 1;
                    return true;
                }
                FastShadow::Empty => {}
                FastShadow::Exact { blocked } => {
                    needed_exact = true;
                    if blocked {
                        self.stats.shadow_exact_tests += 1;
                        return true;
                    }
                }
            }
        }
        if needed_exact {
            self.stats.shadow_exact_tests += 1;
        } else {
            self.stats.shadow_lit_empty += 1;
        }
        false
    }
}

/// Ray–plane intersection with `t` in `(t_min, t_max)`, honouring a finite size.
fn plane_hit(p: &Plane, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
    let denom = p.normal.dot(ray.dir);
    if denom == 0.0 {
        return None;
    }
    let t = p.normal.dot(p.point - ray.origin) / denom;
    if !(t > t_min && t < t_max) {
        return None;
    }
    if let Some((hw, hh)) = p.half_size {
        let d = ray.at(t) - p.point;
        if d.dot(p.axes.0).abs() > hw || d.dot(p.axes.1).abs() > hh {
            return None;
        }
    }
    Some(t)
}

fn plane_color(p: &Plane, at: DVec3) -> DVec3 {
    match p.checker {
        Some(c) => {
            let d = at - p.point;
            let (a, b) = ((d.dot(p.axes.0) / c.tile).floor() as i64, (d.dot(p.axes.1) / c.tile).floor() as i64);
            if (a + b).rem_euclid(2) == 0 {
                p.material.color
            } else {
                c.color
            }
        }
        None => p.material.color,
    }
}

/// Convenience: prepares and renders `scene`.
///
/// # Errors
/// As [`Prepared::new`] and [`render`].
pub fn render_scene(scene: &Scene, control: &Control) -> Result<RenderOutput> {
    render(&Prepared::new(scene)?, control)
}
