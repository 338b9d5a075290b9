//! The light's texel plane: how a world point projects to a light's view
//! (perspective from a point light, orthographic along a directional one),
//! and the lowering of a depth over a box of texels.

use crate::math::DVec3;

/// Relative margin by which depths are lowered against rounding.
pub(super) const DEPTH_MARGIN: f64 = 1e-7;

/// How a world point projects to the light's texel plane.
#[derive(Clone, Copy, Debug)]
pub(super) enum Projection {
    /// A point light at `eye`: `z = (x - eye)·axis`, `(u, v) = ((x - eye)·e1, (x - eye)·e2) / z`.
    Perspective { eye: DVec3 },
    /// A directional light: `z = x·axis`, `(u, v) = (x·e1, x·e2)`.
    Orthographic,
}

/// The texel plane of one light's view.
#[derive(Clone, Copy, Debug)]
pub(super) struct LightView {
    pub projection: Projection,
    /// Unit view axis (the light's travel direction for a directional light).
    pub axis: DVec3,
    pub e1: DVec3,
    pub e2: DVec3,
    /// The texel plane's origin and texels per unit, per axis.
    pub uv0: [f64; 2],
    pub per_unit: [f64; 2],
    pub size: [usize; 2],
}

impl LightView {
    /// Light-space depth and texel-plane coordinates of world point `x`.
    #[inline(always)]
    pub fn project(&self, x: DVec3) -> (f64, [f64; 2]) {
        match self.projection {
            Projection::Perspective { eye } => {
                let q = x - eye;
                let z = q.dot(self.axis);
                let inv = 1.0 / z;
                (z, [q.dot(self.e1) * inv, q.dot(self.e2) * inv])
            }
            Projection::Orthographic => (x.dot(self.axis), [x.dot(self.e1), x.dot(self.e2)]),
        }
    }

    /// Lowers to `z_min` the depth of every texel that meets the box
    /// `[lo, hi]` of texel-plane coordinates.
    #[inline]
    pub fn splat(&self, depth: &mut [f64], z_min: f64, lo: [f64; 2], hi: [f64; 2]) {
        let z = z_min - DEPTH_MARGIN * z_min.abs();
        let range = |a: usize| {
            let slack = 1e-9 * (hi[a] - lo[a] + 1.0 / self.per_unit[a]);
            // truncation of a non-negative value is its floor (NaN maps to 0)
            let t = |u: f64| (((u - self.uv0[a]) * self.per_unit[a]).max(0.0) as usize).min(self.size[a] - 1);
            t(lo[a] - slack)..=t(hi[a] + slack)
        };
        let (ru, rv) = (range(0), range(1));
        for j in rv {
            for d in &mut depth[j * self.size[0]..][ru.clone()] {
                if z < *d {
                    *d = z;
                }
            }
        }
    }
}
