//! The continuum energy ledger: current kinetic and elastic energy, accumulated plastic and
//! damping dissipation, accumulated work of applied, gravity and boundary forces; its balance.

/// Energy terms of a continuum body [J]. Work terms are trapezoidal sums of force times
/// displacement increment, consistent with the central-difference scheme, so the balance of an
/// elastic undamped body closes to round-off (kinetic energy is `1/2 m v(n-1/2).v(n+1/2)`).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct ContinuumEnergy {
    /// Kinetic energy at the current step [J].
    pub kinetic: f64,
    /// Elastic strain energy of the current stress, `1/2 s : C^-1 : s` integrated [J].
    pub elastic: f64,
    /// Accumulated plastic dissipation [J].
    pub plastic: f64,
    /// Accumulated viscous (Rayleigh) damping dissipation: E_d of the paper's eq. 15 [J].
    pub damping_viscous: f64,
    /// Accumulated local (non-viscous) damping dissipation [J].
    pub damping_local: f64,
    /// Accumulated work of applied forces (coupling point forces, pressures) [J].
    pub work_applied: f64,
    /// Accumulated work of gravity [J].
    pub work_gravity: f64,
    /// Accumulated work of boundary forces: quiet-boundary dashpots (negative: absorbed) and
    /// reactions of prescribed-velocity supports [J].
    pub work_boundary: f64,
    /// Accumulated stress work (trapezoidal), a diagnostic equal to elastic + plastic [J].
    pub stress_work: f64,
    /// Kinetic + elastic energy at the first step (initial conditions) [J].
    pub initial: f64,
}

impl ContinuumEnergy {
    /// All damping dissipation [J].
    pub fn damping(&self) -> f64 {
        self.damping_viscous + self.damping_local
    }

    /// Total work put in [J].
    pub fn work(&self) -> f64 {
        self.work_applied + self.work_gravity + self.work_boundary
    }

    /// Balance error: work in minus (stored + dissipated - initial) [J].
    pub fn balance_error(&self) -> f64 {
        self.work() + self.initial - (self.kinetic + self.elastic + self.plastic + self.damping())
    }

    /// Balance error over the largest of the energy terms (0 when nothing happened) [-].
    pub fn relative_balance_error(&self) -> f64 {
        let scale = [
            self.work_applied.abs(),
            self.work_gravity.abs(),
            self.work_boundary.abs(),
            self.initial.abs(),
            self.kinetic,
            self.elastic,
            self.plastic,
            self.damping(),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        if scale > 0.0 { self.balance_error().abs() / scale } else { 0.0 }
    }
}
