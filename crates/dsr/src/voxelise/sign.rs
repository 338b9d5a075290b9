//! Inside/outside without a winding number per sample.
//!
//! **Meshes without unbalanced edges** (closed and consistently oriented,
//! self-intersections allowed) have a winding number that is constant off
//! the surface. [`label_certified`] joins neighbouring samples that the
//! surface provably does not separate (their distances sum to more than the
//! one voxel between them) into components, and one winding number per
//! component signs it: a handful of evaluations for the whole grid, plus
//! one per sample so close to the surface that no neighbour is certified.
//!
//! **Other meshes** (see [`Rims`]) are handled as follows.
//! The voxeliser evaluates the winding number at every *near* sample, those
//! closer than [`NEAR_VOXELS`] to the mesh. Every other sample is labelled
//! with its 6-connected region of non-near samples, and a region takes the
//! sign its near neighbours agree on.
//!
//! Why this is right: adjacent samples are one voxel apart, so if the
//! surface passes between two of them their distances to it sum to at most
//! one voxel. With [`NEAR_VOXELS`] `> 1`, a non-near sample (distance at
//! least `NEAR_VOXELS`) is therefore on the same side as each of its six
//! neighbours: a region of a closed mesh is entirely inside or entirely
//! outside, and so are the near samples bordering it. Distance is 1-Lipschitz,
//! so those bordering samples are at least `NEAR_VOXELS − 1` voxels from the
//! surface, where their own winding numbers are unambiguous. If the
//! neighbours still disagree (holes wider than the near shell, flipped or
//! intersecting triangles), or there are none, the region is marked
//! [`RegionSign::PerSample`].
//!
//! Samples of such regions are signed by [`Signer::sign_remaining`] in blocks of
//! `BLOCK`³ samples, refined octree-fashion: a block with no near sample
//! has no surface inside it (every point of the block is within √3/2 voxel
//! of one of its samples), so the winding number is smooth there, and its
//! change over the block is bounded by the unbalanced edges ([`Rims`]). If
//! the winding number at the block's centre clears ½ by more than that
//! bound plus a tolerance for the fast winding number's error, one
//! evaluation signs the whole block; otherwise the block is split, down to
//! single samples. A single sample next to a near sample takes that
//! neighbour's side when the neighbour's winding number (kept from pass 1)
//! clears ½ by more than the bound allows along the unit segment between
//! them (no surface crosses it); otherwise it gets its own winding number.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::rim::Rims;
use super::winding::FastWinding;
use crate::{Error, Result};

/// Samples closer than this many voxels to the mesh are signed by their own
/// winding number (must exceed 1, see the module docs; the cost of pass 1
/// grows with it).
pub(crate) const NEAR_VOXELS: f64 = 1.25;

/// Label of a near sample, whose value already carries its sign.
pub(crate) const SIGNED: u32 = u32::MAX;
/// Label of a non-near sample before regions are labelled.
pub(crate) const PENDING: u32 = u32::MAX - 1;

/// Side of a block, in samples, for [`Signer::sign_remaining`].
const BLOCK: usize = 8;

/// Margins for errors of the fast winding number when a block is signed by
/// its centre: with the default criterion (measured errors up to 0.035) and
/// with the precise one (measured errors below 0.003).
const FAST_TOLERANCE: f64 = 0.1;
const PRECISE_TOLERANCE: f64 = 0.02;

/// How the samples of one region get their sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RegionSign {
    /// All bordering near samples are inside.
    Inside,
    /// All bordering near samples are outside.
    Outside,
    /// Bordering samples disagree or there are none: evaluate each sample.
    PerSample,
}

/// Replaces every [`PENDING`] label by the index of its 6-connected region
/// and returns each region's sign.
///
/// `values` holds signed values for [`SIGNED`] samples; those with
/// `|value| <= min_vote` (on or next to the surface) do not vote.
///
/// # Errors
/// [`Error::Cancelled`] if `cancel` is set (checked every 2^20 samples).
pub(crate) fn label_regions(
    dims: [usize; 3],
    labels: &mut [u32],
    values: &[f32],
    min_vote: f32,
    cancel: &AtomicBool,
) -> Result<Vec<RegionSign>> {
    let [nx, ny, nz] = dims;
    debug_assert!(labels.len() == nx * ny * nz && values.len() == labels.len());
    debug_assert!(labels.len() < PENDING as usize);
    let (sx, sy) = (1, nx);
    let sz = nx * ny;
    let mut regions = Vec::new();
    let mut stack: Vec<u32> = Vec::new();
    let mut visited = 0usize;

    for seed in 0..labels.len() {
        if labels[seed] != PENDING {
            continue;
        }
        let id = regions.len() as u32;
        let (mut inside, mut outside) = (0usize, 0usize);
        labels[seed] = id;
        stack.push(seed as u32);
        while let Some(s) = stack.pop() {
            visited += 1;
            if visited.is_multiple_of(1 << 20) && cancel.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            let s = s as usize;
            let (i, j, k) = (s % nx, (s / nx) % ny, s / sz);
            let neighbours = [
                (i > 0).then(|| s - sx),
                (i + 1 < nx).then(|| s + sx),
                (j > 0).then(|| s - sy),
                (j + 1 < ny).then(|| s + sy),
                (k > 0).then(|| s - sz),
                (k + 1 < nz).then(|| s + sz),
            ];
            for n in neighbours.into_iter().flatten() {
                match labels[n] {
                    PENDING => {
                        labels[n] = id;
                        stack.push(n as u32);
                    }
                    SIGNED => {
                        let v = values[n];
                        if v > min_vote {
                            inside += 1;
                        } else if v < -min_vote {
                            outside += 1;
                        }
                    }
                    _ => {}
                }
            }
        }
        regions.push(match (inside > 0, outside > 0) {
            (true, false) => RegionSign::Inside,
            (false, true) => RegionSign::Outside,
            _ => RegionSign::PerSample,
        });
    }
    Ok(regions)
}

/// Slack for rounding in the no-crossing certificate `d(p) + d(q) > 1`
/// (distances are stored as f32).
const CERTIFICATE_SLACK: f64 = 1e-4;

/// Labels every sample with its component of the graph joining 6-neighbours
/// `p`, `q` whose distances to the surface satisfy `d(p) + d(q) > 1`, and
/// returns, per component, the sample farthest from the surface.
///
/// The surface cannot cross such an edge (a crossing point `x` would give
/// `d(p) + d(q) ≤ |p − x| + |x − q| = 1`), so for a mesh without unbalanced
/// edges, whose winding number is constant off the surface, every component
/// lies on one side and one winding number signs it. `values` holds the
/// distances times `spacing` (clamping them only weakens the test).
///
/// # Errors
/// [`Error::Cancelled`] if `cancel` is set (checked every 2^20 samples).
pub(crate) fn label_certified(
    dims: [usize; 3],
    values: &[f32],
    spacing: f64,
    labels: &mut [u32],
    cancel: &AtomicBool,
) -> Result<Vec<u32>> {
    let [nx, ny, nz] = dims;
    debug_assert!(labels.len() == nx * ny * nz && values.len() == labels.len());
    let sz = nx * ny;
    let threshold = ((1.0 + CERTIFICATE_SLACK) * spacing) as f32;
    labels.fill(PENDING);
    let mut representatives = Vec::new();
    let mut stack: Vec<u32> = Vec::new();
    let mut visited = 0usize;
    for seed in 0..labels.len() {
        if labels[seed] != PENDING {
            continue;
        }
        let id = representatives.len() as u32;
        let mut best = seed;
        labels[seed] = id;
        stack.push(seed as u32);
        while let Some(s) = stack.pop() {
            visited += 1;
            if visited.is_multiple_of(1 << 20) && cancel.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            let s = s as usize;
            let d = values[s];
            if d > values[best] {
                best = s;
            }
            let (i, j, k) = (s % nx, (s / nx) % ny, s / sz);
            let neighbours = [
                (i > 0).then(|| s - 1),
                (i + 1 < nx).then(|| s + 1),
                (j > 0).then(|| s - nx),
                (j + 1 < ny).then(|| s + nx),
                (k > 0).then(|| s - sz),
                (k + 1 < nz).then(|| s + sz),
            ];
            for n in neighbours.into_iter().flatten() {
                if labels[n] == PENDING && d + values[n] > threshold {
                    labels[n] = id;
                    stack.push(n as u32);
                }
            }
        }
        representatives.push(best as u32);
    }
    Ok(representatives)
}

/// What [`Signer::sign_remaining`] needs besides the samples.
pub(crate) struct Signer<'a> {
    /// Samples per axis.
    pub dims: [usize; 3],
    /// Sign of each region, indexed by label.
    pub regions: &'a [RegionSign],
    /// Every sample's label: [`SIGNED`] or its region.
    pub labels: &'a [u32],
    /// The winding numbers of the [`SIGNED`] samples, if kept (meshes with
    /// unbalanced edges).
    pub near_winding: Option<&'a [f32]>,
    /// Winding numbers in index space.
    pub winding: &'a FastWinding,
    /// Unbalanced edges in index space.
    pub rims: &'a Rims,
}

/// One z-slab of samples being signed.
struct Slab<'s> {
    values: &'s mut [f32],
    /// Global z of the slab's first slice.
    k0: usize,
}

impl Signer<'_> {
    /// Gives every non-[`SIGNED`] sample its sign: `values` holds magnitudes
    /// there, negated for outside samples. Works on slabs of `BLOCK` slices in
    /// parallel, calling `tick` once per slice. Returns the number of winding
    /// numbers evaluated.
    ///
    /// # Errors
    /// [`Error::Cancelled`] if `cancel` is set (checked per slab).
    pub fn sign_remaining(&self, values: &mut [f32], cancel: &AtomicBool, tick: &(dyn Fn() + Sync)) -> Result<u64> {
        let [nx, ny, nz] = self.dims;
        let slab_len = BLOCK * nx * ny;
        let evaluated: Vec<u64> = values
            .par_chunks_mut(slab_len)
            .zip(self.labels.par_chunks(slab_len))
            .enumerate()
            .map(|(s, (values, labels))| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Error::Cancelled);
                }
                let mut slab = Slab { values, k0: s * BLOCK };
                let k1 = (slab.k0 + BLOCK).min(nz);
                // Regions with a known side.
                for (v, &label) in slab.values.iter_mut().zip(labels) {
                    if label != SIGNED && self.regions[label as usize] == RegionSign::Outside {
                        *v = -*v;
                    }
                }
                // Regions that need winding numbers, block by block.
                let mut evaluated = 0;
                for j in (0..ny).step_by(BLOCK) {
                    for i in (0..nx).step_by(BLOCK) {
                        let hi = [(i + BLOCK).min(nx), (j + BLOCK).min(ny), k1];
                        let lo = [i, j, slab.k0];
                        self.refine(&mut slab, lo, hi, &mut evaluated);
                    }
                }
                for _ in slab.k0..k1 {
                    tick();
                }
                Ok(evaluated)
            })
            .collect::<Result<_>>()?;
        Ok(evaluated.iter().sum())
    }

    /// The side of non-near sample `ijk` from a near neighbour's kept winding
    /// number, if one is decisive. No surface lies between them (a crossing
    /// would put `ijk` within one voxel of the surface), so along the unit
    /// segment the winding number changes by at most the rims' bound.
    fn side_from_neighbours(&self, ijk: [usize; 3]) -> Option<bool> {
        let near_winding = self.near_winding?;
        let [nx, ny, nz] = self.dims;
        let [i, j, k] = ijk;
        let p = DVec3::new(i as f64, j as f64, k as f64);
        let neighbours = [
            (i > 0).then(|| [i - 1, j, k]),
            (i + 1 < nx).then(|| [i + 1, j, k]),
            (j > 0).then(|| [i, j - 1, k]),
            (j + 1 < ny).then(|| [i, j + 1, k]),
            (k > 0).then(|| [i, j, k - 1]),
            (k + 1 < nz).then(|| [i, j, k + 1]),
        ];
        for [a, b, c] in neighbours.into_iter().flatten() {
            let s = a + nx * (b + ny * c);
            if self.labels[s] != SIGNED {
                continue;
            }
            let w = f64::from(near_winding[s]);
            if (w - 0.5).abs() <= FAST_TOLERANCE {
                continue;
            }
            let q = DVec3::new(a as f64, b as f64, c as f64);
            if (w - 0.5).abs() > self.rims.gradient_bound(p.min(q), p.max(q)) + FAST_TOLERANCE {
                return Some(w > 0.5);
            }
        }
        None
    }

    /// Signs the [`RegionSign::PerSample`] samples of the block `lo..hi`
    /// (global sample indices, `hi` exclusive).
    fn refine(&self, slab: &mut Slab, lo: [usize; 3], hi: [usize; 3], evaluated: &mut u64) {
        let [nx, ny, _] = self.dims;
        let global = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
        let index = |i: usize, j: usize, k: usize| global(i, j, k) - nx * ny * slab.k0;
        let per_sample = |label: u32| label != SIGNED && self.regions[label as usize] == RegionSign::PerSample;

        // Survey the block.
        let (mut targets, mut near) = (0usize, false);
        for k in lo[2]..hi[2] {
            for j in lo[1]..hi[1] {
                for i in lo[0]..hi[0] {
                    let label = self.labels[global(i, j, k)];
                    near |= label == SIGNED;
                    targets += usize::from(per_sample(label));
                }
            }
        }
        if targets == 0 {
            return;
        }
        let corner = |c: [usize; 3]| DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64);
        let (b_lo, b_hi) = (corner(lo), corner(hi.map(|h| h - 1)));
        if (0..3).all(|a| hi[a] - lo[a] == 1) {
            let inside = self.side_from_neighbours(lo).unwrap_or_else(|| {
                *evaluated += 1;
                self.winding.inside(b_lo)
            });
            if !inside {
                let v = &mut slab.values[index(lo[0], lo[1], lo[2])];
                *v = -*v;
            }
            return;
        }

        // No surface in the block: one winding number may settle it.
        if !near {
            let bound = self.rims.gradient_bound(b_lo, b_hi);
            let margin = 0.5 * (b_hi - b_lo).length() * bound;
            if margin.is_finite() && margin < 0.5 {
                let center = 0.5 * (b_lo + b_hi);
                *evaluated += 1;
                let mut w = self.winding.eval(center);
                let mut decided = (w - 0.5).abs() > margin + FAST_TOLERANCE;
                if !decided && (w - 0.5).abs() > margin - FAST_TOLERANCE {
                    *evaluated += 1;
                    w = self.winding.eval_precise(center);
                    decided = (w - 0.5).abs() > margin + PRECISE_TOLERANCE;
                }
                if decided {
                    if w <= 0.5 {
                        for k in lo[2]..hi[2] {
                            for j in lo[1]..hi[1] {
                                for i in lo[0]..hi[0] {
                                    let s = index(i, j, k);
                                    if per_sample(self.labels[s + nx * ny * slab.k0]) {
                                        slab.values[s] = -slab.values[s];
                                    }
                                }
                            }
                        }
                    }
                    return;
                }
            }
        }

        // Split every axis longer than one sample.
        let mid = [0, 1, 2].map(|a| lo[a] + (hi[a] - lo[a]).div_ceil(2));
        for octant in 0..8 {
            let mut c_lo = lo;
            let mut c_hi = hi;
            let mut empty = false;
            for a in 0..3 {
                if hi[a] - lo[a] == 1 {
                    if octant >> a & 1 == 1 {
                        empty = true;
                    }
                } else if octant >> a & 1 == 0 {
                    c_hi[a] = mid[a];
                } else {
                    c_lo[a] = mid[a];
                }
            }
            if !empty {
                self.refine(slab, c_lo, c_hi, evaluated);
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A 7-sample row: outside | near- | inside inside | near+ ... as labels.
    #[test]
    fn regions_take_their_neighbours_sign() {
        // Row of 9 samples: P P S(-) S(+) P P S(+) S(-) P
        let mut labels = vec![PENDING, PENDING, SIGNED, SIGNED, PENDING, PENDING, SIGNED, SIGNED, PENDING];
        let values = [0.0, 0.0, -0.5, 0.5, 0.0, 0.0, 0.5, -0.5, 0.0];
        let regions = label_regions([9, 1, 1], &mut labels, &values, 1e-6, &AtomicBool::new(false)).unwrap();
        assert_eq!(regions, vec![RegionSign::Outside, RegionSign::Inside, RegionSign::Outside]);
        assert_eq!(labels, vec![0, 0, SIGNED, SIGNED, 1, 1, SIGNED, SIGNED, 2]);
    }

    #[test]
    fn disagreeing_or_missing_neighbours_mean_per_sample() {
        let mut labels = vec![SIGNED, PENDING, SIGNED];
        let regions = label_regions([3, 1, 1], &mut labels, &[0.5, 0.0, -0.5], 1e-6, &AtomicBool::new(false)).unwrap();
        assert_eq!(regions, vec![RegionSign::PerSample]);
        let mut labels = vec![PENDING; 8];
        let regions = label_regions([2, 2, 2], &mut labels, &[0.0; 8], 1e-6, &AtomicBool::new(false)).unwrap();
        assert_eq!(regions, vec![RegionSign::PerSample]);
        assert!(labels.iter().all(|&l| l == 0));
    }
}
