//! Deformable mesh walls. References: statics of a rigid facet (the vertex forces of the
//! barycentric sharing sum to the contact force and give its moment about any point); a rigid
//! mesh wall with a prescribed velocity (a deformable wall whose vertices translate the same
//! way must give the same sphere motion: surface velocity and shear history); a fresh mesh
//! built at the deformed geometry (the refitted BVH and refreshed candidate lists miss no
//! contact); the energy ledger's balance (work of the wall = energy gained); and bitwise
//! determinism for 1, 2 and 4 threads.

mod common;
use common::*;
use impact_dem::trimesh::{MeshQueryScratch, TriMesh};
use impact_dem::{Material, ModelKind, Vec3, WallId, WallShape, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A `n` x `n` grid of squares of side `h` [m] split in triangles, z = `z(x, y)`.
fn sheet(n: usize, h: f64, z: impl Fn(f64, f64) -> f64) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (h * i as f64, h * j as f64);
            v.push(Vec3::new(x, y, z(x, y)));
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
    (v, t)
}

fn material() -> Material {
    Material { normal_damping_ratio: 0.1, ..linear_material(2500.0, 1e5, 5e4, 0.5) }
}

/// Spheres pressed into a wavy deformable sheet: per wall, the vertex forces sum to minus the
/// spheres' contact forces and their moment about a random point equals that of the contact
/// forces at their surface points (found by a fresh query of the same surface).
#[test]
fn vertex_forces_keep_the_sum_and_the_moment_of_the_contacts() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut w, m) = world_one_material(material(), ModelKind::Linear);
    let wave = |x: f64, y: f64| 0.01 * (7.0 * x).sin() * (5.0 * y).cos();
    let (v, t) = sheet(8, 0.05, wave);
    let wall = w.add_deformable_wall(v.clone(), t.clone(), m).unwrap();
    let r = 0.02;
    let mut centres = Vec::new();
    for _ in 0..12 {
        let (x, y) = (rng.random_range(0.03..0.37), rng.random_range(0.03..0.37));
        let c = Vec3::new(x, y, wave(x, y) + r - 0.004);
        if centres.iter().all(|o: &Vec3| (o - c).norm() > 2.0 * r) {
            centres.push(c);
            w.add_sphere(c, r, m).unwrap();
        }
    }
    w.set_timestep(1e-5).unwrap();
    w.prime_forces().unwrap();
    let fv = w.wall_vertex_forces(wall).unwrap().to_vec();
    let mesh = TriMesh::from_triangles("check", v.clone(), t).unwrap();
    let (mut scratch, mut found) = (MeshQueryScratch::default(), Vec::new());
    let o = Vec3::new(0.3, -0.7, 0.5);
    let (mut sum, mut moment) = (Vec3::zeros(), Vec3::zeros());
    for (i, c) in centres.iter().enumerate() {
        found.clear();
        mesh.sphere_contacts(c, r, &mut scratch, &mut found);
        assert_eq!(found.len(), 1, "one smooth contact per sphere");
        let f = w.forces()[i];
        sum -= f;
        moment += (found[0].point - o).cross(&(-f));
    }
    let (mut vs, mut vm) = (Vec3::zeros(), Vec3::zeros());
    for (k, f) in fv.iter().enumerate() {
        vs += f;
        vm += (v[k] - o).cross(f);
    }
    assert!(sum.norm() > 1.0, "the spheres push: {sum:?}");
    assert!((vs - sum).norm() < 1e-12 * sum.norm(), "sum {vs:?} vs {sum:?}");
    assert!((vm - moment).norm() < 1e-10 * moment.norm(), "moment {vm:?} vs {moment:?}");
    assert!((w.walls()[wall.0 as usize].force - sum).norm() < 1e-12 * sum.norm(), "the wall's force");
}

/// Runs a spinning sphere resting on a floor that moves with `v_floor`, either
/// a rigid mesh wall with a prescribed velocity or a deformable wall whose vertices are
/// translated each step; returns the sphere's position and velocity after `steps`.
fn moving_floor(deformable: bool, v_floor: Vec3, steps: usize) -> (Vec3, Vec3, Vec3) {
    let (mut w, m) = world_one_material(material(), ModelKind::Linear);
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    let (v, t) = sheet(6, 0.05, |_, _| 0.0);
    let wall = if deformable {
        w.add_deformable_wall(v.clone(), t, m).unwrap()
    } else {
        let mesh = TriMesh::from_triangles("floor", v.clone(), t).unwrap();
        let id = w.add_wall(WallShape::Mesh(Box::new(mesh)), m).unwrap();
        w.set_wall_velocity(id, v_floor).unwrap();
        id
    };
    let s = w.add_sphere(Vec3::new(0.1, 0.12, 0.02 - 1e-5), 0.02, m).unwrap();
    w.set_angular_velocity(s, Vec3::new(0.0, 3.0, 0.0)).unwrap();
    w.set_timestep(2e-5).unwrap();
    let vel = vec![v_floor; v.len()];
    let mut x = v.clone();
    // Start forces at the start geometry and velocity, before the first move (as the rigid
    // wall has them).
    if deformable {
        w.set_wall_vertices(wall, &x, &vel).unwrap();
    }
    w.prime_forces().unwrap();
    for _ in 0..steps {
        if deformable {
            for p in x.iter_mut() {
                *p += v_floor * w.dt();
            }
            w.set_wall_vertices(wall, &x, &vel).unwrap();
        }
        w.step().unwrap();
    }
    (w.positions()[s], w.velocities()[s], w.angular_velocities()[s])
}

/// Same motion as the rigid wall: the interpolated surface velocity drives the contact.
#[test]
fn a_translated_deformable_floor_moves_a_sphere_like_a_moving_rigid_wall() {
    let v_floor = Vec3::new(0.2, -0.1, 0.01);
    let (xr, vr, wr) = moving_floor(false, v_floor, 4000);
    let (xd, vd, wd) = moving_floor(true, v_floor, 4000);
    assert!(vr.x > 0.02 && vr.y < -0.01, "friction drags the sphere along: {vr:?}");
    assert!((xd - xr).norm() < 1e-9, "position {xd:?} vs {xr:?}");
    assert!((vd - vr).norm() < 1e-7, "velocity {vd:?} vs {vr:?}");
    assert!((wd - wr).norm() < 1e-5, "spin {wd:?} vs {wr:?}");
}

/// A bump grows under resting spheres far beyond the skin: the contacts found each step are
/// those of a fresh mesh at the deformed geometry (refit + candidate refresh), and the ledger
/// balances the wall's work against the energy the spheres gained.
#[test]
fn a_growing_bump_finds_every_contact_and_its_work_balances() {
    let (mut w, m) = world_one_material(material(), ModelKind::Linear);
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    let (v0, t) = sheet(10, 0.03, |_, _| 0.0);
    let wall = w.add_deformable_wall(v0.clone(), t.clone(), m).unwrap();
    let r = 0.012;
    let mut spheres = Vec::new();
    for j in 0..5 {
        for i in 0..5 {
            let c = Vec3::new(0.06 + 0.045 * i as f64, 0.06 + 0.045 * j as f64, r);
            spheres.push(w.add_sphere(c, r, m).unwrap());
        }
    }
    w.set_timestep(2e-5).unwrap();
    let bump = |p: &Vec3, a: f64| a * (-((p.x - 0.15).powi(2) + (p.y - 0.15).powi(2)) / 0.006).exp();
    let (mut scratch, mut found) = (MeshQueryScratch::default(), Vec::new());
    let steps = 3000;
    let mut x = v0.clone();
    let mut vel = vec![Vec3::zeros(); x.len()];
    for k in 0..steps {
        // Amplitude a(t) = 0.03 m * s^2 (3 - 2 s) over the run: smooth start and stop.
        let s = (k + 1) as f64 / steps as f64;
        let a = 0.03 * s * s * (3.0 - 2.0 * s);
        for (q, (p0, u)) in x.iter_mut().zip(v0.iter().zip(vel.iter_mut())) {
            let z = bump(p0, a);
            *u = Vec3::new(0.0, 0.0, (z - q.z) / w.dt());
            q.z = z;
        }
        w.set_wall_vertices(wall, &x, &vel).unwrap();
        w.step().unwrap();
        if k % 50 == 0 {
            let fresh = TriMesh::from_triangles("fresh", x.clone(), t.clone()).unwrap();
            let mut expected = 0;
            for &i in &spheres {
                found.clear();
                expected += fresh.sphere_contacts(&w.positions()[i], r, &mut scratch, &mut found);
            }
            assert_eq!(w.wall_contact_count(), expected, "step {k}");
        }
    }
    let e = w.energy();
    assert!(e.work_deformable_walls > 1e-3, "the bump lifted the spheres: {e:?}");
    assert!(e.balance_error().abs() < 0.02, "balance error {} ({e:?})", e.balance_error());
}

/// The wall's loads and the spheres' state are bitwise identical for 1, 2 and 4 threads.
#[test]
fn deformable_walls_are_deterministic_for_any_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let (mut w, m) = world_one_material(material(), ModelKind::Linear);
            w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
            let (v0, t) = sheet(12, 0.025, |_, _| 0.0);
            let wall: WallId = w.add_deformable_wall(v0.clone(), t, m).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            for j in 0..18 {
                for i in 0..18 {
                    let c = Vec3::new(
                        0.02 + 0.0145 * i as f64,
                        0.02 + 0.0145 * j as f64,
                        0.0075 + rng.random_range(0.0..0.02),
                    );
                    w.add_sphere(c, 0.007, m).unwrap();
                }
            }
            w.set_timestep(1e-5).unwrap();
            let mut x = v0.clone();
            let mut vel = vec![Vec3::zeros(); x.len()];
            for k in 0..600 {
                let time = (k + 1) as f64 * 1e-5;
                for (q, (p0, u)) in x.iter_mut().zip(v0.iter().zip(vel.iter_mut())) {
                    let z = 0.002 * (40.0 * p0.x + 300.0 * time).sin();
                    *u = Vec3::new(0.0, 0.0, (z - q.z) / 1e-5);
                    q.z = z;
                }
                w.set_wall_vertices(wall, &x, &vel).unwrap();
                w.step().unwrap();
            }
            let mut bits: Vec<u64> = w
                .positions()
                .iter()
                .chain(w.velocities())
                .flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
                .collect();
            bits.extend(
                w.wall_vertex_forces(wall)
                    .unwrap()
                    .iter()
                    .flat_map(|f| f.iter().map(|x| x.to_bits()).collect::<Vec<_>>()),
            );
            bits.push(w.energy().work_deformable_walls.to_bits());
            bits
        })
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(4));
}

/// With vertex masses the critical step also covers a light vertex on a contact spring:
/// sqrt(m / kn) (the central-difference limit 2 / omega with a safety factor of 2), with the
/// wall material's linear kn before any contact.
#[test]
fn light_vertices_limit_the_critical_step() {
    let (mut w, m) = world_one_material(material(), ModelKind::Linear);
    let (v, t) = sheet(2, 0.1, |_, _| 0.0);
    let wall = w.add_deformable_wall(v.clone(), t, m).unwrap();
    w.add_sphere(Vec3::new(0.5, 0.5, 0.5), 0.02, m).unwrap(); // far away
    let (free, _) = w.critical_timestep();
    let light = 1e-4;
    let mut masses = vec![1.0; v.len()];
    masses[4] = light;
    w.set_wall_vertex_masses(wall, &masses).unwrap();
    let (dt, _) = w.critical_timestep();
    let expected = (light / 1e5f64).sqrt();
    assert!(expected < free, "the test needs the vertex to limit: {expected} vs {free}");
    assert!((dt - expected).abs() < 1e-12 * expected, "{dt} vs {expected}");
    assert!(w.set_wall_vertex_masses(wall, &masses[..3]).is_err(), "one mass per vertex");
}

/// Script-facing misuse is an error value, not a panic.
#[test]
fn misuse_of_a_deformable_wall_is_an_error() {
    let (mut w, m): (World, _) = world_one_material(material(), ModelKind::Linear);
    let (v, t) = sheet(2, 0.1, |_, _| 0.0);
    let mut dup = v.clone();
    dup.push(v[0]);
    assert!(w.add_deformable_wall(dup, t.clone(), m).is_err(), "coincident vertices");
    let wall = w.add_deformable_wall(v.clone(), t, m).unwrap();
    assert!(w.set_wall_vertices(wall, &v[..3], &v[..3]).is_err(), "wrong count");
    let mut bad = v.clone();
    bad[0].x = f64::NAN;
    assert!(w.set_wall_vertices(wall, &bad, &v).is_err(), "not finite");
    assert!(w.set_wall_velocity(wall, Vec3::x()).is_err(), "no prescribed velocity");
    add_floor(&mut w, m);
    assert!(w.wall_vertex_forces(WallId(1)).is_err(), "a plane is not deformable");
}

/// The growing bump as a `StepPartner` (the coupled continuum's way, `World::step_with`):
/// its vertices placed in `between`, after the spheres' move, give every sphere's state and
/// the ledger bit for bit as placing them before `World::step`; `alongside` runs once a
/// step, and a partner's error comes back inside the world's result.
#[test]
fn a_step_partner_gives_the_numbers_of_the_steps_in_turn() {
    struct Bump {
        v0: Vec<Vec3>,
        x: Vec<Vec3>,
        vel: Vec<Vec3>,
        wall: WallId,
        k: usize,
        dt: f64,
        alongside: usize,
        fail_at: Option<usize>,
    }
    impl Bump {
        /// The vertices of step k (amplitude up to 0.02 m over 1000 steps).
        fn place(&mut self) {
            let s = ((self.k + 1) as f64 / 1000.0).min(1.0);
            let a = 0.02 * s * s * (3.0 - 2.0 * s);
            for (q, (p0, u)) in self.x.iter_mut().zip(self.v0.iter().zip(self.vel.iter_mut())) {
                let z = a * (-((p0.x - 0.15).powi(2) + (p0.y - 0.15).powi(2)) / 0.006).exp();
                *u = Vec3::new(0.0, 0.0, (z - q.z) / self.dt);
                q.z = z;
            }
        }
    }
    impl impact_dem::StepPartner for Bump {
        type Error = String;
        fn alongside(&mut self) -> Result<(), String> {
            self.alongside += 1;
            if self.fail_at == Some(self.k) { Err(format!("failed at step {}", self.k)) } else { Ok(()) }
        }
        fn between(&mut self, w: &mut World) -> Result<(), String> {
            self.place();
            w.set_wall_vertices(self.wall, &self.x, &self.vel).map_err(|e| e.to_string())?;
            self.k += 1;
            Ok(())
        }
    }
    let build = || {
        let (mut w, m) = world_one_material(material(), ModelKind::Linear);
        w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
        let (v0, t) = sheet(10, 0.03, |_, _| 0.0);
        let wall = w.add_deformable_wall(v0.clone(), t, m).unwrap();
        let r = 0.012;
        for j in 0..4 {
            for i in 0..4 {
                w.add_sphere(Vec3::new(0.08 + 0.045 * i as f64, 0.08 + 0.045 * j as f64, r), r, m).unwrap();
            }
        }
        w.set_timestep(2e-5).unwrap();
        let n = v0.len();
        let bump =
            Bump { x: v0.clone(), v0, vel: vec![Vec3::zeros(); n], wall, k: 0, dt: 2e-5, alongside: 0, fail_at: None };
        (w, bump)
    };
    let bits = |w: &World| -> Vec<u64> {
        let state = w.positions().iter().chain(w.velocities());
        let mut v: Vec<u64> = state.flat_map(|p| p.iter().map(|c| c.to_bits())).collect();
        let e = w.energy();
        v.extend([e.work_deformable_walls, e.work_gravity, e.kinetic(), e.strain, e.dashpot].map(f64::to_bits));
        v
    };
    let (mut a, mut pa) = build();
    let (mut b, mut pb) = build();
    for k in 0..1500 {
        pa.place();
        a.set_wall_vertices(pa.wall, &pa.x, &pa.vel).unwrap();
        pa.k += 1;
        a.step().unwrap();
        b.step_with(&mut pb).unwrap().unwrap();
        assert!(bits(&a) == bits(&b), "the partner's order changed a number at step {k}");
    }
    assert_eq!(pb.alongside, 1500);
    assert!(a.energy().work_deformable_walls > 1e-4, "the bump lifted the spheres: {:?}", a.energy());
    pb.fail_at = Some(pb.k);
    let r = b.step_with(&mut pb).expect("the world's own step is fine");
    assert_eq!(r, Err("failed at step 1500".to_string()));
}
