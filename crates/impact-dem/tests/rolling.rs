//! Rolling resistance (the bending part of PFC's `rrlinear`, Itasca PFC 6 documentation
//! "Rolling Resistance Linear Model"): the moment increment is `-k_r dtheta_b` with
//! `k_r = ks R*^2`, `R* = R1 R2 / (R1 + R2)` (a wall: `R* = R`), capped at `mu_r R* Fn`; the
//! twisting spin is not resisted. Checked against closed forms:
//! - one step of a prescribed relative spin gives exactly that moment (and the cap);
//! - a sphere on a frictionless floor rocks at `Omega = sqrt(k_r / I)`;
//! - a saturated moment brakes a spin at the constant rate `mu_r R m g / I`, with or without
//!   the rolling dashpot (off at the cap, and never carrying the moment past it);
//! - the rolling dashpot `2 eta_r sqrt(k_r I_r)` (Ai et al. 2011, `I_r = I + m R^2` on a wall)
//!   gives the rocking the log decrement of damping ratio `eta_r sqrt(I_r / I)`;
//! - on an incline a sphere stays put while `tan(theta) <= mu_r` and above rolls with
//!   `a = 5/7 g (sin(theta) - mu_r cos(theta))` (`I a / R^2 = F_s - mu_r m g cos(theta)` with
//!   `m a = m g sin(theta) - F_s`, for a solid sphere `I = 2/5 m R^2`).

mod common;
use common::*;
use impact_dem::{Material, ModelKind, Vec3, World};

const KN: f64 = 1e6;
const KS: f64 = 5e5;
const RHO: f64 = 2500.0;

fn material(friction: f64, mu_r: f64) -> Material {
    Material { rolling_friction: mu_r, ..linear_material(RHO, KN, KS, friction) }
}

fn sphere_mass(r: f64) -> f64 {
    RHO * 4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// Two unequal spheres along x, overlapping by `dn`, no gravity, friction 0 (no shear force):
/// sphere 0 gets spin `w`, one step of `dt` is taken; returns the world.
fn spun_pair(w0: Vec3, dn: f64, dt: f64) -> (World, f64) {
    let (mut w, m) = world_one_material(material(0.0, 0.4), ModelKind::Linear);
    let (r1, r2) = (0.01, 0.02);
    let a = w.add_sphere(Vec3::new(0.0, 0.0, 0.0), r1, m).unwrap();
    w.add_sphere(Vec3::new(r1 + r2 - dn, 0.0, 0.0), r2, m).unwrap();
    w.set_angular_velocity(a, w0).unwrap();
    w.set_timestep(dt).unwrap();
    w.step().unwrap();
    (w, r1 * r2 / (r1 + r2))
}

/// One step of a bending spin loads the rolling spring by exactly `k_r w dt`, `k_r = ks R*^2`
/// with the two radii's R*; the partner gets the opposite moment.
#[test]
fn one_step_of_bending_spin_gives_ks_rstar2_w_dt() {
    let (wy, dt) = (0.3, 1e-6);
    let (w, rstar) = spun_pair(Vec3::new(0.0, wy, 0.0), 1e-5, dt);
    let expect = -KS * rstar * rstar * wy * dt;
    let t = w.torques();
    eprintln!("torque {:?} expected y {expect:e}", t[0]);
    assert!(rel(t[0].y, expect) < 1e-12, "{} vs {expect}", t[0].y);
    assert!(t[0].x.abs() < 1e-18 && t[0].z.abs() < 1e-18);
    assert!(rel(t[1].y, -expect) < 1e-12);
}

/// A twisting spin (along the normal) meets no rolling moment.
#[test]
fn twisting_spin_is_not_resisted() {
    let (w, _) = spun_pair(Vec3::new(5.0, 0.0, 0.0), 1e-5, 1e-6);
    assert_eq!(w.torques()[0], Vec3::zeros());
}

/// A bending spin that would load the spring past `mu_r R* Fn` in one step is cut there.
#[test]
fn the_moment_is_capped_at_mu_r_rstar_fn() {
    let (w, rstar) = spun_pair(Vec3::new(0.0, 0.0, 1e5), 1e-5, 1e-6);
    let p = w.positions();
    let dn = 0.03 - (p[1] - p[0]).norm();
    let cap = 0.4 * rstar * KN * dn;
    let t = w.torques()[0];
    eprintln!("torque {t:?} cap {cap:e}");
    assert!(rel(t.z, -cap) < 1e-12, "{} vs {}", t.z, -cap);
}

/// A sphere resting on a floor (equilibrium overlap, gravity down).
fn sphere_on_floor(friction: f64, mu_r: f64, gravity: Vec3, dt: f64) -> (World, usize, f64) {
    sphere_on_damped_floor(friction, mu_r, 0.0, gravity, dt)
}

/// [`sphere_on_floor`] with a rolling dashpot of ratio `eta` [-].
fn sphere_on_damped_floor(friction: f64, mu_r: f64, eta: f64, gravity: Vec3, dt: f64) -> (World, usize, f64) {
    let mat = Material { normal_damping_ratio: 0.7, rolling_damping: eta, ..material(friction, mu_r) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    let r = 0.01;
    let overlap = sphere_mass(r) * gravity.z.abs() / KN;
    let s = w.add_sphere(Vec3::new(0.0, 0.0, r - overlap), r, m).unwrap();
    w.set_gravity(gravity);
    w.set_timestep(dt).unwrap();
    (w, s, r)
}

/// With no friction the shear spring carries nothing, so a spin about a horizontal axis meets
/// the rolling spring alone: it rocks at `Omega = sqrt(k_r / I)`, `k_r = ks R^2` on a wall.
#[test]
fn a_sphere_on_a_frictionless_floor_rocks_at_sqrt_kr_over_i() {
    let r = 0.01;
    let inertia = 0.4 * sphere_mass(r) * r * r;
    let omega = (KS * r * r / inertia).sqrt();
    let dt = 1e-3 / omega;
    let (mut w, s, _) = sphere_on_floor(0.0, 0.5, Vec3::new(0.0, 0.0, -9.81), dt);
    // Amplitude k_r theta0 = k_r w0 / Omega a tenth of the cap mu_r R m g.
    let w0 = 0.1 * 0.5 * r * sphere_mass(r) * 9.81 / (KS * r * r) * omega;
    w.set_angular_velocity(s, Vec3::new(w0, 0.0, 0.0)).unwrap();
    // The spin first crosses zero at a quarter period.
    let mut prev = (0.0, w0);
    let t_quarter = loop {
        w.step().unwrap();
        let now = (w.time(), w.angular_velocities()[s].x);
        if now.1 <= 0.0 {
            break prev.0 + (now.0 - prev.0) * prev.1 / (prev.1 - now.1);
        }
        prev = now;
        assert!(w.time() < 10.0 / omega, "no zero crossing");
    };
    let measured = std::f64::consts::FRAC_PI_2 / t_quarter;
    eprintln!("rocking Omega {measured:.6} rad/s, theory {omega:.6}");
    assert!(rel(measured, omega) < 1e-3, "{measured} vs {omega}");
}

/// A fast spin saturates the moment at once: the spin then falls at `mu_r R m g / I`, and the
/// kinetic energy lost is booked as slip (the ledger balances).
#[test]
fn a_saturated_moment_brakes_a_spin_at_mu_r_r_m_g_over_i() {
    for eta in [0.0, 0.3] {
        saturated_brake(eta);
    }
}

fn saturated_brake(eta: f64) {
    let (mu_r, g) = (0.3, 9.81);
    let (mut w, s, r) = sphere_on_damped_floor(0.0, mu_r, eta, Vec3::new(0.0, 0.0, -g), 1e-6);
    let m = sphere_mass(r);
    w.set_angular_velocity(s, Vec3::new(0.0, 20.0, 0.0)).unwrap();
    w.cycle(100).unwrap();
    // The ledger from here: the start state's velocity-dependent moments act over the first
    // half step unbooked (as any dashpot's), which a dashpot at this spin makes visible.
    w.reset_energy();
    let (t1, w1) = (w.time(), w.angular_velocities()[s].y);
    w.cycle(20_000).unwrap();
    let (t2, w2) = (w.time(), w.angular_velocities()[s].y);
    let rate = (w1 - w2) / (t2 - t1);
    let theory = mu_r * r * m * g / (0.4 * m * r * r);
    eprintln!("eta {eta}: spin falls at {rate:.6} rad/s^2, theory {theory:.6}");
    assert!(rel(rate, theory) < 1e-6, "{rate} vs {theory}");
    let e = w.energy();
    eprintln!("slip {:e} J, balance error {:e}", e.slip, e.balance_error());
    assert!(e.slip > 0.99 * 0.2 * m * r * r * (w1 * w1 - w2 * w2));
    assert!(e.balance_error().abs() < 1e-6);
}

/// The rolling dashpot damps the rocking of the frictionless-floor test: about its centre the
/// sphere turns with `I = 2/5 m R^2` while the dashpot is set for `I_r = I + m R^2`, so the
/// damping ratio is `zeta = eta_r sqrt(I_r / I)` and successive spin peaks of the same sign
/// fall by `exp(-2 pi zeta / sqrt(1 - zeta^2))`.
#[test]
fn the_rolling_dashpot_gives_the_rocking_its_log_decrement() {
    let (r, eta) = (0.01, 0.05);
    let m = sphere_mass(r);
    let inertia = 0.4 * m * r * r;
    let omega = (KS * r * r / inertia).sqrt();
    let (mut w, s, _) = sphere_on_damped_floor(0.0, 0.5, eta, Vec3::new(0.0, 0.0, -9.81), 1e-3 / omega);
    let w0 = 0.1 * 0.5 * r * m * 9.81 / (KS * r * r) * omega;
    w.set_angular_velocity(s, Vec3::new(w0, 0.0, 0.0)).unwrap();
    // Local maxima of the spin: one per period.
    let (mut peaks, mut last, mut before) = (Vec::new(), w0, f64::NEG_INFINITY);
    while peaks.len() < 3 {
        w.step().unwrap();
        let now = w.angular_velocities()[s].x;
        if last > before && last >= now && last > 0.0 {
            peaks.push(last);
        }
        (before, last) = (last, now);
        assert!(w.time() < 20.0 / omega, "no peaks");
    }
    let zeta = eta * (3.5f64).sqrt();
    let expect = (-2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    let measured = peaks[2] / peaks[1];
    eprintln!("peak ratio {measured:.6}, theory {expect:.6} (zeta {zeta:.4})");
    assert!(rel(measured, expect) < 2e-3, "{measured} vs {expect}");
}

/// Runs 0.2 s on an incline of `deg`; returns the distance travelled along the slope [m].
fn incline_travel(deg: f64, mu_r: f64) -> f64 {
    let th = deg.to_radians();
    let g = Vec3::new(9.81 * th.sin(), 0.0, -9.81 * th.cos());
    let (mut w, s, _) = sphere_on_floor(0.9, mu_r, g, 2e-6);
    w.cycle(100_000).unwrap();
    w.positions()[s].x
}

/// The incline test: at rest below `tan(theta) = mu_r` (only the springs' elastic give, of the
/// order of `2 m g sin(theta) / ks`, about 1e-7 m here), rolling with
/// `5/7 g (sin - mu_r cos)` above (within 1 %, the springs' start-up aside).
#[test]
fn on_an_incline_a_sphere_holds_below_tan_theta_mu_r_and_rolls_above() {
    let mu_r: f64 = 0.2;
    let hold = incline_travel(0.9 * mu_r.atan().to_degrees(), mu_r);
    eprintln!("below: travelled {hold:e} m");
    assert!(hold.abs() < 1e-6, "moved {hold} m below the limit");
    for deg in [20.0f64, 35.0] {
        let th = deg.to_radians();
        let x = incline_travel(deg, mu_r);
        let a = 2.0 * x / (0.2 * 0.2);
        let theory = 5.0 / 7.0 * 9.81 * (th.sin() - mu_r * th.cos());
        eprintln!("{deg} deg: a {a:.5}, theory {theory:.5}");
        assert!(rel(a, theory) < 0.01, "{deg} deg: {a} vs {theory}");
    }
}

/// The critical step counts the rolling spring: a sphere on a floor has `sqrt(I / (ks R^2 +
/// k_r))` with `k_r = ks R^2` on its rotation, against `sqrt(I / ks R^2)` without.
#[test]
fn the_critical_step_counts_the_rolling_spring() {
    let r = 0.01;
    let inertia = 0.4 * sphere_mass(r) * r * r;
    let crit = |mu_r: f64| {
        let (mut w, _, _) = sphere_on_floor(0.5, mu_r, Vec3::new(0.0, 0.0, -9.81), 1e-7);
        w.step().unwrap();
        w.critical_timestep().0
    };
    let (without, with) = (crit(0.0), crit(0.3));
    let tn = (sphere_mass(r) / KN).sqrt();
    let expect = |k: f64| tn.min((inertia / k).sqrt());
    eprintln!("critical step {without:e} without, {with:e} with rolling");
    assert!(rel(without, expect(KS * r * r)) < 1e-12);
    assert!(rel(with, expect(2.0 * KS * r * r)) < 1e-12);
}
