//! Tests of the linear parallel bond law (crates/impact-dem/src/bond.rs): stiffnesses,
//! strengths and break modes, energy, and objectivity under rigid rotation.
//!
//! References: Potyondy & Cundall (2004) "A bonded-particle model for rock", eqs. for the
//! parallel-bond force/moment increments and peak stresses; the impact paper's eq. 13 (bond
//! strain energy) and eq. 18 (peak stresses); Itasca PFC `linearpbond` (shear strength
//! `tau_c = c - sigma tan(phi)`).

use impact_dem::bond;

use bond::*;
use nalgebra::{Rotation3, Vector3};

const R: f64 = 0.01;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Two touching spheres of radius R on the x axis, at rest, dt = 1 s so that velocities are
/// increments.
fn pair() -> PairKinematics {
    PairKinematics {
        centre1: Vector3::zeros(),
        centre2: Vector3::new(2.0 * R, 0.0, 0.0),
        radius1: R,
        radius2: R,
        velocity1: Vector3::zeros(),
        velocity2: Vector3::zeros(),
        angular_velocity1: Vector3::zeros(),
        angular_velocity2: Vector3::zeros(),
        dt: 1.0,
    }
}

fn params() -> BondParams {
    BondParams::paper_table2()
}

/// Apply `steps` identical increments, returning the last update.
fn drive(state: &mut BondState, p: &BondParams, kin: &PairKinematics, steps: usize) -> BondUpdate {
    let mut last = None;
    for _ in 0..steps {
        let u = update(state, p, kin);
        let broke = u.broken.is_some();
        last = Some(u);
        if broke {
            break;
        }
    }
    last.expect("at least one step")
}

/// Axial stiffness: F = kn_b A u in compression and tension (Potyondy & Cundall 2004).
#[test]
fn axial_response_matches_kn_a() {
    let p = params();
    let k = p.stiffness(R, R);
    let g = p.geometry(R, R);
    assert!(rel(g.radius, 0.5 * R) < 1e-15);
    assert!(rel(k.axial, 4.84e11 * std::f64::consts::PI * 0.005f64.powi(2)) < 1e-12);
    for sign in [1.0, -1.0] {
        let mut s = BondState::new(Vector3::x());
        let mut kin = pair();
        let du = 1e-8;
        kin.velocity2 = Vector3::new(-sign * du, 0.0, 0.0);
        let u = drive(&mut s, &p, &kin, 50);
        assert!(u.broken.is_none());
        let expect = sign * k.axial * 50.0 * du;
        assert!(rel(s.normal_force, expect) < 1e-6, "{} vs {}", s.normal_force, expect);
        // Compression pushes sphere 2 along +x, sphere 1 along -x.
        assert!(rel(u.loads.force2.x, expect) < 1e-6);
        assert!(rel(u.loads.force1.x, -expect) < 1e-6);
        assert!(u.loads.moment1.norm() < 1e-12 * expect.abs());
    }
}

/// Shear stiffness: |Fs| = ks_b A u, opposing the motion; the force at the contact point
/// gives lever-arm moments and the pair's loads balance (zero net force and moment).
#[test]
fn shear_response_matches_ks_a_and_balances() {
    let p = params();
    let k = p.stiffness(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let du = 1e-8;
    kin.velocity2 = Vector3::new(0.0, du, 0.0);
    let u = drive(&mut s, &p, &kin, 40);
    let expect = k.shear * 40.0 * du;
    assert!(rel(s.shear_force.norm(), expect) < 1e-6);
    assert!(rel(-u.loads.force2.y, expect) < 1e-6);
    // Lever arm R from each centre: moment about each centre = (xc - c) x F.
    let m2 = Vector3::new(-R, 0.0, 0.0).cross(&u.loads.force2);
    assert!((u.loads.moment2 - m2).norm() < 1e-9 * m2.norm());
    let net_f = u.loads.force1 + u.loads.force2;
    let net_m =
        u.loads.moment1 + u.loads.moment2 + kin.centre1.cross(&u.loads.force1) + kin.centre2.cross(&u.loads.force2);
    assert!(net_f.norm() < 1e-12 * expect);
    assert!(net_m.norm() < 1e-12 * expect * R);
}

/// Bending stiffness: |Mb| = kn_b I theta for equal and opposite rotations (no shear).
#[test]
fn bending_response_matches_kn_i() {
    let p = params();
    let k = p.stiffness(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let dth = 1e-7;
    kin.angular_velocity2 = Vector3::new(0.0, 0.0, 0.5 * dth);
    kin.angular_velocity1 = Vector3::new(0.0, 0.0, -0.5 * dth);
    let u = drive(&mut s, &p, &kin, 30);
    let expect = k.bending * 30.0 * dth;
    assert!(rel(s.bending_moment.norm(), expect) < 1e-6);
    assert!(rel(-u.loads.moment2.z, expect) < 1e-6);
    assert!(s.shear_force.norm() < 1e-12 * k.shear * R);
    assert!(s.normal_force.abs() < 1e-12 * k.axial * R);
}

/// Twisting stiffness: Mt = -ks_b J theta for a rotation of one sphere about the normal.
#[test]
fn twisting_response_matches_ks_j() {
    let p = params();
    let k = p.stiffness(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let dth = 1e-7;
    kin.angular_velocity2 = Vector3::new(dth, 0.0, 0.0);
    kin.angular_velocity1 = Vector3::new(-dth, 0.0, 0.0);
    let u = drive(&mut s, &p, &kin, 30);
    let expect = k.twist * 60.0 * dth;
    assert!(rel(-s.twisting_moment, expect) < 1e-6);
    assert!(rel(-u.loads.moment2.x, expect) < 1e-6);
    assert!(s.bending_moment.norm() == 0.0 && s.shear_force.norm() == 0.0);
}

/// Stress reached at the break lies within one increment above the strength.
fn within_one_increment(b: &BondBreak, strength: f64, increment: f64) {
    assert!(b.stress >= strength, "{} < {}", b.stress, strength);
    assert!(b.stress < strength + increment * 1.000001, "{} vs {}", b.stress, strength);
}

/// Tension break under axial pull at sigma = sigma_c = 842e3 kPa (paper Table 2); the energy
/// released is Fn^2 / (2 kn_b A) (eq. 13) at the break.
#[test]
fn axial_pull_breaks_in_tension_at_strength() {
    let p = params();
    let g = p.geometry(R, R);
    let k = p.stiffness(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let du = 1e-7;
    kin.velocity2 = Vector3::new(du, 0.0, 0.0);
    // sigma = kn_b u: the break must come at step ceil(sigma_c / (kn_b du)).
    let expected_step = (p.tensile_strength / (p.normal_stiffness * du)).ceil() as usize;
    let mut step = 0;
    let b = loop {
        step += 1;
        let u = update(&mut s, &p, &kin);
        if let Some(b) = u.broken {
            assert_eq!(u.loads, BondLoads::ZERO);
            break b;
        }
        assert!(step < 10 * expected_step);
    };
    assert_eq!(b.mode, BreakMode::Tension);
    assert!(step.abs_diff(expected_step) <= 1, "{step} vs {expected_step}");
    within_one_increment(&b, p.tensile_strength, p.normal_stiffness * du);
    let fn_break = b.stress * g.area;
    assert!(rel(b.energy, fn_break * fn_break / (2.0 * k.axial)) < 1e-9);
    assert!(s.broken);
    // A broken bond stays silent.
    assert_eq!(update(&mut s, &p, &kin).loads, BondLoads::ZERO);
}

/// Shear break under tangential sliding at tau = c (no normal stress).
#[test]
fn sliding_breaks_in_shear_at_cohesion() {
    let p = params();
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let du = 1e-7;
    kin.velocity2 = Vector3::new(0.0, 0.0, du);
    let b = drive(&mut s, &p, &kin, 1_000_000).broken.expect("breaks");
    assert_eq!(b.mode, BreakMode::Shear);
    within_one_increment(&b, p.cohesion, p.shear_stiffness * du);
}

/// Bending break: sigma = beta_m |Mb| R_b / I reaches sigma_c; mode tension (eq. 18).
#[test]
fn bending_breaks_in_tension() {
    let mut p = params();
    p.moment_factor = 0.5;
    let g = p.geometry(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let dth = 1e-6;
    kin.angular_velocity2 = Vector3::new(0.0, 0.5 * dth, 0.0);
    kin.angular_velocity1 = Vector3::new(0.0, -0.5 * dth, 0.0);
    let b = drive(&mut s, &p, &kin, 1_000_000).broken.expect("breaks");
    assert_eq!(b.mode, BreakMode::Tension);
    // d sigma per step = beta kn_b I dth R_b / I = beta kn_b R_b dth.
    within_one_increment(&b, p.tensile_strength, 0.5 * p.normal_stiffness * g.radius * dth);
}

/// Twisting break: tau = beta_m |Mt| R_b / J reaches c; mode shear.
#[test]
fn twisting_breaks_in_shear() {
    let p = params();
    let g = p.geometry(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let dth = 1e-6;
    kin.angular_velocity2 = Vector3::new(dth, 0.0, 0.0);
    let b = drive(&mut s, &p, &kin, 1_000_000).broken.expect("breaks");
    assert_eq!(b.mode, BreakMode::Shear);
    within_one_increment(&b, p.cohesion, p.shear_stiffness * g.radius * dth);
}

/// Shear strength with a friction angle: under compression sigma0 the bond breaks in shear at
/// tau_c = c + sigma0 tan(phi) (PFC linearpbond; tension-positive sigma = -sigma0).
#[test]
fn friction_angle_raises_shear_strength_under_compression() {
    let mut p = params();
    p.friction_angle = 30f64.to_radians();
    p.validate().unwrap();
    let g = p.geometry(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    // Compress to sigma0 = 400 MPa in one increment, then slide.
    let sigma0 = 4.0e8;
    kin.velocity2 = Vector3::new(-sigma0 / p.normal_stiffness, 0.0, 0.0);
    assert!(update(&mut s, &p, &kin).broken.is_none());
    assert!(rel(s.stresses(&p, &g).tensile, -sigma0) < 1e-9);
    let du = 1e-7;
    kin.velocity2 = Vector3::new(0.0, du, 0.0);
    let b = drive(&mut s, &p, &kin, 1_000_000).broken.expect("breaks");
    assert_eq!(b.mode, BreakMode::Shear);
    let tau_c = p.cohesion + sigma0 * p.friction_angle.tan();
    assert!(rel(b.strength, tau_c) < 1e-9);
    within_one_increment(&b, tau_c, p.shear_stiffness * du);
    assert!(b.stress > 1.2 * p.cohesion);
}

/// Bond strain energy (eq. 13) equals the work done on the bond by the prescribed motion
/// (trapezoidal sum of load . increment, exact for a linear spring), with all four modes
/// active together.
#[test]
fn strain_energy_equals_work_done() {
    let p = params();
    let g = p.geometry(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    let mut prev = BondLoads::ZERO;
    let mut work = 0.0;
    for i in 0..200 {
        let t = i as f64 * 0.05;
        kin.velocity2 = Vector3::new(-3e-9 * t.cos(), 2e-9 * t.sin(), -1e-9);
        kin.velocity1 = Vector3::new(0.0, 1e-9, 5e-10 * t.cos());
        kin.angular_velocity2 = Vector3::new(2e-8 * t.sin(), 1e-7, -3e-8 * t.cos());
        // Equal and opposite spin about the normal: no mean twist rotating the plane vectors.
        kin.angular_velocity1 = Vector3::new(-2e-8 * t.sin(), 4e-8, 1e-8);
        let u = update(&mut s, &p, &kin);
        assert!(u.broken.is_none());
        let l = u.loads;
        // Work done BY the driver ON the bond = -(work of the bond's loads on the spheres).
        let dw = |a: &BondLoads| {
            a.force1.dot(&kin.velocity1)
                + a.moment1.dot(&kin.angular_velocity1)
                + a.force2.dot(&kin.velocity2)
                + a.moment2.dot(&kin.angular_velocity2)
        };
        work -= 0.5 * (dw(&prev) + dw(&l)) * kin.dt;
        prev = l;
    }
    let e = s.strain_energy(&p, &g);
    assert!(e > 0.0);
    assert!(rel(work, e) < 1e-9, "work {work} vs energy {e}");
    // Every term contributes.
    assert!(s.normal_force != 0.0 && s.twisting_moment != 0.0);
    assert!(s.shear_force.norm() > 0.0 && s.bending_moment.norm() > 0.0);
}

/// Rigid rotation of a loaded pair: no increments (the relative velocity at the contact is
/// zero), so every stored magnitude and both peak stresses stay unchanged, and the shear
/// force turns with the pair (objectivity of the PFC plane update).
#[test]
fn rigid_rotation_keeps_magnitudes_and_stresses() {
    let p = params();
    let g = p.geometry(R, R);
    let mut s = BondState::new(Vector3::x());
    let mut kin = pair();
    // Load: some compression, shear along y and z, bending, twist.
    kin.velocity2 = Vector3::new(-1e-6, 2e-6, 1e-6);
    kin.angular_velocity2 = Vector3::new(1e-5, 2e-5, -1e-5);
    update(&mut s, &p, &kin);
    let s0 = s;
    let st0 = s.stresses(&p, &g);
    let fs0 = s.shear_force;
    // Rotate rigidly about an oblique axis through the origin, 1 rad in 2000 steps.
    let omega = Vector3::new(0.3, -0.5, 0.8).normalize() * 100.0;
    let steps = 2000;
    let dt = 1.0 / (100.0 * steps as f64);
    let c1 = Vector3::new(-0.003, 0.001, 0.0);
    let c2 = c1 + Vector3::new(2.0 * R, 0.0, 0.0);
    for i in 1..=steps {
        let rot = Rotation3::from_scaled_axis(omega * (i as f64 * dt));
        kin.centre1 = rot * c1;
        kin.centre2 = rot * c2;
        // Velocities of the rigid motion at the current positions.
        kin.velocity1 = omega.cross(&kin.centre1);
        kin.velocity2 = omega.cross(&kin.centre2);
        kin.angular_velocity1 = omega;
        kin.angular_velocity2 = omega;
        kin.dt = dt;
        assert!(update(&mut s, &p, &kin).broken.is_none());
    }
    let st = s.stresses(&p, &g);
    assert!(rel(s.shear_force.norm(), s0.shear_force.norm()) < 1e-9);
    assert!(rel(s.bending_moment.norm(), s0.bending_moment.norm()) < 1e-9);
    assert!(rel(s.normal_force, s0.normal_force) < 1e-6);
    assert!(rel(s.twisting_moment, s0.twisting_moment) < 1e-6);
    assert!(rel(st.tensile, st0.tensile) < 1e-6 && rel(st.shear, st0.shear) < 1e-6);
    // The shear force followed the rotation (to the plane update's O(dt) accuracy).
    let rot = Rotation3::from_scaled_axis(omega * (steps as f64 * dt));
    let expect = rot * fs0;
    let angle = (s.shear_force.normalize().dot(&expect.normalize())).clamp(-1.0, 1.0).acos();
    assert!(angle < 1e-3, "shear force off by {angle} rad");
    assert!(s.shear_force.dot(&s.normal).abs() < 1e-9 * s.shear_force.norm());
}

/// Parameters are validated: the paper's values pass, nonsense is refused with its name.
#[test]
fn parameters_are_validated() {
    assert!(params().validate().is_ok());
    assert!(BondParams::new(4.84e11, 4.84e11, 8.42e8, 8.42e8).is_ok());
    let e = BondParams::new(-1.0, 1.0, 1.0, 1.0).unwrap_err();
    assert!(e.to_string().contains("normal stiffness"));
    let mut p = params();
    p.friction_angle = 2.0;
    assert!(p.validate().unwrap_err().to_string().contains("friction angle"));
    p = params();
    p.moment_factor = f64::NAN;
    assert!(p.validate().is_err());
}
