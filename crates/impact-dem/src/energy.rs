//! The energy ledger in the paper's terms (eq. 9-16): external work, kinetic, strain (current),
//! parallel-bond (current), slip, dashpot, local damping and bond breakage (accumulated), and
//! the balance error.

/// Energy terms [J]. Accumulated terms grow from the moment the ledger was (re)started.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyLedger {
    /// Work of gravity on the spheres, sum of m g . dx [J].
    pub work_gravity: f64,
    /// Work of the moving walls on the spheres [J].
    pub work_walls: f64,
    /// Work of the deformable (coupled) walls on the spheres: what crosses the interface to a
    /// continuum, accumulated [J].
    pub work_deformable_walls: f64,
    /// Translational kinetic energy, current [J].
    pub kinetic_translational: f64,
    /// Rotational kinetic energy, current [J].
    pub kinetic_rotational: f64,
    /// Elastic strain energy in the contacts, current (paper eq. 11) [J].
    pub strain: f64,
    /// Parallel-bond strain energy, current (paper eq. 13) [J].
    pub bond: f64,
    /// Bond strain energy released by breakages, accumulated (lost with the bond) [J].
    pub bond_breakage: f64,
    /// Frictional slip dissipation, accumulated (eq. 14) [J].
    pub slip: f64,
    /// Viscous dashpot dissipation, accumulated (eq. 15) [J].
    pub dashpot: f64,
    /// Local (non-viscous) damping dissipation, accumulated (eq. 16) [J].
    pub local_damping: f64,
    /// Kinetic + contact strain + bond energy when the ledger started [J].
    pub initial: f64,
}

impl EnergyLedger {
    /// Work of external and body forces [J].
    pub fn external_work(&self) -> f64 {
        self.work_gravity + self.work_walls + self.work_deformable_walls
    }

    /// Kinetic energy, translational + rotational [J].
    pub fn kinetic(&self) -> f64 {
        self.kinetic_translational + self.kinetic_rotational
    }

    /// Energy dissipated so far: slip + dashpot + local damping + bond breakage [J].
    pub fn dissipated(&self) -> f64 {
        self.slip + self.dashpot + self.local_damping + self.bond_breakage
    }

    /// Energy supplied minus energy accounted for [J]; zero for a perfect balance.
    pub fn balance_residual(&self) -> f64 {
        self.initial + self.external_work() - (self.kinetic() + self.strain + self.bond + self.dissipated())
    }

    /// Balance residual relative to the larger of the energy supplied and the energy held [-].
    pub fn balance_error(&self) -> f64 {
        let scale = (self.initial + self.external_work().abs())
            .max(self.kinetic() + self.strain + self.bond + self.dissipated())
            .max(f64::MIN_POSITIVE);
        self.balance_residual() / scale
    }
}
