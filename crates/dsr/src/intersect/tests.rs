//! Tests of the walk engine's users against each other and against analytic
//! fields: the crossings iterator, `first_hit` and the occlusion walks.

use proptest::prelude::*;

use super::*;
use crate::classify::{CellClasses, MinMaxBlocks};
use crate::math::DVec3;
use crate::volume::sample::value_at;
use crate::Grid;

/// A field over `grid` for `iso`, with or without min/max blocks.
struct Owned {
    grid: Grid,
    classes: CellClasses,
    blocks: MinMaxBlocks,
}

impl Owned {
    fn new(grid: Grid, iso: f64) -> Self {
        let classes = CellClasses::new(&grid, iso);
        let blocks = MinMaxBlocks::new(&grid);
        Owned { grid, classes, blocks }
    }

    fn field(&self, with_blocks: bool) -> Field<'_> {
        let (blocks, active) = if with_blocks {
            (Some(&self.blocks), self.blocks.active_bounds(self.classes.iso(), self.classes.cell_dims()))
        } else {
            (None, None)
        };
        Field { grid: &self.grid, classes: &self.classes, blocks, active }
    }
}

fn all(field: &Field, ray: &Ray, t_min: f64, t_max: f64, method: Method) -> Vec<Crossing> {
    crossings(field, ray, t_min, t_max, method, &mut TraversalStats::default()).collect()
}

/// Every (field, method) combination the tests run.
fn each_field(f: &Owned, mut check: impl FnMut(&Field, Method)) {
    for with_blocks in [false, true] {
        for method in [Method::Linear, Method::Exact] {
            check(&f.field(with_blocks), method);
        }
    }
}

/// A spherical shell around (20, 20, 20): inside (value above 0) for
/// 9 < r < 15.
fn shell() -> Owned {
    let g = Grid::from_fn([41, 41, 41], [1.0; 3], [0.0; 3], |i, j, k| {
        let r = DVec3::new(i as f64 - 20.0, j as f64 - 20.0, k as f64 - 20.0).length();
        (3.0 - (r - 12.0).abs()) as f32
    })
    .unwrap();
    Owned::new(g, 0.0)
}

const CENTRE: DVec3 = DVec3::new(20.0, 20.0, 20.0);

fn assert_crossings(got: &[Crossing], expected: &[(f64, bool)], tol: f64, what: &str) {
    let summary: Vec<(f64, bool)> = got.iter().map(|c| (c.hit.t, c.entering)).collect();
    assert_eq!(got.len(), expected.len(), "{what}: {summary:?}");
    for (c, &(t, entering)) in got.iter().zip(expected) {
        assert!((c.hit.t - t).abs() <= tol, "{what}: {summary:?}, expected {expected:?}");
        assert_eq!(c.entering, entering, "{what}: {summary:?}");
    }
}

#[test]
fn ray_through_the_centre_of_a_shell_crosses_it_four_times_in_order() {
    let f = shell();
    let d = DVec3::new(1.0, 0.37, 0.21).normalize();
    let ray = Ray::new(CENTRE - 30.0 * d, d);
    each_field(&f, |field, method| {
        let got = all(field, &ray, 0.0, f64::INFINITY, method);
        let expected = [(15.0, true), (21.0, false), (39.0, true), (45.0, false)];
        assert_crossings(&got, &expected, 0.1, &format!("{method:?}, blocks {}", field.blocks.is_some()));
        // each on the interpolant's surface, and the first is first_hit's hit
        if method == Method::Exact {
            for c in &got {
                assert!(value_at(field.grid, ray.at(c.hit.t)).abs() < 1e-5);
            }
        }
        assert_eq!(Some(got[0].hit), first_hit(field, &ray, 0.0, f64::INFINITY, method, &mut Default::default()));
        // a window holds the crossings inside it
        let inner = all(field, &ray, 18.0, 42.0, method);
        assert_eq!(inner, got[1..3]);
    });
}

#[test]
fn a_ray_starting_inside_the_solid_leaves_first() {
    let f = shell();
    let d = DVec3::new(0.3, -1.0, 0.45).normalize();
    each_field(&f, |field, method| {
        let what = format!("{method:?}, blocks {}", field.blocks.is_some());
        // outward from r = 12: out at r = 15
        let out = Ray::new(CENTRE + 12.0 * d, d);
        assert_crossings(&all(field, &out, 0.0, f64::INFINITY, method), &[(3.0, false)], 0.1, &what);
        // inward: out at r = 9, back in and out on the far side
        let inward = Ray::new(CENTRE + 12.0 * d, -d);
        let expected = [(3.0, false), (21.0, true), (27.0, false)];
        assert_crossings(&all(field, &inward, 0.0, f64::INFINITY, method), &expected, 0.1, &what);
        // the full search and the fast scan agree that the ray is blocked
        let mut stats = TraversalStats::default();
        assert!(Search::new(field, &out, method, &mut stats).blocked(0.0, 100.0));
        let mut pending = vec![];
        let scan = Search::new(field, &out, method, &mut stats).scan(0.0, 100.0, false, &mut pending);
        // (the shell is thick enough to hold interior cells at r = 12)
        assert_eq!(scan, occlusion::Scan::Interior);
        // and that a segment ending before the surface, still inside, is blocked too
        assert!(Search::new(field, &out, method, &mut stats).blocked(0.0, 1.0));
    });
}

#[test]
fn crossings_on_sample_points_along_a_cell_edge_are_yielded_once() {
    // the ray runs along the edge y = z = 20; the shell's surfaces cross it
    // exactly at the samples x = 5, 11, 29, 35 (value = iso: outside)
    let f = shell();
    let ray = Ray::new(DVec3::new(-5.0, 20.0, 20.0), DVec3::X);
    each_field(&f, |field, method| {
        let got = all(field, &ray, 0.0, f64::INFINITY, method);
        let expected = [(10.0, true), (16.0, false), (34.0, true), (40.0, false)];
        assert_crossings(&got, &expected, 1e-6, &format!("{method:?}, blocks {}", field.blocks.is_some()));
    });
    // and the same backwards
    let back = Ray::new(DVec3::new(45.0, 20.0, 20.0), -DVec3::X);
    each_field(&f, |field, method| {
        let got = all(field, &back, 0.0, f64::INFINITY, method);
        let expected = [(10.0, true), (16.0, false), (34.0, true), (40.0, false)];
        assert_crossings(&got, &expected, 1e-6, &format!("back, {method:?}, blocks {}", field.blocks.is_some()));
    });
}

/// Sign changes of the interpolant along `ray` over `[t0, t1]`, sampled at `n` points.
fn sampled_sign_changes(grid: &Grid, ray: &Ray, t0: f64, t1: f64, n: usize) -> Vec<(f64, bool)> {
    let mut out = vec![];
    let mut prev = value_at(grid, ray.at(t0)) > 0.0;
    for i in 1..=n {
        let t = t0 + (t1 - t0) * i as f64 / n as f64;
        let now = value_at(grid, ray.at(t)) > 0.0;
        if now != prev {
            out.push((t, now));
        }
        prev = now;
    }
    out
}

#[test]
fn a_ray_in_a_cell_face_finds_the_sign_changes_of_the_interpolant() {
    // y on a plane of samples, z halfway between two
    let f = shell();
    let d = DVec3::new(1.0, 0.0, 0.05).normalize();
    let ray = Ray::new(DVec3::new(-1.0, 24.0, 17.5), d);
    let t1 = 42.0;
    let expected = sampled_sign_changes(&f.grid, &ray, 1.0, t1, 200_000);
    assert_eq!(expected.len(), 4, "{expected:?}");
    for with_blocks in [false, true] {
        let got = all(&f.field(with_blocks), &ray, 0.0, t1, Method::Exact);
        assert_crossings(&got, &expected, 1e-3, &format!("blocks {with_blocks}"));
    }
}

/// One cell whose interpolant, along the diagonal `x = y = s, z = 0.2`, rises
/// above iso and falls back inside the cell: a sheet thinner than the cell.
fn thin_sheet() -> (Owned, f64) {
    let v = [0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let g = Grid::from_fn([2, 2, 2], [1.0; 3], [0.0; 3], |i, j, k| v[i + 2 * j + 4 * k] as f32).unwrap();
    let f = |s: f64| crate::volume::sample::trilinear(&v, DVec3::new(s, s, 0.2));
    let iso = 0.5 * (f(0.0).max(f(1.0)) + f(0.5));
    assert!(f(0.0) < iso && f(1.0) < iso && f(0.5) > iso);
    (Owned::new(g, iso), iso)
}

#[test]
fn a_sheet_thinner_than_a_cell_is_crossed_twice_in_it_by_the_exact_method() {
    let (f, iso) = thin_sheet();
    let ray = Ray::new(DVec3::new(-1.0, -1.0, 0.2), DVec3::new(1.0, 1.0, 0.0));
    for with_blocks in [false, true] {
        let field = f.field(with_blocks);
        let got = all(&field, &ray, 0.0, 10.0, Method::Exact);
        assert_eq!(got.len(), 2, "{got:?}");
        assert!(got[0].entering && !got[1].entering);
        assert!(got[0].hit.t > 1.0 && got[0].hit.t < 1.5 && got[1].hit.t > 1.5 && got[1].hit.t < 2.0, "{got:?}");
        for c in &got {
            assert_eq!(c.hit.cell, [0, 0, 0]);
            assert!((value_at(&f.grid, ray.at(c.hit.t)) - iso).abs() < 1e-6);
        }
        // the paper's method sees the cell's ends only: both below iso
        assert!(all(&field, &ray, 0.0, 10.0, Method::Linear).is_empty());
    }
}

/// A smooth random field: a few blobs on a small grid.
fn blob_field(dims: [usize; 3], blobs: &[(DVec3, f64)], iso: f64) -> Owned {
    let g = Grid::from_fn(dims, [1.0; 3], [0.0; 3], |i, j, k| {
        let p = DVec3::new(i as f64, j as f64, k as f64);
        blobs.iter().map(|&(c, r)| (r * r - (p - c).length_squared()).max(-4.0)).sum::<f64>() as f32
    })
    .unwrap();
    Owned::new(g, iso)
}

fn vec3(r: std::ops::Range<f64>) -> impl Strategy<Value = DVec3> {
    (r.clone(), r.clone(), r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// The first crossing is first_hit's hit, bit for bit; crossings go in
    /// order of `t`, stay in the interval and alternate between entering and
    /// leaving; the full occlusion search agrees with them.
    #[test]
    fn crossings_start_at_first_hit_and_alternate(
        dims in (2usize..20, 2usize..20, 2usize..20),
        blobs in prop::collection::vec((vec3(0.0..20.0), 1.0..6.0f64), 1..5),
        iso in -2.0..8.0f64,
        o in vec3(-6.0..26.0),
        d in vec3(-1.0..1.0),
        t_min in 0.0..4.0f64,
        len in 0.5..60.0f64,
    ) {
        prop_assume!(d.length() > 1e-3);
        let f = blob_field([dims.0, dims.1, dims.2], &blobs, iso);
        let ray = Ray::new(o, d);
        let t_max = t_min + len;
        for with_blocks in [false, true] {
            for method in [Method::Linear, Method::Exact] {
                let field = f.field(with_blocks);
                let got = all(&field, &ray, t_min, t_max, method);
                let first = first_hit(&field, &ray, t_min, t_max, method, &mut Default::default());
                prop_assert_eq!(got.first().map(|c| c.hit), first);
                for c in &got {
                    prop_assert!(c.hit.t >= t_min && c.hit.t <= t_max, "{:?}", c);
                }
                for w in got.windows(2) {
                    prop_assert!(w[1].hit.t >= w[0].hit.t, "{:?}", got);
                    prop_assert!(w[1].entering != w[0].entering, "{:?}", got);
                }
                let mut stats = TraversalStats::default();
                let blocked = Search::new(&field, &ray, method, &mut stats).blocked(t_min, t_max);
                if !got.is_empty() {
                    prop_assert!(blocked);
                }
            }
        }
    }
}
