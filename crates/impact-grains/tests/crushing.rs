//! A single bonded grain crushed between two platens (a miniature of the impact paper's
//! Fig. 4b calibration), integrated by a small central-difference loop in this test: checks
//! that the bonded-cluster template and the parallel-bond set work together, that breakages
//! are recorded, that the energy balance closes, and that the result is the same for any
//! thread count.

use impact_dem::bond;
mod common;

use bond::{BondParams, BondSet, PairKinematics};
use impact_dem::trimesh::TriMesh;
use impact_grains::{BondedClusterTemplate, FillParams, fill_mesh};
use nalgebra::Vector3;

/// Platen contact normal stiffness, the paper's Table 2 wall value [N/m].
const K_WALL: f64 = 1.25e8;
/// Local damping coefficient [-].
const ALPHA: f64 = 0.7;

struct Outcome {
    curve: Vec<(f64, f64)>,
    bonds: BondSet,
    work: f64,
    closure: f64,
    positions: Vec<Vector3<f64>>,
}

/// Crush ballast_01 (20 spheres, bonds between touching/overlapping members, Table 2 bond
/// stiffness, strengths scaled by `strength_factor`) by moving the top platen down at 0.2 m/s
/// for 4 mm, with local damping; return the load-displacement curve and the energy terms.
fn crush(strength_factor: f64) -> Outcome {
    let mesh = TriMesh::read(common::shipped_dir().join("ballast_01.obj")).unwrap();
    let fill = fill_mesh(&mesh, &FillParams::new(20, 0.5e-3)).unwrap();
    let cluster = BondedClusterTemplate::new(&mesh, &fill, 2500.0, 0.0).unwrap();
    assert_eq!(cluster.pieces, 1);
    let n = cluster.radii.len();
    let mut x = cluster.centres.clone();
    let r = cluster.radii.clone();
    let m: Vec<f64> = r.iter().map(|r| cluster.member_density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)).collect();
    let inertia: Vec<f64> = (0..n).map(|i| 0.4 * m[i] * r[i] * r[i]).collect();
    let mut v = vec![Vector3::zeros(); n];
    let mut w = vec![Vector3::zeros(); n];
    let mut bonds = BondSet::default();
    let mut params = BondParams::paper_table2();
    params.tensile_strength *= strength_factor;
    params.cohesion *= strength_factor;
    bonds.params.push(params);
    for &[i, j] in &cluster.bonds {
        let nrm = x[j as usize] - x[i as usize];
        bonds.add(i, j, 0, 0, nrm);
    }
    let bottom = (0..n).map(|i| x[i].z - r[i]).fold(f64::INFINITY, f64::min);
    let top0 = (0..n).map(|i| x[i].z + r[i]).fold(f64::NEG_INFINITY, f64::max);
    // Time step: 0.1 sqrt(m_min / k_max) over the bond and wall stiffnesses.
    let mut k_sphere = vec![K_WALL; n];
    bonds.stiffness_per_sphere(|i| r[i as usize], |i, kt, _| k_sphere[i as usize] += kt);
    let dt = (0..n).map(|i| (m[i] / k_sphere[i]).sqrt()).fold(f64::INFINITY, f64::min) * 0.1;
    let speed = 0.2;
    let steps = (0.004 / speed / dt) as usize;
    let (mut f, mut mom) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
    let (mut work, mut damping) = (0.0, 0.0);
    let mut curve = Vec::new();
    let mut wall_energy = 0.0;
    for step in 0..steps {
        let t = step as f64 * dt;
        let top = top0 - speed * t;
        f.iter_mut().for_each(|a| *a = Vector3::zeros());
        mom.iter_mut().for_each(|a| *a = Vector3::zeros());
        bonds.compute(t, |i, j| {
            let (i, j) = (i as usize, j as usize);
            PairKinematics {
                centre1: x[i],
                centre2: x[j],
                radius1: r[i],
                radius2: r[j],
                velocity1: v[i],
                velocity2: v[j],
                angular_velocity1: w[i],
                angular_velocity2: w[j],
                dt,
            }
        });
        bonds.scatter(&mut f, &mut mom);
        let mut load = 0.0;
        wall_energy = 0.0;
        for i in 0..n {
            let up = x[i].z + r[i] - top;
            if up > 0.0 {
                f[i].z -= K_WALL * up;
                load += K_WALL * up;
                wall_energy += 0.5 * K_WALL * up * up;
            }
            let down = bottom - (x[i].z - r[i]);
            if down > 0.0 {
                f[i].z += K_WALL * down;
                wall_energy += 0.5 * K_WALL * down * down;
            }
        }
        // Work of the moving platen on the grain over this step (force at t, platen speed).
        work += load * speed * dt;
        for i in 0..n {
            // Local damping per component against the mid-step velocity (PFC style).
            for k in 0..3 {
                let fd = -ALPHA * f[i][k].abs() * v[i][k].signum();
                let md = -ALPHA * mom[i][k].abs() * w[i][k].signum();
                let v_new = v[i][k] + (f[i][k] + fd) / m[i] * dt;
                let w_new = w[i][k] + (mom[i][k] + md) / inertia[i] * dt;
                damping -= fd * 0.5 * (v[i][k] + v_new) * dt + md * 0.5 * (w[i][k] + w_new) * dt;
                v[i][k] = v_new;
                w[i][k] = w_new;
            }
            x[i] += v[i] * dt;
        }
        if step % (steps / 40).max(1) == 0 {
            curve.push((top0 - top, load));
        }
    }
    let kinetic: f64 = (0..n).map(|i| 0.5 * m[i] * v[i].norm_squared() + 0.5 * inertia[i] * w[i].norm_squared()).sum();
    let e_bond = bonds.strain_energy(|i| r[i as usize]);
    let stored = kinetic + e_bond + wall_energy + damping + bonds.breakage_energy;
    let closure = (work - stored).abs() / work;
    println!(
        "work {work:.4} J = kinetic {kinetic:.2e} + bond {e_bond:.4} + walls {wall_energy:.4} + \
         damping {damping:.4} + breakage {:.4} J (closure error {closure:.2e}); dt {dt:.2e} s, {steps} steps",
        bonds.breakage_energy
    );
    Outcome { curve, bonds, work, closure, positions: x }
}

/// With the paper's Table 2 strengths (842 MPa) no bond of this 40 mm, 20-sphere grain breaks
/// within 4 mm of platen travel (the load passes 100 kN), and the energy balance
/// W_platen = E_k + E_pb + E_walls + E_damping (impact paper eq. 9) closes within 1 %.
#[test]
fn table2_strength_grain_does_not_break_under_4mm() {
    let out = crush(1.0);
    let peak = out.curve.iter().map(|c| c.1).fold(0.0, f64::max);
    assert!(peak > 1e5, "peak load {peak} N");
    assert!(out.bonds.breaks.is_empty());
    assert!(out.closure < 0.01, "energy closure error {}", out.closure);
}

/// With strengths 1/20 of Table 2 (42 MPa): the grain carries load (the platen force rises
/// from zero), bonds break and each break is recorded with its time, grain, spheres, mode and
/// energy (summing to the breakage loss), and the energy balance W_platen = E_k + E_pb +
/// E_walls + E_damping + E_breakage (eq. 9 with the breakage loss noted under eq. 13) closes
/// within 3 %.
#[test]
fn bonded_grain_crushes_between_platens() {
    let out = crush(0.05);
    for (d, f) in out.curve.iter().step_by(4) {
        println!("  {:.3} mm  {:9.1} N", d * 1e3, f);
    }
    let peak = out.curve.iter().map(|c| c.1).fold(0.0, f64::max);
    assert!(peak > 1e3, "peak load {peak} N");
    assert!(out.work > 0.0);
    let b = &out.bonds;
    assert!(!b.breaks.is_empty(), "no bond broke");
    println!(
        "{} of {} bonds broke; first at {:.3e} s ({:?}, {:.3e} J)",
        b.breaks.len(),
        b.len(),
        b.breaks[0].time,
        b.breaks[0].event.mode,
        b.breaks[0].event.energy
    );
    let sum: f64 = b.breaks.iter().map(|r| r.event.energy).sum();
    assert!((sum - b.breakage_energy).abs() <= 1e-12 * sum.max(1e-30));
    for rec in &b.breaks {
        assert_eq!(rec.grain, 0);
        assert!(rec.event.energy > 0.0 && rec.event.stress >= rec.event.strength);
        assert_eq!(rec.spheres, b.pairs[rec.bond as usize]);
        assert!(b.states[rec.bond as usize].broken);
    }
    assert_eq!(b.intact(), b.len() - b.breaks.len());
    assert!(out.closure < 0.03, "energy closure error {}", out.closure);
}

/// Same crushing run under 1 and 2 rayon threads: identical positions and break records.
#[test]
fn crushing_is_deterministic_across_thread_counts() {
    let run =
        |threads: usize| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| crush(0.05));
    let (a, b) = (run(1), run(2));
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.bonds.breaks, b.bonds.breaks);
}
