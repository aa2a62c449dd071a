//! Linear (PFC) contact: contact duration and restitution against the analytic solution of a
//! linear spring-dashpot oscillator (e.g. Schwager & Poschel 2007; PFC theory manual):
//! duration pi / (omega_0 sqrt(1 - beta^2)), omega_0 = sqrt(kn / m*), and restitution
//! e = exp(-beta pi / sqrt(1 - beta^2)).

mod common;
use common::*;
use impact_dem::{Material, ModelKind, Vec3};

/// Head-on impact of two equal spheres; returns (contact time, restitution).
fn impact(kn: f64, beta: f64) -> (f64, f64, f64) {
    let mat = Material { normal_damping_ratio: beta, ..linear_material(2500.0, kn, kn, 0.0) };
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    let r = 0.005;
    let a = w.add_sphere(Vec3::new(-r - 1e-6, 0.0, 0.0), r, m).unwrap();
    let b = w.add_sphere(Vec3::new(r + 1e-6, 0.0, 0.0), r, m).unwrap();
    w.set_velocity(a, Vec3::new(0.5, 0.0, 0.0)).unwrap();
    w.set_velocity(b, Vec3::new(-0.5, 0.0, 0.0)).unwrap();
    let mstar = 0.5 * w.masses()[0];
    let t_theory = std::f64::consts::PI * (mstar / kn).sqrt() / (1.0 - beta * beta).sqrt();
    w.set_timestep(t_theory / 5000.0).unwrap();
    let (_, _, t) = run_impact(&mut w, a, 1_000_000);
    let e = w.velocities()[b].x / 0.5;
    (t, t_theory, e)
}

/// Undamped: duration pi sqrt(m*/kn) within 0.1 %, restitution 1 within 1e-3.
#[test]
fn linear_contact_duration_undamped() {
    for kn in [1e5, 1e6, 1e7] {
        let (t, tt, e) = impact(kn, 0.0);
        eprintln!("kn {kn:e}: contact time {t:.6e} s (theory {tt:.6e}), e {e:.6}");
        assert!(rel(t, tt) < 1e-3, "kn {kn}: {t} vs {tt}");
        assert!((e - 1.0).abs() < 1e-3);
    }
}

/// Normal dashpot at critical damping ratio beta: restitution within 0.5 % of
/// exp(-beta pi / sqrt(1 - beta^2)) and damped duration within 0.5 %.
#[test]
fn linear_restitution_with_dashpot() {
    for beta in [0.05, 0.1, 0.2, 0.4] {
        let (t, tt, e) = impact(1e6, beta);
        let e_theory = (-beta * std::f64::consts::PI / (1.0f64 - beta * beta).sqrt()).exp();
        eprintln!("beta {beta}: e {e:.5} (theory {e_theory:.5}), duration {t:.5e} ({tt:.5e})");
        assert!(rel(e, e_theory) < 5e-3, "beta {beta}: e {e} vs {e_theory}");
        assert!(rel(t, tt) < 5e-3, "beta {beta}: t {t} vs {tt}");
    }
}
