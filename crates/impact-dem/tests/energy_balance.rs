//! Energy ledger (paper eq. 9-16): in undamped elastic scenes the work of gravity equals the
//! change of kinetic + strain energy plus the slip dissipation, to within 1 % (the residual
//! of the central-difference scheme is O(dt^2)).

mod common;
use common::*;
use impact_dem::generate::{Amount, GenerateSpec, Region, generate_spheres};
use impact_dem::{Material, ModelKind, Vec3, WallShape, World};

/// A box of generated spheres falling under gravity onto a floor, walls on four sides.
fn falling_box(mat: Material, kind: ModelKind, seed: u64) -> World {
    let (mut w, m) = world_one_material(mat, kind);
    let l = 0.1;
    add_floor(&mut w, m);
    add_side_walls(&mut w, m, l);
    let spec = GenerateSpec {
        region: Region::Box { min: Vec3::new(0.0, 0.0, 0.0), max: Vec3::new(l, l, 0.15) },
        amount: Amount::Count(300),
        r_min: 0.004,
        r_max: 0.006,
        material: m,
        seed,
        attempts_per_sphere: 10_000,
    };
    generate_spheres(&mut w, &spec).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w
}

/// Linear model with friction 0.3 (slip counted), no damping; 0.25 s of collisions.
#[test]
fn undamped_linear_scene_balances() {
    let mut w = falling_box(linear_material(2500.0, 1e5, 1e5, 0.3), ModelKind::Linear, 11);
    w.set_auto_timestep(0.2).unwrap();
    let steps = (0.25 / w.dt()) as u64;
    w.cycle(steps).unwrap();
    let e = *w.energy();
    eprintln!("linear: {e:?} error {:.3e} contacts {}", e.balance_error(), w.pair_contact_count());
    assert!(e.work_gravity > 0.0 && e.kinetic() < 0.5 * e.work_gravity, "the scene must collide");
    assert!(e.slip > 0.0, "friction must slip somewhere");
    assert!(e.balance_error().abs() < 0.01, "balance error {}", e.balance_error());
}

/// Hertz-Mindlin, frictionless and elastic (e = 1): kinetic + strain against gravity work.
#[test]
fn undamped_hertz_scene_balances() {
    let mut w = falling_box(hertz_material(1e7, 0.3, 2500.0, 1.0, 0.0), ModelKind::HertzMindlin, 5);
    w.set_timestep(2e-5).unwrap();
    w.cycle(12_000).unwrap();
    let e = *w.energy();
    eprintln!("hertz: {e:?} error {:.3e} contacts {}", e.balance_error(), w.pair_contact_count());
    assert!(e.work_gravity > 0.0 && e.strain > 0.0);
    assert_eq!(e.slip, 0.0);
    assert!(e.balance_error().abs() < 0.01, "balance error {}", e.balance_error());
}

/// With dashpots and local damping the dissipated terms take up the difference: balance still
/// closes within 1 % and every dissipation term is positive.
#[test]
fn damped_scene_dissipation_accounted() {
    let mat = Material {
        local_damping: 0.3,
        normal_damping_ratio: 0.2,
        shear_damping_ratio: 0.1,
        ..linear_material(2500.0, 1e5, 1e5, 0.3)
    };
    let mut w = falling_box(mat, ModelKind::Linear, 3);
    w.set_auto_timestep(0.2).unwrap();
    let steps = (0.25 / w.dt()) as u64;
    w.cycle(steps).unwrap();
    let e = *w.energy();
    eprintln!("damped: {e:?} error {:.3e}", e.balance_error());
    assert!(e.dashpot > 0.0 && e.local_damping > 0.0 && e.slip > 0.0);
    assert!(e.balance_error().abs() < 0.01, "balance error {}", e.balance_error());
}

/// A wall moving at constant speed into a resting sphere does work on it: the wall work term
/// equals the kinetic + strain energy it gives (elastic, no gravity).
#[test]
fn moving_wall_work_balances() {
    let (mut w, m) = world_one_material(linear_material(2500.0, 1e5, 1e5, 0.0), ModelKind::Linear);
    let wall = w.add_wall(WallShape::Plane { point: Vec3::new(0.0, 0.0, -0.001), normal: Vec3::z() }, m).unwrap();
    w.add_sphere(Vec3::new(0.0, 0.0, 0.01), 0.01, m).unwrap();
    w.set_wall_velocity(wall, Vec3::new(0.0, 0.0, 0.5)).unwrap();
    w.set_timestep(1e-6).unwrap();
    w.cycle(20_000).unwrap();
    let e = *w.energy();
    eprintln!("wall: {e:?} error {:.3e}", e.balance_error());
    assert!(e.work_walls > 0.0);
    assert!(e.balance_error().abs() < 0.01, "balance error {}", e.balance_error());
}
