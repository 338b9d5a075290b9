//! The Amanatides–Woo 3D-DDA over the cells of a grid, in index space.
//!
//! Index space has sample `(i, j, k)` at point `(i, j, k)`, so cells are unit
//! cubes and the grid's box is `[0, dims - 1]`. The ray is clipped to that
//! box first; then each step moves to the face-adjacent cell whose boundary
//! the ray crosses first. Consecutive spans tile the clipped interval exactly
//! (`t_exit` of one span is `t_enter` of the next). When the ray crosses an
//! edge or corner exactly, the cells touched only at that point are visited
//! with a zero-length span.
//!
//! Direction components equal to `+0.0` or `-0.0` never step along that axis.

use crate::math::{clip_to_box_inv, max_of, min_of, DVec3, Ray};

/// One cell along a ray and the ray-parameter interval inside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellSpan {
    /// The cell's integer coordinates.
    pub cell: [usize; 3],
    /// Ray parameter where the ray enters the cell.
    pub t_enter: f64,
    /// Ray parameter where it leaves.
    pub t_exit: f64,
}

/// Iterator over the cells a ray passes through, in order of increasing `t`.
///
/// The parameter of the next boundary on each axis is computed afresh from
/// that boundary's coordinate at every step (one multiply by the reciprocal
/// direction), so long walks do not accumulate rounding, and a walk over
/// blocks of cells meets block boundaries at exactly the parameters a cell
/// walk computes for them.
#[derive(Clone, Debug)]
pub struct Dda {
    cell: [i64; 3],
    step: [i64; 3],
    limit: [i64; 3],
    /// Coordinate of the boundary crossed next on each axis.
    bound: [f64; 3],
    /// Change of `bound` per step (± the cell size, 0 on a still axis).
    bound_step: [f64; 3],
    /// Ray parameter of that boundary (`inf` on a still axis).
    t_next: [f64; 3],
    origin: [f64; 3],
    inv: [f64; 3],
    t: f64,
    t_end: f64,
    done: bool,
}

impl Dda {
    /// Starts a traversal of the `cell_dims` cells along `ray` (in index
    /// space), restricted to `t` in `[t_min, t_max]`. Returns `None` when the
    /// ray misses the grid box in that interval or the grid has no cells.
    pub fn new(ray: &Ray, cell_dims: [usize; 3], t_min: f64, t_max: f64) -> Option<Self> {
        if cell_dims.contains(&0) {
            return None;
        }
        let hi = DVec3::new(cell_dims[0] as f64, cell_dims[1] as f64, cell_dims[2] as f64);
        let inv = ray.dir.recip();
        let (t0, t1) = clip_to_box_inv(ray, inv, DVec3::ZERO, hi, t_min, t_max)?;
        Some(Self::from_clipped(ray, inv, cell_dims, t0, t1))
    }

    /// As [`Dda::new`] for an interval `[t0, t1]` already inside the grid
    /// box (no clipping), `inv` the reciprocal of the ray's direction
    /// (`ray.dir.recip()`); `cell_dims` must have no zero.
    #[inline(always)]
    pub fn from_clipped(ray: &Ray, inv: DVec3, cell_dims: [usize; 3], t0: f64, t1: f64) -> Self {
        debug_assert!(!cell_dims.contains(&0));
        let hi = cell_dims.map(|n| n as i64);
        Self::in_box(ray, inv, [0; 3], hi, 1.0, t0, t1)
    }

    /// A walk over the cells `lo..hi` (per axis, exclusive `hi`) of a lattice
    /// of cubes of edge `size` (cell `c` spans `[c·size, (c+1)·size]`), along
    /// `ray` with reciprocal direction `inv`, over `[t0, t1]`, an interval
    /// already inside that box: the starting cell is the one holding
    /// `ray.at(t0)`, clamped into the box. `lo < hi` on every axis.
    #[inline(always)]
    pub fn in_box(ray: &Ray, inv: DVec3, lo: [i64; 3], hi: [i64; 3], size: f64, t0: f64, t1: f64) -> Self {
        let p = ray.at(t0).to_array();
        let (origin, dir, inv) = (ray.origin.to_array(), ray.dir.to_array(), inv.to_array());
        let mut w = Dda {
            cell: [0; 3],
            step: [0; 3],
            limit: [0; 3],
            bound: [0.0; 3],
            bound_step: [0.0; 3],
            t_next: [f64::INFINITY; 3],
            origin,
            inv,
            t: t0,
            t_end: t1,
            done: false,
        };
        let per_size = 1.0 / size;
        for a in 0..3 {
            let (o, d, inv) = (origin[a], dir[a], inv[a]);
            // truncation is the floor here: a negative coordinate is clamped to lo >= 0
            let mut c = ((p[a] * per_size) as i64).clamp(lo[a], hi[a] - 1);
            if !inv.is_finite() {
                // a still axis, or one so slow (subnormal) that it never
                // reaches a boundary in any finite interval
            } else if d > 0.0 {
                // a point exactly on a boundary belongs to the cell ahead
                w.step[a] = 1;
                w.limit[a] = hi[a];
                if ((c + 1) as f64 * size - o) * inv <= t0 && c + 1 < hi[a] {
                    c += 1;
                }
                w.bound[a] = (c + 1) as f64 * size;
                w.bound_step[a] = size;
                w.t_next[a] = (w.bound[a] - o) * inv;
            } else if d < 0.0 {
                w.step[a] = -1;
                w.limit[a] = lo[a] - 1;
                // moving down: a point on boundary c belongs to cell c - 1
                if p[a] <= c as f64 * size && c > lo[a] && (c as f64 * size - o) * inv <= t0 {
                    c -= 1;
                }
                w.bound[a] = c as f64 * size;
                w.bound_step[a] = -size;
                w.t_next[a] = (w.bound[a] - o) * inv;
            }
            w.cell[a] = c;
        }
        debug_assert!(lo.iter().all(|&l| l >= 0));
        w
    }

    /// The span of the current cell, or `None` when the walk is over.
    #[inline]
    pub fn current(&self) -> Option<CellSpan> {
        if self.done {
            return None;
        }
        // the first boundary ahead: the next axis's
        let t = &self.t_next;
        Some(CellSpan {
            cell: [self.cell[0] as usize, self.cell[1] as usize, self.cell[2] as usize],
            t_enter: self.t,
            t_exit: max_of(min_of(min_of(t[0], t[1]), min_of(t[2], self.t_end)), self.t),
        })
    }

    /// The current cell's coordinates (meaningless once the walk is over).
    #[inline(always)]
    pub fn cell(&self) -> [i64; 3] {
        self.cell
    }

    /// Whether the walk is over.
    #[inline(always)]
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Moves to the next cell along the ray.
    #[inline(always)]
    pub fn advance(&mut self) {
        self.advance_while(|_| false);
    }

    /// Advances past the current cell and every following cell for which
    /// `skip(cell)` holds (a tight loop: no spans are built); returns how
    /// many cells were left behind. The walk then stands at the first cell
    /// for which `skip` is false, or is over.
    #[inline(always)]
    pub fn advance_while(&mut self, mut skip: impl FnMut([i64; 3]) -> bool) -> u64 {
        if self.done {
            return 1;
        }
        // the walk's state in registers, the axis chosen by branches, so
        // that no array is indexed at run time
        let (step, limit, bound_step, origin, inv, t_end) =
            (self.step, self.limit, self.bound_step, self.origin, self.inv, self.t_end);
        let [mut c0, mut c1, mut c2] = self.cell;
        let [mut n0, mut n1, mut n2] = self.t_next;
        let [mut b0, mut b1, mut b2] = self.bound;
        let mut t = self.t;
        let mut n = 0;
        macro_rules! step_axis {
            ($a:literal, $c:ident, $tn:ident, $b:ident) => {{
                if $tn >= t_end {
                    true
                } else {
                    $c += step[$a];
                    if $c == limit[$a] {
                        true
                    } else {
                        t = max_of($tn, t);
                        $b += bound_step[$a];
                        $tn = ($b - origin[$a]) * inv[$a];
                        false
                    }
                }
            }};
        }
        let done = loop {
            n += 1;
            let done = if n0 <= n1 && n0 <= n2 {
                step_axis!(0, c0, n0, b0)
            } else if n1 <= n2 {
                step_axis!(1, c1, n1, b1)
            } else {
                step_axis!(2, c2, n2, b2)
            };
            if done || !skip([c0, c1, c2]) {
                break done;
            }
        };
        self.cell = [c0, c1, c2];
        self.t_next = [n0, n1, n2];
        self.bound = [b0, b1, b2];
        self.t = t;
        self.done = done;
        n
    }
}

impl Iterator for Dda {
    type Item = CellSpan;

    #[inline]
    fn next(&mut self) -> Option<CellSpan> {
        let span = self.current()?;
        self.advance();
        Some(span)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(ray: Ray, dims: [usize; 3]) -> Vec<CellSpan> {
        Dda::new(&ray, dims, 0.0, f64::INFINITY).map(|d| d.collect()).unwrap_or_default()
    }

    fn assert_tiles(spans: &[CellSpan]) {
        for w in spans.windows(2) {
            assert_eq!(w[0].t_exit, w[1].t_enter);
            let manhattan: i64 = (0..3).map(|a| (w[0].cell[a] as i64 - w[1].cell[a] as i64).abs()).sum();
            assert_eq!(manhattan, 1, "{w:?} not face-adjacent");
        }
        for s in spans {
            assert!(s.t_exit >= s.t_enter);
        }
    }

    #[test]
    fn axis_aligned_ray_with_negative_zero() {
        let r = Ray::new(DVec3::new(-2.0, 1.5, 2.5), DVec3::new(1.0, -0.0, -0.0));
        let s = cells(r, [4, 4, 4]);
        assert_eq!(s.len(), 4);
        assert_eq!(s[0].cell, [0, 1, 2]);
        assert_eq!(s[3].cell, [3, 1, 2]);
        assert_eq!((s[0].t_enter, s[3].t_exit), (2.0, 6.0));
        assert_tiles(&s);
    }

    #[test]
    fn negative_direction_from_inside() {
        let r = Ray::new(DVec3::new(2.5, 2.5, 2.5), DVec3::new(-1.0, 0.0, 0.0));
        let s = cells(r, [4, 4, 4]);
        assert_eq!(s.iter().map(|c| c.cell[0]).collect::<Vec<_>>(), vec![2, 1, 0]);
        assert_eq!((s[0].t_enter, s[2].t_exit), (0.0, 2.5));
    }

    #[test]
    fn ray_on_a_cell_boundary_moving_down_starts_below() {
        let r = Ray::new(DVec3::new(2.0, 0.5, 0.5), DVec3::new(-1.0, 0.0, 0.0));
        let s = cells(r, [4, 1, 1]);
        assert_eq!(s.iter().map(|c| c.cell[0]).collect::<Vec<_>>(), vec![1, 0]);
    }

    #[test]
    fn grazing_an_edge_and_diagonal_through_corners() {
        let r = Ray::new(DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0));
        let s = cells(r, [3, 3, 3]);
        assert_eq!(s.len(), 3);
        let d = Ray::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        let s = cells(d, [3, 3, 3]);
        assert_tiles(&s);
        assert_eq!(s.first().unwrap().cell, [0, 0, 0]);
        assert_eq!(s.last().unwrap().cell, [2, 2, 2]);
        let miss = Ray::new(DVec3::new(-1.0, 3.5, 0.0), DVec3::new(1.0, 0.0, 0.0));
        assert!(cells(miss, [3, 3, 3]).is_empty());
    }

    #[test]
    fn random_rays_tile_their_interval() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let o = DVec3::new(rnd() * 12.0 - 3.0, rnd() * 12.0 - 3.0, rnd() * 12.0 - 3.0);
            let d = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
            let r = Ray::new(o, d);
            let dims = [5, 6, 7];
            let s = cells(r, dims);
            assert_tiles(&s);
            if let Some((t0, t1)) =
                crate::math::clip_to_box(&r, DVec3::ZERO, DVec3::new(5.0, 6.0, 7.0), 0.0, f64::INFINITY)
            {
                assert!(!s.is_empty());
                assert!((s[0].t_enter - t0).abs() < 1e-12);
                assert!((s.last().unwrap().t_exit - t1).abs() < 1e-9 * (1.0 + t1));
                for sp in &s {
                    let mid = r.at(0.5 * (sp.t_enter + sp.t_exit));
                    for a in 0..3 {
                        assert!(mid[a] >= sp.cell[a] as f64 - 1e-9 && mid[a] <= sp.cell[a] as f64 + 1.0 + 1e-9);
                    }
                }
            }
        }
    }
}
