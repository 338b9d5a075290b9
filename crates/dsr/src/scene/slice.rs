//! Slice planes: a [`Slice`] is the plane through a volume, cut to the
//! volume's box, coloured by the volume's trilinearly interpolated values
//! through a colour map: an MRI slice standing in the 3-D view. It shows
//! data, not shading, unless `lit`; it may be translucent (`opacity`), and
//! casts a shadow only if `shadows`.

use crate::colormap::Colormap;
use crate::math::{DVec3, Ray};
use crate::scene::placement::Volume;
use crate::scene::plane::FARTHEST_HIT;
use crate::volume::sample::value_at;

/// A slice through one volume.
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// Index into [`Scene::volumes`](crate::scene::Scene::volumes).
    pub volume: usize,
    /// A point on the plane (world space).
    pub point: DVec3,
    /// Unit normal (world space).
    pub normal: DVec3,
    /// The colour map.
    pub colormap: Colormap,
    /// Values mapped to the ends of the colour map.
    pub range: (f64, f64),
    /// In [0, 1]: 1 hides what is behind.
    pub opacity: f64,
    /// Whether the lights shade it (`false`: the colour map's colour as is).
    pub lit: bool,
    /// Whether it casts shadows.
    pub shadows: bool,
}

/// Where a ray meets a slice: the parameter and the data value there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceHit {
    /// Ray parameter.
    pub t: f64,
    /// The volume's interpolated value.
    pub value: f64,
}

/// How far outside the grid's index box a slice point may be and still
/// count as on the slice (index units): the rounding of the world-to-index
/// map, so that a slice at `index = 0` or on the last sample is not lost.
const EDGE_SLACK: f64 = 1e-9;

impl Slice {
    /// The plane of sample index `index` along grid axis `axis` (0, 1, 2)
    /// of `volume`, which is `volumes[vi]`.
    pub fn axis_plane(volume: &Volume, axis: usize, index: f64) -> (DVec3, DVec3) {
        let mut i = DVec3::ZERO;
        i[axis] = index;
        let point = volume.world_from_index().transform_point3(i);
        let mut e = DVec3::ZERO;
        e[axis] = 1.0;
        // a plane's normal maps by the inverse transpose
        let normal = (*volume.normal_from_index() * e).normalize();
        (point, normal)
    }

    /// Where `ray` meets the slice with `t` in `(t_min, t_max)`, inside the
    /// volume's box, on finite data (a NaN value is no data: no hit).
    #[inline]
    pub fn hit(&self, volume: &Volume, ray: &Ray, t_min: f64, t_max: f64) -> Option<SliceHit> {
        let denom = self.normal.dot(ray.dir);
        if denom == 0.0 {
            return None;
        }
        let t = self.normal.dot(self.point - ray.origin) / denom;
        if !(t > t_min && t < t_max && t < FARTHEST_HIT) {
            return None;
        }
        let q = volume.index_from_world().transform_point3(ray.at(t));
        let dims = volume.grid().dims();
        for a in 0..3 {
            let hi = (dims[a] - 1) as f64;
            if !(q[a] >= -EDGE_SLACK && q[a] <= hi + EDGE_SLACK) {
                return None;
            }
        }
        let value = value_at(volume.grid(), q);
        value.is_finite().then_some(SliceHit { t, value })
    }

    /// The colour of `value` through the colour map (linear RGB).
    pub fn color(&self, value: f64) -> DVec3 {
        let (lo, hi) = self.range;
        self.colormap.lookup(if hi != lo { (value - lo) / (hi - lo) } else { 0.5 })
    }
}
