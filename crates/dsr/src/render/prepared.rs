//! The prepared scene: a [`Scene`] with its pre-processing done, the work the
//! paper does once per isovalue before any ray is cast (Jones 1997, section
//! 3: the 8-bit corner flags of every cell), plus the min/max blocks that
//! let rays skip empty space.
//!
//! A [`Prepared`] is what every stage after it reads: the tracer looks up a
//! surface's [`Field`] here, the camera culls pixels with each surface's
//! [`footprint`](Prepared::footprint), and the light-space depth bound
//! rasterises the cells inside each [`walk_box`](Prepared::walk_box). Ray
//! queries on a prepared scene (first hit, occlusion) are in
//! [`query`](super::query).

use crate::classify::{CellClasses, MinMaxBlocks};
use crate::intersect::Field;
use crate::math::{box_corners, DVec3};
use crate::scene::Scene;
use crate::shade::surface::{PLANE_OFFSET_RELATIVE, SPAWN_OFFSET_VOXELS};
use crate::Result;
use std::sync::Arc;

/// A scene with its pre-processing done: the cell classes of every surface.
pub struct Prepared<'s> {
    scene: &'s Scene,
    classes: Vec<Arc<CellClasses>>,
    blocks: Vec<Option<Arc<MinMaxBlocks>>>,
    active: Vec<Option<[DVec3; 2]>>,
    plane_offset: f64,
}

impl<'s> Prepared<'s> {
    /// Classifies the cells of every surface (shared between surfaces with
    /// the same volume and isovalue).
    ///
    /// # Errors
    /// [`Error::InvalidInput`](crate::Error::InvalidInput) if the scene does not validate.
    pub fn new(scene: &'s Scene) -> Result<Self> {
        Self::with_cache(scene, &mut PrepCache::default())
    }

    /// As [`new`](Self::new), reusing the cell classes and blocks `cache`
    /// holds from an earlier scene with the same volumes: a new camera,
    /// light or setting costs no classification, a new isovalue classifies
    /// only its own surface (the interactive viewer's case). The cache then
    /// holds what this scene uses and nothing else.
    ///
    /// The cache is keyed by volume index and isovalue, for scenes that
    /// share their `volumes` (clones of one scene). It holds the grids it
    /// was built from and compares them by identity, so a scene with other
    /// volumes empties it rather than getting wrong classes.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_cache(scene: &'s Scene, cache: &mut PrepCache) -> Result<Self> {
        scene.validate()?;
        let same = cache.grids.len() == scene.volumes.len()
            && cache.grids.iter().zip(&scene.volumes).all(|(g, v)| Arc::ptr_eq(g, v.grid_arc()));
        if !same || cache.skip_empty != scene.settings.skip_empty {
            let grids = scene.volumes.iter().map(|v| v.grid_arc().clone()).collect();
            *cache = PrepCache { grids, skip_empty: scene.settings.skip_empty, ..PrepCache::default() };
        }
        let mut classes: Vec<Arc<CellClasses>> = Vec::with_capacity(scene.surfaces.len());
        let mut kept: Vec<((usize, u64), Arc<CellClasses>)> = Vec::new();
        for s in &scene.surfaces {
            let key = (s.volume, s.iso.to_bits());
            let found = kept.iter().chain(cache.classes.iter()).find(|(k, _)| *k == key).map(|(_, c)| c.clone());
            let c = match found {
                Some(c) => c,
                None => Arc::new(CellClasses::try_new(scene.volumes[s.volume].grid(), s.iso)?),
            };
            if !kept.iter().any(|(k, _)| *k == key) {
                kept.push((key, c.clone()));
            }
            classes.push(c);
        }
        cache.classes = kept;
        if cache.blocks.len() != scene.volumes.len() {
            cache.blocks = vec![None; scene.volumes.len()];
        }
        for (vi, v) in scene.volumes.iter().enumerate() {
            let wanted = scene.settings.skip_empty && scene.surfaces.iter().any(|s| s.volume == vi);
            if wanted && cache.blocks[vi].is_none() {
                cache.blocks[vi] = Some(Arc::new(MinMaxBlocks::new(v.grid())));
            }
        }
        let blocks: Vec<Option<Arc<MinMaxBlocks>>> = scene
            .volumes
            .iter()
            .enumerate()
            .map(|(vi, _)| {
                let wanted = scene.settings.skip_empty && scene.surfaces.iter().any(|s| s.volume == vi);
                if wanted {
                    cache.blocks[vi].clone()
                } else {
                    None
                }
            })
            .collect();
        let active = scene
            .surfaces
            .iter()
            .map(|s| {
                let b = &blocks[s.volume];
                b.as_ref().and_then(|b| b.active_bounds(s.iso, scene.volumes[s.volume].grid().cell_dims()))
            })
            .collect();
        let (lo, hi) = scene.world_bounds();
        let plane_offset = PLANE_OFFSET_RELATIVE * (hi - lo).length().max(1.0);
        Ok(Self { scene, classes, blocks, active, plane_offset })
    }

    /// The scene.
    #[inline]
    pub fn scene(&self) -> &'s Scene {
        self.scene
    }

    /// Surface `si`'s grid, cell classes and blocks.
    #[inline]
    pub fn field(&self, si: usize) -> Field<'_> {
        let v = self.scene.surfaces[si].volume;
        Field {
            grid: self.scene.volumes[v].grid(),
            classes: &self.classes[si],
            blocks: self.blocks[v].as_deref(),
            active: self.active[si],
        }
    }

    /// The cell classes of surface `i`.
    pub fn classes(&self, i: usize) -> &CellClasses {
        &self.classes[i]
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

    /// The surfaces with something to walk, each with its cell classes,
    /// once per distinct classes (surfaces of one volume and isovalue share
    /// them): what the camera and light bounds rasterise.
    pub fn distinct_classes(&self) -> Vec<(usize, &CellClasses)> {
        let mut out: Vec<(usize, &CellClasses)> = Vec::new();
        for si in 0..self.scene.surfaces.len() {
            let classes = self.classes(si);
            if self.walk_box(si).is_some() && !out.iter().any(|(_, c)| std::ptr::eq(*c, classes)) {
                out.push((si, classes));
            }
        }
        out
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

    /// Why surfaces will not be seen, one sentence each, for the caller to
    /// show (the library never prints): a surface none of whose cells is
    /// transverse, because its isovalue lies outside its volume's finite
    /// range (at or above the largest finite sample, or below the smallest),
    /// because the volume has no finite sample, or because no cell straddles
    /// it (finite samples on both sides, only ever separated by NaN). Cheap:
    /// a scan of the classes that stops at the first transverse cell.
    pub fn warnings(&self) -> Vec<String> {
        let scene = self.scene;
        let mut out = Vec::new();
        for (i, s) in scene.surfaces.iter().enumerate() {
            if self.classes[i].has_transverse() {
                continue;
            }
            let v = &scene.volumes[s.volume];
            let iso = s.iso;
            let why = match v.grid().finite_range() {
                None => format!("volume {:?} has no finite sample (every sample is NaN)", v.name),
                Some((_, hi)) if iso >= hi as f64 => format!(
                    "isovalue {iso} is at or above the largest finite sample {hi} of volume {:?} (inside means above the isovalue)",
                    v.name
                ),
                Some((lo, _)) if iso < lo as f64 => format!(
                    "isovalue {iso} is below the smallest finite sample {lo} of volume {:?} (every sample is inside)",
                    v.name
                ),
                Some(_) => format!("no cell of volume {:?} has finite corners on both sides of isovalue {iso}", v.name),
            };
            out.push(format!("surfaces[{i}]: {why}; the surface is empty"));
        }
        out
    }

    /// The offset of secondary rays from a hit on surface `surface`, or on
    /// a plane for `None` (world units; see [`crate::shade::surface`]).
    pub fn spawn_offset(&self, surface: Option<usize>) -> f64 {
        match surface {
            Some(si) => SPAWN_OFFSET_VOXELS * self.scene.volumes[self.scene.surfaces[si].volume].min_spacing_world(),
            None => self.plane_offset,
        }
    }
}

/// The pre-processing of earlier scenes, for [`Prepared::with_cache`]: the
/// cell classes of each (volume, isovalue) the last scene used and the
/// min/max blocks of its volumes.
#[derive(Default)]
pub struct PrepCache {
    grids: Vec<Arc<crate::Grid>>,
    skip_empty: bool,
    classes: Vec<((usize, u64), Arc<CellClasses>)>,
    blocks: Vec<Option<Arc<MinMaxBlocks>>>,
}
