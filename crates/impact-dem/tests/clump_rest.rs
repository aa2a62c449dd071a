//! Reproduction of clump packs that never rest at the paper's stiffness (kn = 0.52e8 N/m,
//! local damping 0.7, automatic step at safety 0.3), and the unbalanced-ratio definition for
//! held rigid bodies, and a census of local damping's work in the creep (it brakes the drift,
//! it does not pump energy in). Reference: PFC mean unbalanced-force ratio (mean |unbalanced force| of
//! the free items over mean contact force); a pack at rest has ratio -> 0.

mod common;
use common::*;
use impact_dem::rigid::{ClumpTemplate, UnionGrid};
use impact_dem::{BodyId, Material, ModelKind, Vec3, World};
use nalgebra::UnitQuaternion;

const G: f64 = 9.81;

/// A 4-sphere tetrahedral clump, member radius 10 mm, at density 2650 kg/m^3.
fn tetra_template() -> ClumpTemplate {
    let a = 0.008;
    let c = [Vec3::new(a, a, a), Vec3::new(a, -a, -a), Vec3::new(-a, a, -a), Vec3::new(-a, -a, a)];
    ClumpTemplate::from_sphere_union(&c, &[0.01; 4], 2650.0, UnionGrid { cells: 80 }).unwrap()
}

/// Eight tetra clumps in two layers dropped into a 0.1 m box (kn = ks, friction 0.5, local
/// damping 0.7, auto step safety 0.3); `rotation` false locks every clump's rotation;
/// `viscous` is the contact normal damping ratio [-] (0: local damping only).
fn pack(kn: f64, rotation: bool, viscous: f64) -> World {
    pack_damped(kn, rotation, viscous, 0.7)
}

/// [`pack`] with local damping coefficient `alpha` [-].
fn pack_damped(kn: f64, rotation: bool, viscous: f64, alpha: f64) -> World {
    let mat = Material { local_damping: alpha, normal_damping_ratio: viscous, ..linear_material(2650.0, kn, kn, 0.5) };
    pack_of(mat, rotation)
}

/// The eight clumps of [`pack`] of material `mat`.
fn pack_of(mat: Material, rotation: bool) -> World {
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    add_side_walls(&mut w, m, 0.1);
    let t = tetra_template();
    for k in 0..8 {
        let p =
            Vec3::new(0.025 + 0.05 * (k % 2) as f64, 0.025 + 0.05 * ((k / 2) % 2) as f64, 0.03 + 0.05 * (k / 4) as f64);
        let rot = UnitQuaternion::from_euler_angles(0.4 * k as f64, 0.7 + 0.3 * k as f64, 0.2);
        let id = w.add_clump(&t, p, rot, m).unwrap();
        w.rigid_body_mut(id).unwrap().dof.rotation = [rotation; 3];
    }
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_auto_timestep(0.3).unwrap();
    w
}

/// Mean height of the clump centres [m].
fn mean_height(w: &World) -> f64 {
    let n = w.body_count();
    (0..n as u32).filter_map(|b| w.rigid_body(BodyId(b))).map(|b| b.position.z).sum::<f64>() / n as f64
}

fn body_ke(w: &World) -> f64 {
    (0..w.body_count() as u32)
        .filter_map(|b| w.rigid_body(BodyId(b)))
        .map(|b| {
            let e = b.kinetic_energy();
            e.translational + e.rotational
        })
        .sum()
}

/// Control: the same pack with rotation locked rests (ratio < 1e-5) within 200,000 steps at
/// kn = 0.52e8 N/m (measured: 127,180 steps, 0.26 s; 79,840 steps before the clump critical
/// step counted the shear lever |offset| + r), so translation, contacts, walls and the
/// ratio are fine at this stiffness; the failure below needs the rotational DOFs.
#[test]
fn stiff_clump_pack_rests_with_rotation_locked() {
    let mut w = pack(0.52e8, false, 0.0);
    let out = w.solve_ratio(1e-5, 200_000).unwrap();
    println!("{out:?} t {} s ke {:e} J", w.time(), body_ke(&w));
    assert!(out.converged, "{out:?}");
}

/// Remedy: the same free-rotation pack with viscous contact damping (normal damping ratio
/// 0.3) on top of local damping 0.7 rests (ratio < 1e-5) within 1,000,000 steps at kn =
/// 0.52e8 N/m. Measured: 431,370 steps, 0.80 s (456,870 before gravity acted at the
/// centre of mass, which changes this symmetric clump's loads by round-off; with the clump critical step of
/// kt (|offset| + r)^2, a shorter step). Before it (0.3 of a longer step): ratio 0.5 ->
/// 249,340 steps, 0.3 -> 265,330, 0.2 -> 457,810; 0.1 and 0.05 still ratio 0.04-0.05 after
/// 800,000 steps.
#[test]
fn stiff_clump_pack_rests_with_viscous_contact_damping() {
    let mut w = pack(0.52e8, true, 0.3);
    let out = w.solve_ratio(1e-5, 1_000_000).unwrap();
    println!("{out:?} t {} s ke {:e} J", w.time(), body_ke(&w));
    assert!(out.converged, "{out:?}");
}

/// Why local damping 0.7 alone does not bring this pack to rest (measured with this file and
/// a step-by-step trace of the 3-clump subset k = 0, 2, 4): once the clumps are nearly
/// settled, a clump keeps drifting (tipping/rolling) at v ~ 1e-5..1e-4 m/s while its
/// unbalanced force oscillates at a contact frequency with an amplitude of a third of its
/// weight. Each velocity component keeps its sign over the oscillation (the drift is larger
/// than the oscillation's velocity), so PFC's local damping `-alpha |F_i| sign(v_i)` is then
/// a brake of about alpha |F_i| on the drift and does no net work on the oscillation, which
/// goes on. The oscillation's velocity is about F / sqrt(m kn), so the drift it lets through
/// scales as 1/sqrt(kn) (measured before: ~0.1 rad/s at kn 0.52e6, ~1e-2 at 0.52e7,
/// ~9e-3 at 0.52e8) and the steps to end it as kn: not a defect of the contact or
/// rotation code but the damping law's (suspects ruled out: spinning the stored shear force
/// with the mean spin about the normal, as PFC and Yade do, changes nothing: ratio
/// 0.23-0.49 from 400,000 to 1,000,000 steps; friction 10, so nothing slips: 0.12-0.36;
/// local damping 0.95: 0.17-0.43; earlier sessions: step safety 0.1 and 0.03, ks = 0.1 kn,
/// damping per principal axis: the same). At alpha 0.3 the braking is weak
/// enough: the pack rests in a physical time independent of kn, 0.53 s at 0.52e6 N/m
/// (29,690 steps), 0.51 s at 0.52e7 (88,980), 0.50 s at 0.52e8 (265,690: the test below),
/// and at alpha 0.1 in 0.37 s (192,930 steps), while at 0.7 the 0.52e6 pack takes 5.4 s
/// (337,820 steps) and rests higher (mean clump height 32.0 mm against 31.2 mm at 0.3; at
/// 0.52e8 and 0.7 it is 33.2 mm after 400,000 steps and sinking, against 30.3 mm at rest
/// at 0.3): the damping holds grains up while they drift.
#[test]
fn stiff_clump_pack_rests_at_lower_local_damping() {
    let mut w = pack_damped(0.52e8, true, 0.0, 0.3);
    let out = w.solve_ratio(1e-5, 400_000).unwrap();
    let z = mean_height(&w);
    println!("{out:?} t {} s ke {:e} J mean height {z} m", w.time(), body_ke(&w));
    assert!(out.converged, "{out:?}");
}

/// FAILS (ignored): with free rotation and local damping 0.7 the same pack never rests at
/// kn = 0.52e8 N/m (the drift braked by local damping, see the test above).
/// Earlier measurements (safety 0.3): KE falls to ~1e-8 J by 0.9 s but the ratio stays 0.2-0.5 up to
/// 2,000,000 steps (5.4 s); the mean clump height keeps sinking at ~5.6e-5 m/s with the
/// energy ledger closed (error 5e-4): gravity work ~2e-4 J/s goes into local damping
/// (~80%) and slip (~20%), i.e. a sustained contact-frequency vibration (|F| ~ 0.3 N,
/// v ~ 1e-4 m/s, period ~64 steps = 2 pi sqrt(m/kn)) fed by slow creep. Not a step-size
/// issue (safety 0.1 and 0.03 and a fixed dt behave the same), not the tangential stiffness
/// (ks = 0.1 kn the same), not the frame of rotational damping (damping per principal axis
/// tried: same). At kn = 0.52e6 N/m the same pack rests in 185,830 steps (4.75 s); at
/// 0.52e7 N/m it already fails (ratio 0.03-0.09 and KE slowly rising, 4e-9 -> 2e-8 J, from
/// 2 s to 8.3 s, 1,000,000 steps): the onset lies between 0.52e6 and 0.52e7 N/m although
/// gravity-loaded linear contacts with damping are otherwise scale-free in kn.
/// Smallest failing subset: 3 clumps (the pack's k = 0, 2, 4: clump 4 on clump 0, which
/// leans on the wall x = 0); 2-clump stacks and one layer of 4 rest in < 300,000 steps.
/// There clump 0 turns steadily (rotation angle linear in time, 8.8e-3 rad/s, about an axis
/// near -y/-z) while its centre sinks and drifts at ~5e-5 m/s with overlaps constant
/// (1.5e-8 m): a slow tipping/rolling creep, not an oscillation about a rest state. Reading:
/// the creep excites contact-frequency vibration whose local damping balances the gravity
/// drive, so the creep speed (and the time to reach a stable pose) falls with kn; locking
/// rotation removes the tipping mechanism (control above). Creep speed of clump 0 in that
/// 3-clump case at t = 1.0-1.25 s: ~0.1 rad/s at kn 0.52e6 (it locks into a stable pose at
/// 1.5 s, omega -> 1e-14), ~1-1.4e-2 rad/s at 0.52e7, ~8-10e-3 rad/s at 0.52e8: roughly
/// 1/sqrt(kn), so the same tipping takes ~10x the physical time (~100x the steps) at the
/// paper's kn. Viscous contact damping fixes it (test above); settling at low kn and then
/// raising kn is the other usual remedy (not tested here). Not a ratchet of the damping's
/// sign lag: see `stiff_clump_pack_creeps_under_a_damping_brake_not_a_ratchet`. Also tried
/// (session 6, docs/grains.md): quenching each body's velocity when its load power turns
/// negative (ratio 0.30 after 600,000 steps) or each DOF's (0.51): not at rest; local damping
/// with the sign of the velocity relative to its 300-step running mean rests in 390,600
/// steps, but lengthens the sample rests and lets the paper-size pack collapse (not kept).
#[test]
#[ignore = "open: local damping alone lets stiff clump packs creep for > 2,000,000 steps"]
fn stiff_clump_pack_rests() {
    let mut w = pack(0.52e8, true, 0.0);
    let out = w.solve_ratio(1e-5, 400_000).unwrap();
    println!("{out:?} t {} s ke {:e} J mean height {} m", w.time(), body_ke(&w), mean_height(&w));
    assert!(out.converged, "{out:?}");
}

/// A hammer held still (prescribed zero velocity) away from a resting sphere: its weight is a
/// reaction, not imbalance, so the unbalanced ratio of the resting sphere reaches 1e-5
/// (PFC ratio definition: mean unbalanced force of the free DOFs over mean contact force).
/// Before the fix the held 98 N weight made the ratio 450 (200,000 steps, not converged).
#[test]
fn held_body_does_not_count_as_unbalanced() {
    use impact_dem::rigid::RigidBody;
    let mat = Material { local_damping: 0.7, ..linear_material(2650.0, 1e6, 1e6, 0.5) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    w.add_sphere(Vec3::new(0.0, 0.0, 0.01), 0.01, m).unwrap();
    let mut held = RigidBody::new(10.0, Vec3::repeat(0.1), Vec3::new(1.0, 1.0, 1.0)).unwrap();
    held.prescribed_velocity = Some(Vec3::zeros());
    w.add_rigid_body(held, &[], None).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_auto_timestep(0.3).unwrap();
    let out = w.solve_ratio(1e-5, 200_000).unwrap();
    println!("{out:?}");
    assert!(out.converged, "held body weight counted as imbalance: {out:?}");
}

/// Gravity acts once, on the body's mass at its centre of mass (Newton-Euler: a uniform field
/// exerts no torque about the centre of mass). A clump whose member spheres do not balance
/// about its centroid (a big and a small sphere, with the mass properties of a solid given
/// separately, as a grain's mesh gives them) falls freely without turning. Before the fix
/// the members' own weights acted at their centres: a torque |sum m_i o_i x g| of about
/// 8.4e-3 N m here (sphere masses 0.089 and 0.0014 kg), which turned the clump at
/// 2.7 rad/s after 0.01 s (measured).
#[test]
fn gravity_exerts_no_torque_on_a_free_clump() {
    use impact_dem::rigid::{ClumpTemplate, MassProperties};
    use nalgebra::Matrix3;
    let mat = linear_material(2650.0, 1e6, 1e6, 0.5);
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    let centres = [Vec3::new(-0.01, 0.0, 0.0), Vec3::new(0.02, 0.0, 0.0)];
    let radii = [0.02, 0.005];
    // A solid of 0.1 kg centred at the origin (not the spheres' mass centre, x = -9.5 mm).
    let props = MassProperties {
        mass: 0.1,
        volume: 0.1 / 2650.0,
        centroid: Vec3::zeros(),
        inertia: Matrix3::from_diagonal(&Vec3::new(2e-5, 3e-5, 4e-5)),
    };
    let t = ClumpTemplate::with_properties(&centres, &radii, props).unwrap();
    let rot = UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1);
    let id = w.add_clump(&t, Vec3::new(0.0, 0.0, 1.0), rot, m).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -G));
    w.set_timestep(1e-5).unwrap();
    w.cycle(1000).unwrap();
    let b = w.rigid_body(id).unwrap();
    let omega = b.angular_velocity().norm();
    let t_fall = w.time();
    println!("omega {omega:e} rad/s, vz {} m/s at t {t_fall} s", b.velocity.z);
    assert!(omega < 1e-9, "a uniform field turned the clump: {omega:e} rad/s");
    // Free fall of the centre: v = -g t (central differences are exact for constant force).
    assert!((b.velocity.z + G * t_fall).abs() < 1e-9 * G * t_fall, "{}", b.velocity.z);
}

/// sign(x) with sign(0) = 0, as the engine's local damping takes it.
fn sign0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Local-damping work of the rigid bodies over some steps, recomputed outside the engine
/// from each step's loads at t and velocities at t -+ dt/2 (the engine's law, `rigid.rs`):
/// per DOF `-alpha |F_i| sign(v_i(t - dt/2)) (v_i(t - dt/2) + v_i(t + dt/2)) / 2 dt`.
#[derive(Debug, Default, Clone, Copy)]
struct DampingCensus {
    /// Work done BY the damping loads that adds energy (positive parts) [J].
    injected: f64,
    /// Energy the damping loads removed (minus the negative parts) [J].
    removed: f64,
    /// Part of `removed` done against each DOF's mean velocity over `window` steps (the
    /// drift), the rest against the velocity's deviation from it (the vibration) [J].
    removed_on_drift: f64,
    /// Gravity work on the bodies [J].
    gravity: f64,
    /// Velocity sign changes per body, per DOF and step [-].
    flips: f64,
}

fn damping_census(w: &mut World, alpha: f64, steps: u64, window: u64) -> DampingCensus {
    let nb = w.body_count();
    let mut c = DampingCensus::default();
    // Per body and DOF over the window: sum of d v dt, sum of d dt, sum of v.
    let mut sums = vec![[[0.0f64; 3]; 6]; nb];
    let mut flips = 0u64;
    let mut before = Vec::with_capacity(nb);
    for step in 1..=steps {
        before.clear();
        for b in 0..nb {
            let r = w.rigid_body(BodyId(b as u32)).unwrap();
            before.push((r.force, r.torque, r.velocity, r.angular_velocity()));
        }
        w.step().unwrap();
        let dt = w.dt();
        for (b, &(f, t, v0, w0)) in before.iter().enumerate() {
            let r = w.rigid_body(BodyId(b as u32)).unwrap();
            let (v1, w1) = (r.velocity, r.angular_velocity());
            let dofs = [(f, v0, v1), (t, w0, w1)];
            for (k, (load, a, b1)) in dofs.iter().enumerate() {
                for i in 0..3 {
                    let d = -alpha * load[i].abs() * sign0(a[i]);
                    let vm = 0.5 * (a[i] + b1[i]);
                    let p = d * vm * dt;
                    if p > 0.0 {
                        c.injected += p;
                    } else {
                        c.removed -= p;
                    }
                    let s = &mut sums[b][3 * k + i];
                    s[0] += p;
                    s[1] += d * dt;
                    s[2] += vm;
                    if sign0(a[i]) * sign0(b1[i]) < 0.0 {
                        flips += 1;
                    }
                }
            }
            c.gravity += r.mass() * w.gravity().dot(&v1) * dt;
        }
        if step % window == 0 {
            for s in sums.iter_mut().flatten() {
                c.removed_on_drift -= s[1] * s[2] / window as f64;
                *s = [0.0; 3];
            }
        }
    }
    c.flips = flips as f64 / (steps * nb as u64 * 6) as f64;
    c
}

/// Largest omega dt over the bodies, omega^2 the largest eigenvalue of a body's 6x6 contact
/// stiffness over its mass matrix (each contact `kn n n^T + ks (1 - n n^T)` at its point,
/// the other bodies held; the walls of [`pack`] as planes).
fn largest_omega_dt(w: &World, kn: f64, ks: f64) -> f64 {
    use nalgebra::{Matrix3, Matrix3x6, Matrix6, SymmetricEigen};
    let nb = w.body_count();
    let mut owner = vec![usize::MAX; w.sphere_count()];
    for b in 0..nb {
        for &m in &w.body_link(BodyId(b as u32)).unwrap().members {
            owner[m as usize] = b;
        }
    }
    let mut k6 = vec![Matrix6::<f64>::zeros(); nb];
    let mut add = |b: usize, p: Vec3, n: Vec3| {
        let x = w.rigid_body(BodyId(b as u32)).unwrap().position;
        let kc = Matrix3::from_diagonal_element(ks) + n * n.transpose() * (kn - ks);
        // Contact point displacement of a body move (dx, dtheta): dx - [p - x]x dtheta.
        let mut j = Matrix3x6::<f64>::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
        j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(p - x).cross_matrix()));
        k6[b] += j.transpose() * kc * j;
    };
    let mut pcs = Vec::new();
    w.pair_contact_forces(&mut pcs);
    for c in &pcs {
        for s in [c.i as usize, c.j as usize] {
            if owner[s] != usize::MAX {
                add(owner[s], c.point, c.normal);
            }
        }
    }
    for (s, (p, &r)) in w.positions().iter().zip(w.radii()).enumerate() {
        let planes =
            [(p.z, Vec3::z()), (p.x, Vec3::x()), (0.1 - p.x, -Vec3::x()), (p.y, Vec3::y()), (0.1 - p.y, -Vec3::y())];
        for (d, n) in planes {
            if d < r && owner[s] != usize::MAX {
                add(owner[s], p - n * d, n);
            }
        }
    }
    let mut worst = 0.0f64;
    for (b, k) in k6.iter().enumerate() {
        let body = w.rigid_body(BodyId(b as u32)).unwrap();
        let e = SymmetricEigen::new(body.world_inertia());
        let mut m = Matrix6::<f64>::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::from_diagonal_element(body.mass().powf(-0.5)));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(
            &(e.eigenvectors
                * Matrix3::from_diagonal(&e.eigenvalues.map(|v| v.powf(-0.5)))
                * e.eigenvectors.transpose()),
        );
        let a = m * k * m;
        let om2 = SymmetricEigen::new((a + a.transpose()) * 0.5).eigenvalues.max();
        worst = worst.max(om2.sqrt() * w.dt());
    }
    worst
}

/// Why the pack of [`stiff_clump_pack_rests`] creeps at local damping 0.7 (measured with this
/// test): not a ratchet of the damping's half-step sign lag. A sign lag would make
/// `-alpha |F| sign(v(t - dt/2))` do positive work when v turns within the step; over
/// 400,000 steps the positive parts are 4.4e-4 of the energy the damping removes (measured;
/// 2.7e-4 before the rigid-body step estimate and the no-op-edit fix of session 6). Nor is the
/// step too long for the clumps' stiffest rigid-body mode: omega dt of the 6x6 stiffness over
/// mass at the end is 0.32 (0.196 before; central differences are stable below 2). What it
/// is: in the creep (steps 300,000-400,000, gravity work 6.0e-10 J a step; 2.2e-9 before) the
/// velocity components keep their sign (0.0084 sign changes per DOF and step; a vibration
/// about rest at the contact periods, 30-60 steps here, changes sign 0.03-0.07 times a step)
/// and 0.99 (0.90 before) of the
/// damping's dissipation is done against the DOFs' 1000-step mean velocity, the drift: local
/// damping is a brake of alpha |F| on the creep, proportional to the vibration's force
/// amplitude, and does no net work on the vibration (with a fixed sign(v) the damped load
/// `F - alpha |F| sign(v)` is a conservative piecewise-linear spring), which goes on.
#[test]
fn stiff_clump_pack_creeps_under_a_damping_brake_not_a_ratchet() {
    let mut w = pack(0.52e8, true, 0.0);
    let early = damping_census(&mut w, 0.7, 300_000, 1000);
    let late = damping_census(&mut w, 0.7, 100_000, 1000);
    let omega_dt = largest_omega_dt(&w, 0.52e8, 0.52e8);
    let injected = (early.injected + late.injected) / (early.removed + late.removed);
    let drift_share = late.removed_on_drift / late.removed;
    println!(
        "early {early:?}\nlate {late:?}\ninjected / removed {injected:e}, omega dt {omega_dt}, drift share {drift_share}"
    );
    assert!(injected < 1e-3, "the damping injects {injected:e} of what it removes");
    assert!(omega_dt < 0.5, "omega dt {omega_dt}");
    // Still creeping, the damping taking most of the gravity work, on the drift.
    assert!(late.gravity > 1e-5 && late.removed > 0.5 * late.gravity, "{late:?}");
    assert!(late.flips < 0.02, "{late:?}");
    assert!(drift_share > 0.8, "drift share {drift_share}");
}

/// Rolling resistance (PFC rrlinear, mu_r 0.3) on the same pack at local damping 0.3: with
/// the rolling dashpot (0.3 of critical, Ai et al. 2011) it rests, and looser than without
/// rolling resistance (the grains' rolling held back, as angular grains' would be); the bare
/// rolling spring does not (measured: ratio 0.19-0.21 from 0.6 s to 0.73 s with the kinetic
/// energy at 1e-7-1e-6 J, a ringing the spring alone does not damp, as Ai et al. found for
/// their type A/B models). Measured: 200,290 steps, 0.507 s, mean height 33.9 mm against
/// 30.0 mm at rest without rolling resistance (`stiff_clump_pack_rests_at_lower_local_damping`).
#[test]
fn stiff_clump_pack_rests_looser_with_damped_rolling_resistance() {
    let mut w = rolling_pack(0.3, 0.3);
    let out = w.solve_ratio(1e-5, 400_000).unwrap();
    let z = mean_height(&w);
    println!("{out:?} t {} s mean height {z} m", w.time());
    assert!(out.converged, "{out:?}");
    assert!(z > 0.032, "mean height {z} m: no looser than without rolling resistance");
}

/// [`pack_damped`] at kn 0.52e8 N/m and local damping 0.3 with rolling resistance `mu_r`
/// and rolling dashpot ratio `eta` [-].
fn rolling_pack(mu_r: f64, eta: f64) -> World {
    let mat = Material {
        local_damping: 0.3,
        rolling_friction: mu_r,
        rolling_damping: eta,
        ..linear_material(2650.0, 0.52e8, 0.52e8, 0.5)
    };
    pack_of(mat, true)
}
