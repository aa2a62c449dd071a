//! Sample generation (`impact_grains::compact`): a reduced ballast sample graded to AS 2758.7
//! is pressed to void ratio 0.74 and brought to rest; the same seed gives the same sample for
//! any thread count.

mod common;

use impact_dem::Material;
use impact_dem::trimesh::TriMesh;
use impact_grains::{Envelope, FillParams, PackingTemplate, Sample, SampleSpec, fill_mesh, generate_sample};

fn templates(spheres: usize) -> Vec<PackingTemplate> {
    (1..=10)
        .map(|k| {
            let mesh = TriMesh::read(common::shipped_dir().join(format!("ballast_{k:02}.obj"))).unwrap();
            let fill = fill_mesh(&mesh, &FillParams::new(spheres, 0.5e-3)).unwrap();
            PackingTemplate::new(&mesh, &fill).unwrap()
        })
        .collect()
}

/// Ballast: rock density 2700 kg/m^3 (the paper's G_s = 2.7), friction 0.85 and local damping
/// 0.7 as the paper, contact stiffness 1/100 of the paper's Table 2 (kn 0.52e6 N/m) so the
/// test takes seconds (the paper-size example uses the paper's).
fn ballast() -> Material {
    Material { density: 2700.0, kn: 0.52e6, ks: 0.26e6, friction: 0.85, local_damping: 0.7, ..Material::default() }
}

fn print(s: &Sample) {
    println!(
        "{} grains, {} spheres, dt {:.3e} s; loose e {:.3}, pressed e {:.4} (friction {:.3}), final e {:.4} (over spheres {:.3}, under the mean surface {:.3}), ratio {:.2e}, steps {:?}",
        s.grains.len(),
        s.spheres,
        s.dt,
        s.loose_void_ratio,
        s.pressed_void_ratio,
        s.pressing_friction,
        s.void_ratio,
        s.sphere_void_ratio,
        s.surface_void_ratio,
        s.ratio,
        s.steps
    );
}

/// The brief's target (issue 4, "Must show"): void ratio 0.74 +- 0.02 (mesh volumes, height of
/// a plate on the highest grain), gradation inside the AS 2758.7 envelope at every sieve,
/// at rest (mean unbalanced-force ratio below 1e-5), in a 150 mm mould 100 mm high from the
/// envelope's mid-line without fines, grains of 8 spheres.
#[test]
fn reduced_sample_reaches_the_target_void_ratio_at_rest() {
    let t0 = std::time::Instant::now();
    let templates = templates(8);
    let env = Envelope::as2758_7();
    let spec = SampleSpec::new(0.075, 0.1, 0.74, ballast(), 7);
    let s = generate_sample(&templates, &env.mid_curve(0.019), &spec).unwrap();
    print(&s);
    println!("{:.1} s", t0.elapsed().as_secs_f64());
    let check = env.check(&s.passing);
    for r in &check.rows {
        println!("  {:>7.3} mm: {:6.2} % (limits {} - {})", r.size * 1e3, r.achieved, r.lower, r.upper);
    }
    assert!((s.void_ratio - 0.74).abs() < 0.02, "void ratio {}", s.void_ratio);
    assert!(s.ratio < 1e-5, "ratio {}", s.ratio);
    assert!(check.inside());
    // The sample is what the mould holds: every sphere above the floor, inside the wall, up to
    // the overlap its contact carries at rest (up to 1.6e-3 r measured at kn 0.52e6 N/m: 12 um,
    // about 6 N on a wall sphere), far below a sphere outside (r).
    for g in &s.grains {
        let t = &templates[g.template];
        for i in 0..t.radii.len() {
            let c = g.member_centre(t, i);
            let r = t.radii[i] * g.scale;
            let (floor, wall) = (c.z - r, (c.x * c.x + c.y * c.y).sqrt() + r - 0.075);
            assert!(
                floor > -1e-2 * r && wall < 1e-2 * r,
                "sphere {i} of a grain: radius {r} m, below the floor by {} m, beyond the wall by {wall} m",
                -floor
            );
        }
    }
}

/// The reduced sample at the paper's contacts (Table 2: kn 0.52e8 N/m, ks 0.26e8 N/m,
/// friction 0.85, local damping 0.7), pressed and rested at 1/100 of the stiffness, with or
/// without kinetic damping (`calm`); asserts the targets: e = 0.74 +- 0.02, ratio below
/// 1e-5 under the material's own law, inside AS 2758.7.
fn reduced_sample_at_the_paper_stiffness(calm: bool) -> Sample {
    let t0 = std::time::Instant::now();
    let templates = templates(8);
    let env = Envelope::as2758_7();
    let ballast = Material { kn: 0.52e8, ks: 0.26e8, ..ballast() };
    let spec = SampleSpec { stiffness_scale: 0.01, calm, ..SampleSpec::new(0.075, 0.1, 0.74, ballast, 7) };
    assert!(spec.rest_damping > 0.0 && !spec.keep_rest_damping);
    let s = generate_sample(&templates, &env.mid_curve(0.019), &spec).unwrap();
    print(&s);
    println!("{:.1} s", t0.elapsed().as_secs_f64());
    assert!((s.void_ratio - 0.74).abs() < 0.02, "void ratio {}", s.void_ratio);
    assert!(s.ratio < 1e-5, "ratio {}", s.ratio);
    assert!(env.check(&s.passing).inside());
    s
}

/// The stiffness is restored and the sample rests at it with the rest dashpot; with the
/// dashpot removed the state is at rest under the material's own law at once (a dashpot
/// carries no force at rest).
#[test]
fn reduced_sample_rests_at_the_paper_stiffness() {
    let s = reduced_sample_at_the_paper_stiffness(false);
    assert!(s.steps.check <= 100, "without the dashpot the rest took {} more steps", s.steps.check);
}

/// The same reduced sample with kinetic damping (`calm`) in the rests still ends at rest.
#[test]
fn reduced_sample_rests_with_kinetic_damping() {
    reduced_sample_at_the_paper_stiffness(true);
}

/// Shaking the mould at the scaled stiffness (`shake_cycles`, a numerical device of the rest
/// like `calm`): in the mould's frame gravity runs between 0 and 2 g at amplitude 1. The
/// shaken sample must still meet the targets (e 0.74 +- 0.02, ratio below 1e-5, inside AS
/// 2758.7) with the shaking's steps counted. Measured here (seed 7, 55 grains): the rest at the
/// true stiffness took 8,685 steps shaken against 13,005 unshaken, at e 0.7443 against 0.7424
/// (one grain's rise moves e by about 0.003 in this mould, so no compaction is asserted).
#[test]
fn a_sample_shaken_before_the_stiffness_is_restored_meets_the_targets() {
    let templates = templates(8);
    let env = Envelope::as2758_7();
    let spec = SampleSpec { stiffness_scale: 0.1, ..SampleSpec::new(0.075, 0.1, 0.74, ballast(), 7) };
    let still = generate_sample(&templates, &env.mid_curve(0.019), &spec).unwrap();
    let shaken_spec = SampleSpec { shake_cycles: 10, shake_amplitude: 1.0, shake_frequency: 25.0, ..spec };
    let shaken = generate_sample(&templates, &env.mid_curve(0.019), &shaken_spec).unwrap();
    print(&still);
    print(&shaken);
    assert_eq!(still.steps.shake, 0);
    assert!(shaken.steps.shake > 0);
    assert!(
        (shaken.void_ratio - 0.74).abs() < 0.02 && shaken.ratio < 1e-5,
        "e {}, ratio {}",
        shaken.void_ratio,
        shaken.ratio
    );
    assert!(env.check(&shaken.passing).inside());
    // The shaking comes after the press rounds: those are the same steps.
    assert_eq!(
        (shaken.steps.press, shaken.steps.hold, shaken.steps.release),
        (still.steps.press, still.steps.hold, still.steps.release)
    );
    let bad = SampleSpec { shake_frequency: 0.0, ..shaken_spec };
    assert!(generate_sample(&templates, &env.mid_curve(0.019), &bad).is_err());
}

/// A longer step from the stiffness ramp on (`rest_safety`, twice `safety` here): the soft
/// stages are the same steps, the step of the rest at the true stiffness is about twice as
/// long (it is re-estimated from the contacts, which differ a little), and the sample still
/// meets the targets (e 0.74 +- 0.02, ratio below 1e-5, inside AS 2758.7).
#[test]
fn a_sample_rested_at_a_longer_step_meets_the_targets() {
    let templates = templates(8);
    let env = Envelope::as2758_7();
    let spec = SampleSpec { stiffness_scale: 0.1, ..SampleSpec::new(0.075, 0.1, 0.74, ballast(), 7) };
    let base = generate_sample(&templates, &env.mid_curve(0.019), &spec).unwrap();
    let long_spec = SampleSpec { rest_safety: Some(2.0 * spec.safety), ..spec };
    let long = generate_sample(&templates, &env.mid_curve(0.019), &long_spec).unwrap();
    print(&base);
    print(&long);
    assert_eq!(
        (long.steps.press, long.steps.hold, long.steps.release),
        (base.steps.press, base.steps.hold, base.steps.release)
    );
    let ratio = long.dt / base.dt;
    assert!((ratio - 2.0).abs() < 0.5, "final step {} s against {} s", long.dt, base.dt);
    assert!((long.void_ratio - 0.74).abs() < 0.02 && long.ratio < 1e-5, "e {}, ratio {}", long.void_ratio, long.ratio);
    assert!(env.check(&long.passing).inside());
    let bad = SampleSpec { rest_safety: Some(1.5), ..spec };
    assert!(generate_sample(&templates, &env.mid_curve(0.019), &bad).is_err());
}

/// `deposit_damping`: grains that fall under local damping alpha accelerate at (1 - alpha) g,
/// so at 0.7 they land gentler than at the stage damping 0.1 and the deposit is looser. The
/// target (e 1.2) is looser than either deposit, so the platen only follows the grains down
/// and the final void ratio is the deposit's own, settled under gravity (measured: 0.779
/// against 0.714). The rest is loose (ratio 3e-2) to keep the test short; an out-of-range
/// value is refused.
#[test]
fn a_damped_deposit_is_looser() {
    let templates = templates(4);
    let curve = Envelope::as2758_7().mid_curve(0.019);
    let spec = SampleSpec {
        ratio: 3e-2,
        settle_ratio: 3e-2,
        stage_steps: 20_000,
        stage_damping: Some(0.1),
        ..SampleSpec::new(0.075, 0.1, 1.2, ballast(), 3)
    };
    let fast = generate_sample(&templates, &curve, &spec).unwrap();
    let gentle = generate_sample(&templates, &curve, &SampleSpec { deposit_damping: Some(0.7), ..spec }).unwrap();
    print(&fast);
    print(&gentle);
    assert_eq!(fast.grains.len(), gentle.grains.len());
    assert!(fast.void_ratio < 1.0 && gentle.void_ratio < 1.0, "both settle below the platen's target");
    assert!(
        gentle.void_ratio > fast.void_ratio + 0.03,
        "deposit at 0.7: e {:.4}; at 0.1: e {:.4}",
        gentle.void_ratio,
        fast.void_ratio
    );
    let bad = SampleSpec { deposit_damping: Some(1.0), ..spec };
    assert!(generate_sample(&templates, &curve, &bad).unwrap_err().to_string().contains("deposit damping"));
}

/// Same seed, same sample, bit for bit, with 1 and 2 threads (a looser run: final ratio
/// 3e-2); another seed gives another sample.
#[test]
fn sample_is_deterministic_for_any_thread_count() {
    let templates = templates(4);
    let curve = Envelope::as2758_7().mid_curve(0.019);
    let spec = SampleSpec {
        ratio: 3e-2,
        settle_ratio: 3e-2,
        stage_steps: 1000,
        ..SampleSpec::new(0.075, 0.1, 0.74, ballast(), 3)
    };
    let run = |threads: usize, spec: &SampleSpec| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| generate_sample(&templates, &curve, spec).unwrap())
    };
    let one = run(1, &spec);
    print(&one);
    let two = run(2, &spec);
    assert_eq!(one, two);
    let other = run(2, &SampleSpec { seed: 4, ..spec });
    assert_ne!(one.grains, other.grains);
}

/// Refusals name the problem: a curve not starting at 0 %, a budget too small to press, a
/// stage damping outside [0, 1).
#[test]
fn impossible_samples_are_refused() {
    let templates = templates(4);
    let t = impact_grains::SieveTable::new(&[0.02, 0.06], &[10.0, 100.0]).unwrap();
    let spec = SampleSpec::new(0.06, 0.06, 0.74, ballast(), 1);
    let e = generate_sample(&templates, &t, &spec).unwrap_err().to_string();
    assert!(e.contains("0 % to 100 %"), "{e}");
    let curve = Envelope::as2758_7().mid_curve(0.019);
    let e = generate_sample(&templates, &curve, &SampleSpec { max_steps: 100, ..spec }).unwrap_err().to_string();
    assert!(e.contains("step budget"), "{e}");
    let e =
        generate_sample(&templates, &curve, &SampleSpec { stage_damping: Some(1.0), ..spec }).unwrap_err().to_string();
    assert!(e.contains("stage damping"), "{e}");
}
