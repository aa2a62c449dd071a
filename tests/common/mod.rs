//! Test harness shared by the script-driven integration tests: fresh scratch directories, a
//! script run in-process with what it printed or its rendered error, and a results file's
//! datasets as bits. Not every test file uses every helper.
#![allow(dead_code)]

use impact::app::{self, Capture, RunOptions, Sink};
use std::path::{Path, PathBuf};

/// Datasets of a results file as bits, by name (bitwise comparisons of runs).
pub type Bits = Vec<(String, Vec<u64>)>;

/// A fresh, empty directory named after the test file (`suite`), the test (`tag`) and the
/// process.
pub fn scratch_dir(suite: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-{suite}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `script` in-process into `output` at `threads` worker threads (with the run's seed
/// `seed`, if given); what it printed, or the rendered error (script diagnostics at 100
/// columns, other failures as their message).
pub fn run_script(script: &Path, output: &Path, threads: usize, seed: Option<u64>) -> Result<String, String> {
    let capture = Capture::default();
    let opts = RunOptions {
        script: script.to_path_buf(),
        output: Some(output.to_path_buf()),
        threads: Some(threads),
        seed,
        command_line: String::new(),
        params: Vec::new(),
    };
    match app::run(&opts, Sink::Capture(capture.clone())) {
        Ok(_) => Ok(capture.text()),
        Err(app::RunError::Script(s)) => Err(s.render_plain(100)),
        Err(other) => Err(other.to_string()),
    }
}

/// Every dataset of a results file, as bits.
pub fn bits(path: &Path) -> Bits {
    let data = impact::output::read_datasets(path).unwrap();
    data.into_iter().map(|(k, v)| (k, v.into_iter().map(f64::to_bits).collect())).collect()
}

/// Writes `files` (name, text) into a fresh directory named after `suite` and `tag`, runs
/// `main.impact` from there on one thread and returns what it printed, or the rendered error.
pub fn run_files(suite: &str, tag: &str, files: &[(&str, &str)]) -> Result<String, String> {
    let dir = scratch_dir(suite, tag);
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    run_script(&dir.join("main.impact"), &dir.join("out.h5"), 1, None)
}
