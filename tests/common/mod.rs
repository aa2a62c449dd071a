//! Test harness shared by the script-driven integration tests: run a script from a scratch
//! directory and get what it printed.

use impact::app::{self, Capture, RunOptions, Sink};

/// Writes `files` (name, text) into a fresh directory named after `suite` and `tag`, runs
/// `main.impact` from there on one thread and returns what it printed, or the rendered error.
pub fn run_files(suite: &str, tag: &str, files: &[(&str, &str)]) -> Result<String, String> {
    let dir = std::env::temp_dir().join(format!("impact-{suite}-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let capture = Capture::default();
    let opts = RunOptions {
        script: dir.join("main.impact"),
        output: Some(dir.join("out.h5")),
        threads: Some(1),
        seed: None,
        command_line: String::new(),
        params: Vec::new(),
    };
    match app::run(&opts, Sink::Capture(capture.clone())) {
        Ok(_) => Ok(capture.text()),
        Err(app::RunError::Script(s)) => Err(s.render_plain(100)),
        Err(other) => Err(other.to_string()),
    }
}
