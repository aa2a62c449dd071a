//! `sample save` / `sample load`: a run that loads a saved sample gives bitwise the same
//! results as the run that generated it (the property the quick examples and the
//! discrepancy workflow rely on), and bad sample files get clear errors.

mod common;

use std::path::{Path, PathBuf};

/// A small sample (30 mm-ish grains in a 50 mm mould, 1/100 of the paper's stiffness): the
/// command of both runs differs, the rest is the same.
const HEAD: &str = "set seed 5
material ballast density 2700 kg/m^3 kn 0.52e6 N/m ks 0.26e6 N/m friction 0.85 damping 0.7
gravity (0, 0, -9.81) m/s^2
sieve small sizes [19 mm, 26.5 mm] passing [0, 100]
";

/// After the sample: walls, a generation command (draws the next seed), a short run, a
/// snapshot (positions, velocities, contact forces).
const TAIL: &str = "wall plane origin (0, 0, 0) normal (0, 0, 1) material ballast name floor
wall cylinder base (0, 0, 0) radius 50 mm material ballast
ball generate box from (-20, -20, 120) mm to (20, 20, 160) mm count 5 radius 4 mm material ballast
timestep auto safety 0.3
history ke energy.kinetic every 50
cycle 1500
snapshot
record void_ratio sample.void_ratio
";

fn meshes() -> String {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/meshes");
    let list: Vec<String> =
        (1..=3).map(|k| format!("\"{}\"", root.join(format!("ballast_0{k}.obj")).display())).collect();
    format!("meshes = [{}]\n", list.join(", "))
}

fn run(dir: &Path, name: &str, text: &str) -> Result<(Vec<(String, Vec<u64>)>, String), String> {
    let script = dir.join(name);
    std::fs::write(&script, text).unwrap();
    let out = dir.join(format!("{name}.h5"));
    let printed = common::run_script(&script, &out, 1, None)?;
    Ok((common::bits(&out), printed))
}

fn scratch(tag: &str) -> PathBuf {
    common::scratch_dir("sample-file", tag)
}

#[test]
fn a_loaded_sample_runs_bit_for_bit_like_the_generated_one() {
    let dir = scratch("roundtrip");
    let generate = "sample generate cylinder radius 50 mm height 60 mm void_ratio 0.9 gradation \"small\" meshes meshes spheres 4 material ballast ratio 1e-3\n";
    let gen_script = format!("{HEAD}{}{generate}sample save \"s.h5\"\n{TAIL}", meshes());
    let (made, made_text) = run(&dir, "gen.impact", &gen_script).unwrap();
    assert!(made_text.contains("saved to"), "{made_text}");
    let load_script = format!("{HEAD}sample load \"s.h5\" material ballast\n{TAIL}");
    let (loaded, load_text) = run(&dir, "load.impact", &load_script).unwrap();
    assert!(load_text.contains("loaded from"), "{load_text}");
    // Guards against comparing two empty runs: the snapshot and the history are there.
    let names: Vec<&str> = made.iter().map(|(k, _)| k.as_str()).collect();
    assert!(names.iter().any(|k| k.ends_with("snapshots/1/positions")), "{names:?}");
    assert!(made.iter().any(|(k, v)| k.ends_with("histories/ke/value") && v.len() >= 30));
    assert_eq!(made, loaded, "the loaded run differs from the generating run");
}

/// A step fraction outside (0, 1] is refused at its key, before any grain is placed.
#[test]
fn a_rest_safety_above_one_is_refused_at_its_key() {
    let dir = scratch("rest-safety");
    let generate = "sample generate cylinder radius 50 mm height 60 mm void_ratio 0.9 gradation \"small\" meshes meshes spheres 4 material ballast rest_safety 1.5\n";
    let err = run(&dir, "bad.impact", &format!("{HEAD}{}{generate}", meshes())).unwrap_err();
    assert!(err.contains("impact::arg::range") && err.contains("rest_safety 1.5"), "{err}");
    assert!(err.contains("(0, 1]") && err.contains("0.75"), "{err}");
}

#[test]
fn a_deposit_damping_of_one_is_refused_at_its_key() {
    let dir = scratch("deposit-damping");
    let generate = "sample generate cylinder radius 50 mm height 60 mm void_ratio 0.9 gradation \"small\" meshes meshes spheres 4 material ballast deposit_damping 1\n";
    let err = run(&dir, "bad.impact", &format!("{HEAD}{}{generate}", meshes())).unwrap_err();
    assert!(err.contains("impact::arg::range") && err.contains("deposit damping 1"), "{err}");
    assert!(err.contains("[0, 1)") && err.contains("0.3 g"), "{err}");
}

/// A target looser than the grains settle to under gravity cannot be reached (the platen
/// only presses): the run ends with the sample it has and a warning naming the cause.
#[test]
fn a_sample_denser_than_its_target_is_reported() {
    let dir = scratch("band");
    let generate = "sample generate cylinder radius 50 mm height 60 mm void_ratio 3 gradation \"small\" meshes meshes spheres 4 material ballast ratio 1e-3\n";
    let (_, text) = run(&dir, "dense.impact", &format!("{HEAD}{}{generate}", meshes())).unwrap();
    assert!(text.contains("warning: void ratio") && text.contains("outside the target's band 3 +- 0.02"), "{text}");
    assert!(text.contains("denser than the target") && text.contains("rolling_friction"), "{text}");
    assert!(text.contains("deposit_damping 0.7"), "{text}");
}

#[test]
fn a_missing_sample_file_is_named() {
    let dir = scratch("missing");
    let e = run(&dir, "main.impact", &format!("{HEAD}sample load \"nowhere.h5\" material ballast\n")).unwrap_err();
    assert!(e.contains("impact::sample::file") && e.contains("nowhere.h5") && e.contains("sample save"), "{e}");
}

#[test]
fn a_results_file_is_not_a_sample_file() {
    let dir = scratch("results");
    // A results file of an earlier run, given where a sample file is expected.
    run(&dir, "first.impact", &format!("{HEAD}record x 1\n")).unwrap();
    let e = run(&dir, "main.impact", &format!("{HEAD}sample load \"first.impact.h5\" material ballast\n")).unwrap_err();
    assert!(e.contains("impact::sample::file") && e.contains("not a usable sample file"), "{e}");
}

#[test]
fn save_needs_a_sample() {
    let dir = scratch("none");
    let e = run(&dir, "main.impact", &format!("{HEAD}sample save \"s.h5\"\n")).unwrap_err();
    assert!(e.contains("impact::sample::none"), "{e}");
}

/// The sample files the examples load (examples/*/..._sample.h5) are valid and hold what their
/// make_sample.impact says: each loads, and the void ratio in the session matches the file's.
#[test]
fn the_bundled_sample_files_load() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut found = 0;
    for (file, grains) in [("quick/coupled_sample.h5", 89.0), ("paper/paper_sample.h5", 797.0)] {
        let path = root.join(file);
        if !path.exists() && grains == 0.0 {
            continue; // not made yet (see examples/paper/make_sample.impact)
        }
        found += 1;
        let rec = impact::output::sample_file::read(&path).unwrap();
        let dir = scratch(&format!("bundled-{found}"));
        let script = format!(
            "{HEAD}sample load \"{}\" material ballast\nprint \"n\", sample.grains, \"e\", sample.void_ratio\n",
            path.display()
        );
        let (_, text) = run(&dir, "main.impact", &script).unwrap();
        let fields: Vec<&str> = text.lines().last().unwrap().split_whitespace().collect();
        let (n, e): (f64, f64) = (fields[1].parse().unwrap(), fields[3].parse().unwrap());
        if grains > 0.0 {
            assert_eq!(n, grains, "{file}");
        }
        assert_eq!(n as usize, rec.grains.len());
        // The session measures the void ratio from the placed spheres as the generation did.
        assert!((e - rec.void_ratio).abs() < 1e-5, "{file}: e {e} in the session, {} in the file", rec.void_ratio);
        if file.starts_with("paper") {
            // The paper's sample (issue 4): e 0.74 +- 0.02 at rest to 1e-5.
            assert!((e - 0.74).abs() < 0.02 && rec.ratio < 1e-5, "{file}: e {e}, ratio {}", rec.ratio);
        }
    }
    assert!(found >= 1);
}

/// `sample load ... kind bonded` of a sample made from `meshes` (no `grain template`s): the
/// grains become bonded clusters of the file's own member spheres at exactly the places the
/// rigid clumps put them (the snapshot's sphere centres and radii equal to 1e-12 m), each
/// grain's members joined by Table 2 parallel bonds, registered as session grains whose
/// masses the member spheres carry (the member density); as `fragments 2`, two bonded clumps a
/// grain hold the same spheres at the same places.
#[test]
fn a_sample_of_own_templates_loads_as_bonded_clusters_where_the_clumps_were() {
    let dir = scratch("bonded");
    let sample = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/quick/coupled_sample.h5");
    std::fs::copy(&sample, dir.join("s.h5")).unwrap();
    let head = "material ballast density 2700 kg/m^3 kn 0.52e8 N/m ks 0.26e8 N/m friction 0.85 damping 0.7\n\
                bond property pb kn 4.84e8 kPa/m ks 4.84e8 kPa/m tensile 842e3 kPa cohesion 842e3 kPa multiplier 0.5\n";
    let tail = "snapshot\ntotal = 0 kg\nbonds = 0\nloop k (1, grain.count)\n  total = total + grain.mass(k)\n  bonds = bonds + grain.bonds(k)\nendloop\n\
                record grains grain.count\nrecord bonds bonds\nrecord grain_mass total\nrecord sphere_mass ball.total_mass\n";
    let (rigid, _) =
        run(&dir, "rigid.impact", &format!("{head}sample load \"s.h5\" material ballast\n{tail}")).unwrap();
    let (bonded, _) =
        run(&dir, "bonded.impact", &format!("{head}sample load \"s.h5\" material ballast kind bonded bond pb\n{tail}"))
            .unwrap();
    let get = |d: &[(String, Vec<u64>)], name: &str| -> Vec<f64> {
        d.iter()
            .find(|(k, _)| k.ends_with(name))
            .unwrap_or_else(|| panic!("no dataset {name}"))
            .1
            .iter()
            .map(|&b| f64::from_bits(b))
            .collect()
    };
    for name in ["positions", "radii"] {
        let (a, b) = (get(&rigid, name), get(&bonded, name));
        assert_eq!(a.len(), b.len(), "{name}: same number of spheres");
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-12, "{name}: members moved by {worst:e} m");
    }
    let grains = get(&bonded, "/records/grains")[0];
    let bonds = get(&bonded, "/records/bonds")[0];
    eprintln!("{grains} grains, {bonds} bonds");
    assert_eq!(grains, 89.0, "every grain of the file is a session grain");
    assert!(bonds >= grains, "at least a bond a grain ({bonds} bonds, {grains} grains)");
    let (gm, sm) = (get(&bonded, "/records/grain_mass")[0], get(&bonded, "/records/sphere_mass")[0]);
    assert!((gm - sm).abs() < 1e-9 * gm, "grain masses {gm} kg, member spheres {sm} kg");

    // `fragments 2`: the same spheres at the same places (numbered fragment by fragment, so
    // compared as sorted (x, y, z, r) rows), two rigid clumps a grain bonded across the cut,
    // the grains' mesh masses as before.
    let fragments = format!("{head}sample load \"s.h5\" material ballast kind bonded bond pb fragments 2\n{tail}");
    let (frag, _) = run(&dir, "fragments.impact", &(fragments + "record clumps clump.count\n")).unwrap();
    let rows = |d: &[(String, Vec<u64>)]| -> Vec<[f64; 4]> {
        let (p, r) = (get(d, "positions"), get(d, "radii"));
        let mut v: Vec<[f64; 4]> =
            r.iter().enumerate().map(|(k, &r)| [p[3 * k], p[3 * k + 1], p[3 * k + 2], r]).collect();
        v.sort_by(|a, b| {
            a.iter().zip(b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
        });
        v
    };
    let (a, b) = (rows(&rigid), rows(&frag));
    assert_eq!(a.len(), b.len(), "same number of spheres");
    let worst = a.iter().zip(&b).flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (u - v).abs())).fold(0.0, f64::max);
    assert!(worst < 1e-12, "fragment members moved by {worst:e} m");
    assert_eq!(get(&frag, "/records/grains")[0], 89.0);
    assert_eq!(get(&frag, "/records/clumps")[0], 2.0 * 89.0, "two clumps a grain");
    let frag_bonds = get(&frag, "/records/bonds")[0];
    assert!(frag_bonds >= grains && frag_bonds < bonds, "{frag_bonds} bonds across the cuts, {bonds} in the clusters");
    let fm = get(&frag, "/records/grain_mass")[0];
    assert!((fm - gm).abs() < 1e-12 * gm, "grain masses {fm} kg as fragments, {gm} kg as clusters");
}

/// `fill_volume 1` grows each grain's spheres to its mesh's volume, so the void ratio counted on
/// the spheres' union equals the one counted on the meshes (to the union quadrature's 1e-3 of
/// the volume); the inscribed 4-sphere fill leaves the spheres far looser than the meshes. Out
/// of (0, 2] it is refused at its key.
#[test]
fn a_fill_grown_to_the_mesh_volume_packs_the_spheres_as_the_meshes() {
    let dir = scratch("fill-volume");
    let e = |text: &str| -> (f64, f64) {
        let line = text.lines().find(|l| l.contains("over the spheres' volume")).unwrap_or_else(|| panic!("{text}"));
        let num = |after: &str| -> f64 {
            let rest = &line[line.find(after).unwrap() + after.len()..];
            rest.split(|c: char| !(c.is_ascii_digit() || c == '.')).find(|t| !t.is_empty()).unwrap().parse().unwrap()
        };
        (num("void ratio "), num("; "))
    };
    let generate = |extra: &str| {
        format!(
            "{HEAD}{}sample generate cylinder radius 50 mm height 60 mm void_ratio 1.1 gradation \"small\" meshes meshes spheres 4 {extra} material ballast ratio 1e-3\n",
            meshes()
        )
    };
    let (_, grown) = run(&dir, "grown.impact", &generate("fill_volume 1")).unwrap();
    let (mesh_e, sphere_e) = e(&grown);
    assert!((sphere_e - mesh_e).abs() <= 0.01, "e {mesh_e} on the meshes, {sphere_e} on the spheres: {grown}");
    let (_, inscribed) = run(&dir, "inscribed.impact", &generate("")).unwrap();
    let (mesh_e, sphere_e) = e(&inscribed);
    assert!(sphere_e > mesh_e + 0.3, "e {mesh_e} on the meshes, {sphere_e} on the spheres: {inscribed}");
    let err = run(&dir, "bad.impact", &generate("fill_volume 3")).unwrap_err();
    assert!(err.contains("impact::arg::range") && err.contains("fill volume"), "{err}");
    assert!(err.contains("(0, 2]") && err.contains("0.7"), "{err}");
}
