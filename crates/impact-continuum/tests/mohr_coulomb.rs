//! Mohr-Coulomb: a drained triaxial compression of the paper's subgrade and capping (Table 3)
//! yields at the analytic deviator sigma1 = sigma3 N_phi + 2 c sqrt(N_phi),
//! N_phi = (1 + sin phi) / (1 - sin phi) (Mohr-Coulomb criterion in principal stresses), and
//! the tension cut-off holds a uniaxial tension at sigma_t.

mod common;
use common::*;
use impact_continuum::{
    Constitutive, ContinuumModel, HexMesh, ModelSettings, MohrCoulomb, PlasticState, Support, Sym3, Vec3, ZoneDamping,
    ZoneMaterial,
};

/// Triaxial test on a 1 m cube of 2x2x2 zones: confining pressure `s3` [Pa], then the top
/// pushed down at constant velocity to 2% axial strain. Returns the final axial stress
/// (compression positive) and the model.
fn triaxial(mc: MohrCoulomb, rho: f64, s3: f64) -> (f64, ContinuumModel) {
    let mesh = HexMesh::boxed(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0), [2, 2, 2], 0).unwrap();
    let mat = ZoneMaterial::new("soil", rho, Box::new(mc), ZoneDamping { local: 0.8, rayleigh: None }).unwrap();
    let mut m = ContinuumModel::new(mesh, vec![mat], ModelSettings::default()).unwrap();
    m.support("xmin", Support::Roller(0)).unwrap();
    m.support("ymin", Support::Roller(1)).unwrap();
    m.support("bottom", Support::Roller(2)).unwrap();
    let dt = m.stable_time_step();
    for _ in 0..3000 {
        for set in ["xmax", "ymax", "top"] {
            m.apply_pressure(set, s3).unwrap();
        }
        m.step(dt).unwrap();
    }
    let steps = 20_000;
    let v = 0.02 / (steps as f64 * dt);
    for n in m.face_set_nodes("top").unwrap() {
        m.set_velocity(n as usize, Vec3::new(0.0, 0.0, -v), [false, false, true]).unwrap();
    }
    for _ in 0..steps {
        for set in ["xmax", "ymax"] {
            m.apply_pressure(set, s3).unwrap();
        }
        m.step(dt).unwrap();
    }
    let mean_szz = (0..m.zone_count()).map(|z| m.zone_stress(z).unwrap().0[2]).sum::<f64>() / m.zone_count() as f64;
    (-mean_szz, m)
}

/// Yield stress within 2% for the subgrade (c 30 kPa, phi 25, psi 9) and the capping
/// (c 2 kPa, phi 39, psi 9) at 100 kPa confinement; plastic work is dissipated, the sample
/// dilates (psi > 0), and the energy balance closes.
#[test]
fn triaxial_yield_at_the_mohr_coulomb_stress() {
    let s3 = 100e3;
    for (name, e, c, phi, rho) in [("subgrade", 55e6, 30e3, 25.0, 1850.0), ("capping", 120e6, 2e3, 39.0, 1955.0)] {
        let mc = MohrCoulomb::new(e, 0.3, c, phi, 9.0, None).unwrap();
        let np = mc.n_phi();
        let expect = s3 * np + 2.0 * c * np.sqrt();
        let (s1, m) = triaxial(mc, rho, s3);
        let err = (s1 - expect).abs() / expect;
        let en = m.energy();
        let ps = m.plastic_states(0).unwrap()[0];
        println!(
            "{name}: sigma1 {s1:.1} Pa vs {expect:.1} Pa ({:.3}%), plastic {:.3e} J, dilation {:.3e}, balance {:.2e}",
            err * 100.0,
            en.plastic,
            ps.plastic_volumetric_strain,
            en.relative_balance_error()
        );
        assert!(err < 0.02, "{name}: yield error {err}");
        assert!(en.plastic > 0.0 && ps.ever_yielded && ps.plastic_volumetric_strain > 0.0);
        assert!(en.relative_balance_error() < 0.01, "{name}: balance {}", en.relative_balance_error());
    }
}

/// Uniaxial tension through the constitutive model: the stress stops at the tensile strength
/// (here 5 kPa, below the apex c / tan(phi)), and the apex caps a larger request.
#[test]
fn tension_cut_off_holds() {
    let mc = MohrCoulomb::new(55e6, 0.3, 30e3, 25.0, 9.0, Some(5e3)).unwrap();
    assert_eq!(mc.tension, 5e3);
    let nu = 0.3;
    let mut s = Sym3::ZERO;
    let mut st = PlasticState::default();
    // Uniaxial-stress strain path: e_zz = de, e_xx = e_yy = -nu de.
    let de = 1e-6;
    for _ in 0..200 {
        mc.update_stress(&mut s, &Sym3([-nu * de, -nu * de, de, 0.0, 0.0, 0.0]), &mut st);
    }
    println!("tension: szz {:.1} Pa, mode {}", s.0[2], st.mode);
    assert!((s.0[2] - 5e3).abs() < 1e-6 * 5e3, "szz {}", s.0[2]);
    assert_eq!(st.mode, 2);
    let capped = MohrCoulomb::new(55e6, 0.3, 30e3, 25.0, 9.0, Some(1e9)).unwrap();
    let apex = 30e3 / 25f64.to_radians().tan();
    assert!((capped.tension - apex).abs() < 1e-9 * apex);
    let _ = subgrade_mc(ZoneDamping::default());
}
