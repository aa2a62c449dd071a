//! Runs the settle benchmark without the CLI: `settle FILE STEPS THREADS [hertz|linear]`.

use impact_dem::bench::{BenchModel, BenchOptions, run_settle};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map(String::as_str).unwrap_or("../shared/bench/packing_10k.data");
    let steps: u64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(20_000);
    let threads: usize = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(1);
    let model = match args.get(4).map(String::as_str) {
        Some("linear") => BenchModel::Linear,
        _ => BenchModel::Hertz,
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let mut opts = BenchOptions { steps, model, ..Default::default() };
    if let Some(skin) = args.get(5) {
        opts.skin = skin.parse()?;
    }
    let r = pool.install(|| run_settle(path, &opts))?;
    println!(
        "steps {} spheres {} threads {} time {:.3} s contacts {} wall-contacts {} candidates {} ke {:.6e} J rke {:.6e} J",
        r.steps,
        r.spheres,
        r.threads,
        r.wall_time,
        r.pair_contacts,
        r.wall_contacts,
        r.neighbour_pairs,
        r.kinetic_translational,
        r.kinetic_rotational
    );
    // Every digit, to compare two builds bit for bit.
    println!("exact ke {:e} J rke {:e} J", r.kinetic_translational, r.kinetic_rotational);
    println!("sphere-steps/s: {:.4e} (process cpu {:.2} s)", r.sphere_steps_per_s, process_cpu());
    if let Some(t) = impact_dem::stage_timers::report() {
        println!("stage thread-CPU: {t}");
    }
    Ok(())
}

/// User + system CPU time of the process [s] (Linux /proc, 0 elsewhere).
fn process_cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |k: usize| f.get(k).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}
