//! `Prepared::with_cache`: the viewer's re-use of cell classes and blocks
//! between frames gives the images a fresh `Prepared` gives, and reclassifies
//! only what changed.

use crate::common::{one_surface_scene, perspective, sphere_field};
use dsr::math::DVec3;
use dsr::scene::{Light, Transform};
use dsr::{render, Control, PrepCache, Prepared};

fn ball_scene() -> dsr::Scene {
    let light = Light::Directional { direction: DVec3::new(-1.0, 1.0, -1.0).normalize(), color: DVec3::ONE };
    let cam = perspective(DVec3::new(60.0, -80.0, 50.0), DVec3::splat(15.5), 30.0);
    one_surface_scene(sphere_field(32, DVec3::splat(15.5), 10.0), Transform::default(), 0.0, cam, vec![light], 48, 40)
}

#[test]
fn cached_preparation_renders_what_a_fresh_one_does() {
    let mut cache = PrepCache::default();
    let mut scene = ball_scene();
    for (iso, eye) in
        [(0.0, [60.0, -80.0, 50.0]), (0.0, [-70.0, 40.0, 30.0]), (3.0, [-70.0, 40.0, 30.0]), (0.0, [5.0, 90.0, 10.0])]
    {
        scene.surfaces[0].iso = iso;
        scene.camera = perspective(DVec3::from_array(eye), DVec3::splat(15.5), 30.0);
        let fresh = render(&Prepared::new(&scene).unwrap(), &Control::default()).unwrap();
        let cached = render(&Prepared::with_cache(&scene, &mut cache).unwrap(), &Control::default()).unwrap();
        assert_eq!(fresh.image.pixels, cached.image.pixels, "iso {iso}, eye {eye:?}");
        assert_eq!(fresh.depth, cached.depth);
    }
}

#[test]
fn cache_keeps_classes_of_unchanged_isovalues_and_forgets_the_rest() {
    let mut cache = PrepCache::default();
    let mut scene = ball_scene();
    let first = Prepared::with_cache(&scene, &mut cache).unwrap().classes(0) as *const _;
    scene.camera = perspective(DVec3::new(-70.0, 40.0, 30.0), DVec3::splat(15.5), 30.0);
    let same = Prepared::with_cache(&scene, &mut cache).unwrap().classes(0) as *const _;
    assert_eq!(first, same, "a new camera reclassifies nothing");
    scene.surfaces[0].iso = 2.0;
    let p = Prepared::with_cache(&scene, &mut cache).unwrap();
    assert_ne!(first, p.classes(0) as *const _, "a new isovalue gets its own classes");
    let (t_new, _) = p.classes(0).counts();
    let (t_old, _) = Prepared::new(&ball_scene()).unwrap().classes(0).counts();
    assert!(t_new < t_old, "the smaller ball (iso 2) has fewer transverse cells: {t_new} vs {t_old}");
    drop(p);
    // another scene's volumes (a new grid, same isovalue as a cached entry)
    // empty the cache instead of reusing its classes
    scene.surfaces[0].iso = 0.0;
    Prepared::with_cache(&scene, &mut cache).unwrap();
    let mut other = ball_scene();
    other.volumes[0] = dsr::scene::Volume::new(
        "v",
        std::sync::Arc::new(sphere_field(32, DVec3::splat(15.5), 6.0)),
        &Transform::default(),
    )
    .unwrap();
    let q = Prepared::with_cache(&other, &mut cache).unwrap();
    assert_eq!(q.classes(0).counts(), Prepared::new(&other).unwrap().classes(0).counts());
    assert_ne!(q.classes(0).counts().0, t_old);
}
