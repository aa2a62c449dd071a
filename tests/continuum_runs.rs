//! Continuum runs through the session: the time rule (the zones catch up with the DEM clock in
//! their own stable sub-steps) and thread-count independence of zone results.

mod common;

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

fn run(script: PathBuf, threads: usize) -> (String, Vec<(String, Vec<u64>)>) {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let k = RUNS.fetch_add(1, Ordering::Relaxed);
    let out = std::env::temp_dir().join(format!("impact-zone-runs-{}-{k}.h5", std::process::id()));
    let printed = common::run_script(&script, &out, threads, None).unwrap_or_else(|e| panic!("run failed:\n{e}"));
    (printed, common::bits(&out))
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-zone-runs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A DEM step 7.3 x the continuum's stable step: the zones sub-cycle (8 sub-steps per DEM
/// step), end at the DEM's time, and still settle sigma h / E_oed (linear elasticity,
/// E_oed = E (1 - nu) / ((1 + nu)(1 - 2 nu))) within 1 %.
#[test]
fn zones_sub_cycle_under_a_larger_dem_step_and_keep_the_clock() {
    let script = scratch(
        "subcycle.impact",
        "young = 15.68 MPa\nnu = 0.44\nh = 10 mm\nsigma = 100 kPa\n\
         zone material mat elastic density 950 kg/m^3 young young poisson nu local_damping 0.8\n\
         zone box from (0 m, 0 m, 0 m) to (10 mm, 10 mm, h) size (1, 1, 10) material mat\n\
         zone support bottom fixed\nzone support xmin roller_x\nzone support xmax roller_x\n\
         zone support ymin roller_y\nzone support ymax roller_y\nzone pressure top sigma\n\
         timestep fix 7.3 * zone.dt\ncycle 150\n\
         e_oed = young * (1 - nu) / ((1 + nu) * (1 - 2 * nu))\n\
         print \"settlement\", -zone.displacement(\"top\"), \"expected\", sigma * h / e_oed\n\
         assert abs(zone.time - mech.time) < 1e-12 * mech.time \"the zones end at the DEM's time\"\n\
         assert abs(-zone.displacement(\"top\") - sigma * h / e_oed) < 0.01 * sigma * h / e_oed \"settlement\"\n\
         record settlement -zone.displacement(\"top\")\n",
    );
    let (printed, data) = run(script, 1);
    assert!(printed.contains("settlement"), "{printed}");
    let s = data.iter().find(|(k, _)| k.ends_with("records/settlement")).expect("settlement recorded");
    let v = f64::from_bits(s.1[0]);
    let expected = 100e3 * 0.01 * (1.0 + 0.44) * (1.0 - 0.88) / (15.68e6 * (1.0 - 0.44));
    assert!((v - expected).abs() < 0.01 * expected, "settlement {v} vs sigma h / E_oed {expected}");
}

/// The paper's layered cylinder (examples/continuum/layers.impact): bitwise-identical histories
/// and records for 1 and 2 threads (zone forces are computed per zone in parallel and gathered
/// per node in a fixed order).
#[test]
fn zone_results_do_not_depend_on_the_thread_count() {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/continuum/layers.impact");
    let (_, one) = run(script.clone(), 1);
    assert!(one.iter().any(|(k, v)| k.contains("histories/real_stress/value") && v.len() >= 10));
    let (_, two) = run(script, 2);
    assert_eq!(one, two, "2 threads differ from 1");
}

/// A quiet (Lysmer-Kuhlemeyer) bottom absorbs the compression wave of a step pressure: with
/// rho c dashpots the transmitted state is v = sigma / (rho c) (1-D wave theory), with no
/// reflection, so 3 L/c after loading the bottom still moves at sigma / (rho c), within 2 %
/// (a free end would move at twice that, a fixed one not at all).
#[test]
fn a_quiet_bottom_absorbs_the_wave() {
    let script = scratch(
        "quiet.impact",
        "rho = 1000 kg/m^3\nyoung = 100 MPa\nnu = 0.25\nsigma = 10 kPa\n\
         zone material rod elastic density rho young young poisson nu\n\
         zone box from (0 m, 0 m, 0 m) to (5 mm, 5 mm, 1 m) size (1, 1, 100) material rod\n\
         zone support xmin roller_x\nzone support xmax roller_x\nzone support ymin roller_y\nzone support ymax roller_y\n\
         zone pressure top sigma\nzone quiet bottom\ntimestep fix zone.dt\n\
         c = sqrt(young * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / rho)\n\
         cycle ceil(3 * 1 m / c / zone.dt)\n\
         record bottom_velocity -zone.velocity(\"bottom\")\nrecord expected sigma / (rho * c)\n",
    );
    let (_, data) = run(script, 1);
    let get = |name: &str| f64::from_bits(data.iter().find(|(k, _)| k.ends_with(name)).expect(name).1[0]);
    let (v, expected) = (get("records/bottom_velocity"), get("records/expected"));
    assert!((v - expected).abs() < 0.02 * expected, "bottom velocity {v} vs sigma / (rho c) {expected}");
}
