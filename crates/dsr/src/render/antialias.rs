//! Adaptive anti-aliasing (`[image] antialias = "adaptive"`): one ray per
//! pixel, then `samples × samples` stratified rays only in the pixels that
//! differ from a neighbour.
//!
//! Two passes over the whole image, each in bands of tiles across all cores:
//!
//! 1. the pixel-centre ray of every pixel: its colour, its 8-bit sRGB code,
//!    what it hit first (surface, plane or nothing), depth and normal;
//! 2. every pixel whose code differs from one of its four edge neighbours by
//!    more than [`THRESHOLD`] levels in a channel, or whose first hit is a
//!    different surface or plane (or a hit beside a miss), is refined with
//!    the sub-samples of [`Antialias::Grid`](crate::scene::Antialias) (same
//!    positions and seeds; the centre ray is reused where a sub-sample
//!    falls on it, odd `samples`) in two stages, as in Whitted's (1980)
//!    adaptive supersampling: first the grid's four corners; if those and
//!    the centre agree (one target, every channel within [`THRESHOLD`]
//!    levels) the pixel is their mean, else the rest of the grid is cast and
//!    the pixel is the grid's pixel. Depth and normals stay those of the
//!    centre ray, as in grid mode.
//!
//! Pass 2 reads only pass 1's buffers, so no tile sees a neighbour that
//! another thread is still changing: the image and the counters are bit for
//! bit the same for any thread count.
//!
//! A window of the image ([`super::render_window`]) runs pass 1 over the
//! window and a border of one pixel (inside the image), so that pass 2 sees
//! the same neighbours as in the full image: its pixels are the full
//! render's.
//!
//! Checker planes are box-filtered over each ray's footprint (the pixel's
//! cone, [`Camera::pixel_cone`](crate::scene::Camera::pixel_cone), grown
//! along the path through planar mirrors; `1/samples` of it for the rays of
//! a refined pixel), so distant floors average to grey instead of shimmering
//! ([`Plane::filtered_color_at`](crate::scene::Plane::filtered_color_at)).
//! Grid mode point-samples them, as it always has, so its images do not
//! change.
//!
//! With `samples = 1` there is nothing to refine and only the filter differs
//! from grid mode.

use super::light_depth::LightDepth;
use super::prepared::Prepared;
use super::sampling;
use super::stats::RenderStats;
use super::tracer::{Target, Tracer};
use super::{Control, Visible, Window, TILE};
use crate::image::linear_to_srgb8;
use crate::math::DVec3;
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// A pixel is refined when one of its sRGB channels differs from an edge
/// neighbour's by more than this many 8-bit levels.
pub const THRESHOLD: u8 = 12;

/// What pass 1 keeps per pixel to compare with its neighbours.
#[derive(Clone, Copy, Default)]
struct Key {
    /// sRGB code of the centre ray's colour.
    code: [u8; 3],
    /// 0: nothing hit; 1 + surface index; 1 + surfaces + plane index;
    /// then slices, then the caps of each surface.
    target: u32,
}

/// The image buffers of a render: linear RGB, depth, normals; with the counters.
pub(super) type Buffers = (Vec<[f32; 3]>, Vec<f32>, Vec<[f32; 3]>, RenderStats);

/// Renders `window` of `prep`'s image adaptively (see the module docs).
///
/// # Errors
/// [`Error::Cancelled`] if `control.cancel` was set.
pub(super) fn render(
    prep: &Prepared,
    window: Window,
    control: &Control,
    visible: &Visible,
    light_depth: &[Option<LightDepth>],
) -> Result<Buffers> {
    let scene = prep.scene();
    let (w, h, s) = (scene.width, scene.height, scene.samples);
    // pass 1's rectangle: the window and one pixel around it, in the image
    let (ex0, ey0) = (window.x0.saturating_sub(1), window.y0.saturating_sub(1));
    let (ex1, ey1) = ((window.x0 + window.width + 1).min(w), (window.y0 + window.height + 1).min(h));
    let (ew, eh) = (ex1 - ex0, ey1 - ey0);
    let (tiles_x, win_tiles_x) = (ew.div_ceil(TILE), window.width.div_ceil(TILE));
    let n_tiles = (tiles_x * eh.div_ceil(TILE)) as u64 + (win_tiles_x * window.height.div_ceil(TILE)) as u64;
    let done = AtomicU64::new(0);
    let (w0, spread) = scene.camera.pixel_cone(h);
    let (n_surfaces, n_planes) = (scene.surfaces.len() as u32, scene.planes.len() as u32);
    let n_slices = scene.slices.len() as u32;
    // 0: nothing hit; then surfaces, planes, slices and the caps of each surface
    let target_id = |target: Option<Target>| match target {
        None => 0,
        Some(Target::Surface(si, _)) => 1 + si as u32,
        Some(Target::Plane(pi)) => 1 + n_surfaces + pi as u32,
        Some(Target::Slice(k, _)) => 1 + n_surfaces + n_planes + k as u32,
        Some(Target::Cap { surface, .. }) => 1 + n_surfaces + n_planes + n_slices + surface as u32,
    };
    // a pixel no surface can reach may still show a plane or a slice
    let no_planes = scene.planes.is_empty() && scene.slices.is_empty();
    // the centre ray's seed: that of the grid's middle sub-sample (odd
    // `samples`, where pass 2 reuses it), else one of its own
    let centre_sample = if s % 2 == 1 { (s / 2) * s + s / 2 } else { s * s };
    let n = (ew * eh) as usize;
    let band = (TILE * ew) as usize;
    let tick = |control: &Control| -> Result<()> {
        if control.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Error::Cancelled);
        }
        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(p) = control.progress {
            p(d, n_tiles);
        }
        Ok(())
    };

    // Pass 1: the centre ray of every pixel
    let mut first = vec![[0f32; 3]; n];
    let mut depth = vec![0f32; n];
    let mut normals = vec![[0f32; 3]; n];
    let mut keys = vec![Key::default(); n];
    let stats1: Vec<Result<RenderStats>> = first
        .par_chunks_mut(band)
        .zip(depth.par_chunks_mut(band))
        .zip(normals.par_chunks_mut(band))
        .zip(keys.par_chunks_mut(band))
        .enumerate()
        .map(|(by, (((rgb, dep), nor), key))| {
            let mut tracer = Tracer::new(prep, light_depth);
            tracer.footprint = Some((w0, spread));
            let y0 = ey0 + by as u32 * TILE;
            for tx in 0..tiles_x {
                let x0 = ex0 + tx * TILE;
                for y in y0..(y0 + TILE).min(ey1) {
                    for x in x0..(x0 + TILE).min(ex1) {
                        let i = ((y - y0) * ew + x - ex0) as usize;
                        let mask = visible.mask(x as f64 + 0.5, y as f64 + 0.5);
                        let (c, t, normal, target) = if mask == 0 && no_planes {
                            tracer.stats.primary_rays += 1;
                            (scene.background, f64::INFINITY, DVec3::ZERO, None)
                        } else {
                            let ray = scene.camera.ray(x, y, 0.5, 0.5, w, h);
                            tracer.seed_ray(sampling::ray_seed(x, y, centre_sample));
                            tracer.primary_target_in(&ray, mask, visible.span(x, y))
                        };
                        // on a checker plane, compare the light, not the
                        // (already filtered) pattern: the colour over the
                        // filtered base colour
                        let light = match target {
                            Some(Target::Plane(pi)) if scene.planes[pi].checker.is_some() => {
                                let ray = scene.camera.ray(x, y, 0.5, 0.5, w, h);
                                let base = scene.planes[pi].filtered_color_at(ray.at(t), ray.dir, w0 + spread * t);
                                c / base.max(DVec3::splat(1e-6))
                            }
                            _ => c,
                        };
                        let c = c.as_vec3().to_array();
                        rgb[i] = c;
                        dep[i] = t as f32;
                        nor[i] = normal.as_vec3().to_array();
                        key[i] =
                            Key { code: light.as_vec3().to_array().map(linear_to_srgb8), target: target_id(target) };
                    }
                }
                tick(control)?;
            }
            Ok(tracer.stats)
        })
        .collect();
    // the window's part of pass 1 (all of it for the whole image)
    let (wx0, wy0, ww) = (window.x0, window.y0, window.width);
    let crop = |v: Vec<[f32; 3]>| -> Vec<[f32; 3]> {
        if (ew, eh) == (ww, window.height) {
            return v;
        }
        (wy0..wy0 + window.height)
            .flat_map(|y| {
                let row = ((y - ey0) * ew + wx0 - ex0) as usize;
                v[row..row + ww as usize].iter().copied()
            })
            .collect()
    };
    let cropped_depth: Vec<f32> = if (ew, eh) == (ww, window.height) {
        depth
    } else {
        (wy0..wy0 + window.height)
            .flat_map(|y| {
                let row = ((y - ey0) * ew + wx0 - ex0) as usize;
                depth[row..row + ww as usize].iter().copied()
            })
            .collect()
    };
    let (depth, normals) = (cropped_depth, crop(normals));
    let mut pixels = crop(first.clone());
    if let Some(f) = control.first_pass {
        if s > 1 && stats1.iter().all(Result::is_ok) {
            f(&crate::Image { width: ww, height: window.height, pixels: pixels.clone() });
        }
    }

    // Pass 2: refine where a pixel differs from a neighbour
    let region = Region { x0: ex0, y0: ey0, width: ew, image_width: w, image_height: h };
    let centre_reused = s % 2 == 1;
    let stats2: Vec<Result<RenderStats>> = pixels
        .par_chunks_mut((TILE * ww) as usize)
        .enumerate()
        .map(|(by, rgb)| {
            let mut tracer = Tracer::new(prep, light_depth);
            tracer.footprint = Some((w0 / s as f64, spread / s as f64));
            let y0 = wy0 + by as u32 * TILE;
            for tx in 0..win_tiles_x {
                let x0 = wx0 + tx * TILE;
                for y in y0..(y0 + TILE).min(wy0 + window.height) {
                    for x in x0..(x0 + TILE).min(wx0 + ww) {
                        if s == 1 || !differs(&keys, &region, x, y) {
                            continue;
                        }
                        tracer.stats.refined_pixels += 1;
                        let i = region.index(x, y);
                        let centre = DVec3::from(first[i].map(f64::from));
                        let mut sample = |sx: u32, sy: u32| -> (DVec3, u32) {
                            if centre_reused && sx == s / 2 && sy == s / 2 {
                                return (centre, keys[i].target);
                            }
                            let (ox, oy) = ((sx as f64 + 0.5) / s as f64, (sy as f64 + 0.5) / s as f64);
                            let r = scene.camera.ray(x, y, ox, oy, w, h);
                            tracer.seed_ray(sampling::ray_seed(x, y, sy * s + sx));
                            let (c, _, _, target) = tracer.primary_target_in(
                                &r,
                                visible.mask(x as f64 + ox, y as f64 + oy),
                                visible.span(x, y),
                            );
                            (c, target_id(target))
                        };
                        // stage 1: the grid's corners (and its centre, odd
                        // `samples`); stage 2, only where those disagree:
                        // the rest of the grid
                        let corners = [(0, 0), (s - 1, 0), (0, s - 1), (s - 1, s - 1)];
                        let mut stage: Vec<(DVec3, u32)> = corners.iter().map(|&(sx, sy)| sample(sx, sy)).collect();
                        if centre_reused {
                            stage.push((centre, keys[i].target));
                        }
                        let mut sum: DVec3 = stage.iter().map(|(c, _)| *c).sum();
                        if s == 2 || agree(&stage) {
                            sum /= stage.len() as f64;
                            rgb[((y - y0) * ww + x - wx0) as usize] = sum.as_vec3().to_array();
                            continue;
                        }
                        let mut full = 0;
                        for sy in 0..s {
                            for sx in 0..s {
                                let corner = corners.contains(&(sx, sy));
                                if corner || (centre_reused && sx == s / 2 && sy == s / 2) {
                                    continue;
                                }
                                sum += sample(sx, sy).0;
                                full = 1;
                            }
                        }
                        tracer.stats.fully_refined_pixels += full;
                        sum /= (s * s) as f64;
                        debug_assert!(sum.as_vec3().is_finite(), "pixel ({x}, {y}): colour {sum:?} is not finite");
                        rgb[((y - y0) * ww + x - wx0) as usize] = sum.as_vec3().to_array();
                    }
                }
                tick(control)?;
            }
            Ok(tracer.stats)
        })
        .collect();
    let mut stats = RenderStats::default();
    for r in stats1.into_iter().chain(stats2) {
        stats += r?;
    }
    Ok((pixels, depth, normals, stats))
}

/// Whether the first stage's samples of a refined pixel agree: one target,
/// and no channel's sRGB codes more than [`THRESHOLD`] levels apart.
fn agree(samples: &[(DVec3, u32)]) -> bool {
    let codes: Vec<[u8; 3]> = samples.iter().map(|(c, _)| c.as_vec3().to_array().map(linear_to_srgb8)).collect();
    samples.iter().all(|&(_, t)| t == samples[0].1)
        && (0..3).all(|ch| {
            let (lo, hi) = codes.iter().fold((u8::MAX, 0), |(lo, hi), c| (lo.min(c[ch]), hi.max(c[ch])));
            hi - lo <= THRESHOLD
        })
}

/// Where pass 1's buffers lie in the image: `width` columns from column
/// `x0`, rows from `y0`, of an image `image_width` × `image_height`.
struct Region {
    x0: u32,
    y0: u32,
    width: u32,
    image_width: u32,
    image_height: u32,
}

impl Region {
    /// The buffer index of image pixel `(x, y)`.
    #[inline]
    fn index(&self, x: u32, y: u32) -> usize {
        ((y - self.y0) * self.width + x - self.x0) as usize
    }
}

/// Whether image pixel `(x, y)` differs from one of its four edge
/// neighbours in the image: another first target, or a channel more than
/// [`THRESHOLD`] levels apart. `keys` covers `r`, which holds the pixel
/// and each neighbour inside the image.
#[inline]
fn differs(keys: &[Key], r: &Region, x: u32, y: u32) -> bool {
    let k = keys[r.index(x, y)];
    let apart = |o: Key| o.target != k.target || (0..3).any(|c| o.code[c].abs_diff(k.code[c]) > THRESHOLD);
    (x > 0 && apart(keys[r.index(x - 1, y)]))
        || (x + 1 < r.image_width && apart(keys[r.index(x + 1, y)]))
        || (y > 0 && apart(keys[r.index(x, y - 1)]))
        || (y + 1 < r.image_height && apart(keys[r.index(x, y + 1)]))
}
