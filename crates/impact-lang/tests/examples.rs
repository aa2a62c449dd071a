//! Every examples/language/*.impact script runs cleanly with only the language-level commands
//! (the scripts check their own numbers with `assert`, against the formulas in their comments).
#![allow(clippy::result_large_err)]

use impact_lang::{Interpreter, Registry, SharedBuffer, check_file};
use std::path::PathBuf;

fn examples() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/language");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/language exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "impact"))
        .collect();
    v.sort();
    v
}

fn run(path: &std::path::Path) -> String {
    let mut it = Interpreter::new(Registry::<()>::new(), ());
    let buf = SharedBuffer::new();
    it.set_output(Box::new(buf.clone()));
    if let Err(e) = it.run_file(path) {
        panic!("{} failed:\n{}", path.display(), e.render_plain(100));
    }
    buf.contents()
}

#[test]
fn all_examples_check_and_run() {
    let files = examples();
    assert!(files.len() >= 6, "found {files:?}");
    for f in &files {
        let diags = check_file(&Registry::<()>::new(), f);
        assert!(diags.is_empty(), "{}: {}", f.display(), diags.iter().map(|d| d.render_plain(100)).collect::<String>());
        let out = run(f);
        // Golden output: any change in what an example prints shows up as a snapshot diff.
        let name = f.file_stem().and_then(|s| s.to_str()).unwrap_or("example").to_string();
        insta::assert_snapshot!(format!("example_{name}"), out);
    }
}

fn example(name: &str) -> String {
    run(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/language").join(name))
}

/// v = sqrt(2 g h) = sqrt(2 * 9.81 * 0.15) = 1.715517 m/s (free fall), printed to 6 digits.
#[test]
fn units_example_prints_si() {
    let out = example("units.impact");
    assert!(out.contains("drop height 0.15 m\n"), "{out}");
    assert!(out.contains("impact speed 1.71552 m/s\n"), "{out}");
    assert!(out.contains("bond stiffness 484000000000 Pa/m\n"), "{out}");
    assert!(out.contains("friction angle 0.680678 = 39 deg\n"), "{out}");
}

/// Sums checked by hand: 1+3+5+7+9 = 25; 100 mm + 4 * 25 mm stops at 200 mm.
#[test]
fn control_flow_example() {
    let out = example("control_flow.impact");
    assert!(out.contains("sum of odd numbers below 10 25\n"), "{out}");
    assert!(out.contains("countdown 10\ncountdown 5\ncountdown 0\n"), "{out}");
    assert!(out.contains("ordinary drops 9\n"), "{out}");
}

/// 10! = 3628800; `global` lets a function count three calls; `on end` runs last.
#[test]
fn functions_example() {
    let out = example("functions.impact");
    assert!(out.contains("10! = 3628800\n"), "{out}");
    assert!(out.contains("drops recorded 3\n"), "{out}");
    assert!(out.ends_with("summary: drops = 3\n"), "{out}");
    assert!(out.contains("and h is still 1 m\n"), "{out}");
}

#[test]
fn include_example_uses_common() {
    let out = example("include.impact");
    // E = m g h = 590 * 9.81 * 0.05 = 289.395 J for the first drop.
    assert!(out.contains("energy 289.395 J\n"), "{out}");
}
