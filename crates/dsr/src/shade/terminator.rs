//! The shadow terminator: where smooth shading normals and the faceted
//! surface they shade disagree, shadow rays self-shadow.
//!
//! The surface a ray hits is the trilinear interpolant's level set, which
//! bends at every cell face; its shading normal comes from gradients
//! interpolated across the cell, a smoother surface. Near the terminator
//! (where the light grazes), a point whose shading normal faces the light
//! can lie in a dent of the interpolant that faces away from it; its shadow
//! ray then re-enters the same surface within the cell and the point turns
//! black: comb-like streaks along shadow edges and in folds, which more
//! samples per pixel do not remove (issue 17).
//!
//! The fix is Hanika's ("Hacking the shadow terminator", Ray Tracing Gems
//! II, 2021, ch. 4), carried from triangles to cells. There, each vertex's
//! shading normal defines a tangent plane; the hit is projected onto every
//! plane it lies below, and the projections are interpolated with the
//! hit's barycentric weights to give the shadow ray's origin. Here each of
//! the cell's eight corners has a gradient `g_b` (the same ones the
//! normals interpolate), whose first-order model of the field, `v_b + g_b ·
//! (u − c_b)`, has a planar level set at iso: the corner's tangent plane.
//! A hit on the inside of a corner's plane is moved to that plane, along
//! the corner's normal; the eight moves are weighted trilinearly. Of the
//! sum only the part along the geometric normal, away from the surface on
//! the side the ray came from, is kept, capped at [`MAX_OFFSET_VOXELS`];
//! it is zero where the field is linear (the planes then coincide with the
//! surface). Only shadow rays start from it (reflection rays keep the
//! ordinary spawn point, [`super::surface::spawn_origin`]).
//!
//! Why the projection: a cell's corners are not on the surface (triangle
//! vertices are), and on noisy data a corner far from iso has a tangent
//! plane far off and tilted, so its move runs sideways, into the next fold.
//! On the 4 mm MR head (`mr_head_48x62x42`, iso 40, a grazing directional
//! light, 600²), the unprojected sum capped at 1 voxel made 3,162 pixels
//! darker than without any offset and 1,889 brighter; projected and capped
//! at half a voxel, 224 darker and 1,329 brighter (`docs/accuracy.md`).

use crate::math::DVec3;
use crate::volume::sample::trilinear_gradient;

/// The largest terminator offset, in voxels (index units).
pub const MAX_OFFSET_VOXELS: f64 = 0.5;

/// The terminator offset (index units) at local position `u` of a cell
/// whose corner values are `v` and corner gradients `g` (both in
/// [`cell_corners`](crate::volume::sample::cell_corners)' order), for the
/// level set at `iso`, seen from outside (`outside`: the ray came from
/// the side of values below iso) or from inside. See the module docs.
pub fn offset(v: &[f64; 8], g: &[DVec3; 8], u: DVec3, iso: f64, outside: bool) -> DVec3 {
    offset_with_geometric(v, g, trilinear_gradient(v, u), u, iso, outside)
}

/// [`offset`], given the geometric gradient `geo`: the interpolant's,
/// [`trilinear_gradient`]`(v, u)` (a hit's shading computes it anyway).
#[inline]
pub fn offset_with_geometric(v: &[f64; 8], g: &[DVec3; 8], geo: DVec3, u: DVec3, iso: f64, outside: bool) -> DVec3 {
    // +1: the ray came from the side of values below iso
    let side = if outside { 1.0 } else { -1.0 };
    let mut shift = DVec3::ZERO;
    for b in 0..8 {
        let c = DVec3::new((b & 1) as f64, ((b >> 1) & 1) as f64, (b >> 2) as f64);
        let w = (if b & 1 == 1 { u.x } else { 1.0 - u.x })
            * (if b & 2 == 2 { u.y } else { 1.0 - u.y })
            * (if b & 4 == 4 { u.z } else { 1.0 - u.z });
        let len2 = g[b].length_squared();
        // how far the hit lies on the far side of corner b's tangent plane,
        // times |g_b|: positive when it is inside as seen from the ray
        let depth = side * (v[b] + g[b].dot(u - c) - iso);
        if w > 0.0 && depth > 0.0 && len2 > 0.0 && len2.is_finite() {
            // to the plane, along its normal towards the ray's side
            shift -= g[b] * (side * w * depth / len2);
        }
    }
    // only the part along the geometric normal, away from the surface
    let len2 = geo.length_squared();
    if !(len2 > 0.0 && len2.is_finite()) {
        return DVec3::ZERO;
    }
    let out = geo * (-side / len2.sqrt());
    let d = shift.dot(out);
    if d > 0.0 {
        out * d.min(MAX_OFFSET_VOXELS)
    } else {
        DVec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corners(f: impl Fn(DVec3) -> f64) -> [f64; 8] {
        std::array::from_fn(|b| f(DVec3::new((b & 1) as f64, ((b >> 1) & 1) as f64, (b >> 2) as f64)))
    }

    #[test]
    fn a_linear_field_needs_no_offset() {
        let f = |p: DVec3| 2.0 * p.x - 0.5 * p.y + p.z;
        let g = [DVec3::new(2.0, -0.5, 1.0); 8];
        let u = DVec3::new(0.3, 0.6, 0.2);
        let o = offset(&corners(f), &g, u, f(u), true);
        assert!(o.length() < 1e-12, "{o}");
    }

    /// A sphere of radius 3 centred 2.5 below the cell's centre: the
    /// interpolant's surface sags below the sphere inside the cell, the
    /// corners' tangent planes lie above the hit, and the offset moves it
    /// up (outwards), by a fraction of a voxel.
    #[test]
    fn a_hit_below_the_tangent_planes_moves_out_towards_the_true_surface() {
        let centre = DVec3::new(0.5, 0.5, -2.5);
        let f = |p: DVec3| 3.0 - (p - centre).length(); // > 0 inside
        let g: [DVec3; 8] = std::array::from_fn(|b| {
            let c = DVec3::new((b & 1) as f64, ((b >> 1) & 1) as f64, (b >> 2) as f64);
            -(c - centre).normalize()
        });
        let v = corners(f);
        // the interpolant's crossing above the cell's centre, by bisection in z
        let tri = |u: DVec3| {
            (0..8)
                .map(|b| {
                    let w = (if b & 1 == 1 { u.x } else { 1.0 - u.x })
                        * (if b & 2 == 2 { u.y } else { 1.0 - u.y })
                        * (if b & 4 == 4 { u.z } else { 1.0 - u.z });
                    w * v[b]
                })
                .sum::<f64>()
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if tri(DVec3::new(0.5, 0.5, m)) > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        let u = DVec3::new(0.5, 0.5, lo);
        let true_z = centre.z + 3.0;
        assert!(u.z < true_z, "the interpolant sags: {} vs {true_z}", u.z);
        let o = offset(&v, &g, u, 0.0, true);
        assert!(o.z > 0.0 && o.x.abs() < 1e-12 && o.y.abs() < 1e-12, "{o}");
        // the sphere is 0.086 above the hit; the corners' planes, 0.1-0.2
        assert!(o.z > 0.05 && o.z < 0.3, "{} + {}, sphere at {true_z}", u.z, o.z);
        // seen from inside, the same hit is already on the ray's side of
        // every plane: no offset
        assert_eq!(offset(&v, &g, u, 0.0, false), DVec3::ZERO);
    }

    #[test]
    fn the_offset_is_capped_and_never_nan() {
        let v = [0.0, 0.0, 0.0, 0.0, 100.0, 100.0, 100.0, 100.0];
        let g = [DVec3::new(0.0, 0.0, 1e-3); 8];
        let o = offset(&v, &g, DVec3::splat(0.5), 0.0, true);
        assert!((o.length() - MAX_OFFSET_VOXELS).abs() < 1e-12, "{o}");
        let g = [DVec3::new(f64::NAN, 0.0, 0.0); 8];
        assert_eq!(offset(&v, &g, DVec3::splat(0.5), 0.0, true), DVec3::ZERO);
    }
}
