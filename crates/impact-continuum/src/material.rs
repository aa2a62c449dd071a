//! Zone materials: density, a constitutive model behind the [`Constitutive`] trait (linear
//! elastic, Mohr-Coulomb with tension cut-off), and damping (local and Rayleigh).

use crate::error::{ContinuumError, ContinuumResult};
use crate::tensor::Sym3;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Isotropic elastic moduli.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Moduli {
    /// Bulk modulus K [Pa].
    pub bulk: f64,
    /// Shear modulus G [Pa].
    pub shear: f64,
}

impl Moduli {
    /// From Young's modulus E [Pa] and Poisson's ratio nu [-].
    pub fn from_young_poisson(young: f64, poisson: f64) -> Moduli {
        Moduli { bulk: young / (3.0 * (1.0 - 2.0 * poisson)), shear: young / (2.0 * (1.0 + poisson)) }
    }

    /// P-wave (constrained) modulus K + 4G/3 [Pa].
    pub fn p_wave(&self) -> f64 {
        self.bulk + 4.0 * self.shear / 3.0
    }

    /// Young's modulus [Pa].
    pub fn young(&self) -> f64 {
        9.0 * self.bulk * self.shear / (3.0 * self.bulk + self.shear)
    }

    /// Poisson's ratio [-].
    pub fn poisson(&self) -> f64 {
        (3.0 * self.bulk - 2.0 * self.shear) / (2.0 * (3.0 * self.bulk + self.shear))
    }
}

/// Plastic state of one integration point.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct PlasticState {
    /// Accumulated plastic shear strain measure (sum of |deps_p1 - deps_p3|) [-].
    pub plastic_shear_strain: f64,
    /// Accumulated plastic volumetric strain (dilation positive) [-].
    pub plastic_volumetric_strain: f64,
    /// Failure mode of the last update: 0 elastic, 1 shear, 2 tension.
    pub mode: u8,
    /// Whether this point has ever yielded.
    pub ever_yielded: bool,
}

/// A constitutive model: updates a stress given a strain increment.
/// NOTE: implementations must be pure functions of their inputs (determinism).
pub trait Constitutive: Send + Sync + std::fmt::Debug {
    /// Elastic moduli used for the stable time step, damping and elastic energy.
    fn moduli(&self) -> Moduli;
    /// Updates `stress` [Pa] for the strain increment `strain_inc` [-] (tension positive) and
    /// returns the plastic work done in this increment per unit volume [J/m^3] (>= 0).
    fn update_stress(&self, stress: &mut Sym3, strain_inc: &Sym3, state: &mut PlasticState) -> f64;
    /// Short name for output.
    fn name(&self) -> &'static str;
    /// The model as a saved value (`model save`): a boxed model is written as this enum.
    fn saved(&self) -> SavedModel;
}

/// The constitutive models a model file can hold, by value.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub enum SavedModel {
    Elastic(LinearElastic),
    MohrCoulomb(MohrCoulomb),
}

impl SavedModel {
    /// The model boxed again.
    pub fn into_box(self) -> Box<dyn Constitutive> {
        match self {
            SavedModel::Elastic(m) => Box::new(m),
            SavedModel::MohrCoulomb(m) => Box::new(m),
        }
    }
}

/// Serde for a boxed model through [`SavedModel`] (`#[serde(with = ...)]`).
mod boxed_model {
    use super::{Constitutive, SavedModel};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(m: &Box<dyn Constitutive>, s: S) -> Result<S::Ok, S::Error> {
        m.saved().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Box<dyn Constitutive>, D::Error> {
        SavedModel::deserialize(d).map(SavedModel::into_box)
    }
}

/// Linear isotropic elasticity (incremental form; exact for small strain).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct LinearElastic {
    /// Elastic moduli.
    pub moduli: Moduli,
}

impl LinearElastic {
    /// From Young's modulus [Pa] and Poisson's ratio [-]; checks 0 < E and -1 < nu < 0.5.
    pub fn new(young: f64, poisson: f64) -> ContinuumResult<Self> {
        check_elastic("elastic", young, poisson)?;
        Ok(LinearElastic { moduli: Moduli::from_young_poisson(young, poisson) })
    }
}

fn check_elastic(name: &str, young: f64, poisson: f64) -> ContinuumResult<()> {
    if !(young.is_finite() && young > 0.0) {
        return Err(ContinuumError::InvalidMaterial {
            material: name.into(),
            what: format!("Young's modulus must be positive, got {young} Pa"),
        });
    }
    if !(poisson > -1.0 && poisson < 0.5) {
        return Err(ContinuumError::InvalidMaterial {
            material: name.into(),
            what: format!("Poisson's ratio must be in (-1, 0.5), got {poisson}"),
        });
    }
    Ok(())
}

impl Constitutive for LinearElastic {
    fn moduli(&self) -> Moduli {
        self.moduli
    }
    fn update_stress(&self, stress: &mut Sym3, strain_inc: &Sym3, state: &mut PlasticState) -> f64 {
        let d = Sym3::elastic(strain_inc, self.moduli.bulk, self.moduli.shear);
        *stress = stress.add_scaled(&d, 1.0);
        state.mode = 0;
        0.0
    }
    fn name(&self) -> &'static str {
        "elastic"
    }
    fn saved(&self) -> SavedModel {
        SavedModel::Elastic(*self)
    }
}

/// Mohr-Coulomb elastic-perfectly plastic model with tension cut-off and non-associated flow
/// (dilation angle psi), return mapping in principal stresses as in FLAC's implementation:
/// shear yield `f_s = s1 - s3 N_phi + 2 c sqrt(N_phi)`, tension `f_t = sigma_t - s3`,
/// flow potentials `g_s = s1 - s3 N_psi`, `g_t = -s3`; s1 <= s2 <= s3 (compression negative).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct MohrCoulomb {
    /// Elastic moduli.
    pub moduli: Moduli,
    /// Cohesion c [Pa].
    pub cohesion: f64,
    /// Friction angle phi [rad].
    pub friction: f64,
    /// Dilation angle psi [rad].
    pub dilation: f64,
    /// Tensile strength sigma_t [Pa] (already limited to the apex c / tan(phi)).
    pub tension: f64,
}

impl MohrCoulomb {
    /// From E [Pa], nu [-], cohesion [Pa], friction angle [deg], dilation angle [deg] and
    /// tensile strength [Pa] (`None`: the apex value c / tan(phi)).
    pub fn new(
        young: f64,
        poisson: f64,
        cohesion: f64,
        friction_deg: f64,
        dilation_deg: f64,
        tension: Option<f64>,
    ) -> ContinuumResult<Self> {
        check_elastic("mohr-coulomb", young, poisson)?;
        let bad = |what: String| ContinuumError::InvalidMaterial { material: "mohr-coulomb".into(), what };
        if !(cohesion >= 0.0 && cohesion.is_finite()) {
            return Err(bad(format!("cohesion must be >= 0, got {cohesion} Pa")));
        }
        if !(0.0..90.0).contains(&friction_deg) {
            return Err(bad(format!("friction angle must be in [0, 90) deg, got {friction_deg}")));
        }
        if !(0.0..=friction_deg).contains(&dilation_deg) {
            return Err(bad(format!("dilation angle must be in [0, friction], got {dilation_deg}")));
        }
        let phi = friction_deg.to_radians();
        let apex = if phi > 0.0 { cohesion / phi.tan() } else { f64::INFINITY };
        let t = tension.unwrap_or(apex).min(apex);
        if t < 0.0 {
            return Err(bad(format!("tensile strength must be >= 0, got {t} Pa")));
        }
        Ok(MohrCoulomb {
            moduli: Moduli::from_young_poisson(young, poisson),
            cohesion,
            friction: phi,
            dilation: dilation_deg.to_radians(),
            tension: t,
        })
    }

    /// N_phi = (1 + sin phi) / (1 - sin phi).
    pub fn n_phi(&self) -> f64 {
        let s = self.friction.sin();
        (1.0 + s) / (1.0 - s)
    }

    /// True when stress `s` is inside both the shear and the tension surface by a bound that
    /// needs one square root: with mean q and deviatoric norm |s_dev| = sqrt(6) p, every
    /// principal value lies within q +- 2p, and s_min - N_phi s_max >= q (1 - N_phi) - c_dev p,
    /// c_dev = sqrt(6) |a - mean(a)| for a = (1, 0, -N_phi) (Cauchy-Schwarz on the deviatoric
    /// plane). Conservative: false only sends the point to the exact check.
    fn surely_elastic(&self, s: &Sym3) -> bool {
        let n = self.n_phi();
        let a = s.0;
        let q = s.mean();
        let p2 = (a[0] - q).powi(2)
            + (a[1] - q).powi(2)
            + (a[2] - q).powi(2)
            + 2.0 * (a[3] * a[3] + a[4] * a[4] + a[5] * a[5]);
        let p = (p2 / 6.0).sqrt();
        // |a - mean(a)|^2 for a = (1, 0, -n): (2/3)(1 + n + n^2).
        let c_dev = (6.0 * (2.0 / 3.0) * (1.0 + n + n * n)).sqrt();
        let shear = q * (1.0 - n) - c_dev * p + 2.0 * self.cohesion * n.sqrt();
        shear > 0.0 && q + 2.0 * p < self.tension
    }

    fn n_psi(&self) -> f64 {
        let s = self.dilation.sin();
        (1.0 + s) / (1.0 - s)
    }
}

impl Constitutive for MohrCoulomb {
    fn moduli(&self) -> Moduli {
        self.moduli
    }

    fn update_stress(&self, stress: &mut Sym3, strain_inc: &Sym3, state: &mut PlasticState) -> f64 {
        let (k, g) = (self.moduli.bulk, self.moduli.shear);
        let trial = stress.add_scaled(&Sym3::elastic(strain_inc, k, g), 1.0);
        // Elastic checks, cheapest first: a bound without trigonometry, then the closed-form
        // principal values; eigenvectors only if yielding.
        if self.surely_elastic(&trial) {
            *stress = trial;
            state.mode = 0;
            return 0.0;
        }
        let (lo, hi) = principal_extremes(&trial);
        let sq0 = self.n_phi().sqrt();
        if lo - hi * sq0 * sq0 + 2.0 * self.cohesion * sq0 >= 0.0 && self.tension - hi >= 0.0 {
            *stress = trial;
            state.mode = 0;
            return 0.0;
        }
        let eig = SymmetricEigen::new(trial.to_matrix());
        // Sort principal values ascending: s1 most compressive.
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let s = Vector3::new(eig.eigenvalues[idx[0]], eig.eigenvalues[idx[1]], eig.eigenvalues[idx[2]]);
        let nphi = self.n_phi();
        let npsi = self.n_psi();
        let sq = nphi.sqrt();
        let a1 = k + 4.0 * g / 3.0;
        let a2 = k - 2.0 * g / 3.0;
        let fs = s[0] - s[2] * nphi + 2.0 * self.cohesion * sq;
        let ft = self.tension - s[2];
        let sp = self.tension * nphi - 2.0 * self.cohesion * sq;
        let ap = (1.0 + nphi * nphi).sqrt() + nphi;
        let h = ft + ap * (s[0] - sp);
        let mut n = s;
        let mode;
        if fs < 0.0 && h <= 0.0 {
            // Per unit multiplier, the shear correction of plane (s1, s3) is -(A, B, C).
            let ca = a1 - a2 * npsi;
            let cb = a2 * (1.0 - npsi);
            let cc = a2 - a1 * npsi;
            let lam = fs / (ca - cc * nphi);
            n[0] -= lam * ca;
            n[1] -= lam * cb;
            n[2] -= lam * cc;
            // NOTE: at an edge of the hexagonal cone (s2 = s3: triaxial compression; s1 = s2:
            // extension) the one-plane return breaks the ordering; return to the edge with
            // two multipliers instead (both planes active).
            let c2 = 2.0 * self.cohesion * sq;
            if n[1] > n[2] {
                let fb = s[0] - s[1] * nphi + c2;
                let (p, q) = (-ca + nphi * cc, -ca + nphi * cb);
                let det = p * p - q * q;
                let la = (-fs * p + fb * q) / det;
                let lb = (-fb * p + fs * q) / det;
                n = s;
                n[0] -= (la + lb) * ca;
                n[1] -= la * cb + lb * cc;
                n[2] -= la * cc + lb * cb;
            } else if n[1] < n[0] {
                let fc = s[1] - s[2] * nphi + c2;
                let (p, r) = (-ca + nphi * cc, -cb + nphi * cc);
                let det = p * p - r * r;
                let la = (-fs * p + fc * r) / det;
                let lc = (-fc * p + fs * r) / det;
                n = s;
                n[0] -= la * ca + lc * cb;
                n[1] -= la * cb + lc * ca;
                n[2] -= (la + lc) * cc;
            }
            mode = 1;
        } else if ft < 0.0 {
            let lam = ft / a1;
            n[0] += lam * a2;
            n[1] += lam * a2;
            n[2] += lam * a1;
            // NOTE: near the apex the intermediate values may still exceed sigma_t.
            n[0] = n[0].min(self.tension);
            n[1] = n[1].min(self.tension);
            mode = 2;
        } else {
            *stress = trial;
            state.mode = 0;
            return 0.0;
        }
        // Plastic strain (principal frame) = C^-1 (trial - new).
        let d = s - n;
        let trd = d.sum();
        let dep = d.map(|x| (x - trd / 3.0) / (2.0 * g)).add_scalar(trd / (9.0 * k));
        let work = n.dot(&dep).max(0.0);
        state.plastic_shear_strain += (dep[0] - dep[2]).abs();
        state.plastic_volumetric_strain += dep.sum();
        state.mode = mode;
        state.ever_yielded = true;
        let mut m = Matrix3::zeros();
        for (i, &col) in idx.iter().enumerate() {
            let v = eig.eigenvectors.column(col);
            m += n[i] * v * v.transpose();
        }
        *stress = Sym3::from_matrix(&m);
        work
    }

    fn name(&self) -> &'static str {
        "mohr-coulomb"
    }
    fn saved(&self) -> SavedModel {
        SavedModel::MohrCoulomb(*self)
    }
}

/// Smallest and largest principal values of a symmetric tensor (closed form, trigonometric).
fn principal_extremes(s: &Sym3) -> (f64, f64) {
    let a = s.0;
    let q = s.mean();
    let p1 = a[3] * a[3] + a[4] * a[4] + a[5] * a[5];
    let p2 = (a[0] - q).powi(2) + (a[1] - q).powi(2) + (a[2] - q).powi(2) + 2.0 * p1;
    if p2 <= 0.0 {
        return (q, q);
    }
    let p = (p2 / 6.0).sqrt();
    let b = Sym3([(a[0] - q) / p, (a[1] - q) / p, (a[2] - q) / p, a[3] / p, a[4] / p, a[5] / p]);
    let r = (0.5 * b.to_matrix().determinant()).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let hi = q + 2.0 * p * phi.cos();
    let lo = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    (lo, hi)
}

/// Rayleigh damping `C = alpha M + beta K`, applied per zone (mass part at the nodes,
/// stiffness part as a viscous stress `beta C : strain_rate`).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Rayleigh {
    /// Mass-proportional coefficient alpha [1/s].
    pub alpha: f64,
    /// Stiffness-proportional coefficient beta [s].
    pub beta: f64,
}

impl Rayleigh {
    /// Stiffness-proportional damping with critical ratio `ratio` [-] at `frequency` [Hz]:
    /// beta = 2 ratio / omega (ratio grows linearly with frequency above it).
    pub fn stiffness_proportional(ratio: f64, frequency: f64) -> Rayleigh {
        let w = 2.0 * std::f64::consts::PI * frequency;
        Rayleigh { alpha: 0.0, beta: 2.0 * ratio / w }
    }

    /// Mass and stiffness parts equal at `frequency` [Hz] (FLAC's choice): the ratio is
    /// `ratio` there and larger on both sides. alpha = ratio omega, beta = ratio / omega.
    pub fn balanced(ratio: f64, frequency: f64) -> Rayleigh {
        let w = 2.0 * std::f64::consts::PI * frequency;
        Rayleigh { alpha: ratio * w, beta: ratio / w }
    }

    /// Critical damping ratio at angular frequency `omega` [rad/s].
    pub fn ratio_at(&self, omega: f64) -> f64 {
        0.5 * (self.alpha / omega + self.beta * omega)
    }
}

/// Damping of a zone material.
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct ZoneDamping {
    /// FLAC-style local damping coefficient alpha [-] (0: none) on the material's nodes:
    /// `F_d = -alpha |F_unbal| sign(v)` per degree of freedom.
    pub local: f64,
    /// Optional Rayleigh damping.
    pub rayleigh: Option<Rayleigh>,
}

impl ZoneDamping {
    /// Local damping whose free-vibration decay matches viscous damping ratio `ratio` [-]:
    /// an oscillator with local damping alpha loses (1-alpha)/(1+alpha) of its amplitude per
    /// cycle, so alpha = tanh(delta / 2) with delta = 2 pi ratio / sqrt(1 - ratio^2) (about
    /// pi ratio, FLAC's rule). Frequency-independent and with no stiffness-damping step penalty.
    pub fn local_for_ratio(ratio: f64) -> ZoneDamping {
        let delta = 2.0 * std::f64::consts::PI * ratio / (1.0 - ratio * ratio).sqrt();
        ZoneDamping { local: (0.5 * delta).tanh(), rayleigh: None }
    }
}

/// A zone material: density, constitutive model and damping.
#[derive(serde::Serialize, serde::Deserialize, Debug)]
pub struct ZoneMaterial {
    /// Name (for messages and output).
    pub name: String,
    /// Mass density [kg/m^3].
    pub density: f64,
    /// Constitutive model.
    #[serde(with = "boxed_model")]
    pub model: Box<dyn Constitutive>,
    /// Damping.
    pub damping: ZoneDamping,
}

impl ZoneMaterial {
    /// A material; checks the density is positive and the damping coefficients are >= 0.
    pub fn new(name: &str, density: f64, model: Box<dyn Constitutive>, damping: ZoneDamping) -> ContinuumResult<Self> {
        let bad = |what: String| ContinuumError::InvalidMaterial { material: name.into(), what };
        if !(density.is_finite() && density > 0.0) {
            return Err(bad(format!("density must be positive, got {density} kg/m^3")));
        }
        if !(0.0..1.0).contains(&damping.local) {
            return Err(bad(format!("local damping must be in [0, 1), got {}", damping.local)));
        }
        if let Some(r) = damping.rayleigh {
            if !(r.alpha >= 0.0 && r.beta >= 0.0) {
                return Err(bad(format!("Rayleigh coefficients must be >= 0, got {r:?}")));
            }
        }
        Ok(ZoneMaterial { name: name.into(), density, model, damping })
    }

    /// P-wave speed Cp = sqrt((K + 4G/3) / rho) [m/s].
    pub fn p_wave_speed(&self) -> f64 {
        (self.model.moduli().p_wave() / self.density).sqrt()
    }

    /// Shear-wave speed Cs = sqrt(G / rho) [m/s].
    pub fn s_wave_speed(&self) -> f64 {
        (self.model.moduli().shear / self.density).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The one-square-root bound never calls a stress elastic that the exact principal-value
    /// check calls yielding (it may only be more cautious), over random stresses around the
    /// capping's and the subgrade's surfaces (Table 3 strengths); and it does pass most
    /// stresses well inside, or it would save nothing.
    #[test]
    fn the_cheap_elastic_bound_is_conservative() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (c, phi, t) in [(2e3, 39.0, None), (30e3, 25.0, None), (10e3, 30.0, Some(1e3)), (0.0, 35.0, None)] {
            let mc = MohrCoulomb::new(100e6, 0.3, c, phi, 9.0, t).unwrap();
            let (mut passed, mut inside) = (0, 0);
            for _ in 0..20000 {
                let scale = 10f64.powf(rng.random_range(2.0..6.0));
                let mut s = Sym3([0.0; 6]);
                for k in 0..6 {
                    s.0[k] = rng.random_range(-1.0..1.0) * scale;
                }
                s.0[0] -= scale;
                s.0[1] -= scale;
                s.0[2] -= scale;
                let (lo, hi) = principal_extremes(&s);
                let sq = mc.n_phi().sqrt();
                let exact = lo - hi * sq * sq + 2.0 * mc.cohesion * sq >= 0.0 && mc.tension - hi >= 0.0;
                let cheap = mc.surely_elastic(&s);
                assert!(!cheap || exact, "bound says elastic, exact says yielding: {s:?} (c {c}, phi {phi})");
                passed += cheap as u32;
                inside += exact as u32;
            }
            assert!(
                inside > 1000 && passed * 10 > inside * 3,
                "c {c} phi {phi}: {passed} of {inside} elastic passed the bound"
            );
        }
    }
}
