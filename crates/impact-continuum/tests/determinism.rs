//! Determinism: the layered cylinder (Mohr-Coulomb subgrade, elastic capping, damped mat,
//! gravity, top pressure, quiet side, small and large strain) gives bitwise-identical positions,
//! velocities, stresses and energies on 1 and 2 rayon threads (DESIGN.md rule 5).

mod common;
use common::*;
use impact_continuum::{
    ContinuumModel, CylinderSpec, HexMesh, LayerSpec, ModelSettings, Rayleigh, Support, Vec3, ZoneDamping,
};

fn run(large: bool) -> (Vec<u64>, Vec<u64>) {
    let spec = CylinderSpec {
        radius: 0.15,
        base_z: 0.0,
        core_divisions: 3,
        ring_divisions: 2,
        core_fraction: 0.45,
        layers: vec![
            LayerSpec { name: "subgrade".into(), thickness: 0.05, material: 0, elements: 2 },
            LayerSpec { name: "capping".into(), thickness: 0.1, material: 1, elements: 2 },
            LayerSpec { name: "real".into(), thickness: 0.01, material: 2, elements: 2 },
        ],
    };
    let mesh = HexMesh::cylinder(&spec).unwrap();
    let mats = vec![
        subgrade_mc(ZoneDamping { local: 0.3, rayleigh: None }),
        capping_elastic(ZoneDamping::default()),
        mat(ZoneDamping { local: 0.0, rayleigh: Some(Rayleigh::stiffness_proportional(0.114, 200.0)) }),
    ];
    let settings =
        ModelSettings { gravity: Vec3::new(0.0, 0.0, -9.81), large_strain: large, ..ModelSettings::default() };
    let mut m = ContinuumModel::new(mesh, mats, settings).unwrap();
    m.support("bottom", Support::Fixed).unwrap();
    m.set_quiet("side_capping").unwrap();
    // Large strain: the stable step shrinks as zones deform, keep a margin.
    let dt = 0.9 * m.stable_time_step();
    for k in 0..300 {
        m.apply_pressure("top", 2e5 * (k as f64 / 50.0).min(1.0)).unwrap();
        m.step(dt).unwrap();
    }
    let mut bits = Vec::new();
    for i in 0..m.node_count() {
        for d in 0..3 {
            bits.push(m.positions()[i][d].to_bits());
            bits.push(m.velocities()[i][d].to_bits());
        }
    }
    for z in 0..m.zone_count() {
        for s in m.gauss_stresses(z).unwrap() {
            bits.extend(s.0.iter().map(|v| v.to_bits()));
        }
    }
    let e = m.energy();
    let en = [e.kinetic, e.elastic, e.plastic, e.damping(), e.work_applied, e.work_gravity, e.work_boundary]
        .map(f64::to_bits)
        .to_vec();
    (bits, en)
}

fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(f)
}

/// 1 and 2 threads agree to the bit, in small and in large strain.
#[test]
fn one_and_two_threads_are_bitwise_identical() {
    for large in [false, true] {
        let a = with_threads(1, || run(large));
        let b = with_threads(2, || run(large));
        assert_eq!(a.0.len(), b.0.len());
        assert!(a.0 == b.0, "state differs between 1 and 2 threads (large strain {large})");
        assert!(a.1 == b.1, "energies differ between 1 and 2 threads (large strain {large})");
        assert!(f64::from_bits(a.1[4]) > 0.0, "the load did work");
    }
}
