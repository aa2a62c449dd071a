//! Materials and the contact law of each material pair (linear PFC-style or Hertz-Mindlin).

use crate::error::{DemError, DemResult};

/// Index of a material in the `World`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct MaterialId(pub u16);

/// Bulk and contact properties of one material.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Density [kg/m^3].
    pub density: f64,
    /// Linear model normal contact stiffness [N/m].
    pub kn: f64,
    /// Linear model shear contact stiffness [N/m].
    pub ks: f64,
    /// Coulomb friction coefficient [-].
    pub friction: f64,
    /// PFC local (non-viscous) damping coefficient alpha [-], 0 = none.
    pub local_damping: f64,
    /// Young's modulus for Hertz-Mindlin [Pa].
    pub young: f64,
    /// Poisson's ratio for Hertz-Mindlin [-].
    pub poisson: f64,
    /// Coefficient of restitution for Hertz-Mindlin [-], in (0, 1].
    pub restitution: f64,
    /// Linear model normal dashpot, fraction of critical damping [-].
    pub normal_damping_ratio: f64,
    /// Linear model shear dashpot, fraction of critical damping [-].
    pub shear_damping_ratio: f64,
    /// Rolling resistance coefficient mu_r [-] (PFC's `rr_fric`), 0 = none: at a linear
    /// contact a bending moment of stiffness `ks R^2` resists relative rolling, up to
    /// `mu_r R Fn` (`rolling` module).
    pub rolling_friction: f64,
    /// Rolling dashpot, fraction of the critical damping `2 sqrt(k_r I_r)` of the relative
    /// rotation about the contact point [-] (Ai et al. 2011's type C model; 0 = PFC's
    /// rrlinear, none); it acts only while the rolling moment is below its cap.
    pub rolling_damping: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            density: 2500.0,
            kn: 1e6,
            ks: 1e6,
            friction: 0.5,
            local_damping: 0.0,
            young: 1e7,
            poisson: 0.3,
            restitution: 1.0,
            normal_damping_ratio: 0.0,
            shear_damping_ratio: 0.0,
            rolling_friction: 0.0,
            rolling_damping: 0.0,
        }
    }
}

impl Material {
    /// Checks every field's range.
    pub fn validate(&self) -> DemResult<()> {
        let bad = |what: &'static str, detail: String| Err(DemError::InvalidParameter { what, detail });
        if !(self.density > 0.0 && self.density.is_finite()) {
            return bad("density", format!("{} kg/m^3 must be positive", self.density));
        }
        if !(self.kn >= 0.0 && self.ks >= 0.0 && self.kn.is_finite() && self.ks.is_finite()) {
            return bad("stiffness", format!("kn {} ks {} N/m must be >= 0", self.kn, self.ks));
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return bad("friction", format!("{} must be >= 0", self.friction));
        }
        if !(0.0..1.0).contains(&self.local_damping) {
            return bad("local damping", format!("{} must be in [0, 1)", self.local_damping));
        }
        if !(self.young > 0.0 && self.poisson > -1.0 && self.poisson < 0.5) {
            return bad("elastic constants", format!("E {} Pa, nu {}", self.young, self.poisson));
        }
        if !(self.restitution > 0.0 && self.restitution <= 1.0) {
            return bad("restitution", format!("{} must be in (0, 1]", self.restitution));
        }
        if !(self.normal_damping_ratio >= 0.0 && self.shear_damping_ratio >= 0.0) {
            return bad("damping ratio", "dashpot ratios must be >= 0".into());
        }
        if !(self.rolling_friction >= 0.0 && self.rolling_friction.is_finite()) {
            return bad("rolling friction", format!("{} must be >= 0", self.rolling_friction));
        }
        if !(self.rolling_damping >= 0.0 && self.rolling_damping.is_finite()) {
            return bad("rolling damping", format!("{} must be >= 0", self.rolling_damping));
        }
        Ok(())
    }
}

/// Rolling resistance of a linear law: coefficient mu_r and dashpot ratio (`rolling` module).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Default)]
pub struct RollingLaw {
    /// Rolling resistance coefficient mu_r [-], 0 = none: moment cap mu_r R* Fn.
    pub friction: f64,
    /// Rolling dashpot, fraction of critical damping of the relative rotation [-].
    pub damping: f64,
}

/// Which contact law a material pair uses.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// PFC linear: kn*overlap, incremental shear, Coulomb slip, optional dashpots.
    Linear,
    /// Hertz-Mindlin with tangential history as in LIGGGHTS 3.8.
    HertzMindlin,
}

/// Resolved parameters of the contact law between two materials.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub enum PairLaw {
    /// PFC linear model.
    Linear {
        /// Normal stiffness [N/m].
        kn: f64,
        /// Shear stiffness [N/m].
        ks: f64,
        /// Friction coefficient [-].
        friction: f64,
        /// Normal dashpot critical damping ratio [-].
        beta_n: f64,
        /// Shear dashpot critical damping ratio [-].
        beta_s: f64,
        /// Cut the total normal force (spring + dashpot) at zero (PFC dp_mode 1).
        no_tension_dashpot: bool,
        /// Rolling resistance (`rolling` module).
        rolling: RollingLaw,
    },
    /// Hertz-Mindlin, LIGGGHTS `hertz tangential history`.
    Hertz {
        /// Effective Young's modulus E* [Pa].
        e_star: f64,
        /// Effective shear modulus G* [Pa].
        g_star: f64,
        /// Damping factor -2 sqrt(5/6) beta [-] (>= 0), beta = ln e / sqrt(ln^2 e + pi^2).
        damp: f64,
        /// Friction coefficient [-].
        friction: f64,
    },
}

impl PairLaw {
    /// The default law for materials `a` and `b` under model `kind`.
    /// Linear: stiffnesses in series times two (equals the material's own value for a
    /// same-material pair, so `kn` is the contact stiffness as in PFC), friction the minimum,
    /// damping ratios the mean. Hertz: LIGGGHTS mixing of E*, G*, restitution the minimum.
    pub fn mix(kind: ModelKind, a: &Material, b: &Material) -> PairLaw {
        let series = |x: f64, y: f64| {
            if x + y > 0.0 { 2.0 * x * y / (x + y) } else { 0.0 }
        };
        let friction = a.friction.min(b.friction);
        match kind {
            ModelKind::Linear => PairLaw::Linear {
                kn: series(a.kn, b.kn),
                ks: series(a.ks, b.ks),
                friction,
                beta_n: 0.5 * (a.normal_damping_ratio + b.normal_damping_ratio),
                beta_s: 0.5 * (a.shear_damping_ratio + b.shear_damping_ratio),
                no_tension_dashpot: false,
                rolling: RollingLaw {
                    friction: a.rolling_friction.min(b.rolling_friction),
                    damping: 0.5 * (a.rolling_damping + b.rolling_damping),
                },
            },
            ModelKind::HertzMindlin => {
                let inv_e = (1.0 - a.poisson * a.poisson) / a.young + (1.0 - b.poisson * b.poisson) / b.young;
                let inv_g = 2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / a.young
                    + 2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / b.young;
                let e = a.restitution.min(b.restitution);
                PairLaw::Hertz { e_star: 1.0 / inv_e, g_star: 1.0 / inv_g, damp: hertz_damping_factor(e), friction }
            }
        }
    }

    /// The friction coefficient of the law [-].
    pub fn friction(&self) -> f64 {
        match *self {
            PairLaw::Linear { friction, .. } | PairLaw::Hertz { friction, .. } => friction,
        }
    }
}

/// `-2 sqrt(5/6) beta` with `beta = ln e / sqrt(ln^2 e + pi^2)` (LIGGGHTS hertz), >= 0.
pub fn hertz_damping_factor(restitution: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    let le = restitution.ln();
    let beta = le / (le * le + std::f64::consts::PI * std::f64::consts::PI).sqrt();
    -2.0 * (5.0f64 / 6.0).sqrt() * beta
}

/// Per-contact constants, computed when a pair enters the neighbour list so the hot loop
/// does no mixing. Meaning depends on `kind`; see `ContactConsts::new`.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct ContactConsts {
    /// 0 = linear, 1 = Hertz.
    pub kind: u8,
    /// Linear: kn [N/m]; Hertz: 4/3 E* sqrt(R*) [N/m^1.5].
    pub c_kn: f64,
    /// Linear: ks [N/m]; Hertz: 8 G* sqrt(R*) [N/m^1.5].
    pub c_kt: f64,
    /// Linear: 2 beta_n sqrt(m* kn) [N s/m]; Hertz: damp*sqrt(2 E* sqrt(R*) m*) [N s/m^1.25].
    pub c_gn: f64,
    /// Linear: 2 beta_s sqrt(m* ks) [N s/m]; Hertz: damp*sqrt(8 G* sqrt(R*) m*) [N s/m^1.25].
    pub c_gt: f64,
    /// Friction coefficient [-].
    pub mu: f64,
    /// Linear only: cut total normal force at zero.
    pub no_tension: bool,
    /// Linear only: rolling stiffness ks R*^2 [N m/rad]; 0 without rolling resistance.
    pub c_kr: f64,
    /// Linear only: rolling lever mu_r R* [m], the moment limit over the normal force.
    pub c_mr: f64,
    /// Linear only: rolling dashpot [N m s/rad], set by `with_rolling_inertia`; 0 = none.
    pub c_gr: f64,
}

impl ContactConsts {
    /// Constants for a contact with effective radius `rstar` [m] and mass `mstar` [kg].
    pub fn new(law: &PairLaw, rstar: f64, mstar: f64) -> Self {
        match *law {
            PairLaw::Linear { kn, ks, friction, beta_n, beta_s, no_tension_dashpot, rolling } => Self {
                kind: 0,
                c_kn: kn,
                c_kt: ks,
                c_gn: 2.0 * beta_n * (mstar * kn).sqrt(),
                c_gt: 2.0 * beta_s * (mstar * ks).sqrt(),
                mu: friction,
                no_tension: no_tension_dashpot,
                c_kr: if rolling.friction > 0.0 { ks * rstar * rstar } else { 0.0 },
                c_mr: rolling.friction * rstar,
                c_gr: 0.0,
            },
            PairLaw::Hertz { e_star, g_star, damp, friction } => {
                let sr = rstar.sqrt();
                Self {
                    kind: 1,
                    c_kn: 4.0 / 3.0 * e_star * sr,
                    c_kt: 8.0 * g_star * sr,
                    c_gn: damp * (2.0 * e_star * sr * mstar).sqrt(),
                    c_gt: damp * (8.0 * g_star * sr * mstar).sqrt(),
                    mu: friction,
                    no_tension: false,
                    c_kr: 0.0,
                    c_mr: 0.0,
                    c_gr: 0.0,
                }
            }
        }
    }

    /// Sets the rolling dashpot `2 eta_r sqrt(k_r I_r)` for the relative rotation's inertia
    /// `i_r` [kg m^2] about the contact point (Ai et al. 2011: `1 / I_r = sum 1 / (I + m r^2)`
    /// over the two spheres; a wall counts as infinite).
    pub fn with_rolling_inertia(mut self, law: &PairLaw, i_r: f64) -> Self {
        if let PairLaw::Linear { rolling, .. } = law {
            if self.c_kr > 0.0 && rolling.damping > 0.0 {
                self.c_gr = 2.0 * rolling.damping * (self.c_kr * i_r).sqrt();
            }
        }
        self
    }
}
