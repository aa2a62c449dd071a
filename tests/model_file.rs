//! `model save` / `model restore`: a run that restores a saved model and steps on gives bitwise
//! the numbers of the run that saved it and stepped on (ARCHITECTURE.md, "The save/restore
//! golden"), at another thread count, for breakable bonded fragments and for the coupled drop
//! test with its drop series; bad model files and a restore after drops get clear errors.

mod common;

use common::Bits as Data;
use impact::output::model_file::{self, ModelInfo};
use std::path::{Path, PathBuf};

fn scratch(tag: &str) -> PathBuf {
    common::scratch_dir("model-file", tag)
}

/// Runs `text` as `dir/name` at `threads`; the datasets and the printed text, or the error
/// rendered (with `dir` written as `<dir>`).
fn run(dir: &Path, name: &str, text: &str, threads: usize) -> Result<(Data, String), String> {
    let script = dir.join(name);
    std::fs::write(&script, text).unwrap();
    let out = dir.join(format!("{name}.h5"));
    let printed =
        common::run_script(&script, &out, threads, None).map_err(|e| e.replace(&dir.display().to_string(), "<dir>"))?;
    Ok((common::bits(&out), printed))
}

/// The datasets of `d` under `group` (e.g. "/drops/"), by name.
fn under<'a>(d: &'a Data, group: &str) -> Vec<&'a (String, Vec<u64>)> {
    d.iter().filter(|(k, _)| k.contains(group)).collect()
}

fn values(d: &Data, name: &str) -> Vec<f64> {
    let (_, v) = d.iter().find(|(k, _)| k.ends_with(name)).unwrap_or_else(|| panic!("no dataset {name}"));
    v.iter().map(|&b| f64::from_bits(b)).collect()
}

/// The quick example's grains (89, coupled_sample.h5) as 2 bonded fragments each in a mould,
/// bonds weak enough (70 kPa) that some break before the save and some after, as the grains settle.
fn fragments_head(dir: &Path) -> String {
    let sample = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/quick/coupled_sample.h5");
    std::fs::copy(sample, dir.join("s.h5")).unwrap();
    "set seed 3
material ballast density 2700 kg/m^3 kn 0.52e8 N/m ks 0.26e8 N/m friction 0.85 damping 0.7 rolling_friction 0.1 rolling_damping 0.3
gravity (0, 0, -9.81) m/s^2
bond property pb kn 4.84e8 kPa/m ks 4.84e8 kPa/m tensile 70 kPa cohesion 70 kPa multiplier 0.5
sample load \"s.h5\" material ballast kind bonded bond pb fragments 2
wall plane origin (0, 0, 0) m normal (0, 0, 1) material ballast name floor
wall cylinder base (0, 0, 0) radius 149 mm material ballast
timestep auto safety 0.8
cycle 400
"
    .to_string()
}

/// After the save point: more steps, with histories and records that a restored run must
/// reproduce bit for bit, and a snapshot of every sphere.
const FRAGMENTS_TAIL: &str = "history ke energy.kinetic every 25
history bond energy.bond every 25
cycle 600
snapshot
record broken bond.broken
record error energy.error
record work energy.work
record step mech.step
";

#[test]
fn restored_bonded_fragments_step_bit_for_bit_as_the_saved_ones() {
    let dir = scratch("fragments");
    let head = fragments_head(&dir);
    let (whole, _) = run(&dir, "whole.impact", &format!("{head}{FRAGMENTS_TAIL}"), 1).unwrap();
    let (_, saved) = run(&dir, "save.impact", &format!("{head}model save \"m.h5\"\n"), 1).unwrap();
    assert!(saved.contains("model: saved to m.h5 (time ") && saved.contains("step 400, 0 drops)"), "{saved}");
    let (restored, text) =
        run(&dir, "restore.impact", &format!("model restore \"m.h5\"\n{FRAGMENTS_TAIL}"), 2).unwrap();
    assert!(text.contains("model: restored m.h5"), "{text}");
    // Guards against comparing two empty runs: the snapshot, the histories and some breaks
    // after the save are there.
    let broken = values(&whole, "/records/broken")[0];
    let saved_breaks = values(&whole, "/bonds/breaks/time").iter().filter(|&&t| t > 0.0).count();
    assert!(broken > 0.0 && saved_breaks > 0, "no bond broke: {broken}");
    assert!(values(&whole, "/histories/ke/value").len() >= 24);
    assert_eq!(values(&whole, "/records/step")[0], 1000.0);
    for group in ["/snapshots/", "/histories/", "/records/"] {
        let (a, b) = (under(&whole, group), under(&restored, group));
        assert!(!a.is_empty(), "{group}");
        assert_eq!(a, b, "{group}: the restored run differs from the run that never saved");
    }
    // The breaks after the save: the restored run's are the whole run's last ones.
    let (t_whole, t_rest) = (values(&whole, "/bonds/breaks/time"), values(&restored, "/bonds/breaks/time"));
    assert!(!t_rest.is_empty() && t_rest.len() < t_whole.len());
    assert_eq!(t_whole[t_whole.len() - t_rest.len()..], t_rest[..]);
}

/// The quick coupled example (zones, membrane, plate, hammer): drop 1, a save in the
/// `drop_end` callback, then a run that restores it and drops once more gives the
/// uninterrupted two-drop run's `/drops/` (the saved drop written first) and records, bit for
/// bit, at another thread count.
#[test]
fn a_restored_drop_series_continues_the_saved_one() {
    let dir = scratch("drops");
    let quick = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/quick");
    for f in ["common.impact", "coupled_sample.h5", "hammer_face.obj"] {
        std::fs::copy(quick.join(f), dir.join(f)).unwrap();
    }
    let main = std::fs::read_to_string(quick.join("with_mat.impact")).unwrap();
    let common = std::fs::read_to_string(quick.join("common.impact")).unwrap();
    assert!(main.contains("include \"common.impact\"") && common.contains("loop k (1, n_drops)\n"));
    let (whole, _) = run(&dir, "whole.impact", &main, 1).unwrap();
    let saving = main.replace(
        "include \"common.impact\"",
        "on drop_end call save_model\nfun save_model(k)\n  model save \"m\" + str(k) + \".h5\"\nendfun\ninclude \"common.impact\"",
    );
    std::fs::write(dir.join("one.impact"), common.replace("loop k (1, n_drops)\n", "loop k (1, 1)\n")).unwrap();
    let saving = saving.replace("include \"common.impact\"", "include \"one.impact\"");
    let (_, text) = run(&dir, "save.impact", &saving, 2).unwrap();
    assert!(text.contains("model: saved to m1.h5") && text.contains("1 drop)"), "{text}");
    // The restoring script: the probes, callbacks and the loop of the drops left; the drop
    // height and count come with the model.
    let series = &common[common.find("drop probe").unwrap()..];
    let resume = format!(
        "global h_d, n_drops\nmodel restore \"m1.h5\"\n{}",
        series.replace("loop k (1, n_drops)", "loop k (drop.count + 1, n_drops)")
    );
    let (restored, text) = run(&dir, "restore.impact", &resume, 1).unwrap();
    assert!(text.contains("model: restored m1.h5") && text.contains("drop 2 settlement"), "{text}");
    let drops = under(&whole, "/drops/");
    assert!(drops.len() >= 20 && drops.iter().all(|(_, v)| v.len() == 2), "{drops:?}");
    assert_eq!(drops, under(&restored, "/drops/"), "/drops/ of the restored run");
    assert_eq!(under(&whole, "/records/"), under(&restored, "/records/"), "records of the restored run");
}

#[test]
fn a_missing_model_file_is_named() {
    let dir = scratch("missing");
    let e = run(&dir, "main.impact", "model restore \"nowhere.h5\"\n", 1).unwrap_err();
    assert!(e.contains("impact::model::file") && e.contains("nowhere.h5"), "{e}");
    insta::assert_snapshot!("missing_model_file", e);
}

#[test]
fn a_results_file_is_not_a_model_file() {
    let dir = scratch("results");
    run(&dir, "first.impact", "record x 1\n", 1).unwrap();
    let e = run(&dir, "main.impact", "model restore \"first.impact.h5\"\n", 1).unwrap_err();
    insta::assert_snapshot!("results_file_as_model_file", e);
}

/// A model file of another layout version, and one whose state does not decode (a build with
/// other fields), are refused with the reason, not misread.
#[test]
fn another_builds_model_file_is_refused() {
    let dir = scratch("layout");
    let info = ModelInfo { time: 0.0, steps: 0, drops: 0 };
    model_file::write(&dir.join("garbage.h5"), &[7u8; 64], &info, "").unwrap();
    let e = run(&dir, "main.impact", "model restore \"garbage.h5\"\n", 1).unwrap_err();
    let flat: String = e.split_whitespace().filter(|w| *w != "│").collect::<Vec<_>>().join(" ");
    assert!(flat.contains("does not decode") || flat.contains("bytes left"), "{e}");
    insta::assert_snapshot!("undecodable_model_file", e);
    run(&dir, "save.impact", "model save \"m.h5\"\n", 1).unwrap();
    {
        let f = hdf5::File::open_rw(dir.join("m.h5")).unwrap();
        let v: hdf5::types::VarLenUnicode = "0".parse().unwrap();
        f.attr("format_version").unwrap().write_scalar(&v).unwrap();
    }
    let e = run(&dir, "main.impact", "model restore \"m.h5\"\n", 1).unwrap_err();
    assert!(e.contains("impact::model::file") && e.contains("layout version `0`"), "{e}");
    insta::assert_snapshot!("other_layout_version", e);
}

/// A restore after the run's own drops would splice two drop series: refused.
#[test]
fn a_restore_after_drops_is_refused() {
    let dir = scratch("after-drops");
    std::fs::write(dir.join("face.obj"), "v -0.2 -0.2 0\nv 0.2 -0.2 0\nv 0.2 0.2 0\nv -0.2 0.2 0\nf 1 2 3\nf 1 3 4\n")
        .unwrap();
    let scene = "gravity (0, 0, -9.81) m/s^2
material stiff density 19099 kg/m^3 kn 1e9 N/m ks 1e9 N/m friction 0.5 damping 0.7
material soft density 2500 kg/m^3 kn 1e6 N/m ks 1e6 N/m friction 0.5 damping 0.7
wall plane origin (0, 0, 0) normal (0, 0, 1) material soft name floor
ball create position (0.3, 0, 0.01) m radius 10 mm material soft
clump create centres [(0, 0, 0) m] radii [50 mm] position (0 m, 0 m, 50 mm) material stiff name plate
timestep auto safety 0.2
solve ratio 1e-4 max_steps 100000
top = z(body.pos(\"plate\")) + 50 mm
body create hammer mass 10 kg inertia (1, 1, 1) kg*m^2 position (0 m, 0 m, top) mesh \"face.obj\" material soft vertical_only damping 0.7
model save \"m.h5\"
drop hammer hammer plate plate height 10 mm time 5 ms
model restore \"m.h5\"
";
    let e = run(&dir, "main.impact", scene, 1).unwrap_err();
    assert!(e.contains("impact::model::after_drops"), "{e}");
    insta::assert_snapshot!("restore_after_drops", e);
}

/// `impact dump` shows a model file's attributes by their stored types: the model time as the
/// float it is (HDF5 would convert it to the integer 0 if read as one).
#[test]
fn a_model_files_time_dumps_as_a_float() {
    let dir = scratch("dump");
    let info = ModelInfo { time: 0.15, steps: 148_837, drops: 1 };
    model_file::write(&dir.join("m.h5"), &[1, 2, 3], &info, "").unwrap();
    // Written beside the target and renamed over it: a second save replaces the first, and
    // no partial file is left.
    model_file::write(&dir.join("m.h5"), &[1, 2, 3], &ModelInfo { time: 1.0, ..info }, "").unwrap();
    model_file::write(&dir.join("m.h5"), &[1, 2, 3], &info, "").unwrap();
    assert!(!dir.join("m.h5.partial").exists());
    assert!(model_file::write(&dir.join("no/such/dir/m.h5"), &[1], &info, "").is_err());
    let text = impact::output::digest(&dir.join("m.h5")).unwrap_or_else(|e| panic!("{e}"));
    assert!(text.contains("/ @time = 1.50000e-1") && text.contains("/ @steps = 148837"), "{text}");
    assert!(text.contains("/ @format = \"impact-model\""), "{text}");
}

/// A restore brings back the saved variables, except a parameter given on the command line
/// (`impact run --set`): a resumed case can run more drops than the saved one planned.
#[test]
fn a_given_parameter_keeps_its_value_through_a_restore() {
    let dir = scratch("param");
    let saving = "material m density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m\n\
                  ball create position (0 m, 0 m, 0 m) radius 5 mm material m\n\
                  n_drops = 15\nmodel save \"m.h5\"\n";
    run(&dir, "save.impact", saving, 1).unwrap();
    let resume = "global n_drops\nmodel restore \"m.h5\"\nparam n_drops = n_drops\nprint \"n_drops\", n_drops\n";
    std::fs::write(dir.join("resume.impact"), resume).unwrap();
    let resumed = |params: Vec<(String, String)>| {
        let capture = impact::app::Capture::default();
        let opts = impact::app::RunOptions {
            script: dir.join("resume.impact"),
            output: Some(dir.join("resume.h5")),
            threads: Some(1),
            seed: None,
            command_line: String::new(),
            params,
        };
        impact::app::run(&opts, impact::app::Sink::Capture(capture.clone())).map_err(|e| e.to_string()).unwrap();
        capture.text()
    };
    assert!(resumed(Vec::new()).contains("n_drops 15\n"));
    assert!(resumed(vec![("n_drops".into(), "20".into())]).contains("n_drops 20\n"));
}
