//! PFC local damping (Cundall 1987; PFC manual, "local damping"): F_d = -alpha |F| sign(v) per
//! degree of freedom. For a mass on a linear spring, over a quarter cycle towards equilibrium
//! the damping force opposes the spring force, doing (1 - alpha) of the spring work; away from
//! it, it adds to it, so (1 + alpha) k B^2 / 2 = (1 - alpha) k A^2 / 2: each half cycle the
//! amplitude shrinks by sqrt((1 - alpha) / (1 + alpha)).

mod common;
use common::*;
use impact_dem::{Material, ModelKind, Vec3};

/// A sphere dropped from zero overlap onto a linear floor contact under gravity oscillates
/// about the static overlap m g / kn; the successive extreme amplitudes shrink by the ratio
/// above (tolerance 1 % per half cycle over four half cycles).
#[test]
fn local_damping_amplitude_ratio() {
    for alpha in [0.05, 0.2, 0.7] {
        let kn = 1e5;
        let mat = Material { local_damping: alpha, ..linear_material(2500.0, kn, kn, 0.0) };
        let (mut w, m) = world_one_material(mat, ModelKind::Linear);
        add_floor(&mut w, m);
        let r = 0.01;
        let s = w.add_sphere(Vec3::new(0.0, 0.0, r), r, m).unwrap();
        let g = 9.81;
        w.set_gravity(Vec3::new(0.0, 0.0, -g));
        let z_eq = r - w.masses()[s] * g / kn;
        let period = 2.0 * std::f64::consts::PI * (w.masses()[s] / kn).sqrt();
        w.set_timestep(period / 4000.0).unwrap();
        let mut extremes = vec![r - z_eq];
        let mut last_vz = 0.0;
        for _ in 0..40_000 {
            w.step().unwrap();
            let vz = w.velocities()[s].z;
            if (last_vz < 0.0 && vz >= 0.0) || (last_vz > 0.0 && vz <= 0.0) {
                extremes.push((w.positions()[s].z - z_eq).abs());
            }
            last_vz = vz;
            if extremes.len() > 4 {
                break;
            }
        }
        let theory = ((1.0 - alpha) / (1.0 + alpha)).sqrt();
        for k in 1..extremes.len() {
            let ratio = extremes[k] / extremes[k - 1];
            eprintln!("alpha {alpha}: half cycle {k} ratio {ratio:.5} (theory {theory:.5})");
            assert!(rel(ratio, theory) < 0.01, "alpha {alpha} half cycle {k}: {ratio} vs {theory}");
        }
        assert!(extremes.len() == 5, "four half cycles seen");
        assert!(w.energy().local_damping > 0.0);
    }
}
