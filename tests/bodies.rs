//! The rigid-body and mesh-wall commands (`clump create`, `body create`, `body velocity`,
//! `wall mesh`, `body.*`, `clump.count`) driven from scripts. References: statics (a body at
//! rest on a floor is held by a floor force equal to its weight, M g with M from the union of
//! the member spheres), free fall (v = -g t), and the error messages' stable codes.

mod common;

/// Runs `main.impact` among `files` (name, text): what it printed, or the rendered error.
fn run(tag: &str, files: &[(&str, &str)]) -> Result<String, String> {
    common::run_files("bodies", tag, files)
}

/// Numbers printed after `label` on its line.
fn numbers(out: &str, label: &str) -> Vec<f64> {
    let line = out.lines().find(|l| l.contains(label)).unwrap_or_else(|| panic!("no `{label}` in {out}"));
    line.split(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c))).filter_map(|t| t.parse().ok()).collect()
}

const FLOOR_OBJ: &str = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n";

/// A two-sphere clump settles on a mesh floor read from a file next to the script: the floor
/// carries the clump's weight (union mass, 0.1%), and the script functions see it at rest.
#[test]
fn clump_rests_on_a_mesh_floor_with_its_weight() {
    let script = r#"
material m density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m friction 0.5 damping 0.7
wall mesh file "floor.obj" material m name floor
clump create centres [(-6, 0, 0) mm, (6, 0, 0) mm] radii [10 mm, 10 mm] position (0, 0, 30) mm material m name c
gravity (0, 0, -9.81) m/s^2
timestep fix 1e-5 s
print "clumps", clump.count, "balls", ball.count
cycle 60000
print "floor", z(wall.force("floor"))
print "rest", z(body.pos("c")), norm(body.vel("c")), norm(body.spin("c"))
"#;
    let out = run("rest", &[("main.impact", script), ("floor.obj", FLOOR_OBJ)]).unwrap();
    assert_eq!(numbers(&out, "clumps"), vec![1.0, 2.0], "{out}");
    let floor = -numbers(&out, "floor")[0];
    // Union of two r = 10 mm spheres 12 mm apart: 2 V_sphere - V_lens, lens of two caps of
    // height h = r - d/2 = 4 mm, V_cap = pi h^2 (3r - h) / 3.
    let (r, h) = (0.01f64, 0.004f64);
    let v =
        2.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) - 2.0 * std::f64::consts::PI * h * h * (3.0 * r - h) / 3.0;
    let weight = 2500.0 * v * 9.81;
    assert!((floor - weight).abs() < 1e-3 * weight, "floor {floor} N vs weight {weight} N\n{out}");
    let rest = numbers(&out, "rest");
    assert!((rest[0] - 0.01).abs() < 1e-4 && rest[1] < 1e-3, "{out}");
}

/// A vertical-only body with a mesh face in free fall: v = -g t exactly in central
/// differences, no sideways motion even when given a sideways velocity.
/// `clump create ... fix_spin` holds the rotation and leaves the translation free: two
/// identical lopsided dumbbells (one sphere 8 mm higher) fall onto a floor; before contact both
/// fall freely (v = -g t), and after the lower sphere lands off the centre the free one turns
/// while the fixed one keeps a spin of exactly zero and is stopped by the floor (no damping:
/// it bounces).
#[test]
fn a_clump_with_fixed_spin_falls_without_turning() {
    let script = r#"
material m density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m friction 0.5
wall mesh file "floor.obj" material m name floor
clump create centres [(-6, 0, 0) mm, (6, 0, 8) mm] radii [10 mm, 10 mm] position (0, 0, 30) mm material m name free
clump create centres [(-6, 0, 0) mm, (6, 0, 8) mm] radii [10 mm, 10 mm] position (500, 0, 30) mm material m name held fix_spin
gravity (0, 0, -9.81) m/s^2
timestep fix 1e-5 s
cycle 4000
print "falling", z(body.vel("free")), z(body.vel("held"))
cycle 6000
print "landed", norm(body.spin("free")), norm(body.spin("held")), z(body.pos("held"))
"#;
    let out = run("fix-spin", &[("main.impact", script), ("floor.obj", FLOOR_OBJ)]).unwrap();
    let falling = numbers(&out, "falling");
    // 4000 steps of 1e-5 s: v = -g t = -0.3924 m/s (printed to four digits).
    for v in &falling {
        assert!((v + 9.81 * 0.04).abs() < 5e-5, "{out}");
    }
    let landed = numbers(&out, "landed");
    assert!(landed[0] > 0.1, "the free clump turns on landing: {out}");
    assert_eq!(landed[1], 0.0, "{out}");
    // The floor stopped it: free fall would have taken its centroid to 30 - 49 = -19 mm; it
    // stays above its lower sphere's resting height (14 mm, less the overlap).
    assert!(landed[2] > 0.013, "{out}");
}

#[test]
fn vertical_only_body_falls_straight() {
    let script = r#"
material m density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m
ball create position (0, 0, 0) m radius 5 mm material m
body create h mass 3 kg inertia (1, 1, 1) kg*m^2 position (0, 0, 1) m mesh "face.obj" scale 0.01 material m vertical_only
body velocity h (1, 0, 0) m/s
gravity (0, 0, -9.81) m/s^2
timestep fix 5e-5 s
cycle 2000
print "fall", body.vel("h"), body.pos("h")
"#;
    let out = run("fall", &[("main.impact", script), ("face.obj", FLOOR_OBJ)]).unwrap();
    let f = numbers(&out, "fall");
    assert_eq!((f[0], f[1]), (0.0, 0.0), "{out}");
    assert!((f[2] + 9.81 * 0.1).abs() < 1e-9, "v = -g t: {out}");
    assert_eq!((f[3], f[4]), (0.0, 0.0), "{out}");
}

/// Errors: a missing mesh file says paths are relative to the script; unknown bodies and a
/// body mesh without material have stable codes.
#[test]
fn body_command_errors_have_codes_and_help() {
    let mat = "material m density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m\n";
    let e = run("nofile", &[("main.impact", &format!("{mat}wall mesh file \"nope.stl\" material m\n"))]).unwrap_err();
    assert!(e.contains("impact::engine::mesh") && e.contains("relative to the script"), "{e}");
    let e = run("nobody", &[("main.impact", &format!("{mat}body velocity h (0, 0, 1) m/s\n"))]).unwrap_err();
    assert!(e.contains("impact::engine::unknown_body") && e.contains("no body named `h`"), "{e}");
    let e = run(
        "nomat",
        &[
            ("main.impact", "body create h mass 1 kg inertia (1, 1, 1) kg*m^2 position (0, 0, 0) m mesh \"f.obj\"\n"),
            ("f.obj", FLOOR_OBJ),
        ],
    )
    .unwrap_err();
    assert!(e.contains("needs a `material`"), "{e}");
    let e = run(
        "badclump",
        &[(
            "main.impact",
            &format!("{mat}clump create centres [(0, 0, 0) m] radii [1 mm, 2 mm] position (0, 0, 0) m material m\n"),
        )],
    )
    .unwrap_err();
    assert!(e.contains("impact::engine::parameter"), "{e}");
}
