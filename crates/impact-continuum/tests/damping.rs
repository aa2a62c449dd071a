//! Damping of a layer: free vibration of a laterally constrained column (fixed base, free
//! top) in its first mode, f1 = Cp / (4 H) (quarter-wave resonance). With stiffness-proportional
//! Rayleigh damping set to ratio zeta at f1, the amplitude decays by the logarithmic decrement
//! delta = 2 pi zeta / sqrt(1 - zeta^2) per cycle (single-degree-of-freedom theory; the mat's
//! zeta = 0.114 from the paper's Table 3), and the energy balance (E_d of eq. 15) closes.

mod common;
use common::*;
use impact_continuum::{ContinuumModel, ModelSettings, Rayleigh, Vec3, ZoneDamping};

fn column_in_first_mode(damping: ZoneDamping, h_total: f64, n: usize) -> ContinuumModel {
    let mut m = column(0.005, h_total, 1, n, mat(damping), ModelSettings::default(), true);
    let v = 0.05;
    for i in 0..m.node_count() {
        if m.face_set_nodes("bottom").unwrap().contains(&(i as u32)) {
            continue;
        }
        let z = m.positions()[i].z;
        let vz = v * (std::f64::consts::FRAC_PI_2 * z / h_total).sin();
        m.set_velocity(i, Vec3::new(0.0, 0.0, vz), [false; 3]).unwrap();
    }
    m
}

/// Successive positive peaks of a sampled signal.
fn peaks(s: &[f64]) -> Vec<f64> {
    (1..s.len() - 1).filter(|&i| s[i] > s[i - 1] && s[i] >= s[i + 1] && s[i] > 0.0).map(|i| s[i]).collect()
}

/// Measured damping ratio within 5% of 0.114 over the first cycles, for stiffness-proportional
/// and for balanced (mass + stiffness, FLAC-style) Rayleigh damping centred on f1; energy
/// balance within 1%.
#[test]
fn rayleigh_damping_ratio_sets_the_decay() {
    let (h, n) = (0.1, 20);
    let cp = mat(ZoneDamping::default()).p_wave_speed();
    let f1 = cp / (4.0 * h);
    let zeta = 0.114;
    for r in [Rayleigh::stiffness_proportional(zeta, f1), Rayleigh::balanced(zeta, f1)] {
        decay_check(ZoneDamping { local: 0.0, rayleigh: Some(r) }, h, n, f1, zeta);
    }
}

/// Local damping calibrated to the same ratio (alpha = tanh(delta/2), ~ pi zeta) decays the
/// first mode at that ratio within 5%, with no stiffness-damping cut of the step.
#[test]
fn local_damping_for_a_ratio_sets_the_decay() {
    let (h, n) = (0.1, 20);
    let cp = mat(ZoneDamping::default()).p_wave_speed();
    let f1 = cp / (4.0 * h);
    decay_check(ZoneDamping::local_for_ratio(0.114), h, n, f1, 0.114);
}

fn decay_check(damping: ZoneDamping, h: f64, n: usize, f1: f64, zeta: f64) {
    let mut m = column_in_first_mode(damping, h, n);
    let undamped_dt = column_in_first_mode(ZoneDamping::default(), h, n).stable_time_step();
    let dt = m.stable_time_step();
    let top = m.face_set_nodes("top").unwrap()[0] as usize;
    let mut u = Vec::new();
    while m.time() < 4.0 / f1 {
        m.step(dt).unwrap();
        u.push(m.displacement(top).unwrap().z);
    }
    let pk = peaks(&u);
    assert!(pk.len() >= 3, "peaks {pk:?}");
    let delta = (pk[0] / pk[2]).ln() / 2.0;
    let measured = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    let en = m.energy();
    println!(
        "{:?}: zeta measured {measured:.4} vs {zeta} ({:.2}%), dt {dt:.3e} s (undamped {undamped_dt:.3e} s), E_d {:.4e} J of initial {:.4e} J, balance {:.2e}",
        damping,
        (measured - zeta).abs() / zeta * 100.0,
        en.damping(),
        en.initial,
        en.relative_balance_error()
    );
    assert!((measured - zeta).abs() / zeta < 0.05, "measured ratio {measured}");
    assert!(dt < undamped_dt, "damping must shorten the step");
    // After 4 cycles the energy left is ~exp(-8 delta) of the initial: E_d took the rest.
    assert!(en.damping() > 0.99 * en.initial, "E_d {}", en.damping());
    assert!(en.relative_balance_error() < 0.01, "balance {}", en.relative_balance_error());
}

/// Undamped, the same column keeps its energy (balance to round-off level, no decay), and
/// local damping dissipates it with the balance still closed.
#[test]
fn undamped_and_locally_damped_balances_close() {
    let (h, n) = (0.1, 20);
    let mut m = column_in_first_mode(ZoneDamping::default(), h, n);
    let dt = m.stable_time_step();
    for _ in 0..2000 {
        m.step(dt).unwrap();
    }
    let e = *m.energy();
    println!(
        "undamped: kinetic+elastic {:.6e} J vs initial {:.6e} J, balance {:.2e}",
        e.kinetic + e.elastic,
        e.initial,
        e.relative_balance_error()
    );
    assert!(e.relative_balance_error() < 1e-9);
    assert!(e.damping() == 0.0);
    let mut m = column_in_first_mode(ZoneDamping { local: 0.5, rayleigh: None }, h, n);
    let dt = m.stable_time_step();
    for _ in 0..2000 {
        m.step(dt).unwrap();
    }
    let e = *m.energy();
    println!(
        "local: kinetic+elastic {:.6e} J, damped {:.6e} J, balance {:.2e}",
        e.kinetic + e.elastic,
        e.damping_local,
        e.relative_balance_error()
    );
    assert!(e.damping_local > 0.9 * e.initial);
    assert!(e.relative_balance_error() < 0.01);
}

/// E_d per material (the paper's eq. 15 is the mat's): a mat layer on an undamped capping,
/// struck on top, books all damping to the mat (Rayleigh on one side, local on the other), and
/// the per-material terms add up to the model's damping total (bookkeeping identity, 1e-9).
#[test]
fn damping_is_booked_to_the_damped_material() {
    use impact_continuum::{CylinderSpec, HexMesh, LayerSpec};
    let f1 = 100.0;
    for damping in
        [ZoneDamping::local_for_ratio(0.114), ZoneDamping { local: 0.0, rayleigh: Some(Rayleigh::balanced(0.114, f1)) }]
    {
        let spec = CylinderSpec {
            radius: 0.05,
            base_z: 0.0,
            core_divisions: 2,
            ring_divisions: 1,
            core_fraction: 0.45,
            layers: vec![
                LayerSpec { name: "capping".into(), thickness: 0.03, material: 0, elements: 2 },
                LayerSpec { name: "real".into(), thickness: 0.01, material: 1, elements: 2 },
            ],
        };
        let mesh = HexMesh::cylinder(&spec).unwrap();
        let mut m = ContinuumModel::new(
            mesh,
            vec![capping_elastic(ZoneDamping::default()), mat(damping)],
            ModelSettings::default(),
        )
        .unwrap();
        m.support("bottom", impact_continuum::Support::Fixed).unwrap();
        let dt = m.stable_time_step();
        for k in 0..2000 {
            if k < 50 {
                m.apply_pressure("top", 1e5).unwrap();
            }
            m.step(dt).unwrap();
        }
        let by = m.damping_by_material();
        let total = m.energy().damping();
        assert!(total > 0.0, "the mat damps");
        assert!(by[0] == 0.0, "the undamped capping books nothing: {by:?}");
        assert!((by[0] + by[1] - total).abs() < 1e-9 * total, "{by:?} vs {total}");
    }
}
