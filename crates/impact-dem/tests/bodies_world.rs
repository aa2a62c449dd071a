//! Rigid bodies inside the World: clumps dropped on a floor, torque-free spin, a guided
//! hammer on a sphere bed. References: Newton's laws for a rigid body (weight = M g at rest,
//! impulse = change of momentum), Euler's equations (|L| conserved without torque).

mod common;
use common::*;
use impact_dem::rigid::{ClumpTemplate, DofMask, RigidBody, UnionGrid};
use impact_dem::trimesh::TriMesh;
use impact_dem::{Material, ModelKind, Vec3, WallShape, World};
use nalgebra::UnitQuaternion;

const G: f64 = 9.81;

fn two_sphere_template(density: f64) -> ClumpTemplate {
    let c = [Vec3::new(-0.006, 0.0, 0.0), Vec3::new(0.006, 0.0, 0.0)];
    ClumpTemplate::from_sphere_union(&c, &[0.01, 0.01], density, UnionGrid::default()).unwrap()
}

/// A clump of two overlapping spheres dropped on a plane comes to rest with the floor force
/// equal to the body weight M g (M from the union template, not the member-sphere sum) within
/// 0.1%; free fall before contact follows v = -g t; the energy ledger closes within 1%.
#[test]
fn clump_pair_dropped_on_plane_rests_with_body_weight() {
    let mat = Material { local_damping: 0.7, normal_damping_ratio: 0.3, ..linear_material(2500.0, 1e5, 1e5, 0.5) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    let t = two_sphere_template(2500.0);
    let rot = UnitQuaternion::from_euler_angles(0.2, 0.1, 0.0);
    let id = w.add_clump(&t, Vec3::new(0.0, 0.0, 0.05), rot, m).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_timestep(1e-5).unwrap();
    let mass = w.rigid_body(id).unwrap().mass();
    let member_sum: f64 = w.masses().iter().sum();
    assert!(member_sum > 1.05 * mass, "lens counted once: {member_sum} vs {mass}");
    assert_eq!(w.rigid_body(id).unwrap().local_damping, 0.7, "material damping");
    // Free fall without local damping (PFC damping would also slow a free fall): 100 steps,
    // no contact (gap 0.05 - 0.02 m).
    w.rigid_body_mut(id).unwrap().local_damping = 0.0;
    w.cycle(100).unwrap();
    let v = w.rigid_body(id).unwrap().velocity.z;
    // Central differences: v(t - dt/2) after n steps is -g n dt.
    assert!(rel(v, -G * 100.0 * 1e-5) < 1e-9, "free-fall velocity {v}");
    w.rigid_body_mut(id).unwrap().local_damping = 0.7;
    for _ in 0..60 {
        w.cycle(1000).unwrap();
        let e = w.energy().balance_error();
        assert!(e.abs() < 1e-2, "energy balance error {e}");
    }
    let body = w.rigid_body(id).unwrap();
    assert!(body.velocity.norm() < 1e-4, "at rest: {:?}", body.velocity);
    let floor = w.walls()[0].force.z;
    let weight = mass * G;
    println!("floor {floor} N, body weight {weight} N, member-sum weight {} N", member_sum * G);
    assert!(rel(-floor, weight) < 1e-3, "floor force {floor} vs M g {weight}");
    // Both members touch: the clump lies flat.
    let z: Vec<f64> = w.positions().iter().map(|p| p.z).collect();
    assert!((z[0] - z[1]).abs() < 1e-4, "members {z:?}");
    // Critical step of the body on its two floor contacts (kn = ks = 1e5 N/m, one per
    // member), 1/omega_max of its six-DOF springs (tests/clump_timestep.rs checks that value
    // analytically). Any motion's Rayleigh quotient is below omega_max^2, so the estimate is
    // at most 1/omega of each pure mode: bouncing, sqrt(M / 2 kn), and the twist about the
    // vertical on the two shear springs at the members' horizontal distance h from the centre,
    // sqrt(I_zz / (ks sum h^2)). It is no smaller than the scalar bound it replaced,
    // min(sqrt(M / 2 kn), sqrt(I_min / sum(kn d^2 + ks (d + r)^2))).
    let b = w.rigid_body(id).unwrap();
    let (crit, _) = w.critical_timestep();
    let bounce = (mass / 2e5).sqrt();
    let h2: f64 = w.positions().iter().map(|p| (p - b.position).xy().norm_squared()).sum();
    let i_zz = (b.world_inertia())[(2, 2)];
    let twist = (i_zz / (1e5 * h2)).sqrt();
    let kr: f64 = w
        .positions()
        .iter()
        .map(|p| {
            let d = (p - b.position).norm();
            1e5 * d * d + 1e5 * (d + 0.01) * (d + 0.01)
        })
        .sum();
    let scalar = bounce.min((b.principal_inertia().min() / kr).sqrt());
    println!("critical step {crit} s; bounce {bounce} s, twist {twist} s, scalar bound {scalar} s");
    assert!(
        crit <= bounce * (1.0 + 1e-9) && crit <= twist * (1.0 + 1e-9),
        "critical step {crit} above a pure mode's 1/omega"
    );
    assert!(crit >= scalar, "critical step {crit} below the scalar bound {scalar}");
}

/// `solve_ratio` settles a heap of clumps only (no free sphere): the ratio counts each body
/// once with its load, so it converges, and at rest the floor carries the clumps' weight
/// (sum of body masses times g) within 0.1%.
#[test]
fn solve_ratio_settles_clumps_only() {
    let mat = Material { local_damping: 0.7, ..linear_material(2500.0, 1e5, 1e5, 0.5) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    let t = two_sphere_template(2500.0);
    let mut mass = 0.0;
    for k in 0..6 {
        let p = Vec3::new(0.03 * (k % 3) as f64, 0.0, 0.012 + 0.025 * (k / 3) as f64);
        let rot = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3 * k as f64);
        let id = w.add_clump(&t, p, rot, m).unwrap();
        mass += w.rigid_body(id).unwrap().mass();
    }
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_timestep(1e-5).unwrap();
    let out = w.solve_ratio(1e-4, 500_000).unwrap();
    let floor = -w.walls()[0].force.z;
    println!("{out:?}, floor {floor} N vs {} N", mass * G);
    assert!(out.converged, "{out:?}");
    assert!(rel(floor, mass * G) < 1e-3);
}

/// A cube clump (8 spheres at the corners, no contacts, no gravity) spinning about a generic
/// axis keeps |L| to 1e-9 (torque-free Euler equations; the splitting rotation conserves the
/// world angular momentum to round-off) and its members stay rigid.
#[test]
fn cube_clump_spins_torque_free_keeping_angular_momentum() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    let a = 0.02;
    let mut c = Vec::new();
    for i in 0..8 {
        let s = |b: usize| if i >> b & 1 == 1 { a } else { -a };
        // A slightly elongated cube so the three moments differ (a generic free top).
        c.push(Vec3::new(s(0), 1.2 * s(1), 1.5 * s(2)));
    }
    let t = ClumpTemplate::from_sphere_union(&c, &[0.01; 8], 2500.0, UnionGrid { cells: 200 }).unwrap();
    let id = w.add_clump(&t, Vec3::new(0.0, 0.0, 0.0), UnitQuaternion::identity(), m).unwrap();
    w.rigid_body_mut(id).unwrap().set_angular_velocity(Vec3::new(3.0, 20.0, 1.0));
    w.set_timestep(1e-4).unwrap();
    let l0 = w.rigid_body(id).unwrap().angular_momentum();
    let d01 = (w.positions()[0] - w.positions()[7]).norm();
    w.cycle(20_000).unwrap();
    let b = w.rigid_body(id).unwrap();
    let l1 = b.angular_momentum();
    println!("|L0| {} |L1| {} |dL| {}", l0.norm(), l1.norm(), (l1 - l0).norm());
    assert!(rel(l1.norm(), l0.norm()) < 1e-9);
    assert!((l1 - l0).norm() < 1e-9 * l0.norm());
    let d = (w.positions()[0] - w.positions()[7]).norm();
    assert!(rel(d, d01) < 1e-12, "rigid members {d} vs {d01}");
    assert!(b.orientation.angle() > 0.0);
}

/// Square plate mesh of side `l` [m] centred at the origin of its frame, normal +z.
fn plate(l: f64, n: usize) -> TriMesh {
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            v.push(Vec3::new(-0.5 * l + l * i as f64 / n as f64, -0.5 * l + l * j as f64 / n as f64, 0.0));
        }
    }
    let mut t = Vec::new();
    let idx = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            t.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            t.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    TriMesh::from_triangles("plate", v, t).unwrap()
}

/// A guided hammer: a heavy body (vertical DOF only) with a mesh plate underneath, thrown at
/// 1 m/s onto a 3x3 bed of spheres on a floor. References: impulse-momentum for the system
/// (hammer + spheres): change of vertical momentum = impulse of gravity + floor, within 1% of
/// the momentum exchanged; the DOF mask keeps the hammer from turning or drifting sideways.
#[test]
fn guided_hammer_on_sphere_bed_exchanges_vertical_momentum() {
    let mat = Material { friction: 0.5, ..linear_material(2500.0, 1e6, 1e6, 0.5) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    let r = 0.01;
    for i in 0..3 {
        for j in 0..3 {
            let x = Vec3::new((i as f64 - 1.0) * 2.1 * r + 0.001 * j as f64, (j as f64 - 1.0) * 2.1 * r, r);
            w.add_sphere(x, r, m).unwrap();
        }
    }
    let mut hammer = RigidBody::new(5.0, Vec3::new(0.01, 0.01, 0.01), Vec3::new(0.003, 0.0, 0.06)).unwrap();
    hammer.dof = DofMask::VERTICAL_ONLY;
    hammer.velocity = Vec3::new(0.0, 0.0, -1.0);
    let hid = w.add_rigid_body(hammer, &[], None).unwrap();
    let mut p = plate(0.1, 4);
    p.pose.translation.vector = Vec3::new(0.003, 0.0, 0.03);
    let wid = w.add_wall(WallShape::Mesh(Box::new(p)), m).unwrap();
    w.attach_wall_to_body(wid, hid).unwrap();
    assert!(w.set_wall_velocity(wid, Vec3::z()).is_err(), "a riding wall moves with its body");
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_timestep(2e-6).unwrap();
    let momentum = |w: &World| {
        let b = w.rigid_body(hid).unwrap();
        let s: f64 = w.masses().iter().zip(w.velocities()).map(|(m, v)| m * v.z).sum();
        b.mass() * b.velocity.z + s
    };
    let total_mass = 5.0 + w.masses().iter().sum::<f64>();
    let p0 = momentum(&w);
    let (mut impulse, mut peak) = (0.0, 0.0f64);
    for _ in 0..20_000 {
        w.step().unwrap();
        // Floor force on the spheres (minus the wall's) and gravity on everything.
        impulse += (-w.walls()[0].force.z - total_mass * G) * 2e-6;
        peak = peak.max(w.walls()[1].force.z.abs());
    }
    let p1 = momentum(&w);
    let b = w.rigid_body(hid).unwrap();
    let vh = b.velocity.z;
    println!("hammer v {vh} m/s, dP {} N s, impulse {impulse} N s, peak {peak} N", p1 - p0);
    assert!(peak > 0.0, "the hammer hit the bed");
    assert!(vh > -0.9, "the hammer was slowed: {vh}");
    assert!(((p1 - p0) - impulse).abs() < 1e-2 * (p1 - p0).abs().max(5.0 * 0.1));
    assert_eq!(b.orientation.angle(), 0.0, "cannot rotate");
    assert_eq!(b.angular_velocity(), Vec3::zeros());
    assert_eq!((b.position.x, b.position.y), (0.003, 0.0), "no sideways motion");
}

/// The critical step includes a mesh-surfaced body: a light plate body (0.1 g, lighter than
/// the 10 g sphere it presses on) is limited by sqrt(M / kn) of its one mesh contact
/// (linear kn = 1e6 N/m: 1e-5 s), not by the sphere's sqrt(m / kn) (1e-4 s).
#[test]
fn critical_step_includes_mesh_bodies() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e6, 1e6, 0.5), ModelKind::Linear);
    w.add_sphere(Vec3::new(0.0, 0.0, 0.0), 0.01, m).unwrap();
    let body = RigidBody::new(1e-4, Vec3::new(1.0, 1.0, 1.0), Vec3::new(0.0, 0.0, 0.0099)).unwrap();
    let id = w.add_rigid_body(body, &[], None).unwrap();
    let mut p = plate(0.05, 2);
    p.pose.translation.vector = Vec3::new(0.0, 0.0, 0.0099);
    let wid = w.add_wall(WallShape::Mesh(Box::new(p)), m).unwrap();
    w.attach_wall_to_body(wid, id).unwrap();
    w.set_timestep(1e-7).unwrap();
    w.step().unwrap();
    assert_eq!(w.wall_contact_count(), 1);
    let (crit, _) = w.critical_timestep();
    let expect = (1e-4f64 / 1e6).sqrt();
    println!("critical {crit} s, expected {expect} s");
    assert!(rel(crit, expect) < 1e-12, "{crit} vs {expect}");
}

/// Undamped elastic clump (linear springs, no friction loss at the start, no dashpots)
/// tumbling onto a plane and bouncing: the energy ledger (bodies' kinetic energy, gravity
/// work on the body mass, strain, slip) closes within 0.5% (issue 3's bound for undamped
/// tests is 1%; measured 0.27%).
#[test]
fn undamped_clump_bounce_closes_the_energy_ledger() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.3), ModelKind::Linear);
    add_floor(&mut w, m);
    let t = two_sphere_template(2500.0);
    let rot = UnitQuaternion::from_euler_angles(0.4, 0.2, 0.1);
    let id = w.add_clump(&t, Vec3::new(0.0, 0.0, 0.03), rot, m).unwrap();
    w.rigid_body_mut(id).unwrap().set_angular_velocity(Vec3::new(0.0, 5.0, 2.0));
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_timestep(1e-5).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..100 {
        w.cycle(200).unwrap();
        worst = worst.max(w.energy().balance_error().abs());
    }
    let e = w.energy();
    println!("worst balance error {worst}, work {} J, kinetic {} J, slip {} J", e.external_work(), e.kinetic(), e.slip);
    assert!(e.external_work() > 0.0 && e.slip > 0.0, "it fell and hit the floor");
    assert!(worst < 5e-3, "balance error {worst}");
}

/// Touching a body through `rigid_body_mut` without changing it leaves the run as it was: the
/// forces of the (unchanged) state are recomputed without a second shear increment. A clump
/// set sliding sideways on a frictional floor (its shear springs loaded and slipping, then
/// sticking) is stepped twice, once with a no-op edit before every step; the trajectories
/// agree to round-off (1e-12 m). Before the fix each edit added a step of shear spring force
/// at the edited state's velocities: 6.8e-5 m apart after the 2000 steps.
#[test]
fn a_no_op_body_edit_does_not_add_a_shear_increment() {
    let run = |edit: bool| {
        let mat = Material { local_damping: 0.0, ..linear_material(2500.0, 1e5, 1e5, 0.5) };
        let (mut w, m) = world_one_material(mat, ModelKind::Linear);
        add_floor(&mut w, m);
        w.set_gravity(Vec3::new(0.0, 0.0, -G));
        let t = two_sphere_template(2500.0);
        let id = w.add_clump(&t, Vec3::new(0.0, 0.0, 0.01 - 2e-5), UnitQuaternion::identity(), m).unwrap();
        w.set_timestep(1e-5).unwrap();
        w.rigid_body_mut(id).unwrap().velocity = Vec3::new(0.05, 0.02, 0.0);
        for _ in 0..2000 {
            if edit {
                let _ = w.rigid_body_mut(id).unwrap();
            }
            w.step().unwrap();
        }
        w.rigid_body(id).unwrap().position
    };
    let (plain, edited) = (run(false), run(true));
    println!("plain {plain:?}, edited {edited:?}, apart {:e} m", (plain - edited).norm());
    assert!((plain - edited).norm() < 1e-12, "a no-op edit moved the clump by {:e} m", (plain - edited).norm());
}
