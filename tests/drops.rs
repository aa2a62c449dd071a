//! The drop-weight test machinery (`drop`, `drop probe`, `drop_end`, `/drops/`) on scenes whose
//! answers are known by hand: the peak force of a hammer on one linear contact (energy balance
//! of a mass on a spring under gravity), the settlement of a plate on a linear floor spring
//! under the resting hammer (statics, m g / k), the layout of `/drops/` after N drops, and a
//! killed run keeping its completed drops.

mod common;

use std::path::{Path, PathBuf};

use common::serial;

fn scratch(tag: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = common::scratch_dir("drops", tag);
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    dir
}

/// Runs `main` in a fresh directory; returns what it printed and the results path.
fn run(tag: &str, main: &str) -> (String, PathBuf) {
    let dir = scratch(tag, &[("main.impact", main), ("face.obj", FACE_OBJ)]);
    let out = dir.join("out.h5");
    let printed = common::run_script(&dir.join("main.impact"), &out, 1, None).unwrap_or_else(|e| panic!("{e}"));
    (printed, out)
}

use common::FACE_OBJ;

/// Numbers printed after `label` on its line.
fn numbers(out: &str, label: &str) -> Vec<f64> {
    let line = out.lines().find(|l| l.contains(label)).unwrap_or_else(|| panic!("no `{label}` in {out}"));
    line.split(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c))).filter_map(|t| t.parse().ok()).collect()
}

fn read(path: &Path, name: &str) -> (Vec<f64>, String) {
    let f = hdf5::File::open(path).unwrap();
    let ds = f.dataset(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let units: hdf5::types::VarLenUnicode = ds.attr("units").unwrap().read_scalar().unwrap();
    (ds.read_raw::<f64>().unwrap(), units.as_str().to_string())
}

/// tests/common's hammer scene with numbers: `floor_kn` [N/m], `plate_kg`, `hammer_kg`,
/// `face_kn` [N/m] and the local `damping`.
fn scene(floor_kn: f64, plate_kg: f64, hammer_kg: f64, face_kn: f64, damping: f64) -> String {
    common::hammer_scene(floor_kn, plate_kg, &format!("{hammer_kg} kg"), &format!("{face_kn} N/m"), damping)
}

/// The light hammer's mass [kg] and gravity [m/s^2] of the linear-contact cases.
const HAMMER_KG: f64 = 1.0;
const G: f64 = 9.81;

/// The 1 kg hammer released at contact from 50 mm onto a 2e4 N/m face over the 1000 kg plate
/// on a 1e9 N/m floor, undamped, for 30 ms sampled every step; `print` follows the drop.
/// Returns the output, the results file, the contact stiffness (the material mix
/// 2 k1 k2 / (k1 + k2) of face and plate) [N/m] and the impact speed sqrt(2 g h) [m/s].
fn drop_on_linear_contact(tag: &str, print: &str) -> (String, PathBuf, f64, f64) {
    let (k1, k2, h) = (2e4, 1e9, 0.05);
    let main = scene(1e9, 1000.0, HAMMER_KG, k1, 0.0)
        + "drop hammer hammer plate plate height 50 mm time 30 ms rate 1e6 Hz\n"
        + print;
    let (out, path) = run(tag, &main);
    (out, path, 2.0 * k1 * k2 / (k1 + k2), (2.0 * G * h).sqrt())
}

/// Peak force of a hammer of mass m released at contact with v = sqrt(2 g h) onto a linear
/// contact of stiffness k over a (nearly) fixed plate: energy balance 1/2 k x^2 = 1/2 m v^2 +
/// m g x gives F = k x = m g + sqrt((m g)^2 + k m v^2) (the analytic sqrt(k m) v plus gravity).
/// The contact stiffness is the material mix 2 k1 k2 / (k1 + k2) of the face and the plate;
/// the plate (1000 kg on a 2e9 N/m floor) moves 1e-5 of the hammer's travel. Within 1%.
#[test]
fn peak_force_of_hammer_on_linear_contact() {
    let _s = serial();
    let (out, path, k, v) = drop_on_linear_contact("peak", "print \"peak\", drop.peak_force\n");
    let (m, g) = (HAMMER_KG, G);
    let expect = m * g + ((m * g).powi(2) + k * m * v * v).sqrt();
    let peak = numbers(&out, "peak")[0];
    eprintln!("peak {peak} N, analytic {expect} N");
    assert!((peak - expect).abs() < 0.01 * expect, "peak {peak} N, analytic {expect} N");
    let (hist, units) = read(&path, "histories/impact_force/value");
    assert_eq!(units, "N");
    let (time, _) = read(&path, "histories/impact_force/time");
    assert_eq!(hist.len(), time.len());
    // Sampled at least at 20 kHz (here every step, the step being longer than 1 us).
    let gap = time.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    assert!(gap <= 5e-5, "largest sampling interval {gap} s");
    assert!(time.len() > 100, "{} samples", time.len());
}

/// The shape of the same pulse: the hammer of mass m on the linear contact k is a mass on a
/// spring under gravity, x(t) = x0 + A sin(w t - p) with w = sqrt(k / m), x0 = m g / k,
/// A = sqrt(x0^2 + (v / w)^2) and sin p = x0 / A, in contact while x > 0. So the force
/// k x stays at or above half its peak k (x0 + A) for (pi - 2 asin((A - x0) / 2A)) / w, and
/// leaves at the speed it came in (no damping): its impulse over the contact is 2 m v plus the
/// weight m g over the contact time (pi + 2 p) / w. Within 1% (sampled every step).
#[test]
fn pulse_width_and_impulse_of_hammer_on_linear_contact() {
    let _s = serial();
    let print = "print \"width\", drop.pulse_width, \"impulse\", drop.impulse\n";
    let (out, path, k, v) = drop_on_linear_contact("pulse", print);
    let (m, g) = (HAMMER_KG, G);
    let w = (k / m).sqrt();
    let x0 = m * g / k;
    let a = (x0 * x0 + (v / w).powi(2)).sqrt();
    let width = (std::f64::consts::PI - 2.0 * ((a - x0) / (2.0 * a)).asin()) / w;
    let contact = (std::f64::consts::PI + 2.0 * (x0 / a).asin()) / w;
    let impulse = 2.0 * m * v + m * g * contact;
    let printed = numbers(&out, "width");
    let (got_width, got_impulse) = (printed[0], printed[1]);
    eprintln!("width {got_width} s (analytic {width}), impulse {got_impulse} N s (analytic {impulse})");
    assert!((got_width - width).abs() < 0.01 * width, "width {got_width} s, analytic {width} s");
    assert!((got_impulse - impulse).abs() < 0.01 * impulse, "impulse {got_impulse} N s, analytic {impulse} N s");
    // The datasets hold what the functions gave (printed to 6 digits).
    let (stored, units) = read(&path, "drops/pulse_width");
    assert!((stored[0] - got_width).abs() < 1e-5 * got_width && units == "s", "{stored:?} {units}");
    let (stored, units) = read(&path, "drops/impulse");
    assert!((stored[0] - got_impulse).abs() < 1e-5 * got_impulse && units == "kg m/s", "{stored:?} {units}");
}

/// Settlement of the plate under the resting hammer after the drop settles: the floor spring
/// (mix of 1e9 and 1e6 N/m, k = 2e15/(1e9 + 1e6)) carries the hammer's weight more, so the plate
/// sinks by m g / k (statics; both contacts are linear). Within 1%.
#[test]
fn settlement_of_plate_on_a_linear_floor() {
    let _s = serial();
    let (m, g) = (10.0, 9.81);
    let main = scene(1e6, 10.0, m, 1e9, 0.7)
        + "drop hammer hammer plate plate height 20 mm ke 1e-6 hold 20 ms max_time 2 s\n\
           print \"settlement\", drop.settlement\nprint \"duration\", drop.duration\n";
    let (out, _) = run("settle", &main);
    let k = 2.0 * 1e9 * 1e6 / (1e9 + 1e6);
    let expect = m * g / k;
    let s = numbers(&out, "settlement")[0];
    eprintln!("settlement {s} m, statics {expect} m, {out}");
    assert!((s - expect).abs() < 0.01 * expect, "settlement {s} m, statics {expect} m");
    let d = numbers(&out, "duration")[0];
    assert!(d < 2.0, "the drop must end on the settle test, not at max_time ({d} s)");
}

/// The zone layers' vertical stress through a drop: a 10 kg plate (one sphere) and a 10 kg
/// hammer on a coupled elastic pad (0.4 m square, 50 mm, 4 x 4 x 2 zones, held below and at its
/// sides). Reference: statics of the pad at rest (the mean stress theorem: the volume-mean szz
/// of a body in equilibrium is minus the vertical load on its top over the area, plus half its
/// own weight), -(m_hammer + m_plate + m_sample) g / A - rho g H / 2, against the history's
/// last sample, within 2%; the drop's `/drops/layer_stress/pad` is the history's largest
/// compression, above the static one (the impact).
#[test]
fn layer_stress_of_a_pad_under_the_plate() {
    let _s = serial();
    let main = "gravity (0, 0, -9.81) m/s^2
zone material soft elastic density 100 kg/m^3 young 10 MPa poisson 0.3 local_damping 0.7
zone box from (-0.2 m, -0.2 m, -50 mm) to (0.2 m, 0.2 m, 0 m) size (4, 4, 2) material soft name pad
zone support bottom fixed
zone support xmin roller_x
zone support xmax roller_x
zone support ymin roller_y
zone support ymax roller_y
material stiff density 19099 kg/m^3 kn 1e7 N/m ks 1e7 N/m friction 0.5 damping 0.7
material face density 1000 kg/m^3 kn 1e6 N/m ks 1e6 N/m friction 0.5
material sample density 2500 kg/m^3 kn 1e6 N/m ks 1e6 N/m friction 0.5 damping 0.7
zone couple face top material stiff name pad_top
ball create position (0.15, 0, 0.01) m radius 10 mm material sample
clump create centres [(0, 0, 0) m] radii [50 mm] position (0 m, 0 m, 50 mm) material stiff name plate
timestep auto safety 0.2
solve ratio 1e-5 max_steps 200000
top = z(body.pos(\"plate\")) + 50 mm
body create hammer mass 10 kg inertia (1, 1, 1) kg*m^2 position (0 m, 0 m, top) mesh \"face.obj\" material face vertical_only damping 0.7
drop hammer hammer plate plate height 5 mm settle 0 ke 1e-4 hold 10 ms max_time 0.5 s
print \"duration\", drop.duration
";
    let (out, path) = run("layer_stress", main);
    let (t, _) = read(&path, "histories/layer_stress_pad/time");
    let (szz, units) = read(&path, "histories/layer_stress_pad/value");
    assert_eq!(units, "Pa");
    let (force_t, _) = read(&path, "histories/impact_force/time");
    assert_eq!(t, force_t, "sampled with the impact force");
    let (peak, units) = read(&path, "drops/layer_stress/pad");
    assert_eq!(units, "Pa");
    assert_eq!(peak.len(), 1);
    let g = 9.81;
    let sample_kg = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.01f64.powi(3);
    let statics = -(10.0 + 10.0 + sample_kg) * g / 0.16 - 100.0 * g * 0.05 / 2.0;
    let last = *szz.last().unwrap();
    eprintln!("{out}pad szz at the end {last} Pa, statics {statics} Pa, peak compression {} Pa", peak[0]);
    assert!(numbers(&out, "duration")[0] < 0.5, "the drop must end at rest, not at max_time");
    assert!((last - statics).abs() < 0.02 * statics.abs(), "at rest {last} Pa, statics {statics} Pa");
    let most = -szz.iter().copied().fold(0.0, f64::min);
    assert_eq!(peak[0], most, "the largest compression of the history");
    assert!(peak[0] > 1.2 * statics.abs(), "the impact loads the pad beyond its static load: {} Pa", peak[0]);
}

/// After N drops every `/drops/` dataset holds N values and names its unit; a user probe and
/// the `drop_end` event see each drop; settlement is cumulative (never decreases here).
/// The contact probes count a breakable grain's rigid fragments as one particle: two grains
/// of 2 fragments each, one resting on the other beside the plate, with the sample sphere:
/// C_n = 2 N_c / 3 particles (not 5 bodies), and N_c counts only contacts between the grains
/// (its fragments' bonded pairs are the bond stage's).
#[test]
fn a_grains_fragments_are_one_particle_of_the_coordination_number() {
    let _s = serial();
    let mesh =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/meshes/ballast_01.obj")).unwrap();
    let main = scene(1e6, 10.0, 10.0, 1e7, 0.7)
        + "bond property b kn 4.84e8 kPa/m ks 4.84e8 kPa/m tensile 842e3 kPa cohesion 842e3 kPa multiplier 0.5\n\
           grain template g mesh \"ballast_01.obj\" spheres 10 min_radius 2 mm\n\
           grain create template g at (0.3, 0.1, 0.03) m size 40 mm angles (0, 0, 0) deg kind bonded material sample bond b fragments 2\n\
           grain create template g at (0.3, 0.1, 0.08) m size 40 mm angles (0, 0, 0) deg kind bonded material sample bond b fragments 2\n\
           solve ratio 1e-3 max_steps 200000\n\
           print \"bodies\", clump.count\n\
           drop hammer hammer plate plate height 10 mm time 20 ms\n\
           print \"survey\", drop.contacts, drop.coordination\n";
    let files = [("main.impact", main.as_str()), ("face.obj", FACE_OBJ), ("ballast_01.obj", &mesh)];
    let out = common::run_files("drops", "fragments", &files).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(numbers(&out, "bodies")[0], 5.0, "the plate and four fragments: {out}");
    let survey = numbers(&out, "survey");
    let (contacts, cn) = (survey[0], survey[1]);
    assert!(contacts >= 1.0, "the upper grain rests on the lower: {out}");
    // Printed to 6 digits; five particles would give 2 N_c / 5.
    assert!((cn - 2.0 * contacts / 3.0).abs() < 1e-5 * cn, "C_n {cn} with {contacts} contacts: {out}");
}

#[test]
fn drops_datasets_have_units_and_one_value_per_drop() {
    let _s = serial();
    let main = scene(1e6, 10.0, 10.0, 1e7, 0.7)
        + "drop probe plate_height z(body.pos(\"plate\"))\n\
           on drop_end call done\n\
           fun done(k)\n  print \"ended\", k\nendfun\n\
           loop k (1, 3)\n  drop hammer hammer plate plate height 10 mm time 20 ms filter 2000 Hz\nendloop\n";
    let (out, path) = run("layout", &main);
    assert_eq!(out.matches("ended").count(), 3, "{out}");
    let expect = [
        ("drops/height", "m"),
        ("drops/settlement", "m"),
        ("drops/lateral_displacement", "m"),
        ("drops/lateral/top", "m"),
        ("drops/peak_impact_force", "N"),
        ("drops/peak_impact_force_raw", "N"),
        ("drops/pulse_width", "s"),
        ("drops/impulse", "kg m/s"),
        ("drops/n_contacts", "1"),
        ("drops/max_contact_force", "N"),
        ("drops/coordination_number", "1"),
        ("drops/broken_bonds", "1"),
        ("drops/energy/W_ext", "J"),
        ("drops/energy/E_k", "J"),
        ("drops/energy/E_strain", "J"),
        ("drops/energy/E_f", "J"),
        ("drops/energy/E_d", "J"),
        ("drops/energy/E_pb", "J"),
        ("drops/energy/balance_error", "J"),
        ("drops/balance_error_relative", "1"),
        ("drops/plate_height", "m"),
    ];
    for (name, unit) in expect {
        let (v, u) = read(&path, name);
        assert_eq!(v.len(), 3, "{name}");
        assert_eq!(u, unit, "{name}");
    }
    let (h, _) = read(&path, "drops/height");
    assert!(h.iter().all(|&x| (x - 0.01).abs() < 1e-12));
    // W_ext of a drop is at least the hammer's impact energy m g h_d (plus the work of gravity).
    let (w, _) = read(&path, "drops/energy/W_ext");
    assert!(w.iter().all(|&x| x > 0.9 * 10.0 * 9.81 * 0.01), "{w:?}");
    let (f, _) = read(&path, "histories/impact_force_filtered/value");
    let (t, _) = read(&path, "histories/impact_force/time");
    assert_eq!(f.len(), t.len());
}

/// A run killed from outside during drop 3 keeps drops 1 and 2 (the file is flushed after
/// every drop) and is readable.
#[test]
fn killed_run_keeps_completed_drops() {
    let _s = serial();
    let main = scene(1e6, 10.0, 10.0, 1e7, 0.7)
        + "on drop_end call done\nfun done(k)\n  print \"ended\", k\nendfun\n\
           loop k (1, 3)\n  drop hammer hammer plate plate height 10 mm time 20 ms\nendloop\n\
           drop hammer hammer plate plate height 10 mm time 1000 s max_time 1000 s\n";
    let dir = scratch("killed", &[("main.impact", &main), ("face.obj", FACE_OBJ)]);
    let out = dir.join("out.h5");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(["run", "main.impact", "-o", "out.h5", "--threads", "1"])
        .current_dir(&dir)
        .env("HDF5_USE_FILE_LOCKING", "FALSE")
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::BufRead;
    let stdout = child.stdout.take().unwrap();
    let mut lines = std::io::BufReader::new(stdout).lines();
    let mut seen = 0;
    while let Some(Ok(l)) = lines.next() {
        if l.contains("ended") {
            seen += 1;
            if seen == 3 {
                break;
            }
        }
    }
    assert_eq!(seen, 3, "the run stopped before three drops");
    // The fourth drop runs for 1000 s of simulated time: it is surely running now.
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    let _ = child.wait();
    let (s, units) = read(&out, "drops/settlement");
    assert_eq!(units, "m");
    assert_eq!(s.len(), 3, "completed drops kept: {s:?}");
    let f = hdf5::File::open(&out).unwrap();
    let status: hdf5::types::VarLenUnicode = f.attr("status").unwrap().read_scalar().unwrap();
    assert_eq!(status.as_str(), "running", "killed, so never completed");
}

/// Two caught drops (`catch`: the hammer is stopped and lifted 50 mm after its rebound, then put
/// back at contact for drop 2) of a hammer on a plate over a linear floor spring, with local
/// damping: the DEM ledger (paper eq. 9-16, supplied = initial + external work, accounted =
/// kinetic + strain + dissipated) must balance after each drop, the hammer's removal and
/// re-release included. The face is soft (contact about 2e5 N/m), so the static overlap the
/// hammer is put back with holds (m g)^2 / 2k = 2.4e-2 J, 1.2% of m g h_d, which the ledger
/// must book as supplied by the placement. Below 1e-3 of the energy supplied.
#[test]
fn two_caught_drops_keep_the_energy_balance() {
    let _s = serial();
    // The hammer first rests on the plate (drop_test.impact does too), so the offset it is put
    // back at holds the static overlap.
    let main = scene(1e6, 10.0, 10.0, 1e5, 0.7)
        + "solve ratio 1e-6 max_steps 400000\n\
           on drop_end call done\n\
           fun done(k)\n  print \"balance\", k, energy.error, energy.work, energy.kinetic, energy.strain, energy.local_damping, z(body.pos(\"hammer\")), z(body.pos(\"plate\"))\nendfun\n\
           loop k (1, 2)\n  drop hammer hammer plate plate height 20 mm ke 1e-5 hold 10 ms max_time 1 s catch total 2\nendloop\n";
    let (out, path) = run("catch", &main);
    eprintln!("{out}");
    for k in 1..=2 {
        let v = numbers(&out, &format!("balance {k} "));
        assert!(v[1].abs() < 1e-3, "drop {k}: DEM balance error {} ({out})", v[1]);
    }
    let (rel, _) = read(&path, "drops/balance_error_relative");
    assert_eq!(rel.len(), 2);
    assert!(rel.iter().all(|x| x.abs() < 1e-3), "per-drop balance errors {rel:?}");
}

/// A per-drop value that starts at a later drop (a probe a resumed run adds, or a layer's
/// stress after a restore of drops without it) is written as that drop's entry: the drops
/// before it read NaN, so the dataset stays aligned with `/drops/height`.
#[test]
fn a_probe_that_starts_late_stays_aligned_with_the_drops() {
    use impact::output::{ResultsFile, RunMeta};
    let dir = common::scratch_dir("drops", "late_probe");
    let path = dir.join("late.h5");
    let meta =
        RunMeta { script_path: String::new(), script_source: String::new(), seed: 0, command_line: String::new() };
    let mut f = ResultsFile::create(&path, &meta).unwrap();
    f.append_at("drops/late", 2, 7.0, "m").unwrap();
    f.append_at("drops/late", 3, 8.0, "m").unwrap();
    f.append_at("drops/early", 0, 1.0, "m").unwrap();
    f.flush("completed").unwrap();
    drop(f);
    let (late, units) = read(&path, "drops/late");
    assert_eq!(units, "m");
    assert!(late.len() == 4 && late[0].is_nan() && late[1].is_nan(), "{late:?}");
    assert_eq!(&late[2..], &[7.0, 8.0]);
    assert_eq!(read(&path, "drops/early").0, vec![1.0]);
}
