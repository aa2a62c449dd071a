//! Test meshes shared by the triangle-mesh tests: the axis-aligned box.
#![allow(dead_code)]

use impact_dem::trimesh::TriMesh;
use nalgebra::Vector3;

/// Corners of the box [0,a]x[0,b]x[0,c] shifted by `o` (bit 0 = x, bit 1 = y, bit 2 = z) and
/// its 12 outward (counter-clockwise seen from outside) triangles.
pub fn box_corners_and_triangles(a: f64, b: f64, c: f64, o: Vector3<f64>) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let v = (0..8)
        .map(|i| o + Vector3::new((i & 1) as f64 * a, ((i >> 1) & 1) as f64 * b, ((i >> 2) & 1) as f64 * c))
        .collect();
    let t = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    (v, t)
}

/// The box [0,a]x[0,b]x[0,c] shifted by `o` as a mesh.
pub fn boxed(a: f64, b: f64, c: f64, o: Vector3<f64>) -> TriMesh {
    let (v, t) = box_corners_and_triangles(a, b, c, o);
    TriMesh::from_triangles("box", v, t).expect("a box is a valid mesh")
}

/// The unit box [0,1]^3.
pub fn unit_box() -> TriMesh {
    boxed(1.0, 1.0, 1.0, Vector3::zeros())
}

/// A UV sphere of `n` bands and 2n sectors on the unit sphere, each vertex mapped by `f`
/// (scale it for a ball, stretch it for an ellipsoid); outward triangles.
pub fn uv_sphere_mapped(n: usize, f: impl Fn(Vector3<f64>) -> Vector3<f64>) -> TriMesh {
    let m = 2 * n;
    let mut v = vec![f(Vector3::z())];
    for i in 1..n {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..m {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / m as f64;
            v.push(f(Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())));
        }
    }
    v.push(f(-Vector3::z()));
    let south = (v.len() - 1) as u32;
    let ring = |i: usize, j: usize| (1 + (i - 1) * m + j % m) as u32;
    let mut t = Vec::new();
    for j in 0..m {
        t.push([0, ring(1, j), ring(1, j + 1)]);
        t.push([south, ring(n - 1, j + 1), ring(n - 1, j)]);
    }
    for i in 1..n - 1 {
        for j in 0..m {
            let (a, b, c, d) = (ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1));
            t.push([a, c, d]);
            t.push([a, d, b]);
        }
    }
    TriMesh::from_triangles("uv", v, t).unwrap()
}
