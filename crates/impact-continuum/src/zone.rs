//! Zone kernels: one hexahedral zone's strain increment, stress update (through the material's
//! constitutive model), viscous stress, nodal forces and energy increments, for B-bar (2x2x2)
//! and one-point (Flanagan-Belytschko hourglass) integration.

use crate::Vec3;
use crate::hex::{self, HexGeometry};
use crate::material::{PlasticState, ZoneMaterial};
use crate::model::Integration;
use crate::tensor::Sym3;
use nalgebra::Matrix3;

/// Inputs of one zone update.
#[derive(Clone, Copy)]
pub(crate) struct ZoneStep<'a> {
    /// Geometry the strain increment is measured on (mid-increment in large strain).
    pub kin: &'a HexGeometry,
    /// Geometry the forces act on (current in large strain).
    pub geo: &'a HexGeometry,
    /// Nodal displacement increments x(n) - x(n-1) [m].
    pub dx: &'a [Vec3; 8],
    /// The zone's material.
    pub mat: &'a ZoneMaterial,
    /// Large-strain mode (Jaumann rotation of the stress).
    pub large: bool,
    /// Previous time step [s] (strain rate for the viscous stress).
    pub dt_prev: f64,
    /// Integration rule.
    pub integration: Integration,
    /// Hourglass shape vectors of the zone (reduced integration only): built on the current
    /// positions in large strain, once on the reference ones otherwise.
    pub hourglass: Option<&'a HourglassBasis>,
}

/// A zone's Flanagan-Belytschko hourglass shape vectors and the sum of its squared uniform
/// gradients [1/m^2] (the stiffness scale), fixed for a small-strain zone.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default)]
pub(crate) struct HourglassBasis {
    /// gamma[alpha][a] [-].
    pub gamma: [[f64; 8]; 4],
    /// sum_a b_a . b_a [1/m^2].
    pub bb: f64,
}

impl HourglassBasis {
    /// The basis of a zone with node positions `x` [m] and uniform gradients `b` [1/m].
    pub fn new(x: &[Vec3; 8], b: &[Vec3; 8]) -> Self {
        HourglassBasis { gamma: hex::hourglass_vectors(x, b), bb: b.iter().map(|v| v.norm_squared()).sum() }
    }
}

/// Per-zone per-step energy increments [J] (summed in zone order).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default)]
pub(crate) struct ZoneEnergy {
    pub stress_work: f64,
    pub viscous: f64,
    pub plastic: f64,
    pub elastic: f64,
}

/// Per-zone mechanical state.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default)]
pub(crate) struct ZoneState {
    /// Stress at each Gauss point [Pa].
    pub stress: [Sym3; 8],
    /// Viscous (stiffness-proportional Rayleigh) stress of the last step [Pa].
    pub viscous: [Sym3; 8],
    /// Plastic state at each Gauss point.
    pub plastic: [PlasticState; 8],
    /// Hourglass generalised forces per mode (reduced integration) [N].
    pub hourglass: [Vec3; 4],
}

/// One zone's update: strain increment (B-bar) on geometry `kin`, stress, viscous stress,
/// forces (on geometry `geo`) and energy.
pub(crate) fn zone_update(z: &ZoneStep, st: &mut ZoneState, force: &mut [Vec3; 8], en: &mut ZoneEnergy) {
    if let (Integration::Reduced { hourglass }, Some(hg)) = (z.integration, z.hourglass) {
        zone_update_reduced(z, hourglass, hg, st, force, en);
        return;
    }
    let ZoneStep { kin, geo, dx, mat, large, dt_prev, .. } = *z;
    let mo = mat.model.moduli();
    let beta = mat.damping.rayleigh.map_or(0.0, |r| r.beta);
    let visc_scale = if beta > 0.0 && dt_prev > 0.0 { beta / dt_prev } else { 0.0 };
    let mut div_bar = 0.0;
    for a in 0..8 {
        div_bar += dx[a].dot(&kin.bbar[a]);
    }
    *force = [Vec3::zeros(); 8];
    *en = ZoneEnergy::default();
    for g in 0..8 {
        let mut l = Matrix3::zeros();
        for a in 0..8 {
            l += dx[a] * kin.grad[g][a].transpose();
        }
        let d = Sym3::from_matrix(&l);
        let dbar = d.dev().add_scaled(&Sym3::iso(1.0), div_bar / 3.0);
        let mut s = st.stress[g];
        if large {
            let w = 0.5 * (l - l.transpose());
            s = s.jaumann_rotate(&w, 1.0);
        }
        let s_old = s;
        let wp = mat.model.update_stress(&mut s, &dbar, &mut st.plastic[g]);
        st.stress[g] = s;
        let visc = Sym3::elastic(&dbar, mo.bulk, mo.shear).scale(visc_scale);
        let (wk, wj) = (kin.wj[g], geo.wj[g]);
        en.stress_work += 0.5 * s_old.add_scaled(&s, 1.0).ddot(&dbar) * wk;
        en.viscous += 0.5 * st.viscous[g].add_scaled(&visc, 1.0).ddot(&dbar) * wk;
        en.plastic += wp * wk;
        en.elastic += s.elastic_energy_density(mo.bulk, mo.shear) * wj;
        st.viscous[g] = visc;
        let total = s.add_scaled(&visc, 1.0);
        let p = total.mean();
        let dev = total.dev().to_matrix();
        for a in 0..8 {
            force[a] -= (dev * geo.grad[g][a] + geo.bbar[a] * p) * wj;
        }
    }
}

/// One-point zone update (uniform gradient = the volume-averaged `bbar`) with
/// Flanagan-Belytschko stiffness hourglass control; `hg` holds the hourglass vectors (built
/// on the current positions in large strain, the reference ones otherwise).
fn zone_update_reduced(
    z: &ZoneStep,
    kappa: f64,
    hg: &HourglassBasis,
    st: &mut ZoneState,
    force: &mut [Vec3; 8],
    en: &mut ZoneEnergy,
) {
    let ZoneStep { kin, geo, dx, mat, large, dt_prev, .. } = *z;
    let mo = mat.model.moduli();
    let beta = mat.damping.rayleigh.map_or(0.0, |r| r.beta);
    let visc_scale = if beta > 0.0 && dt_prev > 0.0 { beta / dt_prev } else { 0.0 };
    let mut l = Matrix3::zeros();
    for a in 0..8 {
        l += dx[a] * kin.bbar[a].transpose();
    }
    let d = Sym3::from_matrix(&l);
    let mut s = st.stress[0];
    if large {
        s = s.jaumann_rotate(&(0.5 * (l - l.transpose())), 1.0);
    }
    let s_old = s;
    let mut ps = st.plastic[0];
    let wp = mat.model.update_stress(&mut s, &d, &mut ps);
    let visc = Sym3::elastic(&d, mo.bulk, mo.shear).scale(visc_scale);
    let (vk, v) = (kin.volume, geo.volume);
    *en = ZoneEnergy {
        stress_work: 0.5 * s_old.add_scaled(&s, 1.0).ddot(&d) * vk,
        viscous: 0.5 * st.viscous[0].add_scaled(&visc, 1.0).ddot(&d) * vk,
        plastic: wp * vk,
        elastic: s.elastic_energy_density(mo.bulk, mo.shear) * v,
    };
    st.stress = [s; 8];
    st.viscous = [visc; 8];
    st.plastic = [ps; 8];
    let total = s.add_scaled(&visc, 1.0).to_matrix();
    for a in 0..8 {
        force[a] = -(total * geo.bbar[a]) * v;
    }
    // Hourglass: generalised displacement increments dq = sum_a gamma_a dx_a, stiffness k.
    let HourglassBasis { gamma, bb } = *hg;
    // NOTE: scaled with 2G, not K + 4G/3: hourglass modes are bending-like (shear-governed), and
    // the P-wave modulus over-stiffens them as nu -> 0.5.
    let k = kappa * 2.0 * mo.shear * v * bb / 8.0;
    for (alpha, g) in gamma.iter().enumerate() {
        let dq = (0..8).fold(Vec3::zeros(), |acc, a| acc + dx[a] * g[a]);
        let q_old = st.hourglass[alpha];
        let q = q_old + dq * k;
        st.hourglass[alpha] = q;
        en.stress_work += 0.5 * (q_old + q).dot(&dq);
        if k > 0.0 {
            en.elastic += 0.5 * q.norm_squared() / k;
        }
        for a in 0..8 {
            force[a] -= q * g[a];
        }
    }
}
