//! Rigid-body dynamics verification: torque-free tops, precession, spin-up, translation,
//! constrained DOFs and local damping, each against its analytic solution.

use impact_dem::rigid::{DofMask, RigidBody};
use nalgebra::{UnitQuaternion, Vector3};

fn body(moments: [f64; 3]) -> RigidBody {
    RigidBody::new(1.0, Vector3::from(moments), Vector3::zeros()).unwrap()
}

/// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean:
/// K = pi / (2 AGM(1, sqrt(1 - k^2))) (Abramowitz & Stegun 17.6).
fn elliptic_k(k2: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k2).sqrt());
    for _ in 0..60 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// Torque-free asymmetric top (I = 1, 2, 3 kg m^2), generic spin: the world angular momentum
/// is an exact invariant of Euler's equations (Landau & Lifshitz, Mechanics, sect. 36-37),
/// the splitting scheme keeps it to round-off (< 1e-10 relative, vector and norm) and the
/// kinetic energy to < 1e-4 relative over about 35 nutation periods: 1e5 steps of 1 ms, and
/// 1e6 steps of 0.1 ms (a DEM-like step count, where round-off must not accumulate).
#[test]
fn torque_free_asymmetric_top_conserves_momentum_and_energy() {
    for (dt, steps) in [(1e-3, 100_000), (1e-4, 1_000_000)] {
        let mut b = body([1.0, 2.0, 3.0]);
        b.orientation = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        b.set_angular_velocity(Vector3::new(1.0, 0.4, 2.0));
        let l0 = b.angular_momentum();
        let e0 = b.kinetic_energy().rotational;
        let (mut max_l, mut max_e) = (0.0f64, 0.0f64);
        for _ in 0..steps {
            b.clear_loads();
            b.advance(dt);
            let l = b.angular_momentum();
            max_l = max_l.max((l - l0).norm() / l0.norm());
            max_e = max_e.max((b.kinetic_energy().rotational - e0).abs() / e0);
        }
        println!("dt {dt}: max |dL|/|L| = {max_l:e}, max |dE|/E = {max_e:e}");
        assert!(max_l < 1e-10, "angular momentum drift {max_l:e}");
        assert!(max_e < 1e-4, "energy drift {max_e:e}");
        // The orientation really moved (the test is not of a body at rest).
        let q0 = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        assert!(b.orientation.angle_to(&q0) > 0.1);
    }
}

/// Intermediate-axis (Dzhanibekov) flips: the time between zero crossings of the body-frame
/// angular velocity about the intermediate axis is half the period 4K(k)/lambda of the
/// Jacobi-elliptic solution (Landau & Lifshitz sect. 37, eq. 37.10-37.12 with
/// lambda = sqrt((I3-I2)(M^2-2E I1)/(I1 I2 I3)),
/// k^2 = (I2-I1)(2E I3-M^2)/((I3-I2)(M^2-2E I1)), indices 1 and 3 swapped when M^2 < 2E I2).
/// Tolerance 2 %.
#[test]
fn intermediate_axis_flip_period_matches_elliptic_solution() {
    let i = [1.0, 2.0, 3.0];
    let mut b = body(i);
    b.set_angular_velocity(Vector3::new(0.02, 1.0, 0.03));
    let lb = b.body_angular_momentum();
    let m2 = lb.norm_squared();
    let e = b.kinetic_energy().rotational;
    let (i1, i2, i3) = if m2 > 2.0 * e * i[1] { (i[0], i[1], i[2]) } else { (i[2], i[1], i[0]) };
    let lambda = ((i3 - i2) * (m2 - 2.0 * e * i1) / (i1 * i2 * i3)).abs().sqrt();
    let k2 = (i2 - i1) * (2.0 * e * i3 - m2) / ((i3 - i2) * (m2 - 2.0 * e * i1));
    assert!(k2 > 0.0 && k2 < 1.0, "k^2 = {k2}");
    let half_period = 2.0 * elliptic_k(k2) / lambda;

    let dt = 1e-3;
    let mut crossings = Vec::new();
    let mut prev = b.body_angular_velocity()[1];
    let mut t = 0.0;
    while crossings.len() < 5 && t < 50.0 * half_period {
        b.advance(dt);
        t += dt;
        let w = b.body_angular_velocity()[1];
        if w.signum() != prev.signum() {
            // Linear interpolation of the crossing time.
            crossings.push(t - dt * w / (w - prev));
        }
        prev = w;
    }
    assert!(crossings.len() >= 3, "only {} flips in {t} s", crossings.len());
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let rel = (measured - half_period).abs() / half_period;
    println!("flip half-period measured {measured:.5} s, analytic {half_period:.5} s, rel {rel:e}");
    assert!(rel < 0.02, "flip period off by {rel}");
}

/// Torque-free symmetric top (I1 = I2 = 1, I3 = 2.5 kg m^2): in the body frame the transverse
/// angular velocity turns about the symmetry axis at omega_p = (I3 - I1)/I1 * omega3, and in
/// space the symmetry axis precesses about L at |L|/I1 (Goldstein, Classical Mechanics,
/// sect. 5.6). Tolerance 1 %.
#[test]
fn symmetric_top_precession_rates() {
    let (i1, i3) = (1.0, 2.5);
    let mut b = body([i1, i1, i3]);
    let w3 = 2.0;
    b.set_angular_velocity(Vector3::new(0.3, 0.0, w3));
    let l = b.angular_momentum();
    let dt = 5e-4;
    let steps = 20_000;
    let mut body_angle = 0.0;
    let mut prev = b.body_angular_velocity();
    let mut space_angle = 0.0;
    let lhat = l.normalize();
    let perp = |q: &UnitQuaternion<f64>| {
        let a = q * Vector3::z();
        a - lhat * a.dot(&lhat)
    };
    let mut prev_axis = perp(&b.orientation);
    for _ in 0..steps {
        b.advance(dt);
        let w = b.body_angular_velocity();
        let c = prev.x * w.y - prev.y * w.x;
        body_angle += c.atan2(prev.x * w.x + prev.y * w.y);
        prev = w;
        let a = perp(&b.orientation);
        space_angle += lhat.dot(&prev_axis.cross(&a)).atan2(prev_axis.dot(&a));
        prev_axis = a;
    }
    let t = dt * steps as f64;
    let body_rate = body_angle.abs() / t;
    let expect_body = (i3 - i1) / i1 * w3;
    let space_rate = space_angle.abs() / t;
    let expect_space = l.norm() / i1;
    println!("body {body_rate} vs {expect_body}, space {space_rate} vs {expect_space}");
    assert!((body_rate - expect_body).abs() / expect_body < 0.01);
    assert!((space_rate - expect_space).abs() / expect_space < 0.01);
}

/// Constant torque about a principal axis of a body at rest, turned arbitrarily in space:
/// omega(t) = T t / I and the turned angle T t^2 / (2 I) (Newton-Euler, no gyroscopic term
/// because omega stays along a principal axis). Central differences give omega exactly at the
/// half steps; tolerance 1e-9 on omega, 1e-3 on the angle.
#[test]
fn constant_torque_spin_up() {
    let mut b = body([0.5, 1.0, 2.0]);
    let q0 = UnitQuaternion::from_euler_angles(0.4, 0.2, -0.9);
    b.orientation = q0;
    let axis = q0 * Vector3::y(); // principal axis 2, I = 1.0
    let torque = 0.3;
    let dt = 1e-3;
    let n = 2000;
    for _ in 0..n {
        b.clear_loads();
        b.torque = axis * torque;
        b.advance(dt);
    }
    let t = n as f64 * dt;
    let w = b.angular_velocity();
    let expect = torque * t / 1.0;
    assert!((w - axis * expect).norm() / expect < 1e-9, "omega {w} vs {expect}");
    let angle = b.orientation.angle_to(&q0);
    let expect_angle = torque * t * t / 2.0;
    assert!((angle - expect_angle).abs() / expect_angle < 1e-3, "angle {angle} vs {expect_angle}");
}

/// Constant force, central differences: v(t+dt/2) = v(t-dt/2) + F/m dt exactly, so after n
/// steps from rest v = n F/m dt and x = F/m dt^2 n(n+1)/2 (PFC manual, "Calculation cycle").
#[test]
fn constant_force_central_difference() {
    let mut b = RigidBody::new(590.0, Vector3::new(10.0, 10.0, 20.0), Vector3::zeros()).unwrap();
    let f = Vector3::new(0.0, 0.0, -590.0 * 9.81);
    let dt = 1e-4;
    let n = 1000;
    for _ in 0..n {
        b.clear_loads();
        b.force = f;
        b.advance(dt);
    }
    let a = -9.81;
    let nf = n as f64;
    assert!((b.velocity.z - a * nf * dt).abs() < 1e-12);
    assert!((b.position.z - a * dt * dt * nf * (nf + 1.0) / 2.0).abs() < 1e-12);
}

/// Fixed DOFs: a guided hammer (translation along z only) under an oblique force and a torque
/// moves only vertically (by F_z/m per step) and does not turn.
#[test]
fn guided_body_moves_only_vertically() {
    let mut b = RigidBody::new(590.0, Vector3::new(10.0, 10.0, 20.0), Vector3::zeros()).unwrap();
    b.dof = DofMask::VERTICAL_ONLY;
    for _ in 0..100 {
        b.clear_loads();
        b.add_force_at(&Vector3::new(100.0, -50.0, -5000.0), &Vector3::new(0.1, 0.2, 0.0));
        b.advance(1e-3);
    }
    assert_eq!(b.position.x, 0.0);
    assert_eq!(b.position.y, 0.0);
    assert!(b.position.z < 0.0);
    assert_eq!(b.orientation, UnitQuaternion::identity());
    assert!((b.velocity.z - (-5000.0 / 590.0) * 0.1).abs() < 1e-12);
}

/// Prescribed velocity overrides loads: the body moves at exactly the given velocity.
#[test]
fn prescribed_velocity_overrides_forces() {
    let mut b = body([1.0, 1.0, 1.0]);
    b.prescribed_velocity = Some(Vector3::new(0.0, 0.0, -0.5));
    b.prescribed_angular_velocity = Some(Vector3::new(0.0, 0.0, 2.0));
    for _ in 0..1000 {
        b.clear_loads();
        b.force = Vector3::new(1e3, 0.0, 1e3);
        b.torque = Vector3::new(5.0, 0.0, 0.0);
        b.advance(1e-3);
    }
    assert!((b.position - Vector3::new(0.0, 0.0, -0.5)).norm() < 1e-12);
    assert!((b.orientation.angle() - 2.0).abs() < 1e-9);
    assert!((b.angular_velocity() - Vector3::new(0.0, 0.0, 2.0)).norm() < 1e-12);
}

/// PFC local damping under a constant force: once moving, each DOF sees (1 - alpha) F, and
/// the first step from rest is undamped (sign(0) = 0), so v_n = F/m dt (1 + (n-1)(1-alpha))
/// (Cundall 1987; PFC manual "local damping"). Same for the torque on a rotational DOF.
#[test]
fn local_damping_scales_unbalanced_load() {
    let mut b = body([2.0, 2.0, 2.0]);
    b.local_damping = 0.7;
    let (f, t, dt, n) = (3.0, 1.0, 1e-3, 500);
    let mut dissipated = 0.0;
    for _ in 0..n {
        b.clear_loads();
        b.force = Vector3::new(f, 0.0, 0.0);
        b.torque = Vector3::new(0.0, 0.0, t);
        dissipated += b.advance(dt);
    }
    let factor = 1.0 + (n as f64 - 1.0) * 0.3;
    // Dissipated energy: alpha F times the distance moved (and alpha T times the angle),
    // to the O(1/n) of the staggered velocities.
    let angle = b.orientation.angle();
    let expect = 0.7 * (f * b.position.x + t * angle);
    assert!((dissipated - expect).abs() / expect < 5e-3, "{dissipated} vs {expect}");
    assert!((b.velocity.x - f * dt * factor).abs() < 1e-12, "v {}", b.velocity.x);
    assert!((b.angular_velocity().z - t / 2.0 * dt * factor).abs() < 1e-12);
}

/// Bad construction data is an error, not a panic.
#[test]
fn rejects_non_physical_bodies() {
    assert!(RigidBody::new(0.0, Vector3::repeat(1.0), Vector3::zeros()).is_err());
    assert!(RigidBody::new(1.0, Vector3::new(1.0, -1.0, 1.0), Vector3::zeros()).is_err());
    assert!(RigidBody::new(1.0, Vector3::repeat(1.0), Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
}

/// Rotation free about world z only: a body with principal axes on the world axes under a
/// torque (3, -2, 1) N m spins up about z only, omega_z = T_z t / I_z (Newton-Euler about a
/// fixed axis), and its orientation stays a pure z rotation.
#[test]
fn rotation_free_about_one_axis() {
    let mut b = body([1.0, 2.0, 4.0]);
    b.dof.rotation = [false, false, true];
    let dt = 1e-3;
    for _ in 0..1000 {
        b.clear_loads();
        b.torque = Vector3::new(3.0, -2.0, 1.0);
        b.advance(dt);
    }
    let w = b.angular_velocity();
    assert!(w.x.abs() < 1e-12 && w.y.abs() < 1e-12, "{w}");
    assert!((w.z - 1.0 / 4.0 * 1.0).abs() < 1e-9, "{w}");
    let axis = b.orientation.axis().unwrap();
    assert!((axis.z.abs() - 1.0).abs() < 1e-9);
}

/// Second-order convergence of the splitting: the maximum energy error of a torque-free
/// asymmetric top falls by 4^2 = 16 (within 20 %) with 4 free-rotation substeps
/// (Strang splitting is second order; Hairer, Lubich & Wanner, Geometric Numerical
/// Integration, sect. VII.5).
#[test]
fn rotation_substeps_give_second_order_energy_error() {
    let run = |substeps: u32| {
        let mut b = body([1.0, 2.0, 3.0]);
        b.rotation_substeps = substeps;
        b.set_angular_velocity(Vector3::new(1.0, 0.4, 2.0));
        let e0 = b.kinetic_energy().rotational;
        let mut max_e = 0.0f64;
        for _ in 0..5000 {
            b.advance(2e-2);
            max_e = max_e.max((b.kinetic_energy().rotational - e0).abs() / e0);
        }
        max_e
    };
    let (e1, e4) = (run(1), run(4));
    println!("energy error 1 substep {e1:e}, 4 substeps {e4:e}, ratio {}", e1 / e4);
    assert!((e1 / e4 - 16.0).abs() < 0.2 * 16.0);
}
