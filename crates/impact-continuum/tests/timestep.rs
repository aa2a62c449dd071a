//! The stable time step against the largest natural frequency of the mesh: central
//! differences are stable for dt < 2 / w_max (w_max from power iteration on M^-1 K).

mod common;
use common::*;
use impact_continuum::{ContinuumModel, CylinderSpec, HexMesh, LayerSpec, ModelSettings, Vec3, ZoneDamping};

fn check(m: &ContinuumModel, label: &str) {
    let w = m.max_frequency(400);
    let crit = 2.0 / w;
    let dt = m.stable_time_step();
    println!("{label}: dt {dt:.4e} s, 2/w_max {crit:.4e} s, ratio {:.3}", dt / crit);
    assert!(dt < crit, "{label}: stable step {dt} above the critical {crit}");
}

/// With the default safety factor, cubes, flat zones (the thin mat) and the O-grid cylinder all get a stable step.
#[test]
fn stable_step_is_below_the_critical_step() {
    let settings = ModelSettings::default();
    let cube = HexMesh::boxed(Vec3::zeros(), Vec3::new(0.1, 0.1, 0.1), [4, 4, 4], 0).unwrap();
    check(&ContinuumModel::new(cube, vec![mat(ZoneDamping::default())], settings).unwrap(), "cubes");
    let flat = HexMesh::boxed(Vec3::zeros(), Vec3::new(0.1, 0.1, 0.01), [2, 2, 4], 0).unwrap();
    check(&ContinuumModel::new(flat, vec![mat(ZoneDamping::default())], settings).unwrap(), "flat");
    let spec = CylinderSpec {
        radius: 0.15,
        base_z: 0.0,
        core_divisions: 4,
        ring_divisions: 3,
        core_fraction: 0.45,
        layers: vec![LayerSpec { name: "real".into(), thickness: 0.01, material: 0, elements: 2 }],
    };
    let cyl = HexMesh::cylinder(&spec).unwrap();
    check(&ContinuumModel::new(cyl, vec![mat(ZoneDamping::default())], settings).unwrap(), "cylinder");
}
