//! Parallel bonds through `World::step`: two bonded spheres under axial, shear, bending and
//! twisting motion carry the analytic bond loads (Potyondy & Cundall 2004: `kn_b A`, `ks_b A`,
//! `kn_b I`, `ks_b J` times the relative displacement or rotation) to 1e-6 and break at the
//! step their peak stress (impact paper eq. 18) first reaches the strength, in the right mode;
//! a bonded cluster of overlapping spheres is force-free at rest (reference overlap); the
//! energy balance (paper eq. 9-16 with eq. 13) closes with bonds, with and without breakage;
//! bond results are bitwise identical for 1, 2 and 4 threads.
//!
//! The two-sphere tests prescribe the motion by giving the spheres an enormous density: the
//! bond loads then change their velocities and spins by ~1e-20 relative, so the relative
//! displacement is the prescribed velocity times time.

mod common;
use common::*;
use impact_dem::bond::BondParams;
use impact_dem::{BreakMode, Material, ModelKind, NO_GRAIN, Vec3, World};
use std::f64::consts::PI;

const R: f64 = 0.01;

/// Bond with distinct stiffnesses and strengths, so a mix-up of terms shows.
fn params() -> BondParams {
    BondParams {
        normal_stiffness: 4.0e11,
        shear_stiffness: 1.5e11,
        tensile_strength: 3.0e7,
        cohesion: 2.0e7,
        friction_angle: 0.0,
        radius_multiplier: 0.5,
        moment_factor: 1.0,
    }
}

/// Two touching spheres of radius R on the x axis, bonded; contact kn = `kn` [N/m].
fn pair(kn: f64) -> World {
    let m = Material { density: 1e20, kn, ks: kn, friction: 0.5, ..Material::default() };
    let (mut w, mat) = world_one_material(m, ModelKind::Linear);
    let a = w.add_sphere(Vec3::zeros(), R, mat).unwrap();
    let b = w.add_sphere(Vec3::new(2.0 * R, 0.0, 0.0), R, mat).unwrap();
    let p = w.add_bond_params(params()).unwrap();
    w.add_bond(a, b, p, NO_GRAIN).unwrap();
    w.set_timestep(1e-6).unwrap();
    w
}

/// Bond disc: radius, area, bending and polar moments.
fn disc() -> (f64, f64, f64, f64) {
    let rb = 0.5 * R;
    (rb, PI * rb * rb, PI * rb.powi(4) / 4.0, PI * rb.powi(4) / 2.0)
}

/// Steps until the bond breaks (at most `max`), checking `check(world)` before each step;
/// returns the break record's (mode, stress, strength) and the step count.
fn run_to_break(w: &mut World, max: u64, mut check: impl FnMut(&World)) -> (BreakMode, f64, f64, u64) {
    for n in 1..=max {
        check(w);
        w.step().unwrap();
        if let Some(b) = w.drain_bond_breaks().first() {
            return (b.event.mode, b.event.stress, b.event.strength, n);
        }
    }
    panic!("no break in {max} steps");
}

/// Axial tension: Fn = kn_b A (d - 2R) on each sphere to 1e-6; breaks in tension at the step
/// where sigma = Fn / A first reaches sigma_c (the stress one step earlier was below).
#[test]
fn axial_tension_matches_kn_a_and_breaks_in_tension() {
    let mut w = pair(1e6);
    let v = 0.01;
    w.set_velocity(1, Vec3::new(v, 0.0, 0.0)).unwrap();
    let (_, a, _, _) = disc();
    let p = params();
    let mut last_sigma = 0.0;
    let (mode, stress, strength, _) = run_to_break(&mut w, 100_000, |w| {
        let d = w.positions()[1].x - w.positions()[0].x;
        let f = w.forces()[1];
        if w.step_count() > 0 {
            let expected = -p.normal_stiffness * a * (d - 2.0 * R);
            assert!(rel(f.x, expected) < 1e-6, "step {}: {} vs {expected}", w.step_count(), f.x);
            assert!(f.y.abs() + f.z.abs() < 1e-9 * f.x.abs());
            last_sigma = -f.x / a;
        }
    });
    assert_eq!(mode, BreakMode::Tension);
    assert_eq!(strength, p.tensile_strength);
    let step_stress = p.normal_stiffness * v * 1e-6;
    assert!(last_sigma < p.tensile_strength && stress >= p.tensile_strength, "{last_sigma} {stress}");
    assert!(stress - p.tensile_strength <= step_stress * (1.0 + 1e-6));
    assert_eq!(w.broken_bond_count(), 1);
    // Broken: the spheres part without force (no contact in tension).
    w.step().unwrap();
    assert_eq!(w.forces()[1], Vec3::zeros());
}

/// Axial compression: the bond and the linear part act in parallel, F = (kn_b A + kn) overlap.
#[test]
fn axial_compression_adds_the_linear_part() {
    let kn = 2e6;
    let mut w = pair(kn);
    w.set_velocity(1, Vec3::new(-0.01, 0.0, 0.0)).unwrap();
    let (_, a, _, _) = disc();
    w.cycle(200).unwrap();
    let overlap = 2.0 * R - (w.positions()[1].x - w.positions()[0].x);
    let expected = (params().normal_stiffness * a + kn) * overlap;
    assert!(rel(w.forces()[1].x, expected) < 1e-6, "{} vs {expected}", w.forces()[1].x);
}

/// Shear: sphere 2 slides along y by u; the contact plane turns with the line of centres, so
/// the shear displacement is the tangential path `d0 asinh(u / d0)` and the pair stretches by
/// `d - d0`: Fs = ks_b A d0 asinh(u / d0) in the plane (against the motion) to 1e-6, and
/// Fn = kn_b A (d - d0) along the line to 1e-6 of Fs; breaks in shear when tau = |Fs| / A reaches c.
#[test]
fn shear_matches_ks_a_and_breaks_in_shear() {
    let mut w = pair(1e6);
    w.set_velocity(1, Vec3::new(0.0, 0.01, 0.0)).unwrap();
    let (_, a, _, _) = disc();
    let p = params();
    let d0 = 2.0 * R;
    let mut last_tau = 0.0;
    let (mode, stress, strength, _) = run_to_break(&mut w, 100_000, |w| {
        if w.step_count() == 0 {
            return;
        }
        let d = w.positions()[1] - w.positions()[0];
        let n = d.normalize();
        let f = w.forces()[1];
        let (fn_, ft) = (f.dot(&n), f - n * f.dot(&n));
        let u = d.y;
        let expected = p.shear_stiffness * a * d0 * (u / d0).asinh();
        assert!(rel(ft.norm(), expected) < 1e-6, "step {}: {} vs {expected}", w.step_count(), ft.norm());
        assert!(ft.y < 0.0);
        let stretch = -p.normal_stiffness * a * (d.norm() - d0);
        // The stretch is second order in u; the incremental update sums v.n dt with the
        // end-of-step normal, off by about (v dt / d0) of the shear force.
        assert!((fn_ - stretch).abs() < 1e-6 * expected, "{fn_} vs {stretch}");
        last_tau = ft.norm() / a;
    });
    assert_eq!(mode, BreakMode::Shear);
    assert_eq!(strength, p.cohesion);
    assert!(last_tau < p.cohesion && stress >= p.cohesion);
    assert!(stress - p.cohesion <= p.shear_stiffness * 0.01 * 1e-6 * (1.0 + 1e-6));
}

/// Twisting: sphere 2 spins about the bond axis; Mt = ks_b J theta on sphere 2 (against the
/// spin) to 1e-6; breaks in shear when tau = |Mt| R_b / J reaches c.
#[test]
fn twisting_matches_ks_j_and_breaks_in_shear() {
    let mut w = pair(1e6);
    let omega = 1.0;
    w.set_angular_velocity(1, Vec3::new(omega, 0.0, 0.0)).unwrap();
    let (rb, _, _, j) = disc();
    let p = params();
    let (mode, stress, _, steps) = run_to_break(&mut w, 1_000_000, |w| {
        if w.step_count() == 0 {
            return;
        }
        let theta = omega * w.time();
        let t = w.torques()[1];
        let expected = -p.shear_stiffness * j * theta;
        assert!(rel(t.x, expected) < 1e-6, "step {}: {} vs {expected}", w.step_count(), t.x);
        assert!(w.forces()[1].norm() < 1e-9 * t.x.abs() / R);
    });
    assert_eq!(mode, BreakMode::Shear);
    let theta_break = p.cohesion * j / (rb * p.shear_stiffness * j);
    let step = (theta_break / (omega * 1e-6)).ceil() as u64;
    assert!(steps.abs_diff(step) <= 1, "broke at step {steps}, strength reached at {step}");
    assert!(stress >= p.cohesion);
}

/// Bending: the spheres counter-rotate about z (no relative motion at the contact point);
/// Mb = kn_b I theta_b on sphere 2 to 1e-6; breaks in tension when sigma = |Mb| R_b / I
/// reaches sigma_c.
#[test]
fn bending_matches_kn_i_and_breaks_in_tension() {
    let mut w = pair(1e6);
    let omega = 0.5;
    w.set_angular_velocity(0, Vec3::new(0.0, 0.0, -omega)).unwrap();
    w.set_angular_velocity(1, Vec3::new(0.0, 0.0, omega)).unwrap();
    let (rb, _, i, _) = disc();
    let p = params();
    let (mode, stress, _, steps) = run_to_break(&mut w, 1_000_000, |w| {
        if w.step_count() == 0 {
            return;
        }
        let theta = 2.0 * omega * w.time();
        let t = w.torques()[1];
        let expected = -p.normal_stiffness * i * theta;
        assert!(rel(t.z, expected) < 1e-6, "step {}: {} vs {expected}", w.step_count(), t.z);
    });
    assert_eq!(mode, BreakMode::Tension);
    let theta_break = p.tensile_strength / (rb * p.normal_stiffness);
    let step = (theta_break / (2.0 * omega * 1e-6)).ceil() as u64;
    assert!(steps.abs_diff(step) <= 1, "broke at step {steps}, strength reached at {step}");
    assert!(stress >= p.tensile_strength);
}

/// A 3x3x3 lattice of spheres spaced 1.6 R (overlapping by 0.4 R), bonded: force-free at rest
/// for 2,000 steps (the linear parts' reference overlap is the bonding overlap). Without the
/// reference the overlaps would push with kn 0.4 R = 2e5 N.
fn lattice(w: &mut World, mat: impact_dem::MaterialId, origin: Vec3, spacing: f64) -> Vec<usize> {
    let mut ids = Vec::new();
    for k in 0..27 {
        let (x, y, z) = (k % 3, (k / 3) % 3, k / 9);
        let p = origin + Vec3::new(x as f64, y as f64, z as f64) * spacing;
        ids.push(w.add_sphere(p, R, mat).unwrap());
    }
    ids
}

#[test]
fn bonded_cluster_at_rest_stays_at_rest() {
    let m = linear_material(2650.0, 5.2e7, 2.6e7, 0.85);
    let (mut w, mat) = world_one_material(m, ModelKind::Linear);
    let ids = lattice(&mut w, mat, Vec3::zeros(), 1.6 * R);
    let p = w.add_bond_params(BondParams::paper_table2()).unwrap();
    let n = w.bond_touching(&ids, p, 0.0, 0).unwrap();
    // Neighbours along the axes (1.6 R) and face diagonals (2.26 R > 2 R: not touching).
    assert_eq!(n, 54);
    w.set_auto_timestep(0.2).unwrap();
    w.cycle(2000).unwrap();
    let vmax = w.velocities().iter().map(|v| v.norm()).fold(0.0, f64::max);
    let fmax = w.forces().iter().map(|f| f.norm()).fold(0.0, f64::max);
    assert!(vmax == 0.0 && fmax == 0.0, "v {vmax} f {fmax}");
    assert_eq!(w.pair_contact_count(), 54, "intact bonds count as contacts");
}

/// A bonded lattice thrown at a floor, undamped, frictionless walls off: the ledger
/// (initial + work = kinetic + strain + bond + slip + dashpot + damping + breakage) closes
/// within 1%, once with strong bonds (none break) and once with weak ones (many break).
fn thrown_cluster(strength: f64) -> World {
    let m = linear_material(2650.0, 5.2e7, 2.6e7, 0.5);
    let (mut w, mat) = world_one_material(m, ModelKind::Linear);
    add_floor(&mut w, mat);
    let ids = lattice(&mut w, mat, Vec3::new(0.0, 0.0, 1.05 * R), 1.8 * R);
    let bp = BondParams {
        tensile_strength: strength,
        cohesion: strength,
        normal_stiffness: 4.84e10,
        shear_stiffness: 4.84e10,
        ..BondParams::paper_table2()
    };
    let p = w.add_bond_params(bp).unwrap();
    w.bond_touching(&ids, p, 0.0, 0).unwrap();
    for &i in &ids {
        w.set_velocity(i, Vec3::new(0.3, 0.0, -3.0)).unwrap();
    }
    w.set_angular_velocity(ids[0], Vec3::new(0.0, 20.0, 0.0)).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.set_auto_timestep(0.1).unwrap();
    w
}

#[test]
fn energy_balance_closes_with_bonds_intact_and_breaking() {
    for (strength, breaks) in [(8.42e8, false), (2e5, true)] {
        let mut w = thrown_cluster(strength);
        w.cycle(6000).unwrap();
        let e = *w.energy();
        assert_eq!(w.broken_bond_count() > 0, breaks, "strength {strength}: {} broken", w.broken_bond_count());
        if breaks {
            assert!(e.bond_breakage > 0.0);
        }
        assert!(e.bond > 0.0 || breaks, "bond energy {}", e.bond);
        assert!(e.balance_error().abs() < 0.01, "strength {strength}: error {} ({e:?})", e.balance_error());
    }
}

/// Bond states, loads and breaks are bitwise identical in rayon pools of 1, 2 and 4 threads.
#[test]
fn bonds_are_bitwise_identical_for_1_2_4_threads() {
    let one = bonded_bits(1, || thrown_cluster(2e5), 3000);
    for n in [2, 4] {
        assert!(one == bonded_bits(n, || thrown_cluster(2e5), 3000), "{n} threads differ from 1");
    }
}

/// Bonding freshly added spheres mid-run keeps the energy ledger (their pairs held no contact
/// energy): the work of gravity keeps accumulating from the start, equal to m g times the
/// falls of the spheres (1e-6), and the balance still closes (1e-3).
#[test]
fn bonds_added_mid_run_keep_the_ledger() {
    let m = linear_material(2650.0, 5.2e7, 2.6e7, 0.5);
    let (mut w, mat) = world_one_material(m, ModelKind::Linear);
    let first = w.add_sphere(Vec3::new(0.0, 0.0, 1.0), R, mat).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.set_timestep(1e-6).unwrap();
    w.cycle(1000).unwrap();
    let ids = lattice(&mut w, mat, Vec3::new(1.0, 0.0, 0.0), 1.6 * R);
    let p = w.add_bond_params(BondParams::paper_table2()).unwrap();
    assert_eq!(w.bond_touching(&ids, p, 0.0, 0).unwrap(), 54);
    w.cycle(1000).unwrap();
    let e = w.energy();
    let lattice_mass: f64 = ids.iter().map(|&i| w.masses()[i]).sum();
    let lattice_fall = 0.0 - (w.positions()[ids[0]].z - 0.0);
    let expected = w.masses()[first] * 9.81 * (1.0 - w.positions()[first].z) + lattice_mass * 9.81 * lattice_fall;
    assert!(rel(e.work_gravity, expected) < 1e-6, "{} vs {expected}", e.work_gravity);
    assert!(e.balance_error().abs() < 1e-3, "{e:?}");
}
