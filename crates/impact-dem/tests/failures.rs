//! Failures come back as error values naming what and where (no panic), and the world stays
//! usable (queries work, arrays aligned) after them.

mod common;
use common::*;
use impact_dem::{DemError, ModelKind, Vec3};

#[test]
fn nan_velocity_is_reported_with_sphere_and_step() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    w.add_sphere(Vec3::new(0.0, 0.0, 0.0), 0.01, m).unwrap();
    w.add_sphere(Vec3::new(0.1, 0.0, 0.0), 0.01, m).unwrap();
    w.set_timestep(1e-5).unwrap();
    w.cycle(3).unwrap();
    w.set_velocity(1, Vec3::new(f64::NAN, 0.0, 0.0)).unwrap();
    match w.step() {
        Err(DemError::NonFinite { sphere: 1, step, .. }) => assert_eq!(step, 4),
        other => panic!("expected NonFinite on sphere 1, got {other:?}"),
    }
    assert_eq!(w.positions().len(), 2);
    assert!(w.positions()[0].x.is_finite());
}

#[test]
fn timestep_above_critical_is_refused() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    w.add_sphere(Vec3::zeros(), 0.01, m).unwrap();
    let (crit, sphere) = w.critical_timestep();
    let mass = w.masses()[0];
    assert!(rel(crit, (0.4 * mass / 1e5f64).sqrt()) < 1e-12, "rotational sqrt(I/(ks r^2)) limits");
    match w.set_timestep(1.5 * crit) {
        Err(DemError::TimestepTooLarge { dt, critical, sphere: s }) => {
            assert_eq!(s, sphere);
            assert!(dt > critical);
        }
        other => panic!("expected TimestepTooLarge, got {other:?}"),
    }
    assert!(w.set_timestep(0.9 * crit).is_ok());
    assert!(w.step().is_ok());
}

#[test]
fn dense_contacts_make_a_fixed_step_unstable() {
    // A sphere squeezed between two others has twice the stiffness: the step checked at the
    // neighbour rebuild is refused once the contacts exist.
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.0), ModelKind::Linear);
    for x in [-0.0199, 0.0, 0.0199] {
        w.add_sphere(Vec3::new(x, 0.0, 0.0), 0.01, m).unwrap();
    }
    let r = w.set_timestep(0.95 * (0.4 * w.masses()[0] / 1e5f64).sqrt());
    assert!(matches!(r, Err(DemError::TimestepTooLarge { sphere: 1, .. })), "{r:?}");
}

#[test]
fn leaving_the_domain_is_reported() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    w.add_sphere(Vec3::new(0.0, 0.0, 0.5), 0.01, m).unwrap();
    w.settings.domain = Some((Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 1.0)));
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.set_timestep(1e-4).unwrap();
    let err = w.cycle(100_000).unwrap_err();
    match err {
        DemError::LeftDomain { sphere: 0, z, step, .. } => {
            assert!(z < 0.0);
            // Free fall from 0.5 m takes sqrt(2 * 0.5 / 9.81) = 0.319 s.
            assert!((step as f64 * 1e-4 - 0.3193).abs() < 0.001, "step {step}");
        }
        other => panic!("expected LeftDomain, got {other:?}"),
    }
    assert!(err.to_string().contains("sphere 0 left the domain"));
}

#[test]
fn excessive_overlap_names_the_pair() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    w.add_sphere(Vec3::new(0.0, 0.0, 0.0), 0.01, m).unwrap();
    w.add_sphere(Vec3::new(1.0, 0.0, 0.0), 0.01, m).unwrap();
    w.add_sphere(Vec3::new(0.012, 0.0, 0.0), 0.01, m).unwrap();
    w.settings.check_timestep = false;
    w.set_timestep(1e-6).unwrap();
    match w.step() {
        Err(DemError::ExcessiveOverlap { i: 0, j: 2, overlap, bound, .. }) => {
            assert!((overlap - 0.008).abs() < 1e-6 && (bound - 0.005).abs() < 1e-12);
        }
        other => panic!("expected ExcessiveOverlap, got {other:?}"),
    }
}

#[test]
fn runaway_energy_is_reported() {
    // Checks off and a step 3x the critical one: the explicit scheme blows up.
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.0), ModelKind::Linear);
    add_floor(&mut w, m);
    w.add_sphere(Vec3::new(0.0, 0.0, 0.0099), 0.01, m).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.settings.check_timestep = false;
    w.settings.max_overlap_ratio = 1e9;
    let crit = (w.masses()[0] / 1e5f64).sqrt();
    w.set_timestep(3.0 * crit).unwrap();
    let err = w.cycle(1000).unwrap_err();
    assert!(matches!(err, DemError::RunawayEnergy { .. } | DemError::NonFinite { .. }), "{err:?}");
}

#[test]
fn bad_inputs_are_errors() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.5), ModelKind::Linear);
    assert!(w.add_sphere(Vec3::zeros(), -1.0, m).is_err());
    assert!(w.add_sphere(Vec3::new(f64::NAN, 0.0, 0.0), 1.0, m).is_err());
    assert!(matches!(w.set_velocity(3, Vec3::zeros()), Err(DemError::UnknownId { what: "sphere", index: 3 })));
    assert!(w.step().is_err(), "no time step set");
    assert!(w.set_timestep(-1.0).is_err());
    assert!(w.add_material(impact_dem::Material { density: -1.0, ..Default::default() }).is_err());
}
