//! The same script and seed give bitwise-identical HDF5 datasets for 1, 2 and 4 threads.

mod common;

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

fn run(threads: usize, seed: Option<u64>) -> Vec<(String, Vec<u64>)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // Tests run concurrently: every run gets its own file.
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let k = RUNS.fetch_add(1, Ordering::Relaxed);
    let out = std::env::temp_dir().join(format!("impact-det-{}-{k}.h5", std::process::id()));
    common::run_script(&root.join("examples/dem/settle.impact"), &out, threads, seed).unwrap();
    common::bits(&out)
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let one = run(1, None);
    assert!(
        one.iter().any(|(k, v)| k.contains("histories/ke/value") && v.len() > 10),
        "{:?}",
        one.iter().map(|x| &x.0).collect::<Vec<_>>()
    );
    assert_eq!(one, run(2, None), "2 threads differ from 1");
    assert_eq!(one, run(4, None), "4 threads differ from 1");
}

#[test]
fn the_seed_changes_the_packing() {
    // Guards the test above against a scene that ignores its random input.
    assert_ne!(run(1, None), run(1, Some(12345)));
}
