//! The surface test inside one transverse cell: the paper's linear method and
//! the exact cubic root isolation.
//!
//! Local coordinates of a point `p` (index space) in cell `c` are `p - c`, in
//! [0, 1]³; corner values are ordered by bits `x | y<<1 | z<<2`.
//!
//! The exact test skips its root search where the cubic certainly has no
//! sign change on the span ([`Cubic::keeps_side`]: both ends on one side,
//! and its Bernstein coefficients there too, by a margin far above the
//! rounding of the values the search would compare), so it returns what
//! the search would have, bit for bit.

use super::method::Method;
use crate::math::{clamp_unit, max_of, min_of, DVec3, Ray};
use crate::traverse::CellSpan;
use crate::volume::sample::trilinear;

/// Relative tolerance (of a cell) to which exact roots are refined.
pub const EXACT_TOLERANCE_CELLS: f64 = 1e-7;

/// What is known of the interpolant (minus iso) where the ray enters a cell,
/// from the cell it leaves: the paper carries the exit value of one cell over
/// as the entry value of the next ("a flag is set to indicate the entry point
/// to the next cube"). Carrying it keeps the inside/outside decision at a
/// shared facet identical on both sides, so rounding can never let a ray slip
/// into the solid through a facet whose value equals iso (common with integer
/// data and integer isovalues).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Entry {
    /// Nothing known (the first cell of a walk).
    Unknown,
    /// The previous cell was exterior: the entry value is at most iso.
    Outside,
    /// The previous cell was interior: the entry value is above iso.
    Inside,
    /// The previous cell was transverse and left with this value minus iso.
    Value(f64),
}

impl Entry {
    /// Whether this says the point is inside the solid.
    pub fn is_inside(self) -> bool {
        match self {
            Entry::Inside => true,
            Entry::Value(v) => inside(v),
            Entry::Unknown | Entry::Outside => false,
        }
    }

    /// The entry value to use given the one computed in this cell.
    #[inline]
    fn resolve(self, computed: f64) -> f64 {
        match self {
            Entry::Unknown => computed,
            Entry::Outside => computed.min(0.0),
            Entry::Inside => {
                if computed > 0.0 {
                    computed
                } else {
                    f64::MIN_POSITIVE
                }
            }
            Entry::Value(v) => v,
        }
    }
}

/// Inside means above iso; a value equal to iso is outside (as in the
/// paper's corner flag, equation (1)).
#[inline(always)]
fn inside(v: f64) -> bool {
    v > 0.0
}

/// The result of testing one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CellResult {
    /// The first crossing, at ray parameter `t`; `entering`: whether the
    /// ray goes inside there (from values at most iso to values above).
    Hit {
        /// The ray parameter.
        t: f64,
        /// Whether the ray goes inside.
        entering: bool,
    },
    /// No crossing; the ray leaves the cell with this value minus iso.
    Miss(f64),
}

/// The first `t` in `[span.t_enter, span.t_exit]` where the interpolant of
/// `corners` crosses `iso` along `ray` (index space), by `method`, given
/// what is known of the entry value.
pub fn intersect_cell(
    corners: &[f64; 8],
    span: &CellSpan,
    ray: &Ray,
    iso: f64,
    method: Method,
    entry: Entry,
) -> CellResult {
    // a cell with a NaN corner is no-data, never transverse (crate::classify)
    debug_assert!(!corners.iter().any(|v| v.is_nan()), "cell test on a cell with a NaN corner");
    let (t_enter, t_exit) = (span.t_enter, span.t_exit);
    match along_ray(corners, span, ray, iso, method, entry) {
        Along::Linear { fa, fb } => match linear_crossing(fa, fb) {
            Some(s) => CellResult::Hit { t: t_enter + s * (t_exit - t_enter), entering: !inside(fa) },
            None => CellResult::Miss(fb),
        },
        Along::Exact { cubic, f0, fb, tol } => match cubic.first_root(0.0, t_exit - t_enter, f0, fb, tol) {
            Some(s) => CellResult::Hit { t: t_enter + s, entering: !inside(f0) },
            None => CellResult::Miss(fb),
        },
        Along::Rejected { fb } => CellResult::Miss(fb),
    }
}

/// Every crossing of `iso` in one cell, in order, as [`cell_crossings`] finds them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellCrossings {
    /// Ray parameters of the crossings (the first `len` are set), ascending.
    pub t: [f64; 3],
    /// Whether the ray goes inside at each crossing.
    pub entering: [bool; 3],
    /// How many crossings there are (at most three: the interpolant along
    /// a ray is a cubic; at most one with the linear method).
    pub len: usize,
    /// The value (minus iso) where the ray leaves the cell.
    pub exit: f64,
}

/// Every crossing of `iso` in `[span.t_enter, span.t_exit]` along `ray`, by
/// `method`, given what is known of the entry value: with the exact method
/// every sign change of the interpolant (the first one identical to
/// [`intersect_cell`]'s hit), with the linear method the one the paper's
/// equation (2) finds when the ends straddle iso.
#[inline]
pub fn cell_crossings(
    corners: &[f64; 8],
    span: &CellSpan,
    ray: &Ray,
    iso: f64,
    method: Method,
    entry: Entry,
) -> CellCrossings {
    debug_assert!(!corners.iter().any(|v| v.is_nan()), "cell test on a cell with a NaN corner");
    let (t_enter, t_exit) = (span.t_enter, span.t_exit);
    let mut out = CellCrossings { t: [0.0; 3], entering: [false; 3], len: 0, exit: 0.0 };
    match along_ray(corners, span, ray, iso, method, entry) {
        Along::Linear { fa, fb } => {
            if let Some(s) = linear_crossing(fa, fb) {
                out.t[0] = t_enter + s * (t_exit - t_enter);
                out.entering[0] = !inside(fa);
                out.len = 1;
            }
            out.exit = fb;
        }
        Along::Exact { cubic, f0, fb, tol } => {
            cubic.for_each_root(0.0, t_exit - t_enter, f0, fb, tol, |s, entering| {
                out.t[out.len] = t_enter + s;
                out.entering[out.len] = entering;
                out.len += 1;
            });
            out.exit = fb;
        }
        Along::Rejected { fb } => out.exit = fb,
    }
    out
}

/// The interpolant along a ray's span in one cell, as each method sees it.
enum Along {
    /// The values (minus iso) at the entry, resolved with what was carried
    /// over, and at the exit.
    Linear { fa: f64, fb: f64 },
    /// The cubic in `s = t - t_enter`, the resolved entry value `f0`, the
    /// exit value `fb`, and the tolerance in `s` to refine roots to.
    Exact { cubic: Cubic, f0: f64, fb: f64, tol: f64 },
    /// The exact method, the root search skipped: [`Cubic::keeps_side`]
    /// showed it would find none; the exit value `fb`.
    Rejected { fb: f64 },
}

#[inline(always)]
fn along_ray(corners: &[f64; 8], span: &CellSpan, ray: &Ray, iso: f64, method: Method, entry: Entry) -> Along {
    let cell = span.cell;
    let c = DVec3::new(cell[0] as f64, cell[1] as f64, cell[2] as f64);
    let u0 = ray.origin + ray.dir * span.t_enter - c;
    let u1 = ray.origin + ray.dir * span.t_exit - c;
    let fb = trilinear(corners, clamp_unit(u1)) - iso;
    match method {
        Method::Linear => {
            let fa = entry.resolve(trilinear(corners, clamp_unit(u0)) - iso);
            Along::Linear { fa, fb }
        }
        Method::Exact | Method::ExactWithoutReject => {
            let (cubic, f0) = exact_cubic(corners, u0, ray, iso, entry);
            if method == Method::Exact && cubic.keeps_side(span.t_exit - span.t_enter, f0, fb) {
                return Along::Rejected { fb };
            }
            let len_cells = ray.dir.length();
            let tol = if len_cells > 0.0 { EXACT_TOLERANCE_CELLS / len_cells } else { 0.0 };
            Along::Exact { cubic, f0, fb, tol }
        }
    }
}

/// The exact method's cubic for a span from local `u0` along `ray`, and its
/// entry value resolved with what `entry` knows.
#[inline(always)]
fn exact_cubic(corners: &[f64; 8], u0: DVec3, ray: &Ray, iso: f64, entry: Entry) -> (Cubic, f64) {
    let cubic = Cubic::along_ray(corners, u0, ray.dir, iso);
    let f0 = entry.resolve(cubic.eval(0.0));
    (cubic, f0)
}

/// Relative margin of [`Cubic::keeps_side`], of the sum of the cubic's
/// terms' magnitudes over the span: far above the rounding of its Bernstein
/// coefficients and of the exact test's Horner evaluations (a few ulps of
/// that sum each).
const REJECT_MARGIN: f64 = 1e-12;

/// The paper's equation (2) as a fraction of the span: where the line through
/// `(0, fa)` and `(1, fb)` crosses zero, if the span is transverse (one end
/// inside, the other not).
#[inline]
pub fn linear_crossing(fa: f64, fb: f64) -> Option<f64> {
    if inside(fa) == inside(fb) {
        return None;
    }
    Some((fa / (fa - fb)).clamp(0.0, 1.0))
}

impl CellResult {
    /// The hit parameter, if any.
    pub fn hit(self) -> Option<f64> {
        match self {
            CellResult::Hit { t, .. } => Some(t),
            CellResult::Miss(_) => None,
        }
    }
}

/// `a s³ + b s² + c s + d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic {
    /// Coefficients, highest degree first.
    pub coef: [f64; 4],
}

impl Cubic {
    /// The trilinear interpolant of `corners`, minus `iso`, along
    /// `u(s) = u0 + s * du` (local coordinates): the nested lerps of
    /// [`trilinear`] carried out on polynomials in `s` (linear along x,
    /// quadratic after y, cubic after z), some 50 flops.
    #[inline]
    pub fn along_ray(corners: &[f64; 8], u0: DVec3, du: DVec3, iso: f64) -> Self {
        let v = corners;
        // along x, the four edges: e(s) = e0 + e1 s
        let edge = |a: f64, b: f64| {
            let d = b - a;
            (a + d * u0.x, d * du.x)
        };
        let (e00, e10, e01, e11) = (edge(v[0], v[1]), edge(v[2], v[3]), edge(v[4], v[5]), edge(v[6], v[7]));
        // along y: q(s) = e_lo + (e_hi - e_lo)(u0.y + du.y s), a quadratic
        let face = |lo: (f64, f64), hi: (f64, f64)| {
            let (d0, d1) = (hi.0 - lo.0, hi.1 - lo.1);
            (lo.0 + d0 * u0.y, lo.1 + d0 * du.y + d1 * u0.y, d1 * du.y)
        };
        let (q0, q1) = (face(e00, e10), face(e01, e11));
        // along z: the cubic q0 + (q1 - q0)(u0.z + du.z s)
        let (d0, d1, d2) = (q1.0 - q0.0, q1.1 - q0.1, q1.2 - q0.2);
        let (z0, z1) = (u0.z, du.z);
        Cubic { coef: [d2 * z1, q0.2 + d2 * z0 + d1 * z1, q0.1 + d1 * z0 + d0 * z1, q0.0 + d0 * z0 - iso] }
    }

    /// The value at `s` (Horner).
    #[inline(always)]
    pub fn eval(&self, s: f64) -> f64 {
        let [a, b, c, d] = self.coef;
        ((a * s + b) * s + c) * s + d
    }

    /// Whether [`Cubic::first_root`] on `[0, h]` with end values `f0`, `f1`
    /// certainly finds no sign change: the ends are on one side of zero and
    /// the cubic's Bernstein coefficients on `[0, h]` (whose range holds
    /// every value on it) are on that side by more than a margin covering
    /// the rounding of them and of the values `first_root` evaluates.
    #[inline(always)]
    pub fn keeps_side(&self, h: f64, f0: f64, f1: f64) -> bool {
        let side = inside(f0);
        if inside(f1) != side {
            return false;
        }
        let [a, b, c, d] = self.coef;
        // the cubic in tau = s / h: d + c' tau + b' tau² + a' tau³
        let (c1, b1) = (c * h, b * h * h);
        let a1 = a * h * h * h;
        const THIRD: f64 = 1.0 / 3.0;
        let p1 = d + c1 * THIRD;
        let p2 = d + (c1 + c1 + b1) * THIRD;
        let p3 = d + c1 + b1 + a1;
        // (plus the least normal number, for underflow)
        let margin = REJECT_MARGIN * (d.abs() + c1.abs() + b1.abs() + a1.abs()) + f64::MIN_POSITIVE;
        if side {
            min_of(min_of(d, p1), min_of(p2, p3)) > margin
        } else {
            max_of(max_of(d, p1), max_of(p2, p3)) < -margin
        }
    }

    /// Roots of the derivative strictly inside `(s0, s1)`, ascending.
    fn extrema(&self, s0: f64, s1: f64) -> ([f64; 2], usize) {
        let [a, b, c, _] = self.coef;
        let (qa, qb, qc) = (3.0 * a, 2.0 * b, c);
        let mut out = [0.0; 2];
        let mut n = 0;
        let mut push = |r: f64| {
            if r > s0 && r < s1 {
                out[n] = r;
                n += 1;
            }
        };
        let scale = qa.abs().max(qb.abs()).max(qc.abs());
        if scale == 0.0 {
            return (out, 0);
        }
        if qa.abs() <= 1e-12 * scale {
            if qb != 0.0 {
                push(-qc / qb);
            }
        } else {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                // numerically stable quadratic roots
                let q = -0.5 * (qb + qb.signum() * disc.sqrt());
                let (mut r1, mut r2) = (q / qa, if q != 0.0 { qc / q } else { q / qa });
                if r1 > r2 {
                    std::mem::swap(&mut r1, &mut r2);
                }
                push(r1);
                if r2 != r1 {
                    push(r2);
                }
            }
        }
        (out, n)
    }

    /// The first sign change (inside to outside or back) in `[s0, s1]`,
    /// refined to `tol`, given the values `f0` at `s0` and `f1` at `s1` (so
    /// that the caller's view of the ends is used). Between consecutive
    /// extrema the cubic is monotone, so each piece holds at most one crossing
    /// and the first piece with a sign change holds the first one.
    #[allow(clippy::needless_range_loop)]
    pub fn first_root(&self, s0: f64, s1: f64, f0: f64, f1: f64, tol: f64) -> Option<f64> {
        let (ext, n) = self.extrema(s0, s1);
        let mut lo = s0;
        let mut f_lo = f0;
        for k in 0..=n {
            let (hi, f_hi) = if k < n { (ext[k], self.eval(ext[k])) } else { (s1, f1) };
            if inside(f_hi) != inside(f_lo) {
                return Some(self.refine(lo, hi, f_lo, f_hi, tol));
            }
            lo = hi;
            f_lo = f_hi;
        }
        None
    }

    /// Every sign change in `[s0, s1]` in order, as [`Cubic::first_root`]
    /// finds the first: `found(s, entering)` for each, refined to `tol`,
    /// with whether the value goes from outside to inside there.
    #[allow(clippy::needless_range_loop)]
    pub fn for_each_root(&self, s0: f64, s1: f64, f0: f64, f1: f64, tol: f64, mut found: impl FnMut(f64, bool)) {
        let (ext, n) = self.extrema(s0, s1);
        let mut lo = s0;
        let mut f_lo = f0;
        for k in 0..=n {
            let (hi, f_hi) = if k < n { (ext[k], self.eval(ext[k])) } else { (s1, f1) };
            if inside(f_hi) != inside(f_lo) {
                found(self.refine(lo, hi, f_lo, f_hi, tol), !inside(f_lo));
            }
            lo = hi;
            f_lo = f_hi;
        }
    }

    /// Safeguarded Newton on a bracket `f(lo) f(hi) <= 0` of a monotone
    /// piece, from the secant's guess: each step's value shrinks the
    /// bracket, a step that would leave it bisects instead, and once a step
    /// is shorter than half of `tol` a probe half a `tol` beyond it closes
    /// the bracket to within `tol`. The result is an end of a bracket at
    /// most `tol` wide, so within `tol` of the root, as with the regula
    /// falsi this replaced, in about half the evaluations.
    fn refine(&self, mut lo: f64, mut hi: f64, mut f_lo: f64, mut f_hi: f64, tol: f64) -> f64 {
        let [a, b, c, _] = self.coef;
        let (a3, b2) = (3.0 * a, 2.0 * b);
        let mut s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(s > lo && s < hi) {
            s = 0.5 * (lo + hi);
        }
        for _ in 0..64 {
            if hi - lo <= tol {
                break;
            }
            let f = self.eval(s);
            if f == 0.0 {
                return s;
            }
            if inside(f) == inside(f_lo) {
                lo = s;
                f_lo = f;
            } else {
                hi = s;
                f_hi = f;
            }
            // Newton from s, which is now an end of the bracket
            let n = s - f / ((a3 * s + b2) * s + c);
            s = if !(n > lo && n < hi) {
                // outside, or no slope: bisect
                0.5 * (lo + hi)
            } else if (n - s).abs() < 0.5 * tol {
                // converged: probe just past n, away from s
                if n > s {
                    min_of(n + 0.5 * tol, hi)
                } else {
                    max_of(n - 0.5 * tol, lo)
                }
            } else {
                n
            };
        }
        // the end of the bracket nearer zero
        if f_lo.abs() <= f_hi.abs() {
            lo
        } else {
            hi
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The span `[0, 1]` of cell (0, 0, 0).
    const SPAN: CellSpan = CellSpan { cell: [0, 0, 0], t_enter: 0.0, t_exit: 1.0 };

    fn ray(o: [f64; 3], d: [f64; 3]) -> Ray {
        Ray::new(DVec3::from(o), DVec3::from(d))
    }

    #[test]
    fn cubic_matches_trilinear_along_ray() {
        let v = [0.3, -1.2, 2.0, 0.7, -0.4, 1.1, 0.9, -2.2];
        let (u0, du) = (DVec3::new(0.1, 0.2, 0.9), DVec3::new(0.7, 0.5, -0.8));
        let c = Cubic::along_ray(&v, u0, du, 0.25);
        for i in 0..=10 {
            let s = i as f64 / 10.0;
            assert!((c.eval(s) - (trilinear(&v, u0 + du * s) - 0.25)).abs() < 1e-12);
        }
    }

    /// A cell whose value is high only near the middle of the x = 0.5 line:
    /// a ray along x enters and leaves below iso but crosses it twice.
    fn double_crossing_cell() -> [f64; 8] {
        // f = 4 y(1-y)-ish is not trilinear; use a saddle: corners chosen so that
        // along y = z = 0.5 the value is a - b(x - 0.5)^2 ... trilinear is linear in x
        // along an axis, so dip with a diagonal ray instead (see test).
        [0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0]
    }

    #[test]
    fn exact_finds_double_crossing_that_linear_misses() {
        let v = double_crossing_cell();
        // along the diagonal x = y = z = s the interpolant is
        // 3s - 6s^2 + 4s^3 ... evaluate: entry 0, exit 1; iso 0.45 is crossed twice
        let r = ray([0.0, 0.0, 0.2], [1.0, 1.0, 0.0]);
        let f = |s: f64| trilinear(&v, DVec3::new(s, s, 0.2));
        let iso = 0.5 * (f(0.0).max(f(1.0)) + f(0.5));
        assert!(f(0.0) < iso && f(1.0) < iso && f(0.5) > iso, "{} {} {}", f(0.0), f(0.5), f(1.0));
        assert_eq!(intersect_cell(&v, &SPAN, &r, iso, Method::Linear, Entry::Unknown).hit(), None);
        let t = intersect_cell(&v, &SPAN, &r, iso, Method::Exact, Entry::Unknown).hit().unwrap();
        assert!(t > 0.0 && t < 0.5);
        assert!((f(t) - iso).abs() < 1e-6);
    }

    #[test]
    fn linear_is_the_papers_equation_2() {
        let v = [0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0]; // f = x
        let r = ray([0.0, 0.5, 0.5], [1.0, 0.0, 0.0]);
        let t = intersect_cell(&v, &SPAN, &r, 0.3, Method::Linear, Entry::Unknown).hit().unwrap();
        assert!((t - 0.3).abs() < 1e-12);
        let te = intersect_cell(&v, &SPAN, &r, 0.3, Method::Exact, Entry::Unknown).hit().unwrap();
        assert!((te - 0.3).abs() < 1e-7);
    }

    #[test]
    fn exact_takes_first_of_three_roots() {
        // f(s) = (s-0.2)(s-0.5)(s-0.8) built directly
        let c = Cubic { coef: [1.0, -1.5, 0.66, -0.08] };
        let r = c.first_root(0.0, 1.0, c.eval(0.0), c.eval(1.0), 1e-12).unwrap();
        assert!((r - 0.2).abs() < 1e-9, "{r}");
    }

    #[test]
    fn every_root_of_a_cubic_in_order_alternating() {
        // (s-0.2)(s-0.5)(s-0.8): below iso at 0, so entering first
        let c = Cubic { coef: [1.0, -1.5, 0.66, -0.08] };
        let mut roots = vec![];
        c.for_each_root(0.0, 1.0, c.eval(0.0), c.eval(1.0), 1e-12, |s, entering| roots.push((s, entering)));
        assert_eq!(roots.len(), 3, "{roots:?}");
        for ((s, entering), (want, want_entering)) in roots.iter().zip([(0.2, true), (0.5, false), (0.8, true)]) {
            assert!((s - want).abs() < 1e-9 && *entering == want_entering, "{roots:?}");
        }
        assert_eq!(roots[0].0, c.first_root(0.0, 1.0, c.eval(0.0), c.eval(1.0), 1e-12).unwrap());
    }

    #[test]
    fn cell_crossings_start_at_the_cell_tests_hit() {
        let v = double_crossing_cell();
        let r = ray([0.0, 0.0, 0.2], [1.0, 1.0, 0.0]);
        let f = |s: f64| trilinear(&v, DVec3::new(s, s, 0.2));
        let iso = 0.5 * (f(0.0).max(f(1.0)) + f(0.5));
        let all = cell_crossings(&v, &SPAN, &r, iso, Method::Exact, Entry::Unknown);
        assert_eq!((all.len, all.entering[..2].to_vec()), (2, vec![true, false]));
        assert_eq!(Some(all.t[0]), intersect_cell(&v, &SPAN, &r, iso, Method::Exact, Entry::Unknown).hit());
        assert!(all.t[1] > 0.5 && (f(all.t[1]) - iso).abs() < 1e-6);
        assert_eq!(all.exit, f(1.0) - iso);
        assert_eq!(cell_crossings(&v, &SPAN, &r, iso, Method::Linear, Entry::Unknown).len, 0);
    }

    #[test]
    fn entry_at_iso_after_an_exterior_cell_is_a_hit() {
        // f = 20 + x: the entry facet is exactly at iso 20; rounding must not
        // hide the crossing when the previous cell was exterior
        let v = [20.0, 21.0, 20.0, 21.0, 20.0, 21.0, 20.0, 21.0];
        let r = ray([0.0, 0.5, 0.5], [1.0, 0.0, 0.0]);
        for m in [Method::Linear, Method::Exact] {
            let e = intersect_cell(&v, &SPAN, &r, 20.0, m, Entry::Outside);
            assert_eq!(e.hit(), Some(0.0), "{m:?}");
            // known inside on entry, inside at exit: no crossing
            assert_eq!(intersect_cell(&v, &SPAN, &r, 20.0, m, Entry::Inside).hit(), None);
        }
    }

    /// A small xorshift generator for the random cells.
    struct Rng(u64);
    impl Rng {
        /// Uniform in [0, 1).
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The span of the line `o + t d` in the unit cell at `cell` (slabs), if any.
    fn clip(cell: [usize; 3], o: DVec3, d: DVec3) -> Option<CellSpan> {
        let lo = DVec3::new(cell[0] as f64, cell[1] as f64, cell[2] as f64);
        let (t0, t1) = crate::math::clip_to_box(&Ray::new(o, d), lo, lo + 1.0, f64::NEG_INFINITY, f64::INFINITY)?;
        (t0 < t1).then_some(CellSpan { cell, t_enter: t0, t_exit: t1 })
    }

    /// Whether the reject skips the exact test on `span`, and the exact
    /// test's own verdict (its first root, if any) without it.
    fn reject_and_exact(v: &[f64; 8], span: &CellSpan, r: &Ray, iso: f64, entry: Entry) -> (bool, Option<f64>) {
        let c = DVec3::new(span.cell[0] as f64, span.cell[1] as f64, span.cell[2] as f64);
        let u0 = r.origin + r.dir * span.t_enter - c;
        let u1 = r.origin + r.dir * span.t_exit - c;
        let fb = trilinear(v, clamp_unit(u1)) - iso;
        let rejected = matches!(along_ray(v, span, r, iso, Method::Exact, entry), Along::Rejected { .. });
        let (cubic, f0) = exact_cubic(v, u0, r, iso, entry);
        (rejected, cubic.first_root(0.0, span.t_exit - span.t_enter, f0, fb, EXACT_TOLERANCE_CELLS))
    }

    #[test]
    fn cheap_reject_only_where_the_exact_test_finds_no_root() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let cell = [3, 5, 7];
        let (mut rejected, mut tangent) = (0, 0);
        for case in 0..40_000 {
            // random corners; every fourth cell integer-valued with an integer iso
            let integer = case % 4 == 0;
            let v: [f64; 8] =
                std::array::from_fn(|_| if integer { (rng.next() * 8.0).floor() } else { 2.0 * rng.next() - 1.0 });
            let p = DVec3::new(rng.next(), rng.next(), rng.next());
            let d = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * (0.2 + 5.0 * rng.next());
            let o = DVec3::new(cell[0] as f64, cell[1] as f64, cell[2] as f64) + p - d * (3.0 * rng.next());
            let r = Ray { origin: o, dir: d };
            let Some(span) = clip(cell, o, d) else { continue };
            let iso = if integer { (rng.next() * 8.0).floor() } else { rng.next() - 0.5 };
            for entry in [Entry::Unknown, Entry::Outside, Entry::Inside, Entry::Value(rng.next() - 0.5)] {
                let (skip, root) = reject_and_exact(&v, &span, &r, iso, entry);
                assert!(!skip || root.is_none(), "rejected a root at {root:?}: {v:?} {span:?} {r:?} iso {iso}");
                rejected += usize::from(skip);
            }
            // iso at the greatest value seen along the segment: the segment
            // touches iso (or crosses it), so it must reach the exact test
            let c = DVec3::new(cell[0] as f64, cell[1] as f64, cell[2] as f64);
            let top = (0..=64)
                .map(|k| span.t_enter + (span.t_exit - span.t_enter) * k as f64 / 64.0)
                .map(|t| trilinear(&v, (r.at(t) - c).clamp(DVec3::ZERO, DVec3::ONE)))
                .fold(f64::NEG_INFINITY, f64::max);
            for entry in [Entry::Unknown, Entry::Outside] {
                assert!(!reject_and_exact(&v, &span, &r, top, entry).0, "rejected a touching segment");
                tangent += 1;
            }
        }
        assert!(rejected > 10_000 && tangent > 10_000, "{rejected} rejected, {tangent} touching");
    }

    #[test]
    fn no_root_no_hit() {
        let v = [1.0; 8];
        let r = ray([0.0, 0.5, 0.5], [1.0, 0.0, 0.0]);
        assert_eq!(intersect_cell(&v, &SPAN, &r, 2.0, Method::Exact, Entry::Unknown).hit(), None);
        assert_eq!(intersect_cell(&v, &SPAN, &r, 2.0, Method::Linear, Entry::Unknown).hit(), None);
    }
}
