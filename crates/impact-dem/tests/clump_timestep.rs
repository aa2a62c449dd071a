//! The critical time step of a rigid clump against the analytic frequencies of a dumbbell on
//! springs (rocking between two plates, sliding-and-rocking on one contact): the estimate is
//! 1/omega of the highest (the convention of `World::critical_timestep`, sqrt(m/k) = 1/omega;
//! central differences are stable below 2/omega).

mod common;
use common::*;
use impact_dem::rigid::{ClumpTemplate, MassProperties};
use impact_dem::{ModelKind, Vec3, WallShape, World};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Member radius and half-length of the dumbbell [m] (members touch: offsets +-r).
const R: f64 = 0.01;
const L: f64 = 0.01;
/// Contact stiffness, normal and shear [N/m].
const K: f64 = 1e6;
/// Clump mass [kg] and rocking moment [kg m^2] (about the two axes across the dumbbell).
const MASS: f64 = 0.02;
const I_ROCK: f64 = 2e-6;
/// Overlap at the floor and at the ceiling [m]: a preload that keeps both contacts closed.
const OVERLAP: f64 = 1e-7;

/// A vertical dumbbell (members at z = +-L about its centre) squeezed between a floor and a
/// ceiling, no gravity, no friction limit reached, no damping. Its mass properties are given
/// (a flat disc's: rocking moment `I_ROCK`, axial moment twice that) so that the rocking axes
/// carry the smallest moment, the one the estimate uses. Rocking by theta about x moves both
/// contact points sideways by (L + R) theta against shear springs `K`: omega^2 = 2 K (L + R)^2
/// / I_ROCK (sideways translation decouples by symmetry; the normal springs pass through the
/// centre and do not resist the rocking).
fn dumbbell() -> World {
    let mat = linear_material(2650.0, K, K, 10.0);
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    let centre = L + R - OVERLAP;
    add_floor(&mut w, m);
    w.add_wall(WallShape::Plane { point: Vec3::new(0.0, 0.0, 2.0 * centre), normal: -Vec3::z() }, m).unwrap();
    let t = dumbbell_template();
    let id = w.add_clump(&t, Vec3::new(0.0, 0.0, centre), UnitQuaternion::identity(), m).unwrap();
    w.set_auto_timestep(0.05).unwrap();
    w.rigid_body_mut(id).unwrap().set_angular_velocity(Vec3::new(1e-3, 0.0, 0.0));
    w
}

/// The dumbbell's template: members at z = +-L, a flat disc's mass properties (rocking moment
/// `I_ROCK` about x and y, twice that about its axis).
fn dumbbell_template() -> ClumpTemplate {
    let props = MassProperties {
        mass: MASS,
        volume: MASS / 2650.0,
        centroid: Vector3::zeros(),
        inertia: Matrix3::from_diagonal(&Vector3::new(I_ROCK, I_ROCK, 2.0 * I_ROCK)),
    };
    ClumpTemplate::with_properties(&[Vec3::new(0.0, 0.0, -L), Vec3::new(0.0, 0.0, L)], &[R, R], props).unwrap()
}

fn rocking_omega() -> f64 {
    (2.0 * K * (L + R) * (L + R) / I_ROCK).sqrt()
}

/// Angular frequency of the rocking measured from the zero crossings of omega_x [rad/s].
fn measured_omega(w: &mut World, steps: usize) -> f64 {
    let id = impact_dem::BodyId(0);
    let mut crossings = Vec::new();
    let mut last = (w.time(), w.rigid_body(id).unwrap().angular_velocity().x);
    for _ in 0..steps {
        w.step().unwrap();
        let now = (w.time(), w.rigid_body(id).unwrap().angular_velocity().x);
        if (last.1 > 0.0) != (now.1 > 0.0) {
            // Linear interpolation of the crossing time.
            crossings.push(last.0 + (now.0 - last.0) * last.1 / (last.1 - now.1));
        }
        last = now;
    }
    let n = crossings.len();
    assert!(n > 10, "only {n} crossings");
    std::f64::consts::PI * (n - 1) as f64 / (crossings[n - 1] - crossings[0])
}

/// The engine's dumbbell rocks at the analytic frequency (1e-3), and the critical step
/// estimate is 1/omega of it: the body's highest frequency on its contacts' springs (the
/// six-degree-of-freedom eigenvalue; the scalar bound it replaced, sqrt(I / (2 K L^2 + 2 K
/// (L + R)^2)), was 0.894/omega, and the older kt r^2 lever 7.07e-5 s > 1/omega = 5e-5 s).
#[test]
fn clump_critical_step_bounds_the_rocking_frequency() {
    let mut w = dumbbell();
    let omega = rocking_omega();
    let (crit, _) = w.critical_timestep();
    println!("critical {crit:.4e} s, 1/omega {:.4e} s, dt {:.3e} s", 1.0 / omega, w.dt());
    // The lever is to the contact point, mid-overlap: L + R - 0.5e-7 m, 2.5e-6 relative.
    assert!(rel(crit, 1.0 / omega) < 1e-5, "critical step {crit:e} s against 1/omega {:e} s", 1.0 / omega);
    // 20 periods at 0.05 of the critical step.
    let steps = (20.0 * 2.0 * std::f64::consts::PI / omega / w.dt()) as usize;
    let measured = measured_omega(&mut w, steps);
    println!("omega measured {measured:.6e}, analytic {omega:.6e} rad/s");
    assert!(rel(measured, omega) < 1e-3, "measured {measured:e} analytic {omega:e}");
}

/// The dumbbell standing on its end on a floor, one contact: sideways sliding and rocking
/// about the contact share its shear spring, a rank-one system whose only non-zero
/// frequency is omega^2 = K / m + K (L + R)^2 / I (the normal spring passes through the
/// centre: K / m, lower). The estimate is 1/omega of it; in free flight before the touch
/// (no contact) it is the first-touch bound, below that.
#[test]
fn one_contact_and_first_touch_bound_the_coupled_frequency() {
    let mat = linear_material(2650.0, K, K, 10.0);
    let (mut w, m) = world_one_material(mat, ModelKind::Linear);
    add_floor(&mut w, m);
    let t = dumbbell_template();
    let omega = (K / MASS + K * (L + R) * (L + R) / I_ROCK).sqrt();
    // In flight, 1 mm above the floor.
    let id = w.add_clump(&t, Vec3::new(0.0, 0.0, L + R + 1e-3), UnitQuaternion::identity(), m).unwrap();
    w.set_auto_timestep(0.1).unwrap();
    let (flight, _) = w.critical_timestep();
    println!("first-touch bound {flight:.4e} s, 1/omega on one contact {:.4e} s", 1.0 / omega);
    assert!(flight <= 1.0 / omega, "first-touch bound {flight:e} s above 1/omega {:e} s", 1.0 / omega);
    assert!(flight >= 0.5 / omega, "first-touch bound {flight:e} s needlessly small");
    // Standing on the floor with a small overlap.
    w.rigid_body_mut(id).unwrap().position = Vec3::new(0.0, 0.0, L + R - OVERLAP);
    w.set_auto_timestep(0.1).unwrap();
    w.step().unwrap();
    let (standing, _) = w.critical_timestep();
    // Lever to the contact point mid-overlap, as above.
    assert!(rel(standing, 1.0 / omega) < 1e-5, "one contact: {standing:e} s against 1/omega {:e} s", 1.0 / omega);
}

/// At the estimated step itself (safety 1) the rocking stays bounded (central differences
/// are stable up to 2/omega), so the bound is not only formally conservative.
#[test]
fn dumbbell_is_stable_at_the_estimated_step() {
    let mut w = dumbbell();
    w.set_auto_timestep(1.0).unwrap();
    let id = impact_dem::BodyId(0);
    let mut peak = 0.0f64;
    for _ in 0..20_000 {
        w.step().unwrap();
        peak = peak.max(w.rigid_body(id).unwrap().angular_velocity().x.abs());
    }
    assert!(peak < 1.5e-3, "rocking grew to {peak:e} rad/s from 1e-3");
}
