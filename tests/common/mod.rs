//! Test harness shared by the script-driven integration tests: fresh scratch directories, a
//! script run in-process with what it printed or its rendered error, and a results file's
//! datasets as bits. Not every test file uses every helper.
#![allow(dead_code)]

use impact::app::{self, Capture, RunOptions, Sink};
use std::path::{Path, PathBuf};

/// Serialises a test file's tests: HDF5 opens files without close-on-exec, so a child process
/// spawned by one test (the CLI) would inherit another test's open file and its lock.
pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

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

/// A 0.4 m square face at z = 0 of its frame: the hammer face of [`hammer_scene`].
pub const FACE_OBJ: &str = "v -0.2 -0.2 0\nv 0.2 -0.2 0\nv 0.2 0.2 0\nv -0.2 0.2 0\nf 1 2 3\nf 1 3 4\n";

/// A plate (one heavy sphere of radius 50 mm, a clump named `plate`) on a floor plane, a sample
/// sphere beside it, and a vertical-only hammer (`hammer`, its face `face.obj`, [`FACE_OBJ`])
/// whose face touches the plate's top, at rest. `floor_kn` [N/m], `plate_kg` and `damping`
/// (local, of plate and hammer) are numbers; `hammer_mass` and `face_kn` are script
/// expressions (`"1 kg"`, `"face_kn"`), so a scene can take them from `param`s.
pub fn hammer_scene(floor_kn: f64, plate_kg: f64, hammer_mass: &str, face_kn: &str, damping: f64) -> String {
    let r = 0.05;
    let density = plate_kg / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
    format!(
        "gravity (0, 0, -9.81) m/s^2
material stiff density {density} kg/m^3 kn 1e9 N/m ks 1e9 N/m friction 0.5 damping {damping}
material floor density 1000 kg/m^3 kn {floor_kn} N/m ks {floor_kn} N/m friction 0.5
material face density 1000 kg/m^3 kn {face_kn} ks {face_kn} friction 0.5
material sample density 2500 kg/m^3 kn 1e6 N/m ks 1e6 N/m friction 0.5 damping 0.7
wall plane origin (0, 0, 0) normal (0, 0, 1) material floor name floor
ball create position (0.3, 0, 0.01) m radius 10 mm material sample
clump create centres [(0, 0, 0) m] radii [50 mm] position (0 m, 0 m, 50 mm) material stiff name plate
timestep auto safety 0.2
solve ratio 1e-6 max_steps 400000
top = z(body.pos(\"plate\")) + 50 mm
body create hammer mass {hammer_mass} inertia (1, 1, 1) kg*m^2 position (0 m, 0 m, top) mesh \"face.obj\" material face vertical_only damping {damping}
"
    )
}
