//! A sphere on an incline (tilted gravity over a horizontal plane): it rolls without slip with
//! a = 5/7 g sin(theta) while tan(theta) < 7/2 mu and slides with a = g (sin - mu cos) above
//! (rigid-body dynamics of a solid sphere, e.g. Goldstein; the 7/2 mu limit follows from the
//! friction needed for rolling, 2/7 m g sin(theta) <= mu m g cos(theta)).

mod common;
use common::*;
use impact_dem::{Material, ModelKind, Vec3};

/// Runs 0.2 s of motion; returns (acceleration along the slope, final slip velocity v - w R).
fn slope(theta_deg: f64, mu: f64) -> (f64, f64) {
    let th = theta_deg.to_radians();
    let g = 9.81;
    let kn = 1e6;
    // Normal dashpot removes the settling bounce; no shear dashpot (it would resist slip).
    let mat = Material { normal_damping_ratio: 0.7, ..linear_material(2500.0, kn, kn, mu) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    let r = 0.01;
    let mass = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let overlap = mass * g * th.cos() / kn;
    let s = w.add_sphere(Vec3::new(0.0, 0.0, r - overlap), r, m).unwrap();
    w.set_gravity(Vec3::new(g * th.sin(), 0.0, -g * th.cos()));
    w.set_timestep(2e-6).unwrap();
    let steps = 100_000u64;
    w.cycle(steps).unwrap();
    let t = steps as f64 * 2e-6;
    let x = w.positions()[s].x;
    let slip = w.velocities()[s].x - w.angular_velocities()[s].y * r;
    (2.0 * x / (t * t), slip)
}

/// Below the limit (tan 30 deg = 0.577 < 3.5 * 0.5): rolling, a = 5/7 g sin within 1 %.
#[test]
fn rolls_without_slip_below_limit() {
    for deg in [10.0f64, 30.0, 55.0] {
        let (a, slip) = slope(deg, 0.5);
        let theory = 5.0 / 7.0 * 9.81 * deg.to_radians().sin();
        eprintln!("roll {deg} deg: a {a:.5} (theory {theory:.5}) slip {slip:.2e} m/s");
        assert!(rel(a, theory) < 0.01, "{deg} deg: a {a} vs {theory}");
        assert!(slip.abs() < 1e-3, "{deg} deg: slip velocity {slip}");
    }
}

/// Above the limit (tan 30 deg > 3.5 * 0.1 = 0.35): sliding, a = g (sin - mu cos) within 1 %,
/// and the contact point slips.
#[test]
fn slides_above_limit() {
    for (deg, mu) in [(30.0f64, 0.1), (45.0, 0.2), (65.0, 0.5)] {
        let th = deg.to_radians();
        let (a, slip) = slope(deg, mu);
        let theory = 9.81 * (th.sin() - mu * th.cos());
        eprintln!("slide {deg} deg mu {mu}: a {a:.5} (theory {theory:.5}) slip {slip:.3} m/s");
        assert!(rel(a, theory) < 0.01, "{deg} deg mu {mu}: a {a} vs {theory}");
        assert!(slip > 0.05, "{deg} deg: should slip, slip velocity {slip}");
    }
}
