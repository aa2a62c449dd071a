//! The grain commands (`grain template`, `grain create`, `bond property`) driven from scripts.
//! References: the mass of a placed grain is the mesh's volume (divergence theorem, computed
//! here independently from the OBJ file) times density times the cube of the size ratio; a
//! bonded grain's bonds are the touching/overlapping member pairs of its fill.

mod common;

use impact::app::{self, Capture, RunOptions, Sink};
use impact_dem::trimesh::TriMesh;

/// Runs `script` beside a copy of ballast_01.obj: what it printed, or the rendered error.
fn run(tag: &str, script: &str) -> Result<String, String> {
    let mesh = std::fs::read_to_string(mesh_path()).unwrap();
    common::run_files("grains", tag, &[("main.impact", script), ("ballast_01.obj", &mesh)])
}

fn mesh_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/meshes/ballast_01.obj")
}

/// Numbers printed after `label` on its line.
fn numbers(out: &str, label: &str) -> Vec<f64> {
    let line = out.lines().find(|l| l.contains(label)).unwrap_or_else(|| panic!("no `{label}` in {out}"));
    line.split(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c))).filter_map(|t| t.parse().ok()).collect()
}

const HEAD: &str = r#"
material rock density 2650 kg/m^3 kn 0.52e8 N/m ks 0.26e8 N/m friction 0.85
bond property ballast kn 4.84e8 kPa/m ks 4.84e8 kPa/m tensile 842e3 kPa cohesion 842e3 kPa multiplier 0.5
grain template b1 mesh "ballast_01.obj" spheres 30 min_radius 2 mm
"#;

/// A bonded grain scaled from 40 mm to 50 mm has the mesh's mass at that size (member density
/// compensates the fill's overlaps and gaps), 30 members and a bond per touching pair; the fill
/// quality is reported and plausible for 30 spheres.
#[test]
fn bonded_grain_has_the_mesh_mass_and_bonds_its_touching_members() {
    let script = format!(
        "{HEAD}grain create template b1 at (0, 0, 0) m size 50 mm orientation random kind bonded material rock bond ballast
print \"counts\", grain.count, ball.count, bond.count, bond.broken
print \"mass\", ball.total_mass, grain.mass(1)
print \"per grain\", grain.bonds(1), grain.broken(1)
print \"quality\", grain.volume_ratio(\"b1\"), grain.sieve_size(\"b1\")
"
    );
    let out = run("bonded", &script).unwrap();
    let counts = numbers(&out, "counts");
    assert_eq!(&counts[..2], &[1.0, 30.0], "{out}");
    // Touching pairs of a 30-sphere fill with overlap 0.5: well connected, at most all pairs.
    assert!(counts[2] >= 29.0 && counts[2] <= 435.0, "{out}");
    assert_eq!(counts[3], 0.0);
    let mesh = TriMesh::read(mesh_path()).unwrap();
    let volume = mesh.mass_properties(1.0).unwrap().volume;
    let q = numbers(&out, "quality");
    let (ratio, sieve) = (q[0], q[1]);
    let expected = 2650.0 * volume * (0.05 / sieve).powi(3);
    let masses = numbers(&out, "mass");
    for mass in masses {
        assert!((mass - expected).abs() < 1e-5 * expected, "mass {mass} vs {expected}");
    }
    assert_eq!(numbers(&out, "per grain"), vec![counts[2], 0.0], "{out}");
    assert!((0.6..1.0).contains(&ratio), "volume ratio {ratio}");
    assert!((sieve - 0.04).abs() < 1e-3, "sieve size {sieve}");
}

/// A rigid grain is one clump of the template's 30 spheres; a bonded grain without a bond
/// property and an unknown template are errors with their codes.
#[test]
fn rigid_grain_is_one_clump_and_bad_requests_are_errors() {
    let script = format!(
        "{HEAD}grain create template b1 at (0, 0, 0) m size 40 mm angles (10, 20, 30) deg kind rigid material rock name g
print \"counts\", clump.count, ball.count, bond.count
print \"pos\", body.pos(\"g\")
"
    );
    let out = run("rigid", &script).unwrap();
    assert_eq!(numbers(&out, "counts"), vec![1.0, 30.0, 0.0], "{out}");
    let pos = numbers(&out, "pos");
    assert!(pos.iter().all(|p| p.abs() < 1e-12), "{out}");
    let err =
        run("nobond", &format!("{HEAD}grain create template b1 at (0, 0, 0) m size 40 mm kind bonded material rock\n"))
            .unwrap_err();
    assert!(err.contains("impact::arg::combination"), "{err}");
    let err = run(
        "unknown",
        &format!("{HEAD}grain create template nope at (0, 0, 0) m size 40 mm kind rigid material rock\n"),
    )
    .unwrap_err();
    assert!(err.contains("impact::grain::unknown_template"), "{err}");
}

/// A grain as bonded rigid fragments (`fragments 3`): three clumps holding the 30 members,
/// together the mesh's mass (divergence theorem on the OBJ, as above), bonded across the cuts
/// only (fewer bonds than the bonded cluster's, which also bonds pairs inside a fragment); the
/// option without `kind bonded`, or below 1, or above the member count, is refused with its code.
#[test]
fn a_grain_as_bonded_fragments_has_the_mesh_mass_in_rigid_clumps() {
    let script = format!(
        "{HEAD}grain create template b1 at (0, 0, 0) m size 50 mm angles (10, 20, 30) deg kind bonded material rock bond ballast fragments 3
print \"counts\", grain.count, clump.count, ball.count, bond.count
print \"mass\", grain.mass(1)
grain create template b1 at (1, 0, 0) m size 50 mm angles (10, 20, 30) deg kind bonded material rock bond ballast
print \"cluster bonds\", grain.bonds(2)
print \"quality\", grain.sieve_size(\"b1\")
"
    );
    let out = run("fragments", &script).unwrap();
    let counts = numbers(&out, "counts");
    assert_eq!(&counts[..3], &[1.0, 3.0, 30.0], "{out}");
    let cluster = numbers(&out, "cluster bonds")[0];
    assert!(counts[3] >= 2.0 && counts[3] < cluster, "{} bonds across the cuts, {cluster} in the cluster", counts[3]);
    let mesh = TriMesh::read(mesh_path()).unwrap();
    let volume = mesh.mass_properties(1.0).unwrap().volume;
    let sieve = numbers(&out, "quality")[0];
    let expected = 2650.0 * volume * (0.05 / sieve).powi(3);
    let mass = numbers(&out, "mass")[0];
    assert!((mass - expected).abs() < 1e-5 * expected, "mass {mass} vs {expected}");
    for (tag, tail, code) in [
        ("frag_rigid", "kind rigid material rock fragments 2", "impact::arg::combination"),
        ("frag_zero", "kind bonded material rock bond ballast fragments 0", "impact::arg::range"),
        ("frag_many", "kind bonded material rock bond ballast fragments 31", "member spheres, got 31"),
    ] {
        let err = run(tag, &format!("{HEAD}grain create template b1 at (0, 0, 0) m size 40 mm {tail}\n")).unwrap_err();
        assert!(err.contains(code), "{tag}: {err}");
    }
}

/// `grain template ... fill_volume 1` grows the fill to the mesh's volume (the union of the
/// spheres against the mesh's divergence-theorem volume, as `sample generate` grows its fills);
/// out of (0, 2] it is refused at its key.
#[test]
fn a_grain_template_grown_to_the_mesh_volume() {
    let grown = "grain template g mesh \"ballast_01.obj\" spheres 10 min_radius 2 mm fill_volume 1\n\
                 grain template i mesh \"ballast_01.obj\" spheres 10 min_radius 2 mm\n\
                 print \"grown and inscribed\", grain.volume_ratio(\"g\"), grain.volume_ratio(\"i\")\n";
    let out = run("grown", grown).unwrap();
    let r = numbers(&out, "grown and inscribed");
    assert!((r[0] - 1.0).abs() < 5e-3, "grown to {} of the mesh's volume", r[0]);
    assert!(r[1] < 0.9, "the inscribed fill holds {}", r[1]);
    let err = run("grown_bad", "grain template g mesh \"ballast_01.obj\" spheres 10 min_radius 2 mm fill_volume 3\n")
        .unwrap_err();
    assert!(err.contains("impact::arg::range") && err.contains("fill volume"), "{err}");
}

/// The crushing example (bonds breaking, `bond_break` callbacks, /bonds/breaks) gives
/// bitwise-identical datasets for 1, 2 and 4 threads.
#[test]
fn crushing_example_does_not_depend_on_the_thread_count() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let run = |threads: usize| {
        let out = std::env::temp_dir().join(format!("impact-crush-{}-{threads}.h5", std::process::id()));
        let opts = RunOptions {
            script: root.join("examples/grains/crush.impact"),
            output: Some(out.clone()),
            threads: Some(threads),
            seed: None,
            command_line: String::new(),
            params: Vec::new(),
        };
        app::run(&opts, Sink::Capture(Capture::default())).unwrap();
        let data = impact::output::read_datasets(&out).unwrap();
        data.into_iter().map(|(k, v)| (k, v.into_iter().map(f64::to_bits).collect::<Vec<u64>>())).collect::<Vec<_>>()
    };
    let one = run(1);
    let breaks = one.iter().find(|(k, _)| k.ends_with("bonds/breaks/mode")).map_or(0, |(_, v)| v.len());
    assert!(breaks > 10, "the example must break bonds: {breaks}");
    assert!(one == run(2), "2 threads differ from 1");
    assert!(one == run(4), "4 threads differ from 1");
}

/// `bond group` bonds the touching pair of three spheres (the third is 3 mm away); pulled apart
/// at 0.5 m/s the bond breaks in tension at the first step where its normal stress
/// kn_b * du (du = 0.5 m/s * n * 1e-8 s) reaches the tensile strength 0.99e5 Pa: n = 20
/// (19 steps give 0.95e5 Pa). The `bond_break` callback gets the ids, grain 0 and the mode;
/// /bonds/breaks holds the row with the contact point midway between the surfaces.
#[test]
fn bond_group_break_fires_the_event_and_is_written() {
    let script = r#"
material m density 1e12 kg/m^3 kn 1e6 N/m ks 1e6 N/m friction 0.5
bond property b kn 1e12 Pa/m ks 1e12 Pa/m tensile 0.99e5 Pa cohesion 1e9 Pa multiplier 0.5
ball create position (0, 0, 0) m radius 1 mm material m
ball create position (2, 0, 0) mm radius 1 mm material m velocity (0.5, 0, 0) m/s
ball create position (0, 5, 0) mm radius 1 mm material m velocity (-0.5, 0, 0) m/s
bond group from 1 to 3 bond b
print "bonds", bond.count
fun on_break(a, b, mode, grain)
  print "break", a, b, grain, mode, mech.step
endfun
on bond_break call on_break
timestep fix 1e-8 s
cycle 40
print "broken", bond.broken
"#;
    let dir = std::env::temp_dir().join(format!("impact-grains-group-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("main.impact"), script).unwrap();
    let capture = Capture::default();
    let opts = RunOptions {
        script: dir.join("main.impact"),
        output: Some(dir.join("out.h5")),
        threads: Some(1),
        seed: None,
        command_line: String::new(),
        params: Vec::new(),
    };
    app::run(&opts, Sink::Capture(capture.clone())).unwrap();
    let out = capture.text();
    assert_eq!(numbers(&out, "bonds"), vec![1.0], "{out}");
    let line = out.lines().find(|l| l.starts_with("break")).unwrap_or_else(|| panic!("{out}"));
    assert!(line.contains("tension"), "{line}");
    assert_eq!(numbers(line, "break"), vec![1.0, 2.0, 0.0, 20.0], "{line}");
    assert_eq!(numbers(&out, "broken"), vec![1.0]);
    let data = impact::output::read_datasets(&dir.join("out.h5")).unwrap();
    let get = |name: &str| data.iter().find(|(k, _)| k.ends_with(name)).map(|(_, v)| v.clone()).unwrap();
    assert_eq!(get("bonds/breaks/mode"), vec![1.0]);
    assert_eq!(get("bonds/breaks/sphere_1"), vec![1.0]);
    assert_eq!(get("bonds/breaks/sphere_2"), vec![2.0]);
    assert_eq!(get("bonds/breaks/grain"), vec![0.0]);
    let x = get("bonds/breaks/x")[0];
    assert!((x - (1e-3 + 0.5 * 20.0 * 0.5e-8)).abs() < 1e-12, "contact point x {x}");
    assert!((get("bonds/breaks/time")[0] - 20e-8).abs() < 1e-15);
}

/// Regression: a `bond_break` callback that itself runs `cycle` (whose flush empties the
/// session's pending breakages) while two bonds broke in the same step; both callbacks run
/// and both breakages reach /bonds/breaks.
#[test]
fn bond_break_callback_may_cycle() {
    let script = r#"
material m density 1e12 kg/m^3 kn 1e6 N/m ks 1e6 N/m friction 0.5
bond property b kn 1e12 Pa/m ks 1e12 Pa/m tensile 0.99e5 Pa cohesion 1e9 Pa multiplier 0.5
ball create position (0, 0, 0) m radius 1 mm material m velocity (-0.25, 0, 0) m/s
ball create position (2, 0, 0) mm radius 1 mm material m velocity (0.25, 0, 0) m/s
ball create position (0, 0, 10) mm radius 1 mm material m velocity (-0.25, 0, 0) m/s
ball create position (2, 0, 10) mm radius 1 mm material m velocity (0.25, 0, 0) m/s
bond group from 1 to 4 bond b
calls = 0
fun on_break(a, b, mode, grain)
  global calls
  calls = calls + 1
  cycle 1
endfun
on bond_break call on_break
timestep fix 1e-8 s
cycle 30
print "calls", calls, bond.broken
"#;
    let out = run("nested", script).unwrap();
    assert_eq!(numbers(&out, "calls"), vec![2.0, 2.0], "{out}");
    let dir = std::env::temp_dir().join(format!("impact-grains-nested-{}", std::process::id()));
    let data = impact::output::read_datasets(&dir.join("out.h5")).unwrap();
    let modes = data.iter().find(|(k, _)| k.ends_with("bonds/breaks/mode")).map(|(_, v)| v.clone()).unwrap();
    assert_eq!(modes, vec![1.0, 1.0]);
}
