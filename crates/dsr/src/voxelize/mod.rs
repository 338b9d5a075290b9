//! Voxelisation: triangle meshes and implicit models to scalar grids.
//!
//! [`voxelize`] turns a [`TriMesh`] into a signed distance field whose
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
//! `bvh` (tree over triangles), `winding` (solid angles, exact and fast
//! winding numbers), `rim` (unbalanced edges and the winding number's
//! gradient bound), `distance` (exact point–triangle distances, scattered per
//! slice), `sign` (inside/outside of samples away from the surface),
//! [`implicit`](mod@implicit) and [`csg`](mod@csg).

mod bvh;
pub mod csg;
mod distance;
pub mod implicit;
mod rim;
mod sign;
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
pub use implicit::{voxelize_implicit, Blob, Implicit};
pub use winding::winding_number;

/// Longest triangle edge, in voxels, in the winding number's tree (see
/// `winding::subdivide`).
const WINDING_PIECE_VOXELS: f64 = 4.0;

/// Options of [`voxelize`].
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelizeOptions {
    /// Samples along the longest axis of the mesh bounds, padding included
    /// (at least `2 * padding + 2`).
    pub resolution: usize,
    /// Samples of margin beyond the mesh bounds on every side (default 2).
    pub padding: usize,
    /// Half-width of the band of exact distances, in voxels (default 3):
    /// samples farther than this from the surface hold `±band_voxels * spacing`.
    pub band_voxels: f64,
}

impl Default for VoxelizeOptions {
    fn default() -> Self {
        Self { resolution: 128, padding: 2, band_voxels: 3.0 }
    }
}

/// The result of [`voxelize`]: the field and what the caller should know.
#[derive(Clone, Debug, PartialEq)]
pub struct Voxelized {
    /// The signed distance field.
    pub grid: Grid,
    /// Recoverable oddities (an open mesh, ...), one sentence each, for the
    /// caller to show; the library never prints.
    pub warnings: Vec<String>,
}

/// Where the samples go: `dims`, isotropic `spacing`, world `origin`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Layout {
    pub dims: [usize; 3],
    pub spacing: f64,
    pub origin: DVec3,
}

impl Layout {
    /// Fits `bounds` with `padding` samples of margin and `resolution`
    /// samples along the longest axis; shorter axes are centred.
    pub(crate) fn new(bounds: (DVec3, DVec3), resolution: usize, padding: usize) -> Result<Self> {
        let (lo, hi) = bounds;
        let extent = hi - lo;
        let longest = extent.max_element();
        if !lo.is_finite() || !hi.is_finite() || extent.min_element() < 0.0 {
            return Err(Error::invalid(format!("bounds {lo} to {hi} are not a finite box")));
        }
        if longest <= 0.0 {
            return Err(Error::invalid(format!("bounds {lo} to {hi} have no extent (a single point)")));
        }
        if resolution > u32::MAX as usize || padding > u32::MAX as usize {
            return Err(Error::invalid(format!(
                "resolution {resolution} or padding {padding} is beyond any grid that fits in memory"
            )));
        }
        let min_resolution = 2 * padding + 2;
        if resolution < min_resolution {
            return Err(Error::invalid(format!(
                "resolution {resolution} is too small: with padding {padding} it must be at least {min_resolution}"
            )));
        }
        let cells = (resolution - 1 - 2 * padding) as f64;
        let spacing = longest / cells;
        let center = 0.5 * (lo + hi);
        let mut dims = [0; 3];
        let mut origin = DVec3::ZERO;
        for a in 0..3 {
            dims[a] = if extent[a] == longest {
                resolution
            } else {
                // Tolerance: extent / spacing may land a hair above an integer.
                (extent[a] / spacing - 1e-9).ceil().max(0.0) as usize + 1 + 2 * padding
            };
            origin[a] = center[a] - 0.5 * (dims[a] - 1) as f64 * spacing;
        }
        Ok(Self { dims, spacing, origin })
    }
}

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
///   `w = −1` inside, so it has no inside at all; [`Voxelized::warnings`]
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
pub fn voxelize(
    mesh: &TriMesh,
    opts: &VoxelizeOptions,
    cancel: &AtomicBool,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Voxelized> {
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

    let mut warnings = Vec::new();
    if rims.boundary_edges > 0 || rims.nonmanifold_edges > 0 {
        let nonmanifold = if rims.nonmanifold_edges > 0 {
            format!(", {} non-manifold edges", rims.nonmanifold_edges)
        } else {
            String::new()
        };
        warnings.push(format!(
            "mesh is not closed: {} boundary edges{nonmanifold}; inside/outside decided by winding number",
            rims.boundary_edges
        ));
    } else if rims.len() > 0 {
        warnings.push(format!(
            "mesh orientation is inconsistent: {} edges are traversed twice in the same direction \
             (flipped triangles); inside/outside decided by winding number",
            rims.len()
        ));
    } else if tris.iter().map(|[a, b, c]| a.dot(b.cross(*c))).sum::<f64>() < 0.0 {
        warnings.push(
            "mesh is inside out: its signed volume is negative (triangles face inward), so the \
             winding number is -1 inside and the field has no inside; reverse the triangles"
                .to_string(),
        );
    }
    drop(labels);
    drop(near_winding);
    let grid = Grid::new(layout.dims, values, [h; 3], layout.origin.to_array())?;
    Ok(Voxelized { grid, warnings })
}

/// Test helpers shared by the voxeliser's unit tests.
#[cfg(test)]
pub(crate) mod testutil {
    /// A tiny deterministic random generator (64-bit LCG, Knuth's constants).
    pub struct Lcg(pub u64);

    impl Lcg {
        /// Uniform in `[0, 1)`.
        pub fn next_f64(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }

        /// Uniform in `[lo, hi)`.
        pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next_f64()
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::mesh::shapes::{cuboid, torus, uv_sphere};
    use crate::mesh::unit_cube;
    use testutil::Lcg;

    fn run(mesh: &TriMesh, resolution: usize) -> Voxelized {
        let opts = VoxelizeOptions { resolution, ..Default::default() };
        voxelize(mesh, &opts, &AtomicBool::new(false), &|_, _| {}).unwrap()
    }

    /// Trilinear sample of the grid at world point `p` (inside the grid).
    fn sample(g: &Grid, p: DVec3) -> f64 {
        let q = (p - g.origin()) / g.spacing();
        let [nx, ny, nz] = g.dims();
        let i = (q.x.floor() as usize).min(nx - 2);
        let j = (q.y.floor() as usize).min(ny - 2);
        let k = (q.z.floor() as usize).min(nz - 2);
        let (fx, fy, fz) = (q.x - i as f64, q.y - j as f64, q.z - k as f64);
        let mut v = 0.0;
        for c in 0..8 {
            let (di, dj, dk) = (c & 1, (c >> 1) & 1, (c >> 2) & 1);
            let w = (if di == 1 { fx } else { 1.0 - fx })
                * (if dj == 1 { fy } else { 1.0 - fy })
                * (if dk == 1 { fz } else { 1.0 - fz });
            v += w * g.get(i + di, j + dj, k + dk) as f64;
        }
        v
    }

    /// World position of sample `(i, j, k)`.
    fn at(g: &Grid, i: usize, j: usize, k: usize) -> DVec3 {
        g.origin() + g.spacing() * DVec3::new(i as f64, j as f64, k as f64)
    }

    #[test]
    fn layout_fits_the_mesh_with_padding() {
        let l = Layout::new((DVec3::new(-1.0, 0.0, 2.0), DVec3::new(3.0, 1.0, 2.5)), 21, 2).unwrap();
        assert!((l.spacing - 4.0 / 16.0).abs() < 1e-12);
        assert_eq!(l.dims, [21, 9, 7]);
        assert!((l.origin - DVec3::new(-1.5, -0.5, 1.5)).length() < 1e-12);
        assert!(Layout::new((DVec3::ZERO, DVec3::ONE), 1, 0).is_err());
        assert!(Layout::new((DVec3::ZERO, DVec3::ONE), 5, 2).is_err());
        assert!(Layout::new((DVec3::ONE, DVec3::ONE), 64, 2).is_err());
        assert!(Layout::new((DVec3::ZERO, DVec3::ONE), usize::MAX, usize::MAX / 2).is_err());
        assert!(Layout::new((DVec3::ZERO, DVec3::ONE), 64, usize::MAX).is_err());
    }

    #[test]
    fn bad_options_are_refused() {
        let cube = unit_cube();
        let cancel = AtomicBool::new(false);
        for opts in [
            VoxelizeOptions { resolution: 0, ..Default::default() },
            VoxelizeOptions { resolution: 1, ..Default::default() },
            VoxelizeOptions { band_voxels: f64::NAN, ..Default::default() },
            VoxelizeOptions { band_voxels: 0.0, ..Default::default() },
        ] {
            assert!(matches!(voxelize(&cube, &opts, &cancel, &|_, _| {}), Err(Error::InvalidInput(_))));
        }
        for resolution in [1 << 20, usize::MAX / 2, usize::MAX] {
            let huge = VoxelizeOptions { resolution, ..Default::default() };
            assert!(voxelize(&cube, &huge, &cancel, &|_, _| {}).is_err());
        }
        let bad = TriMesh { positions: vec![DVec3::ZERO], triangles: vec![[0, 0, 5]] };
        assert!(voxelize(&bad, &VoxelizeOptions::default(), &cancel, &|_, _| {}).is_err());
    }

    #[test]
    fn cancel_and_progress() {
        let cube = unit_cube();
        let opts = VoxelizeOptions { resolution: 16, ..Default::default() };
        let r = voxelize(&cube, &opts, &AtomicBool::new(true), &|_, _| {});
        assert!(matches!(r, Err(Error::Cancelled)));
        let calls = AtomicU64::new(0);
        let last_total = AtomicU64::new(0);
        let v = voxelize(&cube, &opts, &AtomicBool::new(false), &|_, total| {
            calls.fetch_add(1, Ordering::Relaxed);
            last_total.store(total, Ordering::Relaxed);
        })
        .unwrap();
        let nz = v.grid.dims()[2] as u64;
        assert_eq!(calls.into_inner(), 2 * nz);
        assert_eq!(last_total.into_inner(), 2 * nz);
        assert!(v.warnings.is_empty(), "{:?}", v.warnings);
    }

    #[test]
    fn cube_field_is_the_exact_box_distance_in_the_band() {
        let lo = DVec3::new(-0.3, 0.2, 1.0);
        let hi = lo + DVec3::new(1.0, 0.7, 0.4);
        let v = run(&cuboid(lo, hi), 40);
        let g = &v.grid;
        let h = g.spacing().x;
        let band = 3.0 * h;
        let [nx, ny, nz] = g.dims();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = at(g, i, j, k);
                    // Signed distance to a box, positive inside.
                    let q = (p - 0.5 * (lo + hi)).abs() - 0.5 * (hi - lo);
                    let outside = q.max(DVec3::ZERO).length() + q.max_element().min(0.0);
                    let expected = (-outside).clamp(-band, band);
                    let got = g.get(i, j, k) as f64;
                    assert!((got - expected).abs() < 1e-5, "({i},{j},{k}): {got} vs {expected}");
                }
            }
        }
    }

    /// Signs at random samples agree with the exact winding number, which
    /// agrees with the analytic signed distance `sd` (positive inside) where
    /// `|sd| > tol` (the mesh's faces may deviate from the analytic surface).
    fn check_signs(mesh: &TriMesh, resolution: usize, sd: impl Fn(DVec3) -> f64, tol: f64, seed: u64) {
        let v = run(mesh, resolution);
        let g = &v.grid;
        let mut rng = Lcg(seed);
        let (mut checked, mut inside) = (0, 0);
        while checked < 1000 {
            let [i, j, k] = g.dims().map(|n| (rng.next_f64() * n as f64) as usize);
            let p = at(g, i, j, k);
            let d = sd(p);
            if d.abs() <= tol {
                continue;
            }
            let w = winding_number(mesh, p);
            assert_eq!(w > 0.5, d > 0.0, "winding {w} disagrees with analytic distance {d} at {p}");
            let value = g.get(i, j, k);
            assert_eq!(value > 0.0, d > 0.0, "sign at {p}: value {value}, analytic {d}");
            checked += 1;
            inside += usize::from(d > 0.0);
        }
        assert!(inside > 50 && inside < 950, "{inside} of 1000 inside");
    }

    fn box_sd(lo: DVec3, hi: DVec3) -> impl Fn(DVec3) -> f64 {
        move |p| {
            let q = (p - 0.5 * (lo + hi)).abs() - 0.5 * (hi - lo);
            -(q.max(DVec3::ZERO).length() + q.max_element().min(0.0))
        }
    }

    #[test]
    fn signs_are_right_for_closed_meshes() {
        let c = DVec3::new(0.5, -1.0, 2.0);
        let size = DVec3::new(2.0, 1.0, 1.5);
        check_signs(&cuboid(c, c + size), 32, box_sd(c, c + size), 1e-9, 1);
        // UV sphere: faces are chords, up to r (1 - cos(π/24)) inside the sphere.
        let sphere = uv_sphere(c, 1.5, 24, 48);
        check_signs(&sphere, 40, |p| 1.5 - (p - c).length(), 0.02, 2);
        let torus_mesh = torus(c, 2.0, 0.6, 64, 24);
        let torus_sd = |p: DVec3| {
            let q = p - c;
            0.6 - (q.truncate().length() - 2.0).hypot(q.z)
        };
        check_signs(&torus_mesh, 48, torus_sd, 0.03, 3);
    }

    #[test]
    fn every_sample_sign_matches_exact_winding_for_a_torus() {
        let mesh = torus(DVec3::ZERO, 1.0, 0.35, 32, 12);
        let v = run(&mesh, 28);
        let g = &v.grid;
        let [nx, ny, nz] = g.dims();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let w = winding_number(&mesh, at(g, i, j, k));
                    let value = g.get(i, j, k);
                    if value != 0.0 {
                        assert_eq!(value > 0.0, w > 0.5, "({i},{j},{k}) w={w} value={value}");
                    }
                }
            }
        }
    }

    #[test]
    fn flipped_triangle_and_small_hole_keep_signs_away_from_the_defect() {
        let c = DVec3::ZERO;
        let mut sphere = uv_sphere(c, 1.0, 32, 64);
        let flipped = 500;
        let defect_flip = sphere.corners(flipped).iter().sum::<DVec3>() / 3.0;
        sphere.triangles[flipped].swap(1, 2);
        let hole = 1500;
        let defect_hole = sphere.corners(hole).iter().sum::<DVec3>() / 3.0;
        sphere.triangles.remove(hole);
        let v = run(&sphere, 48);
        assert!(v.warnings.iter().any(|w| w.contains("not closed: 3 boundary edges")), "{:?}", v.warnings);
        let g = &v.grid;
        let h = g.spacing().x;
        let [nx, ny, nz] = g.dims();
        let mut wrong = 0;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = at(g, i, j, k);
                    let r = p.length();
                    let near_defect = (p - defect_flip).length() < 3.0 * h || (p - defect_hole).length() < 3.0 * h;
                    if near_defect || (r - 1.0).abs() < 0.02 {
                        continue;
                    }
                    if (g.get(i, j, k) > 0.0) != (r < 1.0) {
                        wrong += 1;
                    }
                }
            }
        }
        assert_eq!(wrong, 0);
    }

    #[test]
    fn open_mesh_signs_match_exact_winding_everywhere() {
        // A sphere with a wide hole and a flipped patch: the regions away from
        // the surface are mixed, so blocks and single samples are signed by
        // winding numbers bounded through the unbalanced edges.
        let mut sphere = uv_sphere(DVec3::new(0.1, 0.0, -0.2), 1.0, 16, 32);
        sphere.triangles.drain(0..96); // rings 1-3 around the north pole
        for t in 300..310 {
            sphere.triangles[t].swap(1, 2);
        }
        let v = run(&sphere, 36);
        let g = &v.grid;
        let [nx, ny, nz] = g.dims();
        let (mut checked, mut wrong) = (0, 0);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let w = winding_number(&sphere, at(g, i, j, k));
                    let value = g.get(i, j, k);
                    if (w - 0.5).abs() < 0.06 || value == 0.0 {
                        continue; // on the cap, where the fast winding number may differ
                    }
                    checked += 1;
                    if (value > 0.0) != (w > 0.5) {
                        wrong += 1;
                    }
                }
            }
        }
        assert!(checked > nx * ny * nz / 2);
        assert_eq!(wrong, 0, "{wrong} of {checked} samples have the wrong sign");
    }

    #[test]
    fn small_band_still_signs_every_sample() {
        let c = DVec3::new(0.3, 0.1, 0.0);
        let sphere = uv_sphere(c, 1.0, 24, 48);
        let opts = VoxelizeOptions { resolution: 24, padding: 2, band_voxels: 0.3 };
        let v = voxelize(&sphere, &opts, &AtomicBool::new(false), &|_, _| {}).unwrap();
        let g = &v.grid;
        let h = g.spacing().x as f32;
        let [nx, ny, nz] = g.dims();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = at(g, i, j, k);
                    let value = g.get(i, j, k);
                    assert!(value.abs() <= 0.3 * h * 1.0001);
                    if ((p - c).length() - 1.0).abs() > 0.02 {
                        assert_eq!(value > 0.0, (p - c).length() < 1.0, "({i},{j},{k})");
                    }
                }
            }
        }
    }

    #[test]
    fn inside_out_mesh_is_reported() {
        let mut cube = unit_cube();
        for t in &mut cube.triangles {
            t.swap(1, 2);
        }
        let v = run(&cube, 16);
        assert!(v.warnings.iter().any(|w| w.starts_with("mesh is inside out")), "{:?}", v.warnings);
        // Nothing is inside (samples on the surface may round either way).
        assert!(v.grid.value_range().1 < 1e-6);
    }

    #[test]
    fn open_cube_still_voxelises_with_a_warning() {
        let mut open = unit_cube();
        open.triangles.truncate(10); // no +x face
        let v = run(&open, 24);
        assert!(v.warnings.iter().any(|w| w.starts_with("mesh is not closed: 4 boundary edges")), "{:?}", v.warnings);
        // The centre is inside (w = 5/6 there), far outside is outside.
        let g = &v.grid;
        assert!(sample(g, DVec3::splat(0.5)) > 0.0);
        assert!(sample(g, DVec3::new(0.5, 0.5, -0.08)) < 0.0);
    }

    /// Zero crossings along random lines lie on the analytic surface.
    fn crossing_errors(g: &Grid, surface_distance: impl Fn(DVec3) -> f64, seed: u64) -> (f64, f64) {
        let (lo, hi) = g.world_bounds();
        let center = 0.5 * (lo + hi);
        let mut rng = Lcg(seed);
        let (mut max_err, mut sum_err, mut count) = (0.0f64, 0.0, 0);
        let h = g.spacing().x;
        for _ in 0..300 {
            // Lines from the centre outward in random directions.
            let dir = loop {
                let d = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                if d.length() > 0.1 && d.length() <= 1.0 {
                    break d.normalize();
                }
            };
            let t_max = ((hi - center) / dir.abs()).min_element() * 0.999;
            let steps = (t_max / (0.05 * h)).ceil() as usize;
            let mut prev = sample(g, center);
            for s in 1..=steps {
                let t = t_max * s as f64 / steps as f64;
                let v = sample(g, center + dir * t);
                if (prev > 0.0) != (v > 0.0) {
                    let t0 = t - t_max / steps as f64;
                    let tc = t0 + (t - t0) * prev / (prev - v);
                    let err = surface_distance(center + dir * tc).abs() / h;
                    max_err = max_err.max(err);
                    sum_err += err;
                    count += 1;
                }
                prev = v;
            }
        }
        assert!(count > 0);
        (max_err, sum_err / count as f64)
    }

    #[test]
    fn zero_crossings_lie_on_the_surface() {
        // Sphere mesh: the field encodes the distance to the mesh itself; the
        // analytic sphere differs from it by the chord gap (0.0012 here).
        let c = DVec3::new(0.2, 0.1, -0.3);
        let sphere = uv_sphere(c, 1.0, 64, 128);
        let tris: Vec<[DVec3; 3]> = (0..sphere.triangles.len()).map(|t| sphere.corners(t)).collect();
        let to_mesh =
            |p: DVec3| tris.iter().map(|t| distance::point_triangle_dist2(p, t)).fold(f64::INFINITY, f64::min).sqrt();
        for resolution in [32, 64] {
            let v = run(&sphere, resolution);
            let (max_err, mean_err) = crossing_errors(&v.grid, to_mesh, 5);
            eprintln!(
                "sphere mesh (8k triangles), resolution {resolution}: zero crossing to mesh: \
                 max {max_err:.3} voxel, mean {mean_err:.4} voxel"
            );
            assert!(max_err < 0.1 && mean_err < 0.02, "max {max_err} mean {mean_err}");
            let (max_err, mean_err) = crossing_errors(&v.grid, |p| (p - c).length() - 1.0, 5);
            eprintln!(
                "sphere mesh, resolution {resolution}: zero crossing to analytic sphere: \
                 max {max_err:.3} voxel, mean {mean_err:.4} voxel"
            );
        }

        let lo = DVec3::new(-1.0, -0.5, -0.8);
        let hi = DVec3::new(1.0, 0.7, 0.8);
        let v = run(&cuboid(lo, hi), 64);
        let (max_err, mean_err) = crossing_errors(
            &v.grid,
            |p| {
                let q = (p - 0.5 * (lo + hi)).abs() - 0.5 * (hi - lo);
                q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
            },
            6,
        );
        eprintln!("cube, resolution 64: zero crossing to box: max {max_err:.3} voxel, mean {mean_err:.4} voxel");
        // Trilinear interpolation rounds the box's edges and corners a little.
        assert!(max_err < 0.25 && mean_err < 0.02, "max {max_err} mean {mean_err}");
    }
}
