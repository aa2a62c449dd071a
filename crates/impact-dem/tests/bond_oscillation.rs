//! Time-integrated check of the parallel bond: a bonded pair oscillating axially, in parallel
//! with a linear contact, has the period `2 pi sqrt(m* / (kn_b A + kn))` of a linear
//! oscillator (m* = m1 m2 / (m1 + m2)).

use impact_dem::bond;

use bond::*;
use nalgebra::Vector3;

/// Two R = 10 mm ballast spheres (2500 kg/m^3), the paper's Table 2 bond and contact
/// kn = 0.52e8 N/m, integrated with a central-difference loop (positions at t, velocities at
/// t +- dt/2); the measured period must match the analytic one within 1 %.
#[test]
fn bonded_pair_axial_period_matches_linear_oscillator() {
    let r = 0.01;
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let kn_contact = 0.52e8;
    let p = BondParams::paper_table2();
    let k = p.stiffness(r, r).axial + kn_contact;
    let m_star = 0.5 * m;
    let period = 2.0 * std::f64::consts::PI * (m_star / k).sqrt();
    let dt = period / 200.0;

    // Start overlapped by delta0 with the bond pre-tensioned to balance the contact force, so
    // the pair sits at equilibrium, then kick it: the overlap stays positive (the contact acts
    // throughout) since the amplitude v0 / omega is a tenth of delta0.
    let delta0 = 1e-5;
    let omega = (k / m_star).sqrt();
    let v0 = 0.1 * delta0 * omega;
    let mut x = [0.0, 2.0 * r - delta0];
    let mut v = [0.5 * v0, -0.5 * v0]; // at t - dt/2
    let mut state = BondState::new(Vector3::x());
    state.normal_force = -kn_contact * delta0;
    let mut crossings = Vec::new();
    let mut prev_dev = 0.0;
    let steps = (20.0 * period / dt) as usize;
    for step in 0..steps {
        let kin = PairKinematics {
            centre1: Vector3::new(x[0], 0.0, 0.0),
            centre2: Vector3::new(x[1], 0.0, 0.0),
            radius1: r,
            radius2: r,
            velocity1: Vector3::new(v[0], 0.0, 0.0),
            velocity2: Vector3::new(v[1], 0.0, 0.0),
            angular_velocity1: Vector3::zeros(),
            angular_velocity2: Vector3::zeros(),
            dt,
        };
        let u = update(&mut state, &p, &kin);
        assert!(u.broken.is_none());
        let overlap = 2.0 * r - (x[1] - x[0]);
        assert!(overlap > 0.0, "contact lost at step {step}");
        let f2 = u.loads.force2.x + kn_contact * overlap;
        v[0] += -f2 / m * dt;
        v[1] += f2 / m * dt;
        x[0] += v[0] * dt;
        x[1] += v[1] * dt;
        // Deviation of the overlap from its equilibrium value delta0 (positive = closer).
        let dev = 2.0 * r - (x[1] - x[0]) - delta0;
        if step > 0 && prev_dev < 0.0 && dev >= 0.0 {
            let t = (step as f64 + prev_dev / (prev_dev - dev)) * dt;
            crossings.push(t);
        }
        prev_dev = dev;
    }
    assert!(crossings.len() >= 15, "{} crossings", crossings.len());
    let n = crossings.len() - 1;
    let measured = (crossings[n] - crossings[0]) / n as f64;
    let err = (measured - period).abs() / period;
    println!("period analytic {period:.6e} s, measured {measured:.6e} s, rel. error {err:.2e}");
    assert!(err < 0.01, "period error {err}");
}
