//! Determinism (project rule) with rigid bodies: clumps, free spheres and a mesh floor run in
//! rayon pools of 1, 2 and 4 threads give bitwise-identical states, body states and wall loads,
//! with and without rolling resistance.

mod common;
use common::*;
use impact_dem::rigid::{ClumpTemplate, UnionGrid};
use impact_dem::trimesh::TriMesh;
use impact_dem::{Material, ModelKind, Vec3, WallShape, World};
use nalgebra::UnitQuaternion;

fn scene(rolling_friction: f64) -> World {
    let mat = Material {
        local_damping: 0.2,
        normal_damping_ratio: 0.1,
        rolling_friction,
        rolling_damping: 0.3,
        ..linear_material(2500.0, 2e4, 2e4, 0.5)
    };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    // Mesh floor z = 0, 0.3 m square, 2 x 6 x 6 triangles.
    let n = 6;
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            v.push(Vec3::new(0.3 * i as f64 / n as f64, 0.3 * j as f64 / n as f64, 0.0));
        }
    }
    let idx = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            t.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            t.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    let floor = TriMesh::from_triangles("floor", v, t).unwrap();
    w.add_wall(WallShape::Mesh(Box::new(floor)), m).unwrap();
    let c = [Vec3::new(-0.004, 0.0, 0.0), Vec3::new(0.004, 0.0, 0.0)];
    let tpl = ClumpTemplate::from_sphere_union(&c, &[0.006, 0.005], 2500.0, UnionGrid { cells: 100 }).unwrap();
    // 2 x 1500 member spheres + 1500 free spheres: more than one parallel chunk everywhere.
    let mut k = 0u32;
    for iz in 0..10 {
        for iy in 0..15 {
            for ix in 0..20 {
                let p = Vec3::new(0.01 + 0.014 * ix as f64, 0.01 + 0.019 * iy as f64, 0.0102 + 0.02 * iz as f64);
                k = k.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                let a = (k >> 8) as f64 / (1u32 << 24) as f64 * std::f64::consts::TAU;
                if (ix + iy + iz) % 2 == 0 {
                    w.add_clump(&tpl, p, UnitQuaternion::from_euler_angles(a, 0.3 * a, 0.0), m).unwrap();
                } else {
                    w.add_sphere(p, 0.0045, m).unwrap();
                }
            }
        }
    }
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.set_timestep(2e-5).unwrap();
    w
}

fn bits(w: &World) -> Vec<u64> {
    let mut out = Vec::new();
    for v in w.positions().iter().chain(w.velocities()).chain(w.angular_velocities()) {
        out.extend(v.iter().map(|x| x.to_bits()));
    }
    for i in 0..w.body_count() {
        let b = w.rigid_body(impact_dem::BodyId(i as u32)).unwrap();
        out.extend(b.position.iter().chain(b.velocity.iter()).map(|x| x.to_bits()));
        out.extend(b.orientation.coords.iter().map(|x| x.to_bits()));
        out.extend(b.angular_momentum().iter().map(|x| x.to_bits()));
    }
    for wall in w.walls() {
        out.extend(wall.force.iter().chain(wall.torque.iter()).map(|x| x.to_bits()));
    }
    let e = w.energy();
    out.extend([e.kinetic(), e.strain, e.slip, e.local_damping].map(f64::to_bits));
    out.push(w.wall_contact_count() as u64);
    out.push(w.pair_contact_count() as u64);
    out
}

/// Same bits for 1, 2 and 4 threads after 1500 steps of clumps settling on a mesh floor.
#[test]
fn clumps_and_mesh_wall_same_bits_for_1_2_4_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = scene(0.0);
            w.cycle(1500).unwrap();
            assert!(w.wall_contact_count() > 20, "clumps reached the floor");
            assert!(w.clump_count() == 1500);
            bits(&w)
        })
    };
    let one = run(1);
    assert_eq!(one, run(2), "2 threads");
    assert_eq!(one, run(4), "4 threads");
}

/// The same with rolling resistance (its pair moments computed in parallel chunks, added in
/// pair order), its energy terms included.
#[test]
fn rolling_resistance_same_bits_for_1_2_4_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = scene(0.3);
            w.cycle(8000).unwrap(); // the layers fall onto each other
            let (cand, touch) = (w.neighbour_pair_count(), w.pair_contact_count());
            assert!(cand > 2 * 2048, "more than two chunks of candidate pairs: {cand} ({touch} touching)");
            assert!(touch > 1000, "touching pairs: {touch}");
            let mut b = bits(&w);
            b.push(w.energy().dashpot.to_bits());
            b
        })
    };
    let one = run(1);
    assert_eq!(one, run(2), "2 threads");
    assert_eq!(one, run(4), "4 threads");
}
