//! How far DSR hit points on a voxelised mesh lie from the mesh itself
//! (issue 4): a UV sphere, a cube and, when `../shared/data` is present, the
//! closed Stanford bunny, at several resolutions. Rays from random
//! directions towards the mesh's centre; for each hit, the exact distance to
//! the nearest triangle (brute force), in voxels.
//!
//! ```sh
//! cargo run --release -p dsr --example voxel_accuracy
//! ```

use dsr::math::{DVec3, Ray};
use dsr::mesh::{load_mesh, shapes, TriMesh};
use dsr::scene::{Camera, Light, Projection, RenderSettings, Scene, Surface, Transform, Volume};
use dsr::shade::Material;
use dsr::voxelise::{point_triangle_dist2, voxelise, VoxeliseOptions};
use dsr::Prepared;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

fn main() {
    let mut meshes: Vec<(&str, TriMesh)> = vec![
        ("UV sphere (r = 1, 16k triangles)", shapes::uv_sphere(DVec3::ZERO, 1.0, 64, 128)),
        ("cube (side 2)", shapes::cuboid(DVec3::splat(-1.0), DVec3::splat(1.0))),
    ];
    if let Ok(b) = load_mesh("../shared/data/meshes/stanford_bunny_decimated_closed.off".as_ref()) {
        meshes.push(("Stanford bunny (closed, 7k triangles)", b));
    }
    println!("| mesh | resolution | voxel | rays hit | max distance (voxels) | mean distance (voxels) |");
    println!("|---|---|---|---|---|---|");
    for (name, mesh) in &meshes {
        let tris: Vec<[DVec3; 3]> = mesh.triangles.iter().map(|t| t.map(|i| mesh.positions[i as usize])).collect();
        let (lo, hi) = mesh.bounds();
        let centre = 0.5 * (lo + hi);
        let extent = (hi - lo).length();
        for res in [32, 64, 128] {
            let opts = VoxeliseOptions { resolution: res, ..VoxeliseOptions::default() };
            let v = voxelise(mesh, &opts, &AtomicBool::new(false), &|_, _| {}).expect("voxelise");
            let voxel = v.grid.spacing().x;
            let cam = Camera::new(
                centre + DVec3::new(3.0, -2.0, 1.5) * extent,
                centre,
                DVec3::Z,
                Projection::Perspective { fov_y_radians: 0.5 },
            )
            .expect("camera");
            let scene = Scene {
                width: 4,
                height: 4,
                samples: 1,
                antialias: dsr::scene::Antialias::Grid,
                background: DVec3::ZERO,
                camera: cam,
                lights: vec![Light::Point { position: cam.eye(), color: DVec3::ONE }],
                settings: RenderSettings {
                    skip_empty: std::env::var_os("DSR_NO_SKIP").is_none(),
                    ..RenderSettings::default()
                },
                volumes: vec![Volume::new("m", Arc::new(v.grid), &Transform::default()).expect("volume")],
                surfaces: vec![Surface {
                    volume: 0,
                    iso: 0.0,
                    material: Material::default(),
                    texture: None,
                    opacity: 1.0,
                }],
                planes: vec![],
                clips: vec![],
                slices: vec![],
            };
            let prep = Prepared::new(&scene).expect("scene");
            let mut seed = 99u64;
            let mut rnd = || {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64
            };
            let (mut hits, mut max, mut sum) = (0usize, 0f64, 0f64);
            for _ in 0..1500 {
                let d = loop {
                    let v = DVec3::new(rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0);
                    if v.length() > 0.1 && v.length() <= 1.0 {
                        break v.normalize();
                    }
                };
                let aim = centre + (DVec3::new(rnd(), rnd(), rnd()) - 0.5) * (hi - lo) * 0.5;
                let hit = prep.intersect(&Ray::new(aim - d * extent * 2.0, d), 0.0, f64::INFINITY);
                if hit.is_none() && std::env::var_os("DSR_DEBUG_MISS").is_some() {
                    eprintln!("miss: {name} res {res} aim {aim:?} dir {d:?}");
                }
                if let Some(h) = hit {
                    let dist =
                        tris.iter().map(|t| point_triangle_dist2(h.point, t)).fold(f64::INFINITY, f64::min).sqrt()
                            / voxel;
                    hits += 1;
                    max = max.max(dist);
                    sum += dist;
                }
            }
            println!("| {name} | {res} | {voxel:.4} | {hits} | {max:.3} | {:.4} |", sum / hits.max(1) as f64);
        }
    }
}
