//! 1-D compression wave in a laterally constrained elastic column (the rubber mat's material,
//! nu = 0.44): arrival time d / Cp and stress rho Cp v behind the front (plane-wave theory,
//! Cp = sqrt((K + 4G/3) / rho); formulas.md: mat Cp = 231 m/s).

mod common;
use common::*;
use impact_continuum::{ModelSettings, Vec3, ZoneDamping};

/// Top pushed down at v0; the zone at depth ~1 m sees the front at d / Cp and then
/// sigma_zz = -rho Cp v0 (both within 2%).
#[test]
fn compression_wave_arrival_and_amplitude() {
    let (h, n) = (0.01, 200);
    let len = h * n as f64;
    let mut m = column(h, len, 1, n, mat(ZoneDamping::default()), ModelSettings::default(), true);
    let v0 = 0.1;
    for node in m.face_set_nodes("top").unwrap() {
        m.set_velocity(node as usize, Vec3::new(0.0, 0.0, -v0), [true; 3]).unwrap();
    }
    let rho = 950.0;
    let cp = m.materials()[0].p_wave_speed();
    assert!((cp - 231.0).abs() < 1.0, "Cp {cp}");
    let zone = column_zone_at(&m, 1.0);
    let depth = len - m.zone_centroid(zone).unwrap().z;
    let sigma = rho * cp * v0;
    let dt = m.stable_time_step();
    let t_arr = depth / cp;
    let mut history = Vec::new();
    while m.time() < t_arr + 3e-3 {
        m.step(dt).unwrap();
        history.push((m.time(), -m.zone_stress(zone).unwrap().0[2]));
    }
    // Arrival: first crossing of half the plane-wave stress, linearly interpolated. Zone
    // stresses at step k come from displacements up to time t_k - dt.
    let k = history.iter().position(|&(_, s)| s >= 0.5 * sigma).expect("front never arrived");
    let (t0, s0) = history[k - 1];
    let (t1, s1) = history[k];
    let t_cross = t0 + (0.5 * sigma - s0) / (s1 - s0) * (t1 - t0) - dt;
    let arr_err = (t_cross - t_arr).abs() / t_arr;
    // Plateau: mean stress between 1 and 3 ms after arrival.
    let plateau: Vec<f64> = history.iter().filter(|(t, _)| *t > t_arr + 1e-3).map(|&(_, s)| s).collect();
    let mean = plateau.iter().sum::<f64>() / plateau.len() as f64;
    let amp_err = (mean - sigma).abs() / sigma;
    println!(
        "arrival {t_cross:.6e} s vs {t_arr:.6e} s ({:.3}%), stress {mean:.1} Pa vs {sigma:.1} Pa ({:.3}%)",
        arr_err * 100.0,
        amp_err * 100.0
    );
    assert!(arr_err < 0.02, "arrival error {arr_err}");
    assert!(amp_err < 0.02, "amplitude error {amp_err}");
}
