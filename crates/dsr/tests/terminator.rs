//! The shadow terminator (issue 17 item 3): on convex objects nothing may
//! shadow a point but the point's own side facing away from the light, so
//! any pixel that a shadow ray darkens is self-shadowing of the faceted
//! interpolant under smooth normals. The offset of shadow-ray origins
//! (`shade::terminator`) must remove nearly all of it; without the offset
//! the same scenes show it, so the test can fail.

use crate::common::{field, one_surface_scene};
use dsr::math::DVec3;
use dsr::render::{render_scene, Control};
use dsr::scene::{Camera, Light, Projection, ShadowMode, Transform};
use dsr::shade::NormalMethod;

/// A u8-quantised Gaussian blob (sigma 3.5 voxels, peak 200) on 24³, iso
/// 100: a sphere of radius about 4.1 voxels, coarse enough for the
/// interpolant's facets to show; its surface gradient is some 40 levels
/// per voxel.
fn blob() -> dsr::Grid {
    let c = DVec3::splat(11.5);
    field([24; 3], [1.0; 3], [0.0; 3], |p| (200.0 * (-(p - c).length_squared() / (2.0 * 3.5 * 3.5)).exp()).round())
}

/// Hit pixels whose colour differs between shadows `mode` and `off`.
fn self_shadowed(normals: NormalMethod, mode: ShadowMode, offset: bool) -> (usize, usize) {
    let cam = Camera::new(
        DVec3::new(11.5, -30.0, 11.5),
        DVec3::splat(11.5),
        DVec3::Z,
        Projection::Orthographic { ortho_height: 11.0 },
    )
    .unwrap();
    // the light from the side: the terminator runs down the middle
    let light = Light::directional(DVec3::new(-1.0, 0.15, -0.1), DVec3::ONE, 1.0).unwrap();
    let mut s = one_surface_scene(blob(), Transform::default(), 100.0, cam, vec![light], 160, 160);
    s.settings.normals = normals;
    s.settings.terminator_offset = offset;
    s.settings.shadows = mode;
    let on = render_scene(&s, &Control::default()).unwrap();
    s.settings.shadows = ShadowMode::Off;
    let off = render_scene(&s, &Control::default()).unwrap();
    let hits = on.depth.iter().filter(|d| d.is_finite()).count();
    let differ = (0..160 * 160)
        .filter(|&i| {
            on.depth[i].is_finite()
                && on.image.get((i % 160) as u32, (i / 160) as u32) != off.image.get((i % 160) as u32, (i / 160) as u32)
        })
        .count();
    (differ, hits)
}

#[test]
fn the_offset_removes_self_shadowing_on_a_convex_blob() {
    for normals in [NormalMethod::Central, NormalMethod::Smooth] {
        let (before, hits) = self_shadowed(normals, ShadowMode::Fast, false);
        let (after, _) = self_shadowed(normals, ShadowMode::Fast, true);
        eprintln!("{normals:?}: self-shadowed pixels {before} without the offset, {after} with, of {hits} hit");
        assert!(before >= 20, "{normals:?}: the scene should show the terminator without the offset: {before}");
        assert!(after * 10 <= before, "{normals:?}: {after} of {before} self-shadowed pixels remain");
    }
}

#[test]
fn fast_and_naive_agree_with_the_offset() {
    let (fast, _) = self_shadowed(NormalMethod::Central, ShadowMode::Fast, true);
    let (naive, _) = self_shadowed(NormalMethod::Central, ShadowMode::Naive, true);
    assert_eq!(fast, naive);
}
