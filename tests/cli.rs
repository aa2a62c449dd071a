//! The `impact` binary as a user meets it: exit codes, messages, files left behind.

use std::path::PathBuf;
use std::process::Command;

fn impact() -> Command {
    Command::new(env!("CARGO_BIN_EXE_impact"))
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn version_names_the_program() {
    let out = impact().arg("--version").output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("impact "));
}

#[test]
fn commands_lists_the_engine_vocabulary() {
    let out = impact().arg("commands").output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    for word in
        ["ball generate box", "wall plane", "cycle", "solve", "history", "material", "mech.time", "energy.kinetic"]
    {
        assert!(text.contains(word), "`impact commands` lacks {word}");
    }
}

#[test]
fn check_exits_0_on_a_clean_script_and_1_with_every_diagnostic() {
    let good = scratch("good.impact", "material m density 2500 kg/m^3 kn 1e6 N/m\nprint 1 m\n");
    assert!(impact().arg("check").arg(&good).status().unwrap().success());
    let bad = scratch("bad.impact", "material m kn 5 kPa\nball creat radius 1 mm\n");
    let out = impact().arg("check").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("impact::unit::mismatch"), "{err}");
    assert!(err.contains("stiffness"), "the expected dimension is named: {err}");
    assert!(err.contains("ball create"), "did-you-mean for the misspelt command: {err}");
}

#[test]
fn a_run_that_fails_midway_keeps_what_it_recorded() {
    let script = scratch(
        "fails.impact",
        "material m density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m\n\
         wall plane origin (0 m, 0 m, 0 m) normal (0, 0, 1) material m\n\
         ball create position (0 m, 0 m, 0.01 m) radius 5 mm material m\n\
         gravity (0 m/s^2, 0 m/s^2, -9.81 m/s^2)\n\
         timestep fix 1e-5 s\n\
         history z z(ball.pos(1)) every 10\n\
         cycle 200\n\
         timestep fix 1 s\n\
         cycle 10\n",
    );
    let out_h5 = script.with_extension("h5");
    let out = impact().arg("run").arg(&script).arg("-o").arg(&out_h5).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("impact::engine::timestep"), "{err}");
    assert!(err.contains("fails.impact:8"), "the failing line is named: {err}");
    let dump = impact().arg("dump").arg(&out_h5).output().unwrap();
    let text = String::from_utf8_lossy(&dump.stdout);
    assert!(text.contains("/histories/z/value shape [20]"), "{text}");
    assert!(text.contains("@status = \"failed:"), "{text}");
}

#[test]
fn a_missing_script_is_an_error_not_a_panic() {
    let out = impact()
        .args(["run", "/nonexistent/x.impact", "-o"])
        .arg(std::env::temp_dir().join("never.h5"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("x.impact"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `--set NAME=VALUE` gives a `param` its value (an expression with its unit), and a value that
/// is not an expression, or no `NAME=`, is a clear error.
#[test]
fn set_gives_a_parameter_its_value() {
    let script = scratch("params.impact", "param h_d = 150 mm\nparam n = 2\nprint \"h_d\", h_d, \"n\", n\n");
    let out_file = std::env::temp_dir().join(format!("impact-cli-{}-params.h5", std::process::id()));
    let run = |sets: &[&str]| {
        let mut c = impact();
        c.arg("run").arg(&script).arg("-o").arg(&out_file);
        for s in sets {
            c.args(["--set", s]);
        }
        c.output().unwrap()
    };
    let out = run(&[]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("h_d 0.15 m n 2"), "{out:?}");
    let out = run(&["h_d=200 mm", "n=2 + 1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("h_d 0.2 m n 3"), "{out:?}");
    let out = run(&["h_d=200 furlongs"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--set h_d=200 furlongs:"), "{err}");
    let out = run(&["h_d"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not NAME=VALUE"));
}

/// `impact dump` reads the results file of a run that is still writing it. The writer holds
/// HDF5's file lock (HDF5_USE_FILE_LOCKING, which scripts/test.sh sets for the suite, is
/// removed for both processes); a reader that took the lock too would fail with "unable to
/// lock file".
#[test]
fn dump_reads_the_file_of_a_running_run() {
    let script = scratch(
        "long.impact",
        "material m density 2500 kg/m^3 kn 1e5 N/m ks 1e5 N/m\n\
         ball create position (0 m, 0 m, 0.01 m) radius 5 mm material m\n\
         timestep fix 1e-5 s\n\
         record start 1\n\
         cycle 2000000000\n",
    );
    let out_h5 = script.with_extension("h5");
    let _ = std::fs::remove_file(&out_h5);
    let mut writer = impact()
        .arg("run")
        .arg(&script)
        .arg("-o")
        .arg(&out_h5)
        .env_remove("HDF5_USE_FILE_LOCKING")
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let waited = std::time::Instant::now();
    while !out_h5.exists() && waited.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let dump = impact().arg("dump").arg(&out_h5).env_remove("HDF5_USE_FILE_LOCKING").output().unwrap();
    let still_running = writer.try_wait().unwrap().is_none();
    let _ = writer.kill();
    let _ = writer.wait();
    assert!(still_running, "the writer ended before the reader read: the test proves nothing");
    assert!(dump.status.success(), "{}", String::from_utf8_lossy(&dump.stderr));
    assert!(String::from_utf8_lossy(&dump.stdout).contains("@status = \"running\""), "{dump:?}");
}
