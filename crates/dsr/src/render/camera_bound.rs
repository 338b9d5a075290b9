//! Per-pixel bounds of where camera rays can meet a surface: each camera
//! ray starts its walk where the data is, not where the active box begins
//! (issue 20; beyond the paper).
//!
//! # Why
//! On a framed view of the hydrogen atom (`examples/hydrogen_framed.toml`)
//! a camera ray that hits walks some ten cells and a run of empty blocks
//! before its first transverse cell, and a ray that misses walks the whole
//! active box; both cost more than the cell test that finds the hit.
//!
//! # What
//! Once per render, every group of `GROUP`³ cells (single cells where a
//! cell looks large: `FINE_RAYS_PER_CELL`) holding a cell that is
//! not exterior is rasterised conservatively into the image: its box,
//! grown by `GROW_CELLS`, is projected with [`Camera::footprint`]
//! (which holds every continuous pixel position whose ray meets it), and
//! each pixel of that rectangle keeps the least `t` at which a camera ray
//! can reach the box (the distance from the eye to the world box around
//! it; orthographic: the least depth of its corners) and the greatest `t`
//! at which it can leave it (the farthest corner). A pixel no group
//! touches is background for every surface; any other pixel's rays search
//! the surfaces over `[lo, hi]` only. The cells rasterised are every
//! transverse and no-data cell, the interior cells on the grid's faces
//! and, when camera rays may start inside a grid (the eye inside its box,
//! or any orthographic camera whose image plane cuts it), every interior
//! cell.
//!
//! # Why no pixel changes
//! A ray from outside the cells that are not exterior reaches an interior
//! cell only through a transverse (or no-data) cell, or through a grid
//! face: cells next to each other share a corner, and an interior cell
//! (every corner above iso) never shares one with an exterior cell (every
//! corner at most iso). So every cell a camera ray can stop in, or change
//! its state in, lies in a rasterised group, and the part of the ray
//! before `lo` crosses exterior cells and empty blocks only, at least
//! `GROW_CELLS` from any other cell (so rounding of the start point cannot
//! put the walk in one). A walk started there reaches its first transverse
//! cell in the same state as the full walk: the ray's entry state is
//! "outside" either way, and the DDA computes each boundary's `t` from the
//! boundary's coordinate alone ([`crate::traverse::Dda`]), so the spans of
//! the cells that matter are the same to the bit. Past `hi` there is
//! nothing to meet. The tests render scenes with the bound on and off and
//! compare the images bit for bit (`tests/camera_bound.rs`).

use super::prepared::Prepared;
use crate::classify::CellClasses;
use crate::math::{box_corners, DAffine3, DVec3};
use crate::scene::{Camera, Projection, Scene};
use rayon::prelude::*;

/// Edge, in cells, of the groups rasterised where a cell looks small.
const GROUP: usize = 2;

/// Camera rays across one cell (its projected width in pixels, times
/// samples per pixel along an axis) from which single cells are rasterised
/// instead of `GROUP`³ groups: the bound gets tighter, so a ray starts
/// nearer its first transverse cell, at the price of about four times the
/// boxes. Measured with callgrind on the framed hydrogen
/// (docs/benchmarks.md), where a cell at the volume's centre is 6.9 rays
/// across at 512² (groups better by 1.6%), 10.3 at 768² (single cells
/// better by 3.2%) and 13.7 at 1024² (better by 6.0%).
const FINE_RAYS_PER_CELL: f64 = 8.0;

/// How far, in cells, each group's box is grown before it is projected:
/// far above the rounding of a ray's index-space point (about 1e-13 of the
/// coordinates), far below a cell.
const GROW_CELLS: f64 = 1e-3;

/// Rows of pixels per band of the parallel rasterisation.
const BAND_ROWS: usize = 16;

/// Per pixel, the interval of `t` outside which no camera ray through that
/// pixel meets a surface (see the module docs).
#[derive(Debug)]
pub struct CameraBound {
    width: usize,
    /// Per pixel, row-major: the least `t` (rounded down), `inf` where no
    /// group projects.
    lo: Vec<f32>,
    /// The greatest `t` (rounded up), `-inf` where no group projects.
    hi: Vec<f32>,
    /// Boxes rasterised (groups of cells).
    pub boxes: u64,
}

/// One group's box, projected: the pixel rectangle `[x0, x1) × [y0, y1)`
/// and the `t` interval.
#[derive(Clone, Copy, Debug)]
struct Splat {
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
    lo: f32,
    hi: f32,
}

impl CameraBound {
    /// The bound of `prep`'s camera over its surfaces (`None`: a scene
    /// with no surface to see, where the footprint cull already does all).
    pub fn build(prep: &Prepared) -> Option<Self> {
        let scene = prep.scene();
        let (w, h) = (scene.width as usize, scene.height as usize);
        let mut splats = Vec::new();
        let mut any = false;
        for (si, classes) in prep.distinct_classes() {
            let Some(walk_box) = prep.walk_box(si) else { continue };
            any = true;
            let vol = &scene.volumes[scene.surfaces[si].volume];
            let m = vol.world_from_index();
            let all_interior = rays_may_start_inside(&scene.camera, m, classes.cell_dims());
            // the group's edge a constant in each instance (no divisions)
            splats.extend(if fine_cells(scene, m, walk_box) {
                group_splats::<1>(scene, classes, m, walk_box, all_interior)
            } else {
                group_splats::<GROUP>(scene, classes, m, walk_box, all_interior)
            });
        }
        if !any {
            return None;
        }
        let boxes = splats.len() as u64;
        // each splat into the bands of rows it covers
        let n_bands = h.div_ceil(BAND_ROWS);
        let mut bands: Vec<Vec<u32>> = vec![Vec::new(); n_bands];
        for (i, s) in splats.iter().enumerate() {
            for band in bands.iter_mut().take((s.y1 as usize).div_ceil(BAND_ROWS)).skip(s.y0 as usize / BAND_ROWS) {
                band.push(i as u32);
            }
        }
        let mut lo = vec![f32::INFINITY; w * h];
        let mut hi = vec![f32::NEG_INFINITY; w * h];
        lo.par_chunks_mut(BAND_ROWS * w).zip(hi.par_chunks_mut(BAND_ROWS * w)).zip(&bands).enumerate().for_each(
            |(b, ((lo, hi), band))| {
                let y_band = (b * BAND_ROWS) as u32;
                let rows = (lo.len() / w) as u32;
                for &i in band {
                    let s = splats[i as usize];
                    for y in s.y0.max(y_band)..s.y1.min(y_band + rows) {
                        let row = (y - y_band) as usize * w;
                        let (x0, x1) = (row + s.x0 as usize, row + s.x1 as usize);
                        // comparisons, not f32::min/max (no NaN here), so
                        // that the loops vectorise
                        for v in &mut lo[x0..x1] {
                            *v = if s.lo < *v { s.lo } else { *v };
                        }
                        for v in &mut hi[x0..x1] {
                            *v = if s.hi > *v { s.hi } else { *v };
                        }
                    }
                }
            },
        );
        Some(CameraBound { width: w, lo, hi, boxes })
    }

    /// The interval of `t` over which camera rays through pixel `(x, y)`
    /// (any sub-pixel position) may meet a surface; empty (`lo > hi`)
    /// where they meet none.
    #[inline(always)]
    pub fn span(&self, x: u32, y: u32) -> (f64, f64) {
        let i = y as usize * self.width + x as usize;
        (self.lo[i] as f64, self.hi[i] as f64)
    }

    /// Whether no camera ray through pixel `(x, y)` meets a surface.
    #[inline(always)]
    pub fn is_empty(&self, x: u32, y: u32) -> bool {
        self.lo[y as usize * self.width + x as usize] == f32::INFINITY
    }
}

/// Whether the bound is likely to pay: when the cells to rasterise
/// (transverse ones, about four to a group) are no more than eight times
/// the camera rays (each group costs some 200 instructions, and a ray it
/// spares a walk saves several hundred to a few thousand).
pub fn worth_building(prep: &Prepared) -> bool {
    let scene = prep.scene();
    let rays = scene.width as f64 * scene.height as f64 * (scene.samples * scene.samples) as f64;
    let cells: u64 = prep.distinct_classes().iter().map(|(_, c)| c.counts().0 + c.no_data_count()).sum();
    (cells as f64) <= 8.0 * rays
}

/// Whether a camera ray may start inside the grid box of `cell_dims` cells
/// (placed by `m`): a perspective eye inside the world box around it
/// (grown by a cell), or an orthographic image plane with a grid corner
/// behind it.
fn rays_may_start_inside(camera: &Camera, m: &DAffine3, cell_dims: [usize; 3]) -> bool {
    let hi = DVec3::new(cell_dims[0] as f64, cell_dims[1] as f64, cell_dims[2] as f64);
    let corners = box_corners(DVec3::splat(-1.0), hi + 1.0).map(|c| m.transform_point3(c));
    match camera.projection() {
        Projection::Perspective { .. } => {
            let (lo, hi) = world_box(&corners);
            let e = camera.eye();
            !(e.cmplt(lo).any() || e.cmpgt(hi).any())
        }
        Projection::Orthographic { .. } => !corners.iter().all(|c| (*c - camera.eye()).dot(camera.forward()) > 0.0),
    }
}

/// Whether the cells of a surface whose walk box is `walk_box` (placed by
/// `m`) are rasterised one by one rather than in groups, here and in the
/// lights' depth bounds ([`super::light_depth`]): where a cell at the
/// walk box's centre is at least [`FINE_RAYS_PER_CELL`] camera rays across.
pub(crate) fn fine_cells(scene: &Scene, m: &DAffine3, walk_box: [DVec3; 2]) -> bool {
    rays_per_cell(scene, m, walk_box) >= FINE_RAYS_PER_CELL
}

/// How many camera rays cross a cell at the centre of `walk_box` (placed
/// by `m`) along the image's axes: its projected width in pixels, times
/// the samples per pixel along an axis (0 where it does not project).
fn rays_per_cell(scene: &Scene, m: &DAffine3, walk_box: [DVec3; 2]) -> f64 {
    let lo = ((walk_box[0] + walk_box[1]) * 0.5).floor();
    let corners = box_corners(lo, lo + 1.0).map(|c| m.transform_point3(c));
    // the footprint has a margin of a pixel on each side
    let px = match scene.camera.footprint(&corners, scene.width, scene.height) {
        Some([x0, y0, x1, y1]) => ((x1 - x0).max(y1 - y0) - 2.0).max(0.0),
        None => 0.0,
    };
    px * scene.samples as f64
}

/// The world box around `points`.
fn world_box(points: &[DVec3]) -> (DVec3, DVec3) {
    points.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}

/// The projected boxes of the groups of `G`³ cells of `classes` inside
/// `walk_box` that hold a transverse or no-data cell, or an interior cell
/// on the grid's face (any interior cell with `all_interior`).
fn group_splats<const G: usize>(
    scene: &Scene,
    classes: &CellClasses,
    m: &DAffine3,
    walk_box: [DVec3; 2],
    all_interior: bool,
) -> Vec<Splat> {
    let cd = classes.cell_dims();
    let c0: [usize; 3] = std::array::from_fn(|a| (walk_box[0][a].max(0.0) as usize).min(cd[a]));
    let c1: [usize; 3] = std::array::from_fn(|a| (walk_box[1][a].ceil().max(0.0) as usize).min(cd[a]));
    let (g0, g1) = (c0.map(|c| c / G), c1.map(|c| c.div_ceil(G)));
    let on_face = |a: usize, c: usize| c == 0 || c + 1 == cd[a];
    (g0[2]..g1[2].max(g0[2]))
        .into_par_iter()
        .flat_map_iter(|gz| {
            let mut out = Vec::new();
            let mut marked = vec![false; cd[0].div_ceil(G)];
            for gy in g0[1]..g1[1] {
                let (mut first, mut last) = (usize::MAX, 0);
                for z in gz * G..((gz + 1) * G).min(cd[2]) {
                    for y in gy * G..((gy + 1) * G).min(cd[1]) {
                        let mut mark = |x: usize| {
                            marked[x / G] = true;
                            (first, last) = (first.min(x / G), last.max(x / G));
                        };
                        classes.transverse_or_no_data_in_row(y, z).for_each(&mut mark);
                        if all_interior || on_face(1, y) || on_face(2, z) {
                            classes.interior_in_row(y, z).for_each(&mut mark);
                        } else {
                            for x in [0, cd[0] - 1] {
                                if classes.is_interior(classes.cell_index([x, y, z])) {
                                    mark(x);
                                }
                            }
                        }
                    }
                }
                for gx in first..last.saturating_add(1).min(marked.len()) {
                    if std::mem::replace(&mut marked[gx], false) {
                        let lo = [gx, gy, gz].map(|g| g * G);
                        let hi: [usize; 3] = std::array::from_fn(|a| (lo[a] + G).min(cd[a]));
                        out.extend(splat(scene, m, lo, hi));
                    }
                }
            }
            out
        })
        .collect()
}

/// The projection of the cells `lo..hi` (placed by `m`), grown by
/// `GROW_CELLS`; `None` where it covers no pixel. Inlined into both
/// instances of [`group_splats`], as it was into the one before.
#[inline(always)]
fn splat(scene: &Scene, m: &DAffine3, lo: [usize; 3], hi: [usize; 3]) -> Option<Splat> {
    let f = |v: [usize; 3]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
    let corners = box_corners(f(lo) - GROW_CELLS, f(hi) + GROW_CELLS).map(|c| m.transform_point3(c));
    let camera = &scene.camera;
    let (w, h) = (scene.width, scene.height);
    let (t_lo, t_hi) = match camera.projection() {
        // a camera ray goes forwards (its direction has a positive forward
        // part): a box wholly behind the eye's plane is never met
        Projection::Perspective { .. } if corners.iter().all(|c| (*c - camera.eye()).dot(camera.forward()) <= 0.0) => {
            return None
        }
        Projection::Perspective { .. } => {
            // the eye's distance to the world box around the corners, and
            // to the farthest corner (camera rays have unit direction)
            let (b_lo, b_hi) = world_box(&corners);
            let e = camera.eye();
            let near = (b_lo - e).max(e - b_hi).max(DVec3::ZERO).length();
            let far = corners.iter().map(|c| (*c - e).length()).fold(0.0, f64::max);
            (near, far)
        }
        Projection::Orthographic { .. } => {
            let z = corners.map(|c| (c - camera.eye()).dot(camera.forward()));
            (z.iter().copied().fold(f64::INFINITY, f64::min), z.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        }
    };
    if t_hi.is_nan() || t_hi < 0.0 {
        return None;
    }
    // without a footprint (a corner at or behind the eye): every pixel
    let [fx0, fy0, fx1, fy1] = camera.footprint(&corners, w, h).unwrap_or([0.0, 0.0, w as f64, h as f64]);
    // the pixels whose square [x, x + 1] × [y, y + 1] meets the rectangle
    let clamp = |v: f64, n: u32| if v.is_nan() { 0 } else { v.clamp(0.0, n as f64) as u32 };
    let (x0, x1) = (clamp(fx0.floor(), w), clamp(fx1.floor() + 1.0, w));
    let (y0, y1) = (clamp(fy0.floor(), h), clamp(fy1.floor() + 1.0, h));
    if x0 >= x1 || y0 >= y1 {
        return None;
    }
    Some(Splat { x0, x1, y0, y1, lo: round_down(t_lo.max(0.0)), hi: round_up(t_hi) })
}

/// `v` as the greatest `f32` at most `v`.
fn round_down(v: f64) -> f32 {
    let f = v as f32;
    if f as f64 > v {
        f.next_down()
    } else {
        f
    }
}

/// `v` as the least `f32` at least `v`.
fn round_up(v: f64) -> f32 {
    let f = v as f32;
    if (f as f64) < v {
        f.next_up()
    } else {
        f
    }
}
