//! A/B CPU time per step of two code paths on the bench state after a warm-up, alternating
//! rounds in one process (thread CPU time, so other load on the machine matters less):
//! `kernel_ab FILE WARMUP_STEPS STEPS_PER_ROUND ROUNDS THREADS [pairs|isa] [hertz|linear]`.
//! `pairs` (default): A = touching search + lane kernel, B = one-pair reference kernel;
//! `isa`: A = AVX2 code, B = baseline x86-64 code. Both pairs give identical results.

use impact_dem::bench::{BenchModel, BenchOptions, build_settle_world, parse_liggghts_data};
use impact_dem::isa::{Isa, set_isa, set_reference_pair_kernel};

/// CPU time of this thread [s] (/proc/thread-self/schedstat, immune to time sharing).
fn cpu_now() -> f64 {
    let t = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    t.split_whitespace().next().and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0) * 1e-9
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let path = &a[1];
    let warm: u64 = a[2].parse()?;
    let per: u64 = a[3].parse()?;
    let rounds: usize = a[4].parse()?;
    let threads: usize = a[5].parse()?;
    let mode = a.get(6).cloned().unwrap_or_else(|| "pairs".into());
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    pool.install(|| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let mut atoms = parse_liggghts_data(&std::fs::read_to_string(path)?, path)?;
        if warm == 0 {
            // Compressed lattice: neighbours overlap, a dense contact network at once.
            for a in &mut atoms {
                a.pos *= 0.9;
            }
        }
        let model = match a.get(7).map(String::as_str) {
            Some("linear") => BenchModel::Linear,
            _ => BenchModel::Hertz,
        };
        let opts = BenchOptions { model, ..Default::default() };
        let mut w = build_settle_world(&atoms, &opts)?;
        w.cycle(warm)?;
        println!("contacts {} candidates {}", w.pair_contact_count(), w.neighbour_pair_count());
        let (mut ta, mut tb) = (0.0, 0.0);
        for _ in 0..rounds {
            for scalar in [false, true] {
                // A = AVX2 path, B = baseline path (same results, see `impact_dem::isa`).
                if mode == "isa" {
                    let isa = if scalar { Isa::Baseline } else { Isa::Avx2 };
                    if !set_isa(isa) {
                        return Err("AVX2 not available".into());
                    }
                } else {
                    set_reference_pair_kernel(scalar);
                }
                let t = cpu_now();
                w.cycle(per)?;
                let dt = cpu_now() - t;
                if scalar { tb += dt } else { ta += dt }
            }
        }
        let n = (rounds as u64 * per) as f64;
        println!("{mode}: A {:.1} us/step, B {:.1} us/step", ta / n * 1e6, tb / n * 1e6);
        Ok(())
    })
    .map_err(|e| e as Box<dyn std::error::Error>)
}
