//! Shared helpers of the continuum tests: the paper's layer materials (Table 3) and a
//! laterally constrained column (1-D conditions) built from a box mesh.
#![allow(dead_code)]

use impact_continuum::{
    ContinuumModel, HexMesh, LinearElastic, ModelSettings, Support, Vec3, ZoneDamping, ZoneMaterial,
};

/// The paper's rubber mat (REAL): E 15.68 MPa, nu 0.44, rho 950 kg/m^3 (Table 3).
pub fn mat(damping: ZoneDamping) -> ZoneMaterial {
    let m = impact_continuum::paper::real(damping).unwrap();
    assert_eq!(m.model.moduli().young().round(), 15.68e6);
    m
}

/// The paper's capping, elastic part: E 120 MPa, nu 0.3, rho 1955 kg/m^3 (Table 3).
pub fn capping_elastic(damping: ZoneDamping) -> ZoneMaterial {
    ZoneMaterial::new("capping", 1955.0, Box::new(LinearElastic::new(120e6, 0.3).unwrap()), damping).unwrap()
}

/// The paper's subgrade as Mohr-Coulomb: 55 MPa, 0.3, c 30 kPa, phi 25, psi 9, rho 1850.
pub fn subgrade_mc(damping: ZoneDamping) -> ZoneMaterial {
    impact_continuum::paper::subgrade(damping).unwrap()
}

/// Oedometric modulus E (1 - nu) / ((1 + nu)(1 - 2 nu)) [Pa].
pub fn e_oed(e: f64, nu: f64) -> f64 {
    e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
}

/// A column `nx x nx x nz` of side `w` and height `h` with lateral rollers (x fixed on the x
/// faces, y on the y faces) and, if `fixed_base`, the base fixed vertically.
pub fn column(
    w: f64,
    h: f64,
    nx: usize,
    nz: usize,
    material: ZoneMaterial,
    settings: ModelSettings,
    fixed_base: bool,
) -> ContinuumModel {
    let mesh = HexMesh::boxed(Vec3::zeros(), Vec3::new(w, w, h), [nx, nx, nz], 0).unwrap();
    let mut m = ContinuumModel::new(mesh, vec![material], settings).unwrap();
    m.support("xmin", Support::Roller(0)).unwrap();
    m.support("xmax", Support::Roller(0)).unwrap();
    m.support("ymin", Support::Roller(1)).unwrap();
    m.support("ymax", Support::Roller(1)).unwrap();
    if fixed_base {
        m.support("bottom", Support::Roller(2)).unwrap();
    }
    m
}

/// Index of the zone of a `1 x 1 x nz` column whose centre is closest to elevation `z`.
pub fn column_zone_at(m: &ContinuumModel, z: f64) -> usize {
    (0..m.zone_count())
        .min_by(|&a, &b| {
            (m.zone_centroid(a).unwrap().z - z).abs().total_cmp(&(m.zone_centroid(b).unwrap().z - z).abs())
        })
        .unwrap()
}
