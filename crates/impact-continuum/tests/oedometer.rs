//! Static settlement of a laterally constrained layer under a uniform load, reached by damped
//! (local damping) relaxation: s = sigma h / E_oed, E_oed = E (1 - nu) / ((1 + nu)(1 - 2 nu))
//! (one-dimensional compression; formulas.md gives the paper's layers: capping 161.5 MPa,
//! subgrade 74.0 MPa, mat 50.8 MPa). The mat (nu = 0.44) shows the B-bar zones do not lock.

mod common;
use common::*;
use impact_continuum::{LinearElastic, ModelSettings, Vec3, ZoneDamping, ZoneMaterial};

fn settle(material: ZoneMaterial, h: f64, nz: usize, load: f64) -> f64 {
    let mut m = column(0.1, h, 2, nz, material, ModelSettings::default(), true);
    let dt = m.stable_time_step();
    for _ in 0..20_000 {
        m.apply_pressure("top", load).unwrap();
        m.step(dt).unwrap();
        if m.steps() > 100 && m.max_unbalanced_force() < 1e-9 * load * 0.01 {
            break;
        }
    }
    let top = m.face_set_nodes("top").unwrap();
    -top.iter().map(|&n| m.displacement(n as usize).unwrap().z).sum::<f64>() / top.len() as f64
}

fn local() -> ZoneDamping {
    ZoneDamping { local: 0.8, rayleigh: None }
}

/// Oedometric settlement within 1% for the mat (10 mm, 4 zones through it), the capping
/// (100 mm) and the subgrade (elastic part, 50 mm), under 100 kPa.
#[test]
fn oedometric_settlement_of_the_paper_layers() {
    let load = 100e3;
    let cases = [
        ("real", 15.68e6, 0.44, 950.0, 0.01, 4, 50.8e6),
        ("capping", 120e6, 0.3, 1955.0, 0.1, 8, 161.5e6),
        ("subgrade", 55e6, 0.3, 1850.0, 0.05, 6, 74.0e6),
    ];
    for (name, e, nu, rho, h, nz, paper) in cases {
        let eo = e_oed(e, nu);
        assert!((eo - paper).abs() / paper < 0.003, "{name}: E_oed {eo} vs formulas.md {paper}");
        let mat = ZoneMaterial::new(name, rho, Box::new(LinearElastic::new(e, nu).unwrap()), local()).unwrap();
        let s = settle(mat, h, nz, load);
        let expect = load * h / eo;
        let err = (s - expect).abs() / expect;
        println!("{name}: settlement {s:.6e} m vs {expect:.6e} m ({:.4}%)", err * 100.0);
        assert!(err < 0.01, "{name}: settlement error {err}");
    }
}

/// Self-weight of a constrained column: settlement rho g h^2 / (2 E_oed) within 1%, and the
/// work of gravity equals elastic energy + local damping (balance within 1%).
#[test]
fn self_weight_settlement_and_gravity_work() {
    let (h, rho, e, nu) = (1.0, 1955.0, 120e6, 0.3);
    let g = 9.81;
    let settings = ModelSettings { gravity: Vec3::new(0.0, 0.0, -g), ..ModelSettings::default() };
    let mat = ZoneMaterial::new("capping", rho, Box::new(LinearElastic::new(e, nu).unwrap()), local()).unwrap();
    let mut m = column(0.1, h, 1, 20, mat, settings, true);
    let dt = m.stable_time_step();
    for _ in 0..20_000 {
        m.step(dt).unwrap();
    }
    let top = m.face_set_nodes("top").unwrap();
    let s = -m.displacement(top[0] as usize).unwrap().z;
    let expect = rho * g * h * h / (2.0 * e_oed(e, nu));
    let en = m.energy();
    println!(
        "self weight: settlement {s:.6e} m vs {expect:.6e} m, W_g {:.4e} J, elastic {:.4e} J, balance {:.2e}",
        en.work_gravity,
        en.elastic,
        en.relative_balance_error()
    );
    assert!((s - expect).abs() < 0.01 * expect);
    // Static: the elastic energy is half the work of gravity (linear response).
    assert!((en.elastic - 0.5 * en.work_gravity).abs() < 0.01 * en.elastic);
    assert!(en.relative_balance_error() < 0.01);
}

/// Sub-cycling: `advance` over a step 3.5 x the stable one reaches the same settlement.
#[test]
fn sub_cycled_advance_reaches_the_same_settlement() {
    let mat = ZoneMaterial::new("real", 950.0, Box::new(LinearElastic::new(15.68e6, 0.44).unwrap()), local()).unwrap();
    let mut m = column(0.1, 0.01, 2, 4, mat, ModelSettings::default(), true);
    let big = 3.5 * m.stable_time_step();
    let mut subs = 0;
    for _ in 0..3000 {
        m.apply_pressure("top", 100e3).unwrap();
        subs = m.advance(big).unwrap();
    }
    let top = m.face_set_nodes("top").unwrap();
    let s = -m.displacement(top[0] as usize).unwrap().z;
    let expect = 100e3 * 0.01 / e_oed(15.68e6, 0.44);
    println!("sub-cycled ({subs} sub-steps): settlement {s:.6e} m vs {expect:.6e} m");
    assert_eq!(subs, 4);
    assert!((s - expect).abs() < 0.01 * expect);
    assert!(m.step(big).is_err(), "a plain step above the stable one is refused");
}
