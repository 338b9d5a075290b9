//! Generated meshes: boxes, UV spheres and tori.
//!
//! Every mesh here is closed and consistently oriented with outward normals
//! (counter-clockwise seen from outside), so its generalised winding number
//! is 1 inside and 0 outside. They serve tests, benches and examples that
//! must run without data files.

use std::f64::consts::PI;

use glam::DVec3;

use super::trimesh::{push_fan, TriMesh};

/// An axis-aligned box from `lo` to `hi`: 8 vertices, 12 triangles.
pub fn cuboid(lo: DVec3, hi: DVec3) -> TriMesh {
    let positions = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let quads: [[u32; 4]; 6] = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let mut triangles = Vec::with_capacity(12);
    for q in quads {
        push_fan(&q, &mut triangles);
    }
    TriMesh { positions, triangles }
}

/// A UV sphere with `rings` bands of latitude (at least 2) and `segments`
/// of longitude (at least 3), poles on the z axis. Vertices lie on the
/// sphere; faces are chords, so the mesh is slightly inside it (by at most
/// `radius * (1 - cos(π / max(rings, segments/2)))`).
pub fn uv_sphere(center: DVec3, radius: f64, rings: usize, segments: usize) -> TriMesh {
    let (rings, segments) = (rings.max(2), segments.max(3));
    let mut positions = vec![center + DVec3::Z * radius];
    for i in 1..rings {
        let theta = PI * i as f64 / rings as f64;
        for j in 0..segments {
            let phi = 2.0 * PI * j as f64 / segments as f64;
            let dir = DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            positions.push(center + dir * radius);
        }
    }
    positions.push(center - DVec3::Z * radius);
    let south = (positions.len() - 1) as u32;
    let v = |i: usize, j: usize| (1 + (i - 1) * segments + j % segments) as u32;

    let mut triangles = Vec::with_capacity(2 * rings * segments);
    for j in 0..segments {
        triangles.push([0, v(1, j), v(1, j + 1)]);
        for i in 1..rings - 1 {
            triangles.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            triangles.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
        triangles.push([v(rings - 1, j), south, v(rings - 1, j + 1)]);
    }
    TriMesh { positions, triangles }
}

/// A torus around the z axis through `center`: tube radius `minor` at
/// distance `major` from the axis, with `rings` steps around the axis and
/// `segments` around the tube (at least 3 each).
pub fn torus(center: DVec3, major: f64, minor: f64, rings: usize, segments: usize) -> TriMesh {
    let (rings, segments) = (rings.max(3), segments.max(3));
    let mut positions = Vec::with_capacity(rings * segments);
    for i in 0..rings {
        let u = 2.0 * PI * i as f64 / rings as f64;
        for j in 0..segments {
            let v = 2.0 * PI * j as f64 / segments as f64;
            let rho = major + minor * v.cos();
            positions.push(center + DVec3::new(rho * u.cos(), rho * u.sin(), minor * v.sin()));
        }
    }
    let p = |i: usize, j: usize| ((i % rings) * segments + j % segments) as u32;
    let mut triangles = Vec::with_capacity(2 * rings * segments);
    for i in 0..rings {
        for j in 0..segments {
            triangles.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
            triangles.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
        }
    }
    TriMesh { positions, triangles }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::voxelise::winding_number;

    #[test]
    fn shapes_are_closed_and_outward() {
        let c = DVec3::new(1.0, 2.0, 3.0);
        let cases = [
            (cuboid(c, c + DVec3::new(2.0, 1.0, 3.0)), c + DVec3::new(1.0, 0.5, 1.5)),
            (uv_sphere(c, 2.0, 12, 24), c),
            (torus(c, 2.0, 0.5, 32, 16), c + DVec3::new(2.0, 0.0, 0.0)),
        ];
        for (mesh, inside) in cases {
            assert!(TriMesh::new(mesh.positions.clone(), mesh.triangles.clone()).is_ok());
            assert!(mesh.is_closed());
            assert!((winding_number(&mesh, inside) - 1.0).abs() < 1e-9);
            assert!(winding_number(&mesh, c + DVec3::splat(10.0)).abs() < 1e-9);
        }
        // The torus hole is outside.
        assert!(winding_number(&torus(c, 2.0, 0.5, 32, 16), c).abs() < 1e-9);
    }
}
