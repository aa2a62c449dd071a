//! `World::pair_contact_forces` against analytic contacts: a pressed pair gives the normal
//! spring law at its overlap (linear kn d; Hertz 4/3 E* sqrt(R*) d^1.5, Johnson, Contact
//! Mechanics, eq. 4.22), a sheared pair gives the tangential spring law on the relative
//! tangential displacement (linear ks u_t; Mindlin's no-slip stiffness 8 G* sqrt(R* d) for Hertz,
//! Johnson eq. 7.33), capped at mu F_n once it slips (Coulomb), and the reported forces are the
//! ones the step applied (the spheres' force sums of a lone pair without gravity or dashpots).

mod common;
use common::*;
use impact_dem::{Material, ModelKind, PairContactForce, Vec3, World};

/// Very dense spheres, so the contact barely moves them over the test's few steps.
const DENSITY: f64 = 1e12;
const R: f64 = 0.01;

fn pair(mat: Material, kind: ModelKind, overlap: f64, tangential_speed: f64) -> (World, usize, usize) {
    let (mut w, m) = world_one_material(mat, kind);
    let a = w.add_sphere(Vec3::new(R - 0.5 * overlap, 0.0, 0.0), R, m).unwrap();
    let b = w.add_sphere(Vec3::new(-R + 0.5 * overlap, 0.0, 0.0), R, m).unwrap();
    // a moves along +y past b: the relative tangential velocity of the contact is +y.
    w.set_velocity(a, Vec3::new(0.0, 0.5 * tangential_speed, 0.0)).unwrap();
    w.set_velocity(b, Vec3::new(0.0, -0.5 * tangential_speed, 0.0)).unwrap();
    w.set_timestep(1e-6).unwrap();
    (w, a, b)
}

fn only_contact(w: &World) -> PairContactForce {
    let mut out = Vec::new();
    w.pair_contact_forces(&mut out);
    assert_eq!(out.len(), 1, "{out:?}");
    out[0]
}

/// Tangential displacement in the history after `steps` steps of 1 us at relative speed `v`:
/// one increment a step (the start state's force evaluation, `World::begin_step`, adds none:
/// until session 6 it did, and the history held steps + 1 increments).
fn shear_displacement(v: f64, steps: u64) -> f64 {
    v * steps as f64 * 1e-6
}

/// The query's total force on i is the force the step put on the lone pair's spheres.
fn assert_matches_step(w: &World, c: &PairContactForce) {
    let f = c.force_on_i();
    let (fa, fb) = (w.forces()[c.i as usize], w.forces()[c.j as usize]);
    assert!((f - fa).norm() <= 1e-9 * f.norm(), "query {f:?} vs step {fa:?}");
    assert!((f + fb).norm() <= 1e-9 * f.norm(), "query {f:?} vs step on j {fb:?}");
}

/// Linear pair pressed by 0.1 mm: F_n = kn d, no shear, along the line of centres, the
/// contact point midway through the overlap.
#[test]
fn pressed_linear_pair_gives_kn_overlap() {
    let kn = 2e6;
    let (mut w, a, b) = pair(linear_material(DENSITY, kn, 1e6, 0.5), ModelKind::Linear, 1e-4, 0.0);
    w.step().unwrap();
    let c = only_contact(&w);
    assert_eq!((c.i as usize, c.j as usize), (a, b));
    assert!(rel(c.overlap, 1e-4) < 1e-6, "overlap {}", c.overlap);
    assert!(rel(c.normal_force, kn * 1e-4) < 1e-6, "F_n {} vs {}", c.normal_force, kn * 1e-4);
    assert!(c.shear_force.norm() == 0.0);
    assert!((c.normal - Vec3::x()).norm() < 1e-12);
    assert!(c.point.norm() < 1e-9, "point {:?}", c.point);
    assert_matches_step(&w, &c);
}

/// Hertz pair pressed by 0.1 mm: F_n = 4/3 E* sqrt(R*) d^1.5 with E* = E / (2 (1 - nu^2)),
/// R* = R / 2 for equal spheres.
#[test]
fn pressed_hertz_pair_gives_hertz_force() {
    let (young, nu) = (1e9, 0.3);
    let mat = Material { density: DENSITY, ..hertz_material(young, nu, DENSITY, 1.0, 0.5) };
    let (mut w, _, _) = pair(mat, ModelKind::HertzMindlin, 1e-4, 0.0);
    w.step().unwrap();
    let c = only_contact(&w);
    let e_star = young / (2.0 * (1.0 - nu * nu));
    let expect = 4.0 / 3.0 * e_star * (0.5 * R).sqrt() * c.overlap.powf(1.5);
    assert!(rel(c.overlap, 1e-4) < 1e-6);
    assert!(rel(c.normal_force, expect) < 1e-9, "F_n {} vs {expect}", c.normal_force);
    assert_matches_step(&w, &c);
}

/// Linear pair sheared at 1 mm/s for 20 steps of 1 us (u_t = 20 nm, see `shear_displacement`, far below slip):
/// F_s = -ks u_t on i (against its motion), equal to the stored history the step applied.
#[test]
fn sheared_linear_pair_matches_its_history() {
    let (kn, ks, v) = (2e6, 1e6, 1e-3);
    let (mut w, _, _) = pair(linear_material(DENSITY, kn, ks, 0.5), ModelKind::Linear, 1e-4, v);
    let steps = 20;
    w.cycle(steps).unwrap();
    let c = only_contact(&w);
    let ut = shear_displacement(v, steps);
    assert!(rel(-c.shear_force.y, ks * ut) < 1e-6, "F_s {:?} vs {}", c.shear_force, ks * ut);
    assert!(c.shear_force.dot(&c.normal).abs() < 1e-12 * c.shear_force.norm());
    assert_matches_step(&w, &c);
}

/// Linear pair sheared far past slip: |F_s| = mu kn d (Coulomb).
#[test]
fn slipping_linear_pair_is_capped_at_friction() {
    let (kn, ks, mu, v) = (2e6, 1e6, 0.3, 1.0);
    let (mut w, _, _) = pair(linear_material(DENSITY, kn, ks, mu), ModelKind::Linear, 1e-4, v);
    w.cycle(200).unwrap();
    let c = only_contact(&w);
    assert!(
        rel(c.shear_force.norm(), mu * c.normal_force) < 1e-9,
        "{} vs {}",
        c.shear_force.norm(),
        mu * c.normal_force
    );
    assert!(c.shear_force.y < 0.0);
    assert_matches_step(&w, &c);
}

/// Hertz pair sheared at 1 mm/s for 20 steps: F_s = 8 G* sqrt(R* d) u_t (Mindlin, no slip),
/// G* = G / (2 (2 - nu)) for equal spheres, G = E / (2 (1 + nu)).
#[test]
fn sheared_hertz_pair_gives_mindlin_stiffness() {
    let (young, nu, v) = (1e9, 0.3, 1e-3);
    let mat = Material { restitution: 1.0, ..hertz_material(young, nu, DENSITY, 1.0, 0.5) };
    let (mut w, _, _) = pair(mat, ModelKind::HertzMindlin, 1e-4, v);
    let steps = 20;
    w.cycle(steps).unwrap();
    let c = only_contact(&w);
    let g = young / (2.0 * (1.0 + nu));
    let g_star = g / (2.0 * (2.0 - nu));
    let ut = shear_displacement(v, steps);
    let expect = 8.0 * g_star * (0.5 * R * c.overlap).sqrt() * ut;
    assert!(rel(-c.shear_force.y, expect) < 1e-6, "F_s {:?} vs {expect}", c.shear_force);
    assert_matches_step(&w, &c);
}

/// Spheres apart (within the skin, so a candidate pair) are not a contact.
#[test]
fn separated_pair_is_left_out() {
    let (mut w, m) = world_one_material(linear_material(DENSITY, 1e6, 1e6, 0.5), ModelKind::Linear);
    w.add_sphere(Vec3::new(0.0, 0.0, 0.0), R, m).unwrap();
    w.add_sphere(Vec3::new(2.0 * R + 1e-4, 0.0, 0.0), R, m).unwrap();
    w.set_timestep(1e-6).unwrap();
    w.step().unwrap();
    let mut out = vec![];
    w.pair_contact_forces(&mut out);
    assert!(out.is_empty(), "{out:?}");
    assert!(w.neighbour_pair_count() == 1, "the apart pair is a candidate within the skin");
}
