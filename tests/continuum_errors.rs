//! Script errors of the continuum commands (`zone ...`, `layer`, `membrane`): each has a
//! stable code, points at the offending text and says how to fix it; none panics.

use impact::app::{self, Capture, RunOptions, Sink};

/// Runs `text` as a script and returns the plain rendering of its error.
fn failure(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("impact-continuum-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let script = dir.join(format!("{name}.impact"));
    std::fs::write(&script, text).unwrap();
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

const MAT: &str = "zone material rubber elastic density 950 kg/m^3 young 15.68 MPa poisson 0.44\n";

#[test]
fn a_layer_of_an_unknown_material_names_the_known_ones() {
    let r = failure("unknown_material", &format!("{MAT}layer real thickness 10 mm material rubbr\n"));
    assert!(r.contains("impact::zone::unknown_material"), "{r}");
    assert!(r.contains("no zone material named `rubbr`"), "{r}");
    assert!(r.contains("known zone materials: rubber"), "{r}");
    assert!(r.contains("layer real thickness 10 mm material rubbr"), "the source line is shown: {r}");
}

#[test]
fn a_cylinder_without_layers_says_to_declare_them() {
    let r = failure("no_layers", &format!("{MAT}zone cylinder radius 150 mm\n"));
    assert!(r.contains("impact::zone::no_layers"), "{r}");
    assert!(r.contains("`zone cylinder` needs layers to mesh"), "{r}");
    assert!(r.contains("layer NAME thickness T material M"), "the help shows the command: {r}");
}

#[test]
fn a_bad_support_name_lists_the_supports() {
    let r = failure(
        "bad_support",
        &format!(
            "{MAT}zone box from (0 m, 0 m, 0 m) to (1 m, 1 m, 1 m) size (1, 1, 1) material rubber\nzone support bottom roller_q\n"
        ),
    );
    assert!(r.contains("impact::arg::choice") && r.contains("roller_q"), "{r}");
    for s in ["fixed", "roller_x", "roller_z", "normal", "free"] {
        assert!(r.contains(s), "the supports are listed ({s}): {r}");
    }
}

#[test]
fn an_unknown_face_set_lists_the_sets() {
    let r = failure(
        "unknown_set",
        &format!(
            "{MAT}zone box from (0 m, 0 m, 0 m) to (1 m, 1 m, 1 m) size (1, 1, 1) material rubber\nzone support botom fixed\n"
        ),
    );
    assert!(r.contains("impact::zone::unknown_set"), "{r}");
    assert!(r.contains("no face set named `botom`"), "{r}");
    assert!(r.contains("bottom") && r.contains("xmax"), "{r}");
}

#[test]
fn a_friction_angle_without_its_unit_is_refused() {
    let r = failure(
        "angle",
        "zone material soil mohr_coulomb density 1850 kg/m^3 young 55 MPa poisson 0.3 cohesion 30 kPa friction 25\n",
    );
    assert!(r.contains("impact::arg::range"), "{r}");
    assert!(r.contains("friction 30 deg"), "the help shows the unit: {r}");
}

#[test]
fn plastic_parameters_on_an_elastic_material_are_refused() {
    let r =
        failure("not_plastic", "zone material m elastic density 950 kg/m^3 young 1 MPa poisson 0.3 cohesion 1 kPa\n");
    assert!(r.contains("impact::zone::not_plastic"), "{r}");
}

#[test]
fn cycling_zones_without_a_time_step_says_how_to_set_one() {
    let r = failure(
        "no_timestep",
        &format!("{MAT}zone box from (0 m, 0 m, 0 m) to (1 m, 1 m, 1 m) size (1, 1, 1) material rubber\ncycle 10\n"),
    );
    assert!(r.contains("impact::zone::no_timestep"), "{r}");
    assert!(r.contains("timestep fix zone.dt"), "{r}");
}

#[test]
fn gravity_after_meshing_is_an_error_not_ignored() {
    let r = failure(
        "gravity",
        &format!(
            "{MAT}zone box from (0 m, 0 m, 0 m) to (1 m, 1 m, 1 m) size (1, 1, 1) material rubber\n\
             gravity (0 m/s^2, 0 m/s^2, -9.81 m/s^2)\ntimestep fix zone.dt\ncycle 1\n"
        ),
    );
    assert!(r.contains("impact::zone::gravity_changed"), "{r}");
}

#[test]
fn queries_before_meshing_say_how_to_build_zones() {
    let r = failure("no_zones", "print zone.stress(\"real\")\n");
    assert!(r.contains("impact::zone::no_zones"), "{r}");
    let r = failure("no_membrane", "membrane pressure 1 kPa\n");
    assert!(r.contains("impact::zone::no_membrane"), "{r}");
}
