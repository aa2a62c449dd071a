//! Quiet (Lysmer-Kuhlemeyer viscous) boundary: a plane P-wave pulse hitting the base of a
//! laterally constrained column is absorbed (normal incidence: the dashpot rho Cp equals the
//! impedance, so the reflection coefficient is zero in the continuum limit; Lysmer and
//! Kuhlemeyer 1969). A fixed base reflects it fully, the contrast that shows the test can fail.

mod common;
use common::*;
use impact_continuum::{ModelSettings, Support, ZoneDamping};

/// Peak compressive stress of the incident and reflected pulses at mid-height.
fn incident_and_reflected(quiet: bool) -> (f64, f64, f64) {
    let (h, n) = (0.01, 100);
    let len = h * n as f64;
    let mut m = column(h, len, 1, n, mat(ZoneDamping::default()), ModelSettings::default(), !quiet);
    if quiet {
        m.set_quiet("bottom").unwrap();
    }
    let _ = Support::Free;
    let cp = m.materials()[0].p_wave_speed();
    let zone = column_zone_at(&m, 0.5 * len);
    let pulse = 20.0 * h / cp; // half-sine of 20 zones' length
    let p0 = 10e3;
    let dt = m.stable_time_step();
    let t_mid = 0.5 * len / cp;
    let (mut inc, mut refl) = (0.0f64, 0.0f64);
    while m.time() < 3.0 * t_mid + 2.0 * pulse {
        let t = m.time();
        if t < pulse {
            m.apply_pressure("top", p0 * (std::f64::consts::PI * t / pulse).sin()).unwrap();
        }
        m.step(dt).unwrap();
        let s = m.zone_stress(zone).unwrap().0[2].abs();
        if m.time() < t_mid + 1.5 * pulse {
            inc = inc.max(s);
        } else if m.time() > 3.0 * t_mid - 0.5 * pulse {
            refl = refl.max(s);
        }
    }
    (inc, refl, m.energy().work_boundary / m.energy().work_applied)
}

/// Reflected amplitude below 10% of the incident with the quiet base, above 90% with a fixed
/// base; the dashpots absorb most of the input work.
#[test]
fn quiet_base_absorbs_the_wave() {
    let (inc, refl, absorbed) = incident_and_reflected(true);
    let (inc_f, refl_f, _) = incident_and_reflected(false);
    println!(
        "quiet: incident {inc:.1} Pa, reflected {refl:.1} Pa ({:.2}%), boundary/applied work {absorbed:.3}",
        100.0 * refl / inc
    );
    println!("fixed: incident {inc_f:.1} Pa, reflected {refl_f:.1} Pa ({:.2}%)", 100.0 * refl_f / inc_f);
    assert!(refl < 0.1 * inc, "quiet reflection {refl} vs incident {inc}");
    assert!(refl_f > 0.9 * inc_f, "fixed reflection {refl_f} vs incident {inc_f}");
    assert!(absorbed < -0.9, "quiet boundary absorbed {absorbed} of the input work");
}

/// Shear (S) wave: a column free only in x carries a shear pulse at Cs = sqrt(G / rho); the
/// quiet base (rho Cs tangential dashpots) absorbs it: reflection below 10% of the incident.
#[test]
fn quiet_base_absorbs_a_shear_wave() {
    use impact_continuum::{ContinuumModel, CouplingSurface, HexMesh, Vec3};
    let (h, n) = (0.01, 100);
    let len = h * n as f64;
    let mesh = HexMesh::boxed(Vec3::zeros(), Vec3::new(h, h, len), [1, 1, n], 0).unwrap();
    let mut m = ContinuumModel::new(mesh, vec![mat(ZoneDamping::default())], ModelSettings::default()).unwrap();
    for i in 0..m.node_count() {
        m.fix_node(i, [false, true, true]).unwrap();
    }
    m.set_quiet("bottom").unwrap();
    let cs = m.materials()[0].s_wave_speed();
    let zone = column_zone_at(&m, 0.5 * len);
    let pulse = 20.0 * h / cs;
    let tau = 5e3;
    let dt = m.stable_time_step();
    let t_mid = 0.5 * len / cs;
    let top = m.face_set_nodes("top").unwrap();
    let (mut inc, mut refl) = (0.0f64, 0.0f64);
    while m.time() < 3.0 * t_mid + 2.0 * pulse {
        let t = m.time();
        if t < pulse {
            let f = tau * (std::f64::consts::PI * t / pulse).sin() * h * h / 4.0;
            for &i in &top {
                m.add_node_force(i as usize, Vec3::new(f, 0.0, 0.0)).unwrap();
            }
        }
        m.step(dt).unwrap();
        let s = m.zone_stress(zone).unwrap().0[5].abs();
        if m.time() < t_mid + 1.5 * pulse {
            inc = inc.max(s);
        } else if m.time() > 3.0 * t_mid - 0.5 * pulse {
            refl = refl.max(s);
        }
    }
    println!("shear quiet: incident {inc:.1} Pa, reflected {refl:.1} Pa ({:.2}%)", 100.0 * refl / inc);
    assert!(inc > 0.9 * tau && inc < 1.1 * tau, "incident {inc}");
    assert!(refl < 0.1 * inc, "reflection {refl} vs {inc}");
}
