//! Times `generate_sample` on the paper's ballast sample (300 mm mould, 400 mm of ballast, AS
//! 2758.7 mid-line without fines, ten shipped grains of 10 spheres, Table 2 contacts) and
//! prints each stage's steps: `cargo run --release -p impact-grains --example paper_sample --
//! [radius_mm height_mm [spheres]]` from the workspace root. Environment overrides for
//! experiments: `STIFFNESS_SCALE`, `DENSITY_SCALE`, `REST_DAMPING`, `STAGE_DAMPING`, `KN` (ks = kn / 2) [N/m],
//! `SEED`, `CALM` (1 = kinetic damping in the rests), `PRESS_SPEED` (largest platen speed) [m/s],
//! `SHAKE_CYCLES`, `SHAKE_AMPLITUDE` (fraction of g), `SHAKE_FREQUENCY` [Hz],
//! `ROLLING` (rolling friction mu_r of the grains and walls) [-], `ROLLING_DAMPING` [-], `RAMP_STEPS` (steps a doubling of the stiffness takes),
//! `GRADING=coarse` (26.5/37.5/53 mm passing 2/25/90 %, inside AS 2758.7 near its coarse edge). Each stage is traced on stderr.

use impact_dem::Material;
use impact_dem::trimesh::TriMesh;
use impact_grains::{Envelope, FillParams, PackingTemplate, SampleSpec, SieveTable, fill_mesh, generate_sample};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse()).collect::<Result<_, _>>()?;
    let radius = args.first().copied().unwrap_or(150.0) * 1e-3;
    let height = args.get(1).copied().unwrap_or(400.0) * 1e-3;
    let spheres = args.get(2).copied().unwrap_or(10.0) as usize;
    let t0 = std::time::Instant::now();
    let templates = (1..=10)
        .map(|k| {
            let mesh = TriMesh::read(format!("examples/meshes/ballast_{k:02}.obj"))?;
            let (lo, hi) = mesh.world_bounds();
            let fill = fill_mesh(&mesh, &FillParams::new(spheres, 0.01 * (hi - lo).min()))?;
            Ok(PackingTemplate::new(&mesh, &fill)?)
        })
        .collect::<Result<Vec<_>, Box<dyn std::error::Error>>>()?;
    // Table 2: kn 0.52e8 N/m, ks 0.26e8 N/m, friction 0.85; local damping 0.7; G_s 2.7.
    let ballast =
        Material { density: 2700.0, kn: 0.52e8, ks: 0.26e8, friction: 0.85, local_damping: 0.7, ..Material::default() };
    let env_f64 = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let ballast = match env_f64("KN") {
        Some(kn) => Material { kn, ks: 0.5 * kn, ..ballast },
        None => ballast,
    };
    let ballast = Material {
        rolling_friction: env_f64("ROLLING").unwrap_or(0.0),
        rolling_damping: env_f64("ROLLING_DAMPING").unwrap_or(0.0),
        ..ballast
    };
    let seed = env_f64("SEED").map_or(2758, |s| s as u64);
    let mut spec = SampleSpec::new(radius, height, 0.74, ballast, seed);
    spec.max_steps = 3_000_000;
    if let Some(v) = env_f64("STIFFNESS_SCALE") {
        spec.stiffness_scale = v;
    }
    if let Some(v) = env_f64("DENSITY_SCALE") {
        spec.density_scale = v;
    }
    if let Some(v) = env_f64("REST_DAMPING") {
        spec.rest_damping = v;
    }
    if let Some(v) = env_f64("STAGE_DAMPING") {
        spec.stage_damping = Some(v);
    }
    spec.trace = true;
    if let Some(v) = env_f64("RAMP_STEPS") {
        spec.ramp_steps = v as u64;
    }
    spec.calm = env_f64("CALM").is_some_and(|v| v > 0.0);
    if let Some(v) = env_f64("SHAKE_CYCLES") {
        spec.shake_cycles = v as u64;
    }
    if let Some(v) = env_f64("SHAKE_AMPLITUDE") {
        spec.shake_amplitude = v;
    }
    if let Some(v) = env_f64("SHAKE_FREQUENCY") {
        spec.shake_frequency = v;
    }
    if let Some(v) = env_f64("PRESS_SPEED") {
        spec.platen_speed = v;
    }
    let env = Envelope::as2758_7();
    // GRADING=coarse: a curve inside the envelope near its coarse edge (few fines).
    let curve = match std::env::var("GRADING").as_deref() {
        Ok("coarse") => SieveTable::new(&[0.019, 0.0265, 0.0375, 0.053, 0.063], &[0.0, 2.0, 25.0, 90.0, 100.0])?,
        _ => env.mid_curve(0.019),
    };
    let s = generate_sample(&templates, &curve, &spec)?;
    let check = env.check(&s.passing);
    println!(
        "{} grains, {} spheres, dt {:.3e} s; loose e {:.3}, pressed e {:.4}, final e {:.4}, ratio {:.2e}, inside AS 2758.7 {}; steps {:?}; {:.1} s",
        s.grains.len(),
        s.spheres,
        s.dt,
        s.loose_void_ratio,
        s.pressed_void_ratio,
        s.void_ratio,
        s.ratio,
        check.inside(),
        s.steps,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
