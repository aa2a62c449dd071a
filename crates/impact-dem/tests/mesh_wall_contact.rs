//! Triangle-mesh walls in the World. References: a plane wall of the same material (the same
//! contact law, so the same force and overlap), and the rolling-without-slip solution on an
//! incline, a = 5/7 g sin(theta) (solid sphere, I = 2/5 m r^2), which needs the shear history
//! carried across triangle edges.

mod common;
use common::*;
use impact_dem::trimesh::TriMesh;
use impact_dem::{Material, ModelKind, Vec3, WallShape};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

const G: f64 = 9.81;

/// Rectangle mesh `lx` x `ly` [m] in its frame's x-y plane from (0,0), `nx` x `ny` cells.
fn grid(lx: f64, ly: f64, nx: usize, ny: usize) -> TriMesh {
    let mut v = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            v.push(Vec3::new(lx * i as f64 / nx as f64, ly * j as f64 / ny as f64, 0.0));
        }
    }
    let idx = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut t = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            t.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            t.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    TriMesh::from_triangles("grid", v, t).unwrap()
}

fn material() -> Material {
    Material { normal_damping_ratio: 0.2, ..linear_material(2500.0, 1e5, 1e5, 0.5) }
}

/// Drops a sphere onto `floor` (None = plane z = 0) and returns (z, floor force z) after it
/// settled; the sphere sits over (x, y).
fn settle_on(floor: Option<TriMesh>, x: f64, y: f64) -> (f64, f64) {
    let (mut w, m) = world_one_material(material(), ModelKind::Linear);
    match floor {
        None => add_floor(&mut w, m),
        Some(mesh) => {
            w.add_wall(WallShape::Mesh(Box::new(mesh)), m).unwrap();
        }
    }
    w.add_sphere(Vec3::new(x, y, 0.0105), 0.01, m).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_timestep(1e-5).unwrap();
    w.cycle(30_000).unwrap();
    assert_eq!(w.wall_contact_count(), 1, "one contact per flat region");
    (w.positions()[0].z, w.walls()[0].force.z)
}

/// A sphere resting on a two-triangle floor and on a finely triangulated plate (sitting on a
/// vertex shared by six triangles) gives the plane wall's overlap and force to 1e-9.
#[test]
fn sphere_on_mesh_floor_matches_plane_wall() {
    let (z0, f0) = settle_on(None, 0.05, 0.05);
    let mut two = grid(0.1, 0.1, 1, 1);
    two.pose = Isometry3::translation(0.0, 0.0, 0.0);
    let (z1, f1) = settle_on(Some(two), 0.031, 0.057);
    let (z2, f2) = settle_on(Some(grid(0.1, 0.1, 20, 20)), 0.05, 0.05);
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-6;
    println!("plane z {z0} F {f0}; two triangles z {z1} F {f1}; 800 triangles z {z2} F {f2}");
    assert!(rel(-f0, m * G) < 1e-6, "plane carries the weight");
    let (d0, d1, d2) = (0.01 - z0, 0.01 - z1, 0.01 - z2);
    assert!(rel(d1, d0) < 1e-9 && rel(d2, d0) < 1e-9, "overlaps {d0} {d1} {d2}");
    assert!(rel(f1, f0) < 1e-9 && rel(f2, f0) < 1e-9, "forces {f0} {f1} {f2}");
}

/// Rolling on an inclined plane of `theta` [rad] made of `cells` x 2 squares (4 cells x 2
/// triangles per 2 cm): returns the acceleration along the slope measured from the speed
/// change over 0.3 s, the smallest friction force over that time relative to 2/7 m g sin
/// (the rolling solution's), and the largest slip speed of the contact point [m/s]. A shear
/// dashpot (0.3 of critical) removes the start-up oscillation of the shear spring first.
fn incline_rolling(theta: f64, cells: usize) -> (f64, f64, f64) {
    let mat = Material { shear_damping_ratio: 0.3, ..material() };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    let mut mesh = grid(2.0, 0.2, cells, 2);
    let rot = UnitQuaternion::from_euler_angles(0.0, theta, 0.0);
    mesh.pose = Isometry3::from_parts(Translation3::new(-1.0, -0.1, 0.0), rot);
    // Rotation about y by theta: the slope direction is rot * x, the normal rot * z.
    let (down, n) = (rot * Vec3::x(), rot * Vec3::z());
    w.add_wall(WallShape::Mesh(Box::new(mesh)), m).unwrap();
    let r = 0.01;
    let mass = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let dn = mass * G * theta.cos() / 1e5;
    let start = Vec3::new(-1.0, 0.0, 0.0) + rot * Vec3::new(0.2, 0.1, 0.0) + n * (r - dn);
    w.add_sphere(start, r, m).unwrap();
    let g = Vec3::new(0.0, 0.0, -G);
    w.set_gravity(g);
    w.set_timestep(1e-5).unwrap();
    w.cycle(5_000).unwrap();
    let v0 = w.velocities()[0].dot(&down);
    let rolling_friction = 2.0 / 7.0 * mass * G * theta.sin();
    let (mut fmin, mut slip_max) = (f64::INFINITY, 0.0f64);
    for _ in 0..30_000 {
        w.step().unwrap();
        let contact = w.forces()[0] - g * mass;
        let ft = contact - n * contact.dot(&n);
        fmin = fmin.min(ft.norm() / rolling_friction);
        let vp = w.velocities()[0] + w.angular_velocities()[0].cross(&(-n * r));
        slip_max = slip_max.max((vp - n * vp.dot(&n)).norm());
    }
    let v1 = w.velocities()[0].dot(&down);
    assert_eq!(w.wall_contact_count(), 1);
    ((v1 - v0).abs() / 0.3, fmin, slip_max)
}

/// Rolling without slip on an inclined mesh plane (tan 10 deg = 0.18 < 3.5 mu): a =
/// 5/7 g sin(theta) within 1%, across about 30 triangle edges, with the friction force never
/// dropping (a history reset at an edge would zero it for a step) and the contact point at
/// rest: measured 2.2e-5 m/s at most (a history reset every step leaves a steady slip
/// F/(ks dt + c_t), measured 2.5e-4 m/s).
#[test]
fn sphere_rolls_across_triangle_edges_as_on_a_plane() {
    let theta = 10f64.to_radians();
    // 5 mm cells: the sphere travels ~75 mm.
    let (a, fmin, slip) = incline_rolling(theta, 400);
    let expect = 5.0 / 7.0 * G * theta.sin();
    println!("a {a} m/s^2 (5/7 g sin = {expect}), min friction / rolling {fmin}, max slip {slip} m/s");
    assert!(rel(a, expect) < 1e-2, "a {a} vs {expect}");
    assert!(fmin > 0.9, "friction dropped to {fmin} of the rolling value");
    assert!(slip < 1e-4, "contact slipped at {slip} m/s");
}

/// A mesh wall moving with a prescribed velocity records its force and pushes a sphere
/// like a plane wall moving at the same speed (same law, same kinematics) to 1e-9.
#[test]
fn moving_mesh_wall_pushes_like_a_moving_plane() {
    let run = |mesh: bool| {
        let (mut w, m) = world_one_material(material(), ModelKind::Linear);
        let id = if mesh {
            w.add_wall(WallShape::Mesh(Box::new(grid(0.1, 0.1, 3, 3))), m).unwrap()
        } else {
            w.add_wall(WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() }, m).unwrap()
        };
        w.add_sphere(Vec3::new(0.05, 0.05, 0.0101), 0.01, m).unwrap();
        w.set_wall_velocity(id, Vec3::new(0.0, 0.0, 0.2)).unwrap();
        w.set_timestep(1e-5).unwrap();
        let mut peak = 0.0f64;
        for _ in 0..2000 {
            w.step().unwrap();
            peak = peak.max(w.walls()[0].force.z.abs());
        }
        (w.velocities()[0].z, peak)
    };
    let (vp, fp) = run(false);
    let (vm, fm) = run(true);
    println!("plane v {vp} peak {fp}; mesh v {vm} peak {fm}");
    assert!(vp > 0.3 && fp > 0.0);
    assert!(rel(vm, vp) < 1e-9 && rel(fm, fp) < 1e-9);
}
