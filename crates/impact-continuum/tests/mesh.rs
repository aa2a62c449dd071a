//! Layered cylinder mesh (O-grid): volume and face areas of the inscribed 4n-gon prism
//! (geometry), outward normals and named face sets; and a uniaxial-stress patch test on the
//! distorted O-grid zones with the mat's nu = 0.44: settlement sigma h / E and radial expansion
//! nu sigma r / E (Hooke's law; B-bar mean dilatation passes the patch test).

mod common;
use common::*;
use impact_continuum::{
    ContinuumModel, CouplingSurface, CylinderSpec, HexMesh, LayerSpec, ModelSettings, Support, Vec3, ZoneDamping,
};

fn spec(n: usize) -> CylinderSpec {
    CylinderSpec {
        radius: 0.15,
        base_z: 0.0,
        core_divisions: n,
        ring_divisions: 3,
        core_fraction: 0.45,
        layers: vec![
            LayerSpec { name: "subgrade".into(), thickness: 0.05, material: 0, elements: 2 },
            LayerSpec { name: "capping".into(), thickness: 0.1, material: 0, elements: 3 },
            LayerSpec { name: "real".into(), thickness: 0.01, material: 0, elements: 2 },
        ],
    }
}

/// Volume and face areas equal those of the inscribed polygon prism to round-off; normals
/// point outward; per-layer and interface sets exist with the right sizes.
#[test]
fn cylinder_geometry_and_face_sets() {
    let n = 4;
    let s = spec(n);
    let mesh = HexMesh::cylinder(&s).unwrap();
    let m = ContinuumModel::new(mesh, vec![mat(ZoneDamping::default())], ModelSettings::default()).unwrap();
    let sides = (4 * n) as f64;
    let h = 0.16;
    let poly = 0.5 * sides * 0.15f64.powi(2) * (2.0 * std::f64::consts::PI / sides).sin();
    let vol: f64 = (0..m.zone_count()).map(|z| m.zone_volume(z).unwrap()).sum();
    assert!((vol - poly * h).abs() < 1e-12 * vol, "volume {vol} vs {}", poly * h);
    let area = |set: &str| -> f64 {
        m.face_set(set)
            .unwrap()
            .iter()
            .map(|&f| {
                let x: Vec<Vec3> = m.facet_nodes(f).unwrap().iter().map(|&i| m.positions()[i as usize]).collect();
                0.5 * (x[2] - x[0]).cross(&(x[3] - x[1])).norm()
            })
            .sum()
    };
    assert!((area("top") - poly).abs() < 1e-12);
    assert!((area("bottom") - poly).abs() < 1e-12);
    let chord = 2.0 * 0.15 * (std::f64::consts::PI / sides).sin();
    assert!((area("side") - sides * chord * h).abs() < 1e-12);
    assert!((area("side_real") - sides * chord * 0.01).abs() < 1e-12);
    for (set, check) in [("top", 2usize), ("bottom", 2), ("side", 0)] {
        for &f in m.face_set(set).unwrap() {
            let nrm = m.facet_normal(f).unwrap();
            let ids = m.facet_nodes(f).unwrap();
            let c = ids.iter().fold(Vec3::zeros(), |a, &i| a + m.positions()[i as usize]) / 4.0;
            let ok = match (set, check) {
                ("top", _) => nrm.z > 0.999,
                ("bottom", _) => nrm.z < -0.999,
                _ => nrm.dot(&Vec3::new(c.x, c.y, 0.0).normalize()) > 0.99,
            };
            assert!(ok, "{set} facet {f} normal {nrm:?}");
        }
    }
    let per_level = n * n + 4 * n * 3;
    assert_eq!(m.face_set("interface_subgrade_capping").unwrap().len(), per_level);
    assert_eq!(m.face_set("interface_capping_real").unwrap().len(), per_level);
    assert_eq!(m.face_set("top_real").unwrap().len(), per_level);
    assert_eq!(m.zone_count(), per_level * 7);
    let names: Vec<&str> = m.face_set_names().collect();
    assert!(names.contains(&"side_capping") && names.contains(&"top") && names.contains(&"bottom"));
    assert!(m.face_set("nonsense").is_err());
}

/// Uniaxial compression of the O-grid cylinder (nu = 0.44): settlement and radial expansion
/// within 0.01% of Hooke's law after damped relaxation (consistent pressure loads).
#[test]
fn uniaxial_patch_test_on_the_o_grid() {
    let n = 4;
    let mesh = HexMesh::cylinder(&spec(n)).unwrap();
    let mut m =
        ContinuumModel::new(mesh, vec![mat(ZoneDamping { local: 0.8, rayleigh: None })], ModelSettings::default())
            .unwrap();
    // Base on z rollers; the centre node pinned and one node on the x axis held in y.
    for node in m.face_set_nodes("bottom").unwrap() {
        let x = m.positions()[node as usize];
        let fix = [x.x.abs() < 1e-12 && x.y.abs() < 1e-12, x.y.abs() < 1e-12 && x.x > 0.0, true];
        m.fix_node(node as usize, fix).unwrap();
    }
    let load = 50e3;
    let dt = m.stable_time_step();
    for _ in 0..6000 {
        m.apply_pressure("top", load).unwrap();
        m.step(dt).unwrap();
    }
    let (e, nu, h, r) = (15.68e6, 0.44, 0.16, 0.15);
    let top = m.face_set_nodes("top").unwrap();
    let settle = -top.iter().map(|&i| m.displacement(i as usize).unwrap().z).sum::<f64>() / top.len() as f64;
    let side = m.face_set_nodes("side").unwrap();
    let radial = side
        .iter()
        .map(|&i| {
            let x = m.positions()[i as usize];
            let x0 = x - m.displacement(i as usize).unwrap();
            m.displacement(i as usize).unwrap().dot(&Vec3::new(x0.x, x0.y, 0.0).normalize())
        })
        .sum::<f64>()
        / side.len() as f64;
    let (s_exp, r_exp) = (load * h / e, nu * load * r / e);
    println!("settlement {settle:.6e} vs {s_exp:.6e} m, radial {radial:.6e} vs {r_exp:.6e} m");
    assert!((settle - s_exp).abs() < 1e-4 * s_exp, "settlement");
    assert!((radial - r_exp).abs() < 1e-4 * r_exp, "radial");
}

/// Oedometric compression of the O-grid cylinder in a rigid ring (skew rollers on the side,
/// z rollers at the base), nu = 0.44: settlement sigma h / E_oed within 1% (no locking), no
/// radial motion of the side, and the energy balance closes.
#[test]
fn oedometer_in_a_ring_on_the_o_grid() {
    let mesh = HexMesh::cylinder(&spec(4)).unwrap();
    let mut m =
        ContinuumModel::new(mesh, vec![mat(ZoneDamping { local: 0.8, rayleigh: None })], ModelSettings::default())
            .unwrap();
    m.support("side", Support::Normal).unwrap();
    m.support("bottom", Support::Roller(2)).unwrap();
    let load = 50e3;
    let dt = m.stable_time_step();
    for _ in 0..6000 {
        m.apply_pressure("top", load).unwrap();
        m.step(dt).unwrap();
    }
    let top = m.face_set_nodes("top").unwrap();
    let settle = -top.iter().map(|&i| m.displacement(i as usize).unwrap().z).sum::<f64>() / top.len() as f64;
    let expect = load * 0.16 / e_oed(15.68e6, 0.44);
    let radial = m
        .face_set_nodes("side")
        .unwrap()
        .iter()
        .map(|&i| {
            let u = m.displacement(i as usize).unwrap();
            let x = m.positions()[i as usize] - u;
            u.dot(&Vec3::new(x.x, x.y, 0.0).normalize()).abs()
        })
        .fold(0.0, f64::max);
    println!(
        "ring oedometer: settlement {settle:.6e} vs {expect:.6e} m, max radial {radial:.2e} m, balance {:.2e}",
        m.energy().relative_balance_error()
    );
    assert!((settle - expect).abs() < 0.01 * expect);
    assert!(radial < 1e-12);
    assert!(m.energy().relative_balance_error() < 0.01);
}
