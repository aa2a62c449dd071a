//! Determinism (project rule): the same scene run in rayon pools of 1, 2 and 4 threads gives
//! bitwise-identical sphere states, wall loads and statistics (the pair stage runs its fixed
//! partitions one after the other on one thread, side by side on more).

mod common;
use common::*;
use impact_dem::generate::{Amount, GenerateSpec, Region, generate_spheres};
use impact_dem::{Material, ModelKind, Vec3, WallShape, World};

fn scene(kind: ModelKind) -> World {
    let mat = Material { local_damping: 0.1, normal_damping_ratio: 0.05, ..hertz_material(1e7, 0.3, 2500.0, 0.5, 0.5) };
    let mat = Material { kn: 5e3, ks: 5e3, ..mat };
    let (mut w, m) = world_one_material(mat, kind);
    add_floor(&mut w, m);
    w.add_wall(
        WallShape::Cylinder {
            base: Vec3::new(0.05, 0.05, 0.0),
            axis: Vec3::z(),
            radius: 0.05,
            inside: true,
            length: None,
        },
        m,
    )
    .unwrap();
    let spec = GenerateSpec {
        region: Region::Cylinder { base: Vec3::new(0.05, 0.05, 0.0), radius: 0.05, height: 0.12 },
        amount: Amount::Count(2500),
        r_min: 0.0015,
        r_max: 0.003,
        material: m,
        seed: 7,
        attempts_per_sphere: 10_000,
    };
    generate_spheres(&mut w, &spec).unwrap();
    w.set_gravity(Vec3::new(0.0, 0.0, -9.81));
    w.set_timestep(2e-5).unwrap();
    w
}

fn bits(w: &World) -> Vec<u64> {
    let mut out = Vec::new();
    for v in
        w.positions().iter().chain(w.velocities()).chain(w.angular_velocities()).chain(w.forces()).chain(w.torques())
    {
        out.extend(v.iter().map(|x| x.to_bits()));
    }
    for wall in w.walls() {
        out.extend(wall.force.iter().chain(wall.torque.iter()).map(|x| x.to_bits()));
    }
    let e = w.energy();
    out.extend(
        [e.kinetic(), e.strain, e.slip, e.dashpot, e.local_damping, e.work_gravity, w.unbalanced_ratio()]
            .map(f64::to_bits),
    );
    out.push(w.pair_contact_count() as u64);
    out.push(w.wall_contact_count() as u64);
    out
}

fn run(threads: usize, kind: ModelKind) -> (Vec<u64>, usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut w = scene(kind);
        w.cycle(6000).unwrap();
        (bits(&w), w.neighbour_pair_count())
    })
}

#[test]
fn bitwise_identical_for_1_2_4_threads() {
    for kind in [ModelKind::HertzMindlin, ModelKind::Linear] {
        let (one, candidates) = run(1, kind);
        assert!(candidates > 2 * 2048, "enough pairs for several parallel chunks: {candidates}");
        assert!(one[one.len() - 2] > 500, "contacts: {}", one[one.len() - 2]);
        for n in [2, 4] {
            let (other, _) = run(n, kind);
            assert_eq!(one.len(), other.len());
            let first = one.iter().zip(&other).position(|(a, b)| a != b);
            assert!(first.is_none(), "{kind:?}: {n} threads differ from 1 at value {first:?}");
        }
    }
}
