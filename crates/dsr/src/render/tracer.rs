//! The tracer: follows one ray through the prepared scene. The nearest hit
//! over every surface (the DDA search of Jones 1997, section 3) and plane,
//! Phong shading of that hit with a shadow ray per light (section 4, the fast
//! test of [`shadow`] module), and mirror reflections up to the
//! scene's `max_depth` (section 5), followed iteratively.
//!
//! An area light (a sphere light, a sun with a disc) gets `light_samples`
//! shadow rays per shaded point, stratified over the light
//! ([`Light::sample_area`](crate::scene::Light::sample_area)); the point is
//! shaded with the light's centre direction and the radiance scaled by the
//! mean transmittance of those rays. Each is a shadow ray like a point
//! light's, so the paper's fast test decides each (an interior cell ends
//! it at once). With `ambient_occlusion`, the ambient term is scaled by
//! the mean transmittance of cosine-weighted rays about the shading normal
//! up to the AO distance, through the same test. Their sample points are
//! hashed from the camera ray's seed ([`Tracer::seed_ray`], see
//! [`sampling`]).
//!
//! Clip planes cut the surfaces of the volumes they name (the search of
//! each runs over the part of the ray its clips keep, and caps close the cut,
//! see `render::clipping`); slices are planes of data; with any
//! translucent surface or slice, camera and mirror rays composite every
//! layer they cross ([`composite`](super::composite)).
//!
//! One [`Tracer`] serves one thread: it keeps each surface's field and
//! world-to-index map, scratch space for the fast shadow test, and the work
//! counters it adds to.

use super::light_depth::LightDepth;
use super::prepared::Prepared;
use super::sampling;
use super::shadow::{self, FastShadow};
use super::stats::RenderStats;
use super::FULL_SPAN;
use crate::intersect::{
    first_hit_walked_flat_below, CornerCache, Field, Hit, Search, TraversalStats, FLAT_BOUNDED_WALK_CELLS,
    FLAT_WALK_CELLS,
};
use crate::math::{DAffine3, DVec3, Ray};
use crate::scene::slice::SliceHit;
use crate::scene::{AmbientOcclusion, Light, ShadowMode};
use crate::shade::surface::GradientCache;
use crate::shade::{self, SurfacePoint};

/// A `nearest` mask that searches every surface.
pub const ALL_SURFACES: u64 = u64::MAX;

/// What a ray hit first.
#[derive(Clone, Copy, Debug)]
pub enum Target {
    /// Surface `.0`, at the hit `.1` in its grid.
    Surface(usize, Hit),
    /// Plane `.0`.
    Plane(usize),
    /// The cut face of surface `surface` on the plane of half-space
    /// `plane` of clip `clip`.
    Cap {
        /// The surface cut.
        surface: usize,
        /// The clip.
        clip: usize,
        /// The half-space of the clip whose plane it is on.
        plane: usize,
    },
    /// Slice `.0`, where the data is `.1.value`.
    Slice(usize, SliceHit),
}

impl Target {
    /// The surface this is on (a surface hit or a cap), if any.
    #[inline]
    pub fn surface(&self) -> Option<usize> {
        match *self {
            Target::Surface(si, _) | Target::Cap { surface: si, .. } => Some(si),
            Target::Plane(_) | Target::Slice(..) => None,
        }
    }
}

/// A shaded hit: what a primary ray reports beside its colour.
#[derive(Clone, Copy, Debug)]
pub struct Shaded {
    /// Linear RGB.
    pub color: DVec3,
    /// Ray parameter of the hit.
    pub t: f64,
    /// Unit normal, facing the ray.
    pub normal: DVec3,
    /// What the ray hit first.
    pub target: Target,
}

/// A hit's shading without its reflection ([`Tracer::shade`]).
#[derive(Clone, Copy)]
pub(super) struct LocalShade {
    /// Ambient, diffuse and specular light, linear RGB.
    pub(super) local: DVec3,
    /// The material's mirror reflectivity.
    pub(super) reflectivity: f64,
    /// Unit normal, facing the ray.
    pub(super) normal: DVec3,
    /// Where secondary rays start.
    pub(super) origin: DVec3,
}

/// Traces rays through a prepared scene (one per thread).
pub struct Tracer<'p, 's> {
    pub(super) prep: &'p Prepared<'s>,
    /// Each surface's field and world-to-index map, looked up once.
    pub(super) surfaces: Vec<(Field<'p>, DAffine3)>,
    /// Per surface, the clips that cut its volume (empty: not clipped).
    pub(super) clips_of: Vec<Vec<usize>>,
    /// The surfaces that are opaque (opacity 1), as a `nearest` mask.
    pub(super) opaque_mask: u64,
    /// Whether camera rays composite translucent layers.
    pub(super) composite: bool,
    /// Per surface, whether it is clipped or translucent: its shadow test
    /// is [`Tracer::special_transmittance`](super::clipping).
    pub(super) special: Vec<bool>,
    /// Whether any surface is.
    pub(super) clipped_or_translucent: bool,
    /// Scratch for [`Tracer::composite`](super::composite): the layers
    /// along the ray, one list per reflection depth.
    pub(super) layers: Vec<Vec<(f64, Target)>>,
    /// Scratch for the layers a shadow ray crosses.
    pub(super) layers_scratch: Vec<(f64, Target)>,
    /// Scratch for the fast shadow test's exact pass, reused across rays.
    pub(super) pending: Vec<shadow::Pending>,
    /// Per light, the depth bound that shortens fast shadow rays (empty: none).
    pub(super) light_depth: &'p [Option<LightDepth>],
    /// Scratch for [`Tracer::trace`]: the local colour and reflectivity of
    /// each mirror hit along the current chain.
    chain: Vec<(DVec3, f64)>,
    /// A pixel's footprint `(w0, spread)` (see [`Camera::pixel_cone`](crate::scene::Camera::pixel_cone)):
    /// with `Some`, checker planes are box-filtered over it (adaptive
    /// anti-aliasing); `None`: point-sampled.
    pub footprint: Option<(f64, f64)>,
    /// The current camera ray's seed ([`Tracer::seed_ray`]).
    seed: u64,
    /// The hits shaded since the seed was set: with the seed, the key of
    /// a hit's sample points.
    shaded: u64,
    /// The cells shaded last, with their corner gradients.
    gradient_cache: GradientCache,
    /// The cells tested last, with their corner values.
    corner_cache: CornerCache,
    /// The work done so far.
    pub stats: RenderStats,
}

impl<'p, 's> Tracer<'p, 's> {
    /// A tracer over `prep`, with the lights' depth bounds (may be empty).
    pub fn new(prep: &'p Prepared<'s>, light_depth: &'p [Option<LightDepth>]) -> Self {
        let scene = prep.scene();
        let surfaces = (0..scene.surfaces.len())
            .map(|si| (prep.field(si), *scene.volumes[scene.surfaces[si].volume].index_from_world()))
            .collect();
        // typed: `.zip(&clips_of)` below cannot infer it once dicom-object's
        // `IntoIterator for &FileDicomObject<_>` is in the crate graph
        let clips_of: Vec<Vec<usize>> = scene
            .surfaces
            .iter()
            .map(|s| (0..scene.clips.len()).filter(|&ci| scene.clips[ci].cuts(s.volume)).collect())
            .collect();
        let opaque_mask = scene.surfaces.iter().enumerate().fold(u64::MAX, |m, (si, s)| {
            if si < 64 && s.opacity < 1.0 {
                m & !(1 << si)
            } else {
                m
            }
        });
        let special: Vec<bool> = scene
            .surfaces
            .iter()
            .zip(&clips_of)
            .map(|(s, c): (_, &Vec<usize>)| s.opacity < 1.0 || !c.is_empty())
            .collect();
        Tracer {
            prep,
            surfaces,
            clipped_or_translucent: special.contains(&true),
            special,
            clips_of,
            opaque_mask,
            composite: scene.has_translucency(),
            layers: Vec::new(),
            layers_scratch: Vec::new(),
            pending: Vec::new(),
            light_depth,
            chain: Vec::new(),
            footprint: None,
            seed: 0,
            shaded: 0,
            gradient_cache: GradientCache::default(),
            corner_cache: CornerCache::default(),
            stats: RenderStats::default(),
        }
    }

    /// Seeds the sample points of soft shadows and ambient occlusion for
    /// the next camera ray (and its reflections and layers), from its
    /// pixel and sub-sample ([`sampling::ray_seed`]); the render loops call
    /// it before each camera ray, so images do not depend on the thread
    /// that renders a pixel.
    #[inline]
    pub fn seed_ray(&mut self, seed: u64) {
        self.seed = seed;
        self.shaded = 0;
    }

    /// The scene traced.
    #[inline]
    pub fn scene(&self) -> &'s crate::scene::Scene {
        self.prep.scene()
    }

    /// Colour of a camera ray, and (distance, normal) of its first hit.
    pub fn primary(&mut self, ray: &Ray, mask: u64) -> (DVec3, (f64, DVec3)) {
        self.primary_in(ray, mask, FULL_SPAN)
    }

    /// As [`Tracer::primary`], searching the opaque unclipped surfaces over
    /// `span` of `t` only (see [`camera_bound`](super::camera_bound)): the
    /// camera bound's interval for the ray's pixel, outside of which it
    /// meets no surface.
    pub fn primary_in(&mut self, ray: &Ray, mask: u64, span: (f64, f64)) -> (DVec3, (f64, DVec3)) {
        self.stats.primary_rays += 1;
        let shaded = if self.composite { self.composite(ray, 0, mask, 0.0) } else { self.trace_in(ray, 0, mask, span) };
        match shaded {
            Some(s) => {
                self.stats.primary_hits += 1;
                (s.color, (s.t, s.normal))
            }
            None => (self.prep.scene().background, (f64::INFINITY, DVec3::ZERO)),
        }
    }

    /// As [`Tracer::primary`], with what the ray hit first (`None`: nothing).
    pub fn primary_target(&mut self, ray: &Ray, mask: u64) -> (DVec3, f64, DVec3, Option<Target>) {
        self.primary_target_in(ray, mask, FULL_SPAN)
    }

    /// As [`Tracer::primary_target`] over `span` (see [`Tracer::primary_in`]).
    pub fn primary_target_in(&mut self, ray: &Ray, mask: u64, span: (f64, f64)) -> (DVec3, f64, DVec3, Option<Target>) {
        self.stats.primary_rays += 1;
        let shaded = if self.composite { self.composite(ray, 0, mask, 0.0) } else { self.trace_in(ray, 0, mask, span) };
        match shaded {
            Some(s) => {
                self.stats.primary_hits += 1;
                (s.color, s.t, s.normal, Some(s.target))
            }
            None => (self.prep.scene().background, f64::INFINITY, DVec3::ZERO, None),
        }
    }

    /// Distance and normal of the first hit, without shading.
    pub fn geometry(&mut self, ray: &Ray, mask: u64) -> (f64, DVec3) {
        match self.nearest(ray, 0.0, f64::INFINITY, mask) {
            Some((t, target)) => (t, self.surface_point(ray, t, &target).normal),
            None => (f64::INFINITY, DVec3::ZERO),
        }
    }

    /// The nearest surface, cap, plane or opaque slice along `ray` in
    /// `(t_min, t_max]`; only the surfaces whose bit is set in `mask` are
    /// searched (surfaces from the 65th on always are). Translucent slices
    /// are left to [`composite`](super::composite).
    pub fn nearest(&mut self, ray: &Ray, t_min: f64, t_max: f64, mask: u64) -> Option<(f64, Target)> {
        self.nearest_in(ray, t_min, t_max, mask, FULL_SPAN)
    }

    /// As [`Tracer::nearest`], with the opaque unclipped surfaces searched
    /// over `span` only (see [`Tracer::primary_in`]).
    #[inline(always)]
    fn nearest_in(&mut self, ray: &Ray, t_min: f64, t_max: f64, mask: u64, span: (f64, f64)) -> Option<(f64, Target)> {
        let scene = self.prep.scene();
        let method = scene.settings.intersection;
        let mut best: Option<(f64, Target)> = None;
        let mut t_best = t_max;
        let mut trav = TraversalStats::default();
        for (si, ((field, to_index), clips)) in self.surfaces.iter().zip(&self.clips_of).enumerate() {
            if si < 64 && (mask >> si) & 1 == 0 {
                continue;
            }
            if clips.is_empty() {
                let r = ray.transformed(to_index);
                // a span from the camera bound starts at the data
                let flat = if span == FULL_SPAN { FLAT_WALK_CELLS } else { FLAT_BOUNDED_WALK_CELLS };
                let span = (t_min.max(span.0), t_best.min(span.1));
                let search = Search::new(field, &r, method, &mut trav).with_corner_cache(&mut self.corner_cache);
                if let Some(hit) = first_hit_walked_flat_below(search, span, flat) {
                    t_best = hit.t;
                    best = Some((hit.t, Target::Surface(si, hit)));
                }
            } else if let Some((t, target)) = self.first_clipped(si, ray, t_min, t_best, &mut trav) {
                t_best = t;
                best = Some((t, target));
            }
        }
        self.stats.add_traversal(trav);
        for (pi, p) in scene.planes.iter().enumerate() {
            if let Some(t) = p.hit(ray, t_min, t_best) {
                t_best = t;
                best = Some((t, Target::Plane(pi)));
            }
        }
        if !scene.slices.is_empty() {
            self.nearest_slice(ray, t_min, t_best, &mut best);
        }
        best
    }

    /// [`Tracer::surface_point`] of a cap (out of line, as is
    /// [`Tracer::slice_point`]: the common hits stay small).
    #[inline(never)]
    fn cap_point(&self, ray: &Ray, t: f64, surface: usize, clip: usize, plane: usize) -> SurfacePoint {
        let offset = self.prep.spawn_offset(Some(surface));
        SurfacePoint::on_cap(self.prep.scene(), surface, clip, plane, ray, t, offset)
    }

    /// [`Tracer::surface_point`] of slice `k`, hit at `h`.
    #[inline(never)]
    fn slice_point(&self, ray: &Ray, t: f64, k: usize, h: SliceHit) -> SurfacePoint {
        let scene = self.prep.scene();
        let offset =
            crate::shade::surface::SPAWN_OFFSET_VOXELS * scene.volumes[scene.slices[k].volume].min_spacing_world();
        SurfacePoint::on_slice(scene, k, ray, t, h.value, offset)
    }

    /// The nearest opaque slice in `(t_min, t_max)`, into `best`.
    #[inline(never)]
    fn nearest_slice(&self, ray: &Ray, t_min: f64, mut t_max: f64, best: &mut Option<(f64, Target)>) {
        let scene = self.prep.scene();
        for (k, sl) in scene.slices.iter().enumerate() {
            if sl.opacity < 1.0 {
                continue;
            }
            if let Some(h) = sl.hit(&scene.volumes[sl.volume], ray, t_min, t_max) {
                t_max = h.t;
                *best = Some((h.t, Target::Slice(k, h)));
            }
        }
    }

    /// The shading frame of the hit at `t` on `target` (see [`SurfacePoint`]).
    #[inline]
    pub fn surface_point(&mut self, ray: &Ray, t: f64, target: &Target) -> SurfacePoint {
        let scene = self.prep.scene();
        match *target {
            Target::Surface(si, hit) => SurfacePoint::on_volume(scene, si, ray, t, &hit, &mut self.gradient_cache),
            Target::Plane(pi) => SurfacePoint::on_plane(ray, t, &scene.planes[pi], self.prep.spawn_offset(None)),
            Target::Cap { surface, clip, plane } => self.cap_point(ray, t, surface, clip, plane),
            Target::Slice(k, h) => self.slice_point(ray, t, k, h),
        }
    }

    /// Traces `ray` and its mirror reflections; `None` if it hits nothing.
    /// `depth` is the number of bounces already made to reach `ray` (0 for
    /// a camera ray): at most `max_depth - depth` more are followed.
    ///
    /// Reflection is iterative, not recursive, so no `max_depth` can
    /// exhaust the stack: the chain of hits is walked forwards, each hit's
    /// local colour and reflectivity kept, and the colour folded backwards
    /// from the last hit (or the background the last ray escapes to) as
    /// `local * (1 - r) + reflected * r`, the same arithmetic in the same
    /// order as a recursive tracer, so the image is bit for bit the same.
    pub fn trace(&mut self, ray: &Ray, depth: u32, mask: u64) -> Option<Shaded> {
        self.trace_in(ray, depth, mask, FULL_SPAN)
    }

    /// As [`Tracer::trace`], with `ray`'s own search over `span` (see
    /// [`Tracer::primary_in`]; its reflections search in full).
    #[inline(always)]
    fn trace_in(&mut self, ray: &Ray, depth: u32, mask: u64, span: (f64, f64)) -> Option<Shaded> {
        let (t, target) = self.nearest_in(ray, 0.0, f64::INFINITY, mask, span)?;
        let max_depth = self.prep.scene().settings.max_depth;
        let first = self.shade(ray, t, &target, 0.0);
        if !(first.reflectivity > 0.0 && depth < max_depth) {
            return Some(Shaded { color: first.local, t, normal: first.normal, target });
        }
        // the chain of mirror hits, reused across rays
        let mut chain = std::mem::take(&mut self.chain);
        chain.clear();
        chain.push((first.local, first.reflectivity));
        let (mut ray, mut hit, mut depth) = (*ray, first, depth);
        let (first_t, first_target, mut travelled) = (t, target, t);
        let last = loop {
            self.stats.reflection_rays += 1;
            depth += 1;
            let d = ray.dir.normalize();
            ray = Ray::new(hit.origin, d - 2.0 * d.dot(hit.normal) * hit.normal);
            let Some((t, target)) = self.nearest(&ray, 0.0, f64::INFINITY, ALL_SURFACES) else {
                break self.prep.scene().background;
            };
            hit = self.shade(&ray, t, &target, travelled);
            travelled += t;
            if !(hit.reflectivity > 0.0 && depth < max_depth) {
                break hit.local;
            }
            chain.push((hit.local, hit.reflectivity));
        };
        let color = chain.iter().rev().fold(last, |reflected, &(local, r)| local * (1.0 - r) + reflected * r);
        self.chain = chain;
        Some(Shaded { color, t: first_t, normal: first.normal, target: first_target })
    }

    /// The local shading of the hit at `t` on `target` along `ray`:
    /// ambient, and diffuse and specular terms of each light that is not
    /// shadowed, without the mirror term. `travelled`: the path length
    /// from the eye to `ray`'s origin (for the footprint filter). Always
    /// inlined: as a call it cost a camera ray some 17 instructions
    /// (callgrind, hydrogen 512²).
    #[inline(always)]
    pub(super) fn shade(&mut self, ray: &Ray, t: f64, target: &Target, travelled: f64) -> LocalShade {
        let scene = self.prep.scene();
        let SurfacePoint { normal: n, material, mut color, spawn: origin, shadow_spawn, position } =
            self.surface_point(ray, t, target);
        if let Target::Slice(k, _) = *target {
            if !scene.slices[k].lit {
                // a slice shows the data as it is
                return LocalShade { local: color, reflectivity: 0.0, normal: n, origin };
            }
        }
        if let (Some((w0, spread)), Target::Plane(pi)) = (self.footprint, *target) {
            color = scene.planes[pi].filtered_color_at(position, ray.dir, w0 + spread * (travelled + t));
        }
        let to_eye = -ray.dir.normalize();
        let mut local = shade::ambient(&material, color);
        // a cap is left through the removed side: not in its surface's shell
        let own_surface = match *target {
            Target::Surface(si, _) => Some(si),
            _ => None,
        };
        // the key of this hit's sample points
        let key = sampling::mix(self.seed, self.shaded);
        self.shaded += 1;
        if let Some(ao) = scene.settings.ambient_occlusion {
            if local != DVec3::ZERO {
                local *= self.ambient_visibility(shadow_spawn, n, own_surface, ao, key);
            }
        }
        for (li, light) in scene.lights.iter().enumerate() {
            let s = light.sample(origin);
            if n.dot(s.direction) <= 0.0 {
                continue;
            }
            // the ray along the unnormalised `to_light` (see `LightSample`),
            // from the terminator-offset origin where there is one (as are
            // the rays to area lights and the occlusion rays)
            let lit = if scene.settings.shadows == ShadowMode::Off {
                1.0
            } else if light.is_area() {
                self.area_transmittance(light, li, shadow_spawn, own_surface, sampling::mix(key, li as u64))
            } else if shadow_spawn == origin {
                self.transmittance(&Ray::new(origin, s.to_light), s.t_max, own_surface, Some(li))
            } else {
                let o = light.sample(shadow_spawn);
                self.transmittance(&Ray::new(shadow_spawn, o.to_light), o.t_max, own_surface, Some(li))
            };
            if lit == 0.0 {
                continue;
            }
            let radiance = if lit == 1.0 { s.radiance } else { s.radiance * lit };
            local += shade::phong_light(&material, color, n, s.direction, to_eye, radiance);
        }
        LocalShade { local, reflectivity: material.reflectivity, normal: n, origin }
    }

    /// The mean transmittance of `light_samples` shadow rays from `origin`
    /// to points of area light `light` (number `li`), stratified over it
    /// with the lattice `key` shifts ([`sampling::lattice_point`]).
    #[inline(never)]
    fn area_transmittance(
        &mut self,
        light: &Light,
        li: usize,
        origin: DVec3,
        own_surface: Option<usize>,
        key: u64,
    ) -> f64 {
        let n = self.prep.scene().settings.light_samples;
        let mut sum = 0.0;
        for i in 0..n {
            let s = light.sample_area(origin, sampling::lattice_point(key, i, n));
            sum += self.transmittance(&Ray::new(origin, s.to_light), s.t_max, own_surface, Some(li));
        }
        sum / n as f64
    }

    /// The fraction of ambient light that reaches `origin` (normal `n`):
    /// the mean transmittance of `ao.samples` cosine-weighted rays about
    /// `n`, each `ao.distance` long (the ray `origin + t·d·distance`,
    /// `t` in `(0, 1)`, as a point light's shadow ray). They take the
    /// shadow test (in `fast` mode the paper's: an interior cell ends a ray
    /// at once) but count as [`RenderStats::ao_rays`], not shadow rays.
    #[inline(never)]
    fn ambient_visibility(
        &mut self,
        origin: DVec3,
        n: DVec3,
        own_surface: Option<usize>,
        ao: AmbientOcclusion,
        key: u64,
    ) -> f64 {
        let before = self.stats;
        // a key of its own, apart from the lights' (mixed with their index)
        let key = sampling::mix(key, u64::MAX);
        let mut sum = 0.0;
        for i in 0..ao.samples {
            let d = sampling::cosine_direction(n, sampling::lattice_point(key, i, ao.samples));
            sum += self.transmittance(&Ray::new(origin, d * ao.distance), 1.0, own_surface, None);
        }
        self.stats.restore_shadow_counters(&before);
        self.stats.ao_rays += u64::from(ao.samples);
        sum / ao.samples as f64
    }

    /// Whether anything blocks `ray` for `t` in `(0, t_max)` completely
    /// (see [`Tracer::transmittance`]).
    pub fn occluded(&mut self, ray: &Ray, t_max: f64, own_surface: Option<usize>, light: Option<usize>) -> bool {
        self.transmittance(ray, t_max, own_surface, light) == 0.0
    }

    /// The fraction of light that passes along `ray` for `t` in
    /// `(0, t_max)`: 0 if a plane, an opaque surface (or its cap) or an
    /// opaque shadow-casting slice blocks it, else the product of `1 − α`
    /// over the crossings of translucent surfaces and slices (1: nothing in
    /// the way). `own_surface`: the surface the ray leaves; `light`: the
    /// light it goes to, whose depth bound may shorten the walk.
    pub fn transmittance(&mut self, ray: &Ray, t_max: f64, own_surface: Option<usize>, light: Option<usize>) -> f64 {
        self.stats.shadow_rays += 1;
        let scene = self.prep.scene();
        if scene.planes.iter().any(|p| p.hit(ray, 0.0, t_max).is_some_and(|t| t < t_max)) {
            self.stats.shadow_occluded_plane += 1;
            return 0.0;
        }
        let mut through = 1.0;
        for sl in scene.slices.iter().filter(|s| s.shadows) {
            if sl.hit(&scene.volumes[sl.volume], ray, 0.0, t_max).is_some() {
                through *= 1.0 - sl.opacity;
            }
        }
        if through == 0.0 {
            self.stats.shadow_occluded_plane += 1;
            return 0.0;
        }
        let mut trav = TraversalStats::default();
        let blocked = match scene.settings.shadows {
            ShadowMode::Naive | ShadowMode::Off => {
                self.stats.shadow_exact_tests += 1;
                self.naive_occluded(ray, t_max, &mut trav)
            }
            ShadowMode::Fast => self.fast_occluded(ray, t_max, own_surface, light, &mut trav),
        };
        if !blocked && self.clipped_or_translucent {
            through *= self.special_transmittance(ray, t_max, own_surface, light, &mut trav);
        }
        self.stats.add_traversal(trav);
        if blocked || through == 0.0 {
            return 0.0;
        }
        if through < 1.0 {
            self.stats.shadow_attenuated += 1;
        }
        through
    }

    /// The naive test over every opaque unclipped surface.
    fn naive_occluded(&self, ray: &Ray, t_max: f64, trav: &mut TraversalStats) -> bool {
        let method = self.prep.scene().settings.intersection;
        self.surfaces.iter().zip(&self.special).any(|((field, to_index), &special)| {
            let r = ray.transformed(to_index);
            !special && shadow::naive_blocked(Search::new(field, &r, method, trav), 0.0, t_max)
        })
    }

    /// The paper's fast test over every opaque unclipped surface (see [`shadow`]).
    fn fast_occluded(
        &mut self,
        ray: &Ray,
        t_max: f64,
        own_surface: Option<usize>,
        light: Option<usize>,
        trav: &mut TraversalStats,
    ) -> bool {
        let method = self.prep.scene().settings.intersection;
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
            if self.special[si] {
                continue;
            }
            let (field, to_index) = self.surfaces[si];
            let r = ray.transformed(&to_index);
            let search = Search::new(&field, &r, method, trav).with_corner_cache(&mut self.corner_cache);
            let verdict = shadow::fast_test(search, 0.0, t_walk, own_surface == Some(si), &mut self.pending);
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
