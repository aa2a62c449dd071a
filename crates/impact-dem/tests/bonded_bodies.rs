//! Parallel bonds between members of different rigid bodies (the fragments of a breakable
//! grain): the bond's loads reach the bodies, so two bonded two-sphere clumps oscillate
//! axially with the linear oscillator's period `2 pi sqrt(m* / (kn_b A))` (Potyondy & Cundall
//! 2004, the bond's axial stiffness; m* = M / 2 for two equal clumps of mass M), and a bond
//! pulled apart between two clumps carries `kn_b A (d - d0)` to 1e-6 and breaks at the step its
//! tensile stress (impact paper eq. 18) first reaches the strength; a lattice of bonded slabs
//! thrown at a floor closes its energy ledger (paper eq. 9-16) within 1% with the bonds intact
//! and breaking, bitwise the same for 1, 2 and 4 threads; members of one body cannot be bonded.

mod common;
use common::*;
use impact_dem::bond::BondParams;
use impact_dem::rigid::{ClumpTemplate, UnionGrid};
use impact_dem::{BodyId, BreakMode, Material, MaterialId, ModelKind, NO_GRAIN, Vec3, World};
use nalgebra::UnitQuaternion;
use std::f64::consts::PI;

const R: f64 = 0.01;

/// The paper's Table 2 bond stiffness with a strength `strength` [Pa].
fn bond(strength: f64) -> BondParams {
    BondParams { tensile_strength: strength, cohesion: strength, ..BondParams::paper_table2() }
}

/// A clump of two touching spheres of radius R along x, centred at `x` [m], at `density`.
fn two_sphere_clump(w: &mut World, mat: MaterialId, x: f64, density: f64) -> BodyId {
    let centres = [Vec3::new(-R, 0.0, 0.0), Vec3::new(R, 0.0, 0.0)];
    let t = ClumpTemplate::from_sphere_union(&centres, &[R, R], density, UnionGrid { cells: 400 }).unwrap();
    w.add_clump(&t, Vec3::new(x, 0.0, 0.0), UnitQuaternion::identity(), mat).unwrap()
}

/// Two clumps end to end, their inner members touching at x = 0 and bonded; contact kn
/// negligible (1 N/m) so that the bond alone is the spring. Returns the world, the bodies and
/// the bond's axial stiffness kn_b A [N/m].
fn bonded_clumps(density: f64, strength: f64) -> (World, [BodyId; 2], f64) {
    let m = Material { density, kn: 1.0, ks: 1.0, friction: 0.5, ..Material::default() };
    let (mut w, mat) = world_one_material(m, ModelKind::Linear);
    let a = two_sphere_clump(&mut w, mat, -2.0 * R, density);
    let b = two_sphere_clump(&mut w, mat, 2.0 * R, density);
    let p = w.add_bond_params(bond(strength)).unwrap();
    // Members 0, 1 are body a's (x = -3R, -R), 2, 3 body b's (x = R, 3R).
    w.add_bond(1, 2, p, NO_GRAIN).unwrap();
    let area = PI * (0.5 * R) * (0.5 * R);
    (w, [a, b], bond(strength).normal_stiffness * area)
}

#[test]
fn two_bonded_clumps_oscillate_at_the_linear_oscillator_period() {
    let density = 2650.0;
    let (mut w, [a, b], k) = bonded_clumps(density, 1e12);
    let mass = w.rigid_body(a).unwrap().mass();
    let expected = 2.0 * PI * (0.5 * mass / k).sqrt();
    w.set_timestep(expected / 400.0).unwrap();
    let v0 = 0.01;
    w.set_body_velocity(a, Vec3::new(-0.5 * v0, 0.0, 0.0)).unwrap();
    w.set_body_velocity(b, Vec3::new(0.5 * v0, 0.0, 0.0)).unwrap();
    let gap = |w: &World| w.rigid_body(b).unwrap().position.x - w.rigid_body(a).unwrap().position.x - 4.0 * R;
    // Upward zero crossings of the gap (from compression into tension), interpolated.
    let mut crossings = Vec::new();
    let mut prev = gap(&w);
    for _ in 0..4000 {
        w.step().unwrap();
        let g = gap(&w);
        if prev < 0.0 && g >= 0.0 {
            crossings.push(w.time() - w.dt() * g / (g - prev));
        }
        prev = g;
    }
    assert!(crossings.len() >= 8, "{} crossings", crossings.len());
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    assert!(rel(period, expected) < 0.01, "period {period} s vs {expected} s");
    // The amplitude: v0 / omega of the relative motion, the bodies (not their members alone)
    // carrying the bond.
    let amplitude = v0 / (2.0 * PI / expected);
    let mut largest: f64 = 0.0;
    for _ in 0..800 {
        w.step().unwrap();
        largest = largest.max(gap(&w).abs());
    }
    assert!(rel(largest, amplitude) < 0.01, "amplitude {largest} m vs {amplitude} m");
    assert_eq!(w.broken_bond_count(), 0);
    assert!(w.energy().balance_error().abs() < 1e-3, "{:?}", w.energy());
}

#[test]
fn a_bond_between_clumps_carries_kn_a_and_breaks_in_tension_at_its_strength() {
    // Heavy clumps: the bond changes their velocities by ~1e-20, so the stretch is v t.
    let strength = 3.0e7;
    let (mut w, [a, b], k) = bonded_clumps(1e20, strength);
    w.set_timestep(1e-6).unwrap();
    let v = 0.01;
    w.set_body_velocity(b, Vec3::new(v, 0.0, 0.0)).unwrap();
    let area = PI * (0.5 * R) * (0.5 * R);
    let mut last_sigma = 0.0;
    let mut broke = None;
    for n in 1..=200_000u64 {
        w.step().unwrap();
        if let Some(br) = w.drain_bond_breaks().first() {
            broke = Some((br.event.mode, br.event.stress, n));
            break;
        }
        let stretch = w.rigid_body(b).unwrap().position.x - w.rigid_body(a).unwrap().position.x - 4.0 * R;
        let f = w.rigid_body(b).unwrap().force;
        let expected = -k * stretch;
        assert!(rel(f.x, expected) < 1e-6, "step {n}: {} vs {expected}", f.x);
        assert!(f.y.abs() + f.z.abs() < 1e-9 * f.x.abs());
        let fa = w.rigid_body(a).unwrap().force;
        assert!(rel(-fa.x, f.x) < 1e-12, "action and reaction: {} vs {}", fa.x, f.x);
        last_sigma = -f.x / area;
    }
    let (mode, stress, _) = broke.expect("the bond breaks");
    assert_eq!(mode, BreakMode::Tension);
    let step_stress = bond(strength).normal_stiffness * v * 1e-6;
    assert!(last_sigma < strength && stress >= strength, "{last_sigma} {stress}");
    assert!(stress - strength <= step_stress * (1.0 + 1e-6));
    w.step().unwrap();
    assert_eq!(w.rigid_body(b).unwrap().force, Vec3::zeros(), "broken and apart: no load");
}

#[test]
fn members_of_one_body_are_not_bonded() {
    let (mut w, _, _) = bonded_clumps(2650.0, 1e12);
    let p = w.add_bond_params(bond(1e12)).unwrap();
    let err = w.add_bond(0, 1, p, NO_GRAIN).unwrap_err().to_string();
    assert!(err.contains("same rigid body"), "{err}");
}

/// A 3x3x3 lattice spaced 1.8 R, as three slabs x = const, each a rigid clump of 9 spheres,
/// the slabs bonded where members of neighbouring slabs overlap (18 bonds), thrown at a
/// floor with spin under gravity.
fn thrown_slabs(strength: f64) -> World {
    let m = linear_material(2650.0, 5.2e7, 2.6e7, 0.5);
    let (mut w, mat) = world_one_material(m, ModelKind::Linear);
    add_floor(&mut w, mat);
    let s = 1.8 * R;
    let mut bodies = Vec::new();
    for x in 0..3 {
        let centres: Vec<Vec3> =
            (0..9).map(|k| Vec3::new(0.0, (k % 3) as f64 * s - s, (k / 3) as f64 * s - s)).collect();
        let t = ClumpTemplate::from_sphere_union(&centres, &[R; 9], 2650.0, UnionGrid { cells: 200 }).unwrap();
        let at = Vec3::new(x as f64 * s, 0.0, 1.05 * R + s) + t.properties.centroid;
        bodies.push(w.add_clump(&t, at, UnitQuaternion::identity(), mat).unwrap());
    }
    let p = w
        .add_bond_params(BondParams { normal_stiffness: 4.84e10, shear_stiffness: 4.84e10, ..bond(strength) })
        .unwrap();
    // Members are numbered slab by slab (9 each): bond k of slab x to k of slab x + 1.
    for x in 0..2 {
        for k in 0..9 {
            w.add_bond(9 * x + k, 9 * (x + 1) + k, p, 0).unwrap();
        }
    }
    for (n, &b) in bodies.iter().enumerate() {
        w.set_body_velocity(b, Vec3::new(0.3, 0.0, -3.0)).unwrap();
        if n == 0 {
            w.rigid_body_mut(b).unwrap().set_angular_velocity(Vec3::new(0.0, 20.0, 0.0));
        }
    }
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.set_auto_timestep(0.1).unwrap();
    w
}

#[test]
fn energy_balance_closes_for_bonded_clumps_intact_and_breaking() {
    for (strength, breaks) in [(8.42e8, false), (2e5, true)] {
        let mut w = thrown_slabs(strength);
        w.cycle(6000).unwrap();
        let e = *w.energy();
        assert_eq!(w.bond_count(), 18);
        assert_eq!(w.broken_bond_count() > 0, breaks, "strength {strength}: {} broken", w.broken_bond_count());
        if breaks {
            assert!(e.bond_breakage > 0.0);
        }
        assert!(e.balance_error().abs() < 0.01, "strength {strength}: error {} ({e:?})", e.balance_error());
        // The ledger takes the bond energy the bond stage summed; the bond store's own sum
        // over the states (eq. 13, bond order) must give the same bits.
        assert!(breaks || e.bond > 0.0, "strength {strength}: no bond energy");
        assert_eq!(e.bond.to_bits(), w.bond_energy().to_bits(), "strength {strength}");
    }
}

#[test]
fn bonded_clumps_are_bitwise_identical_for_1_2_4_threads() {
    let one = bonded_bits(1, || thrown_slabs(2e5), 3000);
    assert!(!one.is_empty());
    for n in [2, 4] {
        assert!(one == bonded_bits(n, || thrown_slabs(2e5), 3000), "{n} threads differ from 1");
    }
}
