//! The coupling commands from scripts (`zone couple face`, `zone couple every`, `membrane
//! couple`): misuse is an error with a stable code that points at the script; a coupled drop
//! run from a script gives the same rebound for 1 and 2 threads, bit for bit (determinism rule).

use impact::app::{self, Capture, RunOptions, Sink};

fn script(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-coupling-script-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.impact"));
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `text` and returns the plain rendering of its error.
fn failure(name: &str, text: &str) -> String {
    let script = script(name, text);
    // Results beside the script in the temporary directory, not in the working directory.
    let output = Some(script.with_extension("h5"));
    let opts =
        RunOptions { script, output, threads: Some(1), seed: None, command_line: String::new(), params: Vec::new() };
    match app::run(&opts, Sink::Capture(Capture::default())) {
        Ok(_) => panic!("script `{name}` should fail"),
        Err(app::RunError::Script(s)) => s.render_plain(100),
        Err(other) => other.to_string(),
    }
}

/// Runs `text` with `threads` and returns what it printed.
fn printed(name: &str, text: &str, threads: usize) -> String {
    let script = script(name, text);
    let output = Some(script.with_extension(format!("{threads}.h5")));
    let opts = RunOptions {
        script,
        output,
        threads: Some(threads),
        seed: None,
        command_line: String::new(),
        params: Vec::new(),
    };
    let capture = Capture::default();
    app::run(&opts, Sink::Capture(capture.clone())).unwrap_or_else(|e| panic!("{name}: {e}"));
    capture.text()
}

const SETUP: &str = "material steel density 7800 kg/m^3 kn 2e5 N/m ks 1e5 N/m friction 0.3
zone material rubber elastic density 1000 kg/m^3 young 5 MPa poisson 0.3
zone box from (0 m, 0 m, 0 m) to (100 mm, 100 mm, 40 mm) size (4, 4, 2) material rubber
";

#[test]
fn coupling_a_face_set_twice_is_refused() {
    let r = failure(
        "twice",
        &format!("{SETUP}zone couple face top material steel\nzone couple face top material steel name again\n"),
    );
    assert!(r.contains("impact::zone::coupled_twice"), "{r}");
    assert!(r.contains("face set `top` is already coupled"), "{r}");
}

#[test]
fn an_unknown_face_set_lists_the_known_ones() {
    let r = failure("unknown_set", &format!("{SETUP}zone couple face tpo material steel\n"));
    assert!(r.contains("impact::zone::unknown_set") && r.contains("zmax"), "{r}");
}

#[test]
fn an_unknown_dem_material_names_the_known_ones() {
    let r = failure("unknown_material", &format!("{SETUP}zone couple face top material steal\n"));
    assert!(r.contains("impact::engine::unknown_material") && r.contains("steel"), "{r}");
}

#[test]
fn coupling_before_zones_or_membrane_says_how_to_build_them() {
    let r = failure("no_zones", "material steel\nzone couple face top material steel\n");
    assert!(r.contains("impact::zone::no_zones"), "{r}");
    let r = failure("no_membrane", "material steel\nmembrane couple material steel\n");
    assert!(r.contains("impact::zone::no_membrane"), "{r}");
}

#[test]
fn a_coupled_wall_cannot_be_given_a_velocity() {
    let r = failure(
        "wall_move",
        &format!("{SETUP}zone couple face top material steel\nwall move zone_top velocity (0, 0, 1) m/s\n"),
    );
    assert!(r.contains("impact::engine::parameter") && r.contains("deformable"), "{r}");
}

#[test]
fn a_zero_exchange_interval_is_a_range_error() {
    let r = failure("every_zero", &format!("{SETUP}zone couple every 0\n"));
    assert!(r.contains("impact::arg::range") && r.contains("zone couple every 0"), "{r}");
}

/// The same coupled drop with 1 and 2 threads prints the same numbers (full precision).
#[test]
fn a_coupled_drop_is_deterministic_for_any_thread_count() {
    let text = format!(
        "{SETUP}zone support bottom fixed
zone couple face top material steel
zone couple every 2
ball create position (47 mm, 55 mm, 60.1 mm) radius 20 mm material steel velocity (0.1, 0, -1) m/s
timestep fix 2e-5 s
cycle 400
v = ball.vel(1)
print \"v\", v[1] * 1e15, v[3] * 1e15, \"E\", zone.energy.coupling * 1e15, energy.session_error
assert abs(energy.session_error) < 0.02 \"balance\"
"
    );
    let one = printed("det", &text, 1);
    assert!(one.contains("v "), "{one}");
    assert_eq!(one, printed("det", &text, 2));
}

/// The coupled drop of the example on one-point zones (`reduced`, about 3x cheaper a step)
/// gives the B-bar zones' restitution within 1 % and their E_d within 5 % (reference: the
/// B-bar run; tests/reduced.rs of the continuum checks the element itself).
#[test]
fn reduced_zones_give_the_b_bar_rebound() {
    let run = |flag: &str| {
        let text = format!(
            "gravity (0 m/s^2, 0 m/s^2, -9.81 m/s^2)
material steel density 7800 kg/m^3 kn 1e6 N/m ks 5e5 N/m friction 0.3
zone material real elastic density 950 kg/m^3 young 15.68 MPa poisson 0.44 damping_ratio 0.114
zone box from (0 m, 0 m, 0 m) to (100 mm, 100 mm, 20 mm) size (4, 4, 2) material real name real {flag}
zone support bottom fixed
zone couple face top material steel
ball create position (47 mm, 55 mm, 40 mm) radius 20 mm material steel velocity (0 m/s, 0 m/s, -1 m/s)
timestep auto safety 0.5
cycle 1000
print ball.vel(1)[3] / (1 m/s), energy.damping_zone / (1 J)
"
        );
        let out = printed(&format!("reduced_{}", flag.is_empty()), &text, 1);
        let v: Vec<f64> = out.split_whitespace().filter_map(|w| w.parse().ok()).collect();
        assert_eq!(v.len(), 2, "{out}");
        (v[0], v[1])
    };
    let (e_bbar, d_bbar) = run("");
    let (e_red, d_red) = run("reduced");
    assert!(e_bbar > 0.5, "it rebounds: {e_bbar}");
    assert!((e_red - e_bbar).abs() < 0.01 * e_bbar, "restitution {e_red} vs {e_bbar}");
    assert!((d_red - d_bbar).abs() < 0.05 * d_bbar, "E_d {d_red} J vs {d_bbar} J");
}
