//! Reduced (one-point) integration with Flanagan-Belytschko hourglass control (Flanagan and
//! Belytschko 1981): the stable step stays below 2 / w_max (power iteration), the uniaxial
//! patch test on the distorted O-grid passes exactly (hourglass vectors are orthogonal to linear
//! fields), the 1-D wave arrives at d / Cp with rho Cp v, the undamped energy balance closes,
//! results are bitwise thread-count independent, and under a point load the hourglass control
//! keeps the response within the range of the B-bar zones (no zero-energy mode).

mod common;
use common::*;
use impact_continuum::{
    ContinuumModel, CylinderSpec, HexMesh, Integration, LayerSpec, ModelSettings, Support, Vec3, ZoneDamping,
};

fn reduced() -> ModelSettings {
    ModelSettings { integration: Integration::Reduced { hourglass: 0.1 }, ..ModelSettings::default() }
}

fn cylinder(settings: ModelSettings, damping: ZoneDamping) -> ContinuumModel {
    let spec = CylinderSpec {
        radius: 0.15,
        base_z: 0.0,
        core_divisions: 4,
        ring_divisions: 3,
        core_fraction: 0.45,
        layers: vec![
            LayerSpec { name: "capping".into(), thickness: 0.1, material: 0, elements: 3 },
            LayerSpec { name: "real".into(), thickness: 0.01, material: 0, elements: 2 },
        ],
    };
    ContinuumModel::new(HexMesh::cylinder(&spec).unwrap(), vec![mat(damping)], settings).unwrap()
}

/// Stable step below the critical one on cubes and on the O-grid cylinder.
#[test]
fn reduced_stable_step_is_below_critical() {
    let cube = HexMesh::boxed(Vec3::zeros(), Vec3::new(0.1, 0.1, 0.1), [4, 4, 4], 0).unwrap();
    for (name, m) in [
        ("cubes", ContinuumModel::new(cube, vec![mat(ZoneDamping::default())], reduced()).unwrap()),
        ("cylinder", cylinder(reduced(), ZoneDamping::default())),
    ] {
        let crit = 2.0 / m.max_frequency(400);
        let dt = m.stable_time_step();
        println!("{name}: dt {dt:.4e} s vs critical {crit:.4e} s ({:.3})", dt / crit);
        assert!(dt < crit, "{name}");
    }
}

/// Uniaxial compression of the O-grid cylinder: Hooke's law to 0.01%.
#[test]
fn reduced_patch_test() {
    let mut m = cylinder(reduced(), ZoneDamping { local: 0.8, rayleigh: None });
    for node in m.face_set_nodes("bottom").unwrap() {
        let x = m.positions()[node as usize];
        let fix = [x.x.abs() < 1e-12 && x.y.abs() < 1e-12, x.y.abs() < 1e-12 && x.x > 0.0, true];
        m.fix_node(node as usize, fix).unwrap();
    }
    let dt = m.stable_time_step();
    for _ in 0..6000 {
        m.apply_pressure("top", 50e3).unwrap();
        m.step(dt).unwrap();
    }
    let top = m.face_set_nodes("top").unwrap();
    let settle = -top.iter().map(|&i| m.displacement(i as usize).unwrap().z).sum::<f64>() / top.len() as f64;
    let expect = 50e3 * 0.11 / 15.68e6;
    println!("reduced patch: settlement {settle:.6e} vs {expect:.6e} m");
    assert!((settle - expect).abs() < 1e-4 * expect);
}

/// Wave front and amplitude within 2%, and the undamped balance to round-off.
#[test]
fn reduced_wave_and_balance() {
    let (h, n) = (0.01, 200);
    let len = h * n as f64;
    let mut m = column(h, len, 1, n, mat(ZoneDamping::default()), reduced(), true);
    let v0 = 0.1;
    for node in m.face_set_nodes("top").unwrap() {
        m.set_velocity(node as usize, Vec3::new(0.0, 0.0, -v0), [true; 3]).unwrap();
    }
    let cp = m.materials()[0].p_wave_speed();
    let zone = column_zone_at(&m, 1.0);
    let depth = len - m.zone_centroid(zone).unwrap().z;
    let dt = m.stable_time_step();
    let mut hist = Vec::new();
    while m.time() < depth / cp + 3e-3 {
        m.step(dt).unwrap();
        hist.push((m.time() - dt, -m.zone_stress(zone).unwrap().0[2]));
    }
    let sigma = 950.0 * cp * v0;
    let k = hist.iter().position(|&(_, s)| s >= 0.5 * sigma).unwrap();
    let t = hist[k - 1].0 + (0.5 * sigma - hist[k - 1].1) / (hist[k].1 - hist[k - 1].1) * dt;
    let plateau: Vec<f64> = hist.iter().filter(|(tt, _)| *tt > depth / cp + 1e-3).map(|p| p.1).collect();
    let mean = plateau.iter().sum::<f64>() / plateau.len() as f64;
    println!(
        "reduced wave: arrival {t:.5e} vs {:.5e} s, stress {mean:.1} vs {sigma:.1} Pa, balance {:.2e}",
        depth / cp,
        m.energy().relative_balance_error()
    );
    assert!((t - depth / cp).abs() < 0.02 * depth / cp);
    assert!((mean - sigma).abs() < 0.02 * sigma);
    assert!(m.energy().relative_balance_error() < 1e-9);
}

/// A point load on one top node of a plate on a fixed base: the reduced zones with hourglass
/// control settle within a factor 0.8-1.6 of the B-bar zones, with the energy balance closed;
/// without control (kappa = 0) the zero-energy mode makes the node sink far more.
#[test]
fn reduced_point_load_is_controlled() {
    let mut out = Vec::new();
    let free = ModelSettings { integration: Integration::Reduced { hourglass: 0.0 }, ..ModelSettings::default() };
    for settings in [ModelSettings::default(), reduced(), free] {
        let mesh = HexMesh::boxed(Vec3::zeros(), Vec3::new(0.2, 0.2, 0.05), [6, 6, 3], 0).unwrap();
        let mut m = ContinuumModel::new(mesh, vec![mat(ZoneDamping { local: 0.8, rayleigh: None })], settings).unwrap();
        m.support("bottom", Support::Fixed).unwrap();
        let node = (0..m.node_count())
            .min_by(|&a, &b| {
                let d = |i: usize| (m.positions()[i] - Vec3::new(0.1, 0.1, 0.05)).norm();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let dt = m.stable_time_step();
        for _ in 0..8000 {
            m.add_force(node, Vec3::new(0.0, 0.0, -100.0)).unwrap();
            m.step(dt).unwrap();
        }
        out.push((-m.displacement(node).unwrap().z, m.energy().relative_balance_error(), m.max_unbalanced_force()));
    }
    println!(
        "point load: B-bar {:.4e} m, reduced {:.4e} m (ratio {:.3}), no hourglass control {:.4e} m; balances {:.1e} {:.1e}",
        out[0].0,
        out[1].0,
        out[1].0 / out[0].0,
        out[2].0,
        out[0].1,
        out[1].1
    );
    assert!(out[2].0 > 2.0 * out[0].0, "without control the hourglass mode must show: {}", out[2].0);
    let ratio = out[1].0 / out[0].0;
    assert!(ratio > 0.8 && ratio < 1.6, "ratio {ratio}");
    assert!(out[1].2 < 1e-3 * 100.0, "reduced model not in equilibrium: {}", out[1].2);
    assert!(out[0].1 < 0.01 && out[1].1 < 0.01);
}

/// 1 and 2 threads agree to the bit with reduced integration (small and large strain).
#[test]
fn reduced_is_deterministic() {
    let run = |large: bool| {
        let settings = ModelSettings { large_strain: large, gravity: Vec3::new(0.0, 0.0, -9.81), ..reduced() };
        let mut m = cylinder(settings, ZoneDamping { local: 0.2, rayleigh: None });
        m.support("bottom", Support::Fixed).unwrap();
        let dt = 0.9 * m.stable_time_step();
        for _ in 0..200 {
            m.apply_pressure("top_real", 1e5).unwrap();
            m.step(dt).unwrap();
        }
        m.positions().iter().flat_map(|p| p.iter().map(|v| v.to_bits()).collect::<Vec<_>>()).collect::<Vec<u64>>()
    };
    for large in [false, true] {
        let a = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| run(large));
        let b = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap().install(|| run(large));
        assert!(a == b, "large {large}");
    }
}
