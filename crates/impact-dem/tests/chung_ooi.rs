//! Chung & Ooi (2011), "Benchmark tests for verifying discrete element modelling codes at
//! particle impact level", Granular Matter 13:643-656, tests 1-4, for the Hertz-Mindlin model.

mod common;
use common::*;
use impact_dem::{Material, ModelKind, Vec3, World};

/// Test 1: two identical spheres R = 10 mm approaching at +-10 m/s (relative 20 m/s),
/// frictionless, elastic. Peak force, max overlap and contact time against Hertz theory
/// (Johnson 1985): tolerance 1 %.
#[test]
fn test1_normal_impact_of_identical_spheres() {
    for (name, e, nu, rho) in [("glass", 48e9, 0.2, 2800.0), ("limestone", 20e9, 0.25, 2500.0)] {
        let (mut w, m) = world_one_material(hertz_material(e, nu, rho, 1.0, 0.0), ModelKind::HertzMindlin);
        let r = 0.01;
        let a = w.add_sphere(Vec3::new(-r - 1e-5, 0.0, 0.0), r, m).unwrap();
        let b = w.add_sphere(Vec3::new(r + 1e-5, 0.0, 0.0), r, m).unwrap();
        w.set_velocity(a, Vec3::new(10.0, 0.0, 0.0)).unwrap();
        w.set_velocity(b, Vec3::new(-10.0, 0.0, 0.0)).unwrap();
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let mass = w.masses()[0];
        let (dmax, fmax, tc) = hertz_impact(e_star, 0.5 * r, 0.5 * mass, 20.0);
        w.set_timestep(tc / 4000.0).unwrap();
        let (f, d, t) = run_impact(&mut w, a, 100_000);
        eprintln!("{name}: F {f:.6e}/{fmax:.6e} N, d {d:.6e}/{dmax:.6e} m, tc {t:.6e}/{tc:.6e} s");
        assert!(rel(f, fmax) < 0.01, "{name}: peak force {f} vs {fmax}");
        assert!(rel(d, dmax) < 0.01, "{name}: max overlap {d} vs {dmax}");
        assert!(rel(t, tc) < 0.01, "{name}: contact time {t} vs {tc}");
        // Elastic: the spheres rebound at their impact speed.
        assert!(rel(w.velocities()[b].x, 10.0) < 1e-3);
    }
}

/// Test 2: sphere R = 0.1 m on a rigid plane at 0.2 m/s, frictionless, elastic (wall E
/// taken 1e8 times larger so E* = E/(1-nu^2)). Tolerance 1 % against Hertz theory.
#[test]
fn test2_sphere_on_rigid_plane() {
    for (name, e, nu, rho) in [("Al alloy", 70e9, 0.3, 2699.0), ("Mg alloy", 40e9, 0.35, 1800.0)] {
        let mut w = World::new();
        let m = w.add_material(hertz_material(e, nu, rho, 1.0, 0.0)).unwrap();
        let rigid = w.add_material(hertz_material(e * 1e8, nu, rho, 1.0, 0.0)).unwrap();
        w.set_contact_model_all(ModelKind::HertzMindlin);
        add_floor(&mut w, rigid);
        let r = 0.1;
        let s = w.add_sphere(Vec3::new(0.0, 0.0, r + 1e-6), r, m).unwrap();
        w.set_velocity(s, Vec3::new(0.0, 0.0, -0.2)).unwrap();
        let e_star = 1.0 / ((1.0 - nu * nu) / e + (1.0 - nu * nu) / (e * 1e8));
        let (dmax, fmax, tc) = hertz_impact(e_star, r, w.masses()[0], 0.2);
        w.set_timestep(tc / 4000.0).unwrap();
        let (f, d, t) = run_impact(&mut w, s, 100_000);
        eprintln!("{name}: F {f:.6e}/{fmax:.6e} N, d {d:.6e}/{dmax:.6e} m, tc {t:.6e}/{tc:.6e} s");
        assert!(rel(f, fmax) < 0.01, "{name}: peak force {f} vs {fmax}");
        assert!(rel(d, dmax) < 0.01, "{name}: max overlap {d} vs {dmax}");
        assert!(rel(t, tc) < 0.01, "{name}: contact time {t} vs {tc}");
        let wall_force = w.walls()[0].force;
        assert!(wall_force.norm() == 0.0, "contact over, wall load cleared");
    }
}

/// Sphere of radius `r` [m] hitting a plane of the same material at speed `v` [m/s] and
/// angle `theta` from the normal [rad]; returns (rebound normal and tangential velocity of
/// the centre, spin about the y axis).
fn oblique(mat: Material, r: f64, v: f64, theta: f64) -> (f64, f64, f64) {
    let (mut w, m) = world_one_material(mat, ModelKind::HertzMindlin);
    add_floor(&mut w, m);
    let s = w.add_sphere(Vec3::new(0.0, 0.0, r + 1e-7), r, m).unwrap();
    w.set_velocity(s, Vec3::new(v * theta.sin(), 0.0, -v * theta.cos())).unwrap();
    let e_star = mat.young / (1.0 - mat.poisson * mat.poisson);
    let (_, _, tc) = hertz_impact(e_star, r, w.masses()[0], v * theta.cos().max(0.05));
    w.set_timestep(tc / 2000.0).unwrap();
    run_impact(&mut w, s, 1_000_000);
    let (vel, om) = (w.velocities()[s], w.angular_velocities()[s]);
    (vel.z, vel.x, om.y)
}

/// Test 3: restitution sweep, R = 2.5 mm at 3.9 m/s on a plane of the same material, Al2O3
/// and cast iron: the rebound/impact speed ratio equals the input restitution. The LIGGGHTS
/// damping (gamma = -2 sqrt(5/6) beta sqrt(Sn m*)) is exact only for a linear spring; for
/// Hertz it is the Tsuji-type approximation, so the tolerance is 2.5 % absolute.
#[test]
fn test3_restitution_sweep() {
    for (name, e, nu, rho) in [("Al2O3", 380e9, 0.23, 4000.0), ("cast iron", 100e9, 0.25, 7000.0)] {
        let mut worst: f64 = 0.0;
        for k in 1..=10 {
            let e_in = k as f64 / 10.0;
            let (vn, _, _) = oblique(hertz_material(e, nu, rho, e_in, 0.0), 2.5e-3, 3.9, 0.0);
            let e_out = vn / 3.9;
            worst = worst.max((e_out - e_in).abs());
            assert!((e_out - e_in).abs() < 0.025, "{name}: restitution in {e_in} out {e_out}");
        }
        eprintln!("{name}: worst |e_out - e_in| = {worst:.4}");
    }
}

/// Test 4: oblique impact at 3.9 m/s, R = 2.5 mm, mu = 0.092, e = 0.98 on Al2O3 and Al alloy.
/// Gross sliding (tan theta > 7/2 mu (1 + e)): tangential velocity change mu (v_n + v_n'),
/// rebound spin 5 mu (v_n + v_n') / (2 R), tangential restitution 1 - mu (1 + e)/tan theta,
/// rebound angle from these (Chung & Ooi 2011 eq. for test 4; Maw et al. 1976). Tolerance
/// 1 %. Below the transition the contact sticks for part of the impact, so the spin is below
/// the sliding value and the contact point leaves close to rolling.
#[test]
fn test4_oblique_impact() {
    let mu = 0.092;
    let r = 2.5e-3;
    for (name, e, nu, rho) in [("Al2O3", 380e9, 0.23, 4000.0), ("Al alloy", 70e9, 0.33, 2700.0)] {
        let mat = hertz_material(e, nu, rho, 0.98, mu);
        for deg in [40.0f64, 50.0, 60.0, 70.0, 80.0] {
            let th = deg.to_radians();
            let (vn_in, vt_in) = (3.9 * th.cos(), 3.9 * th.sin());
            let (vn, vt, w) = oblique(mat, r, 3.9, th);
            let impulse = mu * (vn_in + vn);
            let vt_theory = vt_in - impulse;
            let w_theory = 5.0 * impulse / (2.0 * r);
            assert!(rel(vt, vt_theory) < 0.01, "{name} {deg} deg: v_t' {vt} vs {vt_theory}");
            assert!(rel(w, w_theory) < 0.01, "{name} {deg} deg: spin {w} vs {w_theory}");
            let et = vt / vt_in;
            let et_theory = 1.0 - mu * (1.0 + vn / vn_in) / th.tan();
            assert!(rel(et, et_theory) < 0.01, "{name} {deg} deg: e_t {et} vs {et_theory}");
            let angle = (vt / vn).atan();
            let angle_theory = (vt_theory / vn).atan();
            assert!(rel(angle, angle_theory) < 0.01, "{name} {deg} deg: rebound angle");
            eprintln!(
                "{name} {deg} deg (sliding): e_t {et:.5} (theory {et_theory:.5}) spin {w:.3} ({w_theory:.3}) rad/s angle {:.4} ({:.4}) deg",
                angle.to_degrees(),
                angle_theory.to_degrees()
            );
        }
        for deg in [5.0f64, 10.0, 20.0, 25.0] {
            let th = deg.to_radians();
            let (vn_in, vt_in) = (3.9 * th.cos(), 3.9 * th.sin());
            let (vn, vt, w) = oblique(mat, r, 3.9, th);
            let w_sliding = 5.0 * mu * (vn_in + vn) / (2.0 * r);
            // Part of the impact sticks: the tangential impulse is below the Coulomb one.
            assert!(w < 0.999 * w_sliding && w > 0.0, "{name} {deg} deg: spin {w} below sliding {w_sliding}");
            assert!(vt_in - vt <= mu * (vn_in + vn) * (1.0 + 1e-9), "{name} {deg} deg: impulse above Coulomb");
            // Angular impulse = R x tangential impulse for a solid sphere: w R = 5/2 dv_t.
            assert!(
                rel(w * r, 2.5 * (vt_in - vt)) < 0.01,
                "{name} {deg} deg: w R {} vs 5/2 dv_t {}",
                w * r,
                2.5 * (vt_in - vt)
            );
            eprintln!(
                "{name} {deg} deg (sticking part): e_t {:.4} spin {w:.2} rad/s (sliding {w_sliding:.2})",
                vt / vt_in
            );
        }
    }
}
