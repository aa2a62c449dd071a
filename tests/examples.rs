//! Golden tests: every script under examples/ runs, and what it printed plus the digest of its
//! HDF5 results is compared with the stored snapshot in tests/snapshots/. A script opts out
//! with a line starting `; golden: skip`, a reason may follow (long runs, e.g. the full paper cases).
//! Hidden files (a name starting with `.`) are scratch copies and are left out.

use impact::app::{self, Capture, RunOptions, Sink};
use std::path::{Path, PathBuf};

fn scripts(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            scripts(&p, out);
        } else if p.extension().is_some_and(|e| e == "impact")
            // Hidden files are the scripts' scratch copies (scripts/bench-sample.sh,
            // scripts/scatter-drop.sh), not examples.
            && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'))
        {
            out.push(p);
        }
    }
}

#[test]
fn every_example_matches_its_golden_output() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut all = Vec::new();
    scripts(&root.join("examples"), &mut all);
    assert!(!all.is_empty(), "no examples found");
    let tmp = std::env::temp_dir().join(format!("impact-golden-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut ran = 0;
    for script in &all {
        let text = std::fs::read_to_string(script).unwrap();
        // The directive may carry its reason on the same line: `; golden: skip (why)`.
        if text.lines().any(|l| l.trim_start().starts_with("; golden: skip")) {
            continue;
        }
        let rel = script.strip_prefix(root.join("examples")).unwrap();
        let name = rel.with_extension("").to_string_lossy().replace(['/', '\\'], "__");
        let output = tmp.join(format!("{name}.h5"));
        let capture = Capture::default();
        let opts = RunOptions {
            script: script.clone(),
            output: Some(output.clone()),
            threads: Some(1),
            seed: None,
            command_line: String::new(),
            params: Vec::new(),
        };
        if let Err(e) = app::run(&opts, Sink::Capture(capture.clone())) {
            let rendered = match &e {
                app::RunError::Script(s) => s.render_plain(100),
                other => other.to_string(),
            };
            panic!("example {} failed:\n{rendered}", rel.display());
        }
        let digest = impact::output::digest(&output).unwrap();
        let snapshot = format!("--- printed ---\n{}--- results ---\n{digest}", capture.text());
        insta::assert_snapshot!(name, snapshot);
        ran += 1;
    }
    assert!(ran > 0, "every example opted out");
}
