//! Shared helpers of the verification tests: small scenes and measurements.
#![allow(dead_code)]

use impact_dem::{Material, MaterialId, ModelKind, Vec3, WallShape, World};

/// A Hertz material (frictionless unless `friction` > 0) [SI].
pub fn hertz_material(young: f64, poisson: f64, density: f64, restitution: f64, friction: f64) -> Material {
    Material { density, young, poisson, restitution, friction, ..Default::default() }
}

/// A linear material [SI].
pub fn linear_material(density: f64, kn: f64, ks: f64, friction: f64) -> Material {
    Material { density, kn, ks, friction, ..Default::default() }
}

/// World with one material used for spheres and walls, with `kind` for every pair.
pub fn world_one_material(m: Material, kind: ModelKind) -> (World, MaterialId) {
    let mut w = World::new();
    let id = w.add_material(m).expect("valid material");
    w.set_contact_model_all(kind);
    (w, id)
}

/// Adds a floor z = 0 facing +z.
pub fn add_floor(w: &mut World, mat: MaterialId) {
    w.add_wall(WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() }, mat).expect("wall");
}

/// Relative error |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Hertz analytic normal impact (Johnson; Chung & Ooi 2011 eq. for tests 1-2): max overlap
/// [m], peak force [N], contact time [s] for effective E* [Pa], R* [m], m* [kg], relative
/// approach speed v [m/s].
pub fn hertz_impact(e_star: f64, r_star: f64, m_star: f64, v: f64) -> (f64, f64, f64) {
    let dmax = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let fmax = 4.0 / 3.0 * e_star * r_star.sqrt() * dmax.powf(1.5);
    let tc = 2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2);
    (dmax, fmax, tc)
}

/// Runs until contact ends (no touching contact after having had one) and returns the peak
/// |force| on sphere `probe`, the max overlap and the contact time, measured step by step.
pub fn run_impact(w: &mut World, probe: usize, max_steps: u64) -> (f64, f64, f64) {
    let (mut fmax, mut dmax, mut steps_in_contact) = (0.0f64, 0.0f64, 0u64);
    let mut touched = false;
    for _ in 0..max_steps {
        w.step().expect("step");
        let touching = w.pair_contact_count() + w.wall_contact_count() > 0;
        if touching {
            touched = true;
            steps_in_contact += 1;
            let g = w.gravity() * w.masses()[probe];
            fmax = fmax.max((w.forces()[probe] - g).norm());
            dmax = dmax.max(w.max_overlap());
        } else if touched {
            break;
        }
    }
    (fmax, dmax, steps_in_contact as f64 * w.dt())
}

/// Four vertical plane walls closing the box [0, l] x [0, l] on its sides.
pub fn add_side_walls(w: &mut World, mat: MaterialId, l: f64) {
    for (p, n) in [
        (Vec3::zeros(), Vec3::x()),
        (Vec3::new(l, 0.0, 0.0), -Vec3::x()),
        (Vec3::zeros(), Vec3::y()),
        (Vec3::new(0.0, l, 0.0), -Vec3::y()),
    ] {
        w.add_wall(WallShape::Plane { point: p, normal: n }, mat).unwrap();
    }
}

/// A seeded generator of numbers in [0, 1) (a 64-bit LCG: reproducible random scenes without
/// a dependency).
pub fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The bits of a bonded scene after `steps` steps of `scene()` in a rayon pool of `threads`:
/// positions, velocities, spins, forces, every breakage (time, bond, energy) and the bond
/// energy, for bitwise thread-count comparisons.
pub fn bonded_bits(threads: usize, scene: fn() -> World, steps: u64) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut w = scene();
        w.cycle(steps).unwrap();
        let mut bits: Vec<u64> = Vec::new();
        for v in w.positions().iter().chain(w.velocities()).chain(w.angular_velocities()).chain(w.forces()) {
            bits.extend(v.iter().map(|x| x.to_bits()));
        }
        for b in &w.bonds().breaks {
            bits.extend([b.time.to_bits(), b.bond as u64, b.event.energy.to_bits()]);
        }
        bits.push(w.energy().bond.to_bits());
        bits
    })
}
