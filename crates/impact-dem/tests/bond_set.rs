//! Tests of `BondSet` (crates/impact-dem/src/bond.rs): flat storage, parallel update with
//! a fixed result for any thread count, scatter in bond order, break records and energy.

use impact_dem::bond;

use bond::*;
use nalgebra::Vector3;

/// A chain of 6 spheres (R = 10 mm, touching along x) pulled apart at increasing speeds.
fn run(threads: usize) -> (BondSet, Vec<Vector3<f64>>) {
    let r = 0.01;
    let n = 6;
    let mut x: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(2.0 * r * i as f64, 0.0, 0.0)).collect();
    // Velocity grows quadratically along the chain: the last bond stretches fastest.
    let v: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(1e-3 * (i * i) as f64, 1e-4 * i as f64, 0.0)).collect();
    let mut set = BondSet::default();
    set.params.push(BondParams::paper_table2());
    for i in 0..n - 1 {
        set.add(i as u32, i as u32 + 1, 7, 0, Vector3::x());
    }
    let dt = 1e-4;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let (mut f, mut m) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
    pool.install(|| {
        for step in 0..4000 {
            set.compute(step as f64 * dt, |i, j| PairKinematics {
                centre1: x[i as usize],
                centre2: x[j as usize],
                radius1: r,
                radius2: r,
                velocity1: v[i as usize],
                velocity2: v[j as usize],
                angular_velocity1: Vector3::zeros(),
                angular_velocity2: Vector3::zeros(),
                dt,
            });
            f.iter_mut().chain(m.iter_mut()).for_each(|a| *a = Vector3::zeros());
            set.scatter(&mut f, &mut m);
            let net: Vector3<f64> = f.iter().sum();
            let scale: f64 = f.iter().map(|a| a.norm()).sum::<f64>().max(1.0);
            assert!(net.norm() <= 1e-12 * scale);
            for (p, vel) in x.iter_mut().zip(&v) {
                *p += vel * dt;
            }
        }
    });
    (set, f)
}

/// The bond with the largest stretch rate (the last) breaks first, in tension, recorded with
/// its spheres, grain and time; scatter sums to zero net force (Newton's third law); the set's
/// strain energy is the sum of eq. 13 over bonds; 1 and 2 threads give the same bits.
#[test]
fn bond_set_updates_records_and_is_thread_independent() {
    let (a, fa) = run(1);
    let (b, fb) = run(2);
    assert_eq!(a.breaks, b.breaks);
    assert_eq!(fa, fb);
    assert!(!a.breaks.is_empty());
    let first = a.breaks[0];
    assert_eq!(first.bond, 4);
    assert_eq!(first.spheres, [4, 5]);
    assert_eq!(first.grain, 7);
    assert_eq!(first.event.mode, BreakMode::Tension);
    assert!(first.time > 0.0);
    let sum: f64 = a.breaks.iter().map(|r| r.event.energy).sum();
    assert!((sum - a.breakage_energy).abs() <= 1e-12 * sum);
    assert_eq!(a.intact() + a.breaks.len(), a.len());
    let p = BondParams::paper_table2();
    let g = p.geometry(0.01, 0.01);
    let direct: f64 = a.states.iter().map(|s| s.strain_energy(&p, &g)).sum();
    assert!((a.strain_energy(|_| 0.01) - direct).abs() <= 1e-12 * direct.max(1e-30));
    // Time-step stiffness: two sphere entries per intact bond.
    let mut calls = 0;
    a.stiffness_per_sphere(
        |_| 0.01,
        |_, kt, kr| {
            assert!(kt > 0.0 && kr > 0.0);
            calls += 1;
        },
    );
    assert_eq!(calls, 2 * a.intact());
}
