//! Voxelisation: triangle meshes and implicit models to scalar grids.
//!
//! [`voxelise`] turns a [`TriMesh`] into a signed distance field whose
//! isosurface at 0 is the mesh, following Jones 1996 (*The production of
//! volume data from triangular meshes using voxelisation*): distances to the
//! triangles are computed exactly near the surface and the field is then
//! rendered like any scanned volume. Inside/outside comes from the
//! generalised winding number (Jacobson et al. 2013), evaluated quickly with
//! a BVH (Barill et al. 2018), so meshes with small holes or flipped
//! triangles still voxelise sensibly.
//!
//! [`implicit`](mod@implicit) samples analytic models (sphere, torus, gyroid, soft blobs)
//! and [`csg`](mod@csg) combines fields by union, intersection and difference.
//!
//! # Conventions
//! * Fields are **positive inside, negative outside**, with the surface at
//!   iso value 0, in **world units** (for distance fields).
//! * Samples sit at grid points ([`crate::volume`]); the grid's spacing is
//!   isotropic and its origin places the field where the mesh is in world space.
//!
//! # Modules
//! `options` (what is asked, what is returned), `layout` (grid sizing),
//! `warnings` (what is odd about the mesh), `bvh` (tree over triangles), `winding` (solid angles, exact and fast
//! winding numbers), `rim` (unbalanced edges and the winding number's
//! gradient bound), `distance` (exact point–triangle distances, scattered per
//! slice), `sign` (inside/outside of samples away from the surface),
//! [`implicit`](mod@implicit) and [`csg`](mod@csg).

mod bvh;
pub mod csg;
mod distance;
pub mod implicit;
mod layout;
mod options;
mod rim;
mod sign;
#[cfg(test)]
mod tests;
#[cfg(test)]
pub(crate) mod testutil;
mod warnings;
mod winding;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use crate::mesh::TriMesh;
use crate::{limits, Error, Grid, Result};
use bvh::Bvh;
use rim::Rims;
use sign::{NEAR_VOXELS, PENDING, SIGNED};
use winding::FastWinding;

pub use csg::{csg, resample_onto, CsgOp};
pub use distance::point_triangle_dist2;
pub use implicit::{voxelise_implicit, Blob, Implicit};
pub use winding::winding_number;

pub(crate) use layout::Layout;
pub use options::{VoxeliseOptions, Voxelised};
use warnings::mesh_warnings;

/// Longest triangle edge, in voxels, in the winding number's tree (see
/// `winding::subdivide`).
const WINDING_PIECE_VOXELS: f64 = 4.0;

/// Voxelises a triangle mesh into a signed distance field.
///
/// # Contract
/// * **Output**: a [`Grid`] of signed Euclidean distances to the mesh in
///   **world units**, **positive inside, negative outside**, the surface at
///   iso value 0. The grid is placed in world space where the mesh is:
///   sample `(i, j, k)` sits at `origin + spacing * (i, j, k)`.
/// * **Layout**: isotropic spacing `h = L / (resolution − 1 − 2 padding)`, with
///   `L` the longest extent of the mesh bounds, so `resolution` samples span
///   the longest axis with `padding` samples of margin at each end; the other
///   axes get as many samples as their extent needs plus the same margin, and
///   are centred on the mesh.
/// * **Band**: distances are exact (to the closest point of the closest
///   triangle) for samples within `band_voxels * h` of the surface; farther
///   samples hold exactly `±band_voxels * h`, with the sign of their true
///   side, so clamping never creates zero crossings.
/// * **Inside/outside** is decided by the generalised winding number `w`
///   (Jacobson et al. 2013): `w > 0.5` is inside. The mesh need not be closed
///   nor consistently oriented; for a closed mesh with outward
///   (counter-clockwise) triangles this is the exact inside, and
///   self-intersecting closed parts (`w = 2`) are inside too. Small holes are
///   bridged, and flipped triangles affect only samples within about a
///   triangle's size of them. A mesh whose triangles all face inward has
///   `w = −1` inside, so it has no inside at all; [`Voxelised::warnings`]
///   says so (negative signed volume), as it does for open meshes and
///   inconsistent orientation.
/// * **Method** (all in index space, voxel units). Exact distances come from
///   scattering each triangle into the samples within the band of it, slice
///   by slice (`distance`); `w` from a BVH-accelerated fast winding number
///   (Barill et al. 2018, `winding`), evaluated at few samples:
///   1. if every edge of the mesh is traversed equally often in both
///      directions (closed and consistently oriented, self-intersections
///      allowed), `w` is constant off the surface: neighbouring samples whose
///      distances sum to more than the voxel between them cannot be separated
///      by the surface, so the components they form are signed by one `w`
///      each (`sign::label_certified`);
///   2. otherwise (holes, flipped or non-manifold triangles; `rim`), `w` is
///      evaluated at every sample within 1.25 voxels of the surface; the other
///      samples form 6-connected regions that take the side their bordering
///      near samples agree on, and regions whose neighbours disagree are
///      signed by `w` in blocks, each settled by one evaluation when
///      `|w − ½|` at its centre exceeds the change of `w` over the block
///      allowed by the unbalanced edges (their Biot–Savart bound), else split
///      down to single samples (`sign`).
///
///   Slices (and slabs of slices) run in parallel with rayon.
///
/// # Accuracy
/// Distances are exact to rounding (f64, stored as f32). The fast winding
/// number is within a few hundredths of the exact sum (0.035 worst case on a
/// test sphere) and is re-evaluated more precisely within 0.15 of ½, so signs
/// match the exact winding number except where it is within about 0.05 of ½
/// (across hole caps). Zero crossings of the trilinearly interpolated field
/// lie within 0.02 voxel of the mesh on smooth parts; near sharp edges and
/// corners trilinear interpolation rounds the surface (up to about 0.2 voxel
/// on a cube's corners).
///
/// `cancel` is checked once per slice (and during the sequential labelling);
/// `progress(done, total)` is called once per finished slice of each of the
/// two parallel passes (`total = 2 * dims[2]`), possibly from several threads
/// and out of order.
///
/// # Errors
/// [`Error::InvalidInput`] for an invalid mesh (see [`TriMesh::new`]), a
/// degenerate one (all vertices at one point), `resolution < max(2,
/// 2 * padding + 2)`, or a band that is not finite and positive;
/// [`Error::TooLarge`] if the grid and its work arrays would not fit in memory;
/// [`Error::Cancelled`] if `cancel` was set.
pub fn voxelise(
    mesh: &TriMesh,
    opts: &VoxeliseOptions,
    cancel: &AtomicBool,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Voxelised> {
    mesh.validate()?;
    if !(opts.band_voxels.is_finite() && opts.band_voxels > 0.0) {
        return Err(Error::invalid(format!("band_voxels must be finite and positive, not {}", opts.band_voxels)));
    }
    let layout = Layout::new(mesh.bounds(), opts.resolution, opts.padding)?;
    let [nx, ny, nz] = layout.dims;
    let what = format!("a {nx}x{ny}x{nz} voxelised grid");
    let n = limits::checked_bytes(&layout.dims, 1, &what)?;
    if n >= u128::from(PENDING) {
        return Err(Error::invalid(format!("{what} has more samples than the voxeliser supports (2^32 - 2)")));
    }

    // Geometry in index space, where distances are in voxels.
    let index_from_world = |p: DVec3| (p - layout.origin) / layout.spacing;
    let positions: Vec<DVec3> = mesh.positions.iter().map(|&p| index_from_world(p)).collect();
    let rims = Rims::new(&positions, &mesh.triangles, &mesh.welded_indices());
    // Field (f32), labels (u32), worst-case flood-fill stack (u32), and the
    // near samples' winding numbers (f32) when the mesh has unbalanced edges.
    let keep_winding = rims.len() > 0;
    let per_sample = if keep_winding { 16 } else { 12 };
    limits::check_allocation(limits::checked_bytes(&layout.dims, per_sample, &what)?, &what)?;
    let n = n as usize; // < 2^32, checked above
    let tris: Vec<[DVec3; 3]> = mesh.triangles.iter().map(|t| t.map(|v| positions[v as usize])).collect();
    // The winding number's tree, over pieces at most a few voxels long.
    let pieces = winding::subdivide(&tris, WINDING_PIECE_VOXELS, (4 * tris.len()).max(1 << 19));
    let bvh = Bvh::build(&pieces);
    let winding = FastWinding::new(&pieces, &bvh);
    let band = opts.band_voxels;
    let scan_radius = band.max(NEAR_VOXELS);
    let buckets = distance::SliceBuckets::new(&tris, nz, scan_radius)?;

    let total = 2 * nz as u64;
    let done = AtomicU64::new(0);
    let tick = || {
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    };
    let h = layout.spacing;
    let slice_len = nx * ny;
    let mut values = vec![0f32; n];
    let mut labels = vec![SIGNED; n];
    let mut near_winding = vec![0f32; if keep_winding { n } else { 0 }];

    if rims.len() == 0 {
        // Balanced mesh: constant winding number off the surface.
        // Pass 1: exact distances (up to the scan radius, at least one voxel).
        values.par_chunks_mut(slice_len).enumerate().try_for_each(|(k, values)| {
            if cancel.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            let mut d2 = vec![scan_radius * scan_radius; slice_len];
            distance::scan_slice(&tris, buckets.slice(k), k, [nx, ny], scan_radius, &mut d2);
            for (v, &d2) in values.iter_mut().zip(&d2) {
                *v = (d2.sqrt() * h) as f32;
            }
            tick();
            Ok(())
        })?;
        // Components the surface does not cross, one winding number each.
        let representatives = sign::label_certified(layout.dims, &values, h, &mut labels, cancel)?;
        let position = |s: u32| {
            let s = s as usize;
            DVec3::new((s % nx) as f64, ((s / nx) % ny) as f64, (s / slice_len) as f64)
        };
        let inside: Vec<bool> = representatives.par_iter().map(|&s| winding.inside(position(s))).collect();
        // Pass 2: clamp to the band and apply the signs.
        let band_world = (band * h) as f32;
        values.par_chunks_mut(slice_len).zip(labels.par_chunks(slice_len)).try_for_each(|(values, labels)| {
            if cancel.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            for (v, &label) in values.iter_mut().zip(labels) {
                let magnitude = v.min(band_world);
                *v = if inside[label as usize] { magnitude } else { -magnitude };
            }
            tick();
            Ok(())
        })?;
    } else {
        // Pass 1: exact distances; signs of the samples near the surface.
        let pass1 = |k: usize, values: &mut [f32], labels: &mut [u32], mut near_w: Option<&mut [f32]>| {
            if cancel.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            let mut d2 = vec![scan_radius * scan_radius; slice_len];
            distance::scan_slice(&tris, buckets.slice(k), k, [nx, ny], scan_radius, &mut d2);
            for (s, &d2) in d2.iter().enumerate() {
                let d = d2.sqrt();
                let magnitude = (d.min(band) * h) as f32;
                if d < NEAR_VOXELS {
                    let w = winding.eval_for_sign(DVec3::new((s % nx) as f64, (s / nx) as f64, k as f64));
                    values[s] = if w > 0.5 { magnitude } else { -magnitude };
                    if let Some(near_w) = near_w.as_deref_mut() {
                        near_w[s] = w as f32;
                    }
                } else {
                    values[s] = magnitude;
                    labels[s] = PENDING;
                }
            }
            tick();
            Ok(())
        };
        let slices = values.par_chunks_mut(slice_len).zip(labels.par_chunks_mut(slice_len));
        if keep_winding {
            slices
                .zip(near_winding.par_chunks_mut(slice_len))
                .enumerate()
                .try_for_each(|(k, ((v, l), w))| pass1(k, v, l, Some(w)))?;
        } else {
            slices.enumerate().try_for_each(|(k, (v, l))| pass1(k, v, l, None))?;
        }

        // Regions of samples away from the surface, and their signs.
        let min_vote = (1e-6 * h) as f32;
        let regions = sign::label_regions(layout.dims, &mut labels, &values, min_vote, cancel)?;

        // Pass 2: sign the samples away from the surface.
        let signer = sign::Signer {
            dims: layout.dims,
            regions: &regions,
            labels: &labels,
            near_winding: keep_winding.then_some(&near_winding[..]),
            winding: &winding,
            rims: &rims,
        };
        signer.sign_remaining(&mut values, cancel, &tick)?;
    }

    let warnings = mesh_warnings(&rims, &tris);
    drop(labels);
    drop(near_winding);
    let grid = Grid::new(layout.dims, values, [h; 3], layout.origin.to_array())?;
    Ok(Voxelised { grid, warnings })
}
