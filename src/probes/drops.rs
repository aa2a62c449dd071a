//! Per-drop measurements of the drop-weight test: the reference taken before the first drop,
//! the time-history samples of one drop, and the record of its probes written to `/drops/`.

use super::contacts::ContactSurvey;
use super::lateral::Outline;
use crate::output::schema;
use impact_dem::EnergyLedger;

/// State before the first drop that every drop is measured against.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct DropReference {
    /// Plate centre height [m].
    pub plate_z: f64,
    /// Where the sample outline is measured.
    pub outline: Outline,
    /// Outline radius of each band (bottom, middle, top) [m].
    pub band_radii: [Option<f64>; 3],
}

/// Energy terms of one drop in the paper's names (eq. 9-16), all [J] except the error.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default, PartialEq)]
pub struct DropEnergy {
    /// Work supplied during the drop: the hammer's kinetic energy when released at contact plus
    /// the work of gravity and walls over the drop [J].
    pub w_ext: f64,
    /// Largest kinetic energy during the drop (sampled) [J].
    pub e_k: f64,
    /// Largest contact strain energy during the drop (sampled) [J].
    pub e_strain: f64,
    /// Contact strain energy at the end of the drop [J].
    pub e_strain_end: f64,
    /// Energy gone into the parallel bonds over the drop: their strain energy's change plus the
    /// energy released by breakage (paper eq. 13) [J].
    pub e_pb: f64,
    /// Frictional slip dissipation over the drop [J].
    pub e_f: f64,
    /// Damping dissipation over the drop: local damping, dashpots, zone and membrane damping [J].
    pub e_d: f64,
    /// Energy balance residual of the run at the end of the drop: supplied minus accounted for [J].
    pub balance_error: f64,
    /// The residual relative to the energy supplied [-].
    pub balance_error_relative: f64,
}

/// The session's energy at one instant: the DEM ledger, the continuum's damping and the
/// session-wide balance (grains and zones together).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyState {
    /// The DEM ledger.
    pub dem: EnergyLedger,
    /// Zone and membrane damping, accumulated (the mat's E_d) [J].
    pub zone_damping: f64,
    /// Energy supplied to grains and continuum, accumulated [J].
    pub supplied: f64,
    /// Energy held and dissipated by grains and continuum [J].
    pub accounted: f64,
}

impl DropEnergy {
    /// The drop's terms from the energy at its start and end and the sampled maxima.
    pub fn between(start: &EnergyState, end: &EnergyState, max_kinetic: f64, max_strain: f64) -> Self {
        let bond = |e: &EnergyLedger| e.bond + e.bond_breakage;
        let damping = |e: &EnergyState| e.dem.local_damping + e.dem.dashpot + e.zone_damping;
        let residual = end.supplied - end.accounted;
        DropEnergy {
            w_ext: end.supplied - start.supplied,
            e_k: max_kinetic,
            e_strain: max_strain,
            e_strain_end: end.dem.strain,
            e_pb: bond(&end.dem) - bond(&start.dem),
            e_f: end.dem.slip - start.dem.slip,
            e_d: damping(end) - damping(start),
            balance_error: residual,
            balance_error_relative: residual / end.supplied.abs().max(end.accounted.abs()).max(f64::MIN_POSITIVE),
        }
    }
}

/// Everything measured for one drop.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, Default, PartialEq)]
pub struct DropRecord {
    /// Drop height h_d [m].
    pub height: f64,
    /// Simulated time at the start of the drop [s].
    pub start_time: f64,
    /// Simulated duration of the drop until it ended [s].
    pub duration: f64,
    /// Plate settlement since the reference, positive downwards [m].
    pub settlement: f64,
    /// Lateral (radial) displacement of each band since the reference [m].
    pub lateral: [f64; 3],
    /// Mean of `lateral` [m].
    pub lateral_displacement: f64,
    /// Peak hammer-plate contact force, filtered if a filter is set [N].
    pub peak_impact_force: f64,
    /// Peak hammer-plate contact force of the raw samples [N].
    pub peak_impact_force_raw: f64,
    /// Width of the force's peak at half its height (filtered if a filter is set) [s].
    pub pulse_width: f64,
    /// Time integral of the raw hammer-plate force over the drop [N s].
    pub impulse: f64,
    /// Touching sphere pairs between sample particles at the end of the drop [-].
    pub n_contacts: f64,
    /// Largest elastic normal contact force in the sample at the end of the drop [N].
    pub max_contact_force: f64,
    /// Contacts per particle 2 N_c / N_p at the end of the drop [-].
    pub coordination_number: f64,
    /// Bonds broken since the start of the run [-].
    pub broken_bonds: f64,
    /// The energy terms.
    pub energy: DropEnergy,
}

impl DropRecord {
    /// Fills the contact probes from a survey.
    pub fn set_contacts(&mut self, s: &ContactSurvey) {
        self.n_contacts = s.contacts.len() as f64;
        self.max_contact_force = s.max_force;
        self.coordination_number = s.coordination;
    }

    /// Every dataset of the record: (path under `/drops/`, value, SI unit).
    pub fn datasets(&self) -> Vec<(String, f64, &'static str)> {
        use schema::drops as d;
        let mut v: Vec<(String, f64, &'static str)> = vec![
            (d::HEIGHT.into(), self.height, "m"),
            (d::START_TIME.into(), self.start_time, "s"),
            (d::DURATION.into(), self.duration, "s"),
            (d::SETTLEMENT.into(), self.settlement, "m"),
            (d::LATERAL_DISPLACEMENT.into(), self.lateral_displacement, "m"),
            (d::CIRCUMFERENCE_CHANGE.into(), std::f64::consts::TAU * self.lateral_displacement, "m"),
            (d::PEAK_IMPACT_FORCE.into(), self.peak_impact_force, "N"),
            (d::PEAK_IMPACT_FORCE_RAW.into(), self.peak_impact_force_raw, "N"),
            (d::PULSE_WIDTH.into(), self.pulse_width, "s"),
            (d::IMPULSE.into(), self.impulse, "kg m/s"),
            (d::N_CONTACTS.into(), self.n_contacts, "1"),
            (d::MAX_CONTACT_FORCE.into(), self.max_contact_force, "N"),
            (d::COORDINATION_NUMBER.into(), self.coordination_number, "1"),
            (d::BROKEN_BONDS.into(), self.broken_bonds, "1"),
        ];
        for (band, value) in super::lateral::BANDS.iter().zip(self.lateral) {
            v.push((format!("{}/{band}", d::LATERAL_GROUP), value, "m"));
        }
        let e = &self.energy;
        for (name, value, unit) in [
            (d::E_W_EXT, e.w_ext, "J"),
            (d::E_K, e.e_k, "J"),
            (d::E_STRAIN, e.e_strain, "J"),
            (d::E_STRAIN_END, e.e_strain_end, "J"),
            (d::E_PB, e.e_pb, "J"),
            (d::E_F, e.e_f, "J"),
            (d::E_D, e.e_d, "J"),
            (d::E_BALANCE_ERROR, e.balance_error, "J"),
        ] {
            v.push((format!("{}/{name}", d::ENERGY_GROUP), value, unit));
        }
        // Dimensionless, so outside the energy group (whose figure overlays terms in J).
        v.push((d::BALANCE_ERROR_RELATIVE.into(), e.balance_error_relative, "1"));
        v
    }
}

/// The samples of one drop's time histories, written to `/histories/<name>/` at its end.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct DropSamples {
    /// Sample times [s].
    pub time: Vec<f64>,
    /// Hammer-plate contact force [N].
    pub impact_force: Vec<f64>,
    /// The same through the low-pass filter (empty without a filter) [N].
    pub impact_force_filtered: Vec<f64>,
    /// Vertical acceleration of the plate [m/s^2].
    pub plate_acceleration: Vec<f64>,
}

impl DropSamples {
    /// Empties the buffers, keeping their capacity.
    pub fn clear(&mut self) {
        self.time.clear();
        self.impact_force.clear();
        self.impact_force_filtered.clear();
        self.plate_acceleration.clear();
    }

    /// The histories to write: (name under `/histories/`, values, SI unit).
    pub fn histories(&self) -> Vec<(&'static str, &[f64], &'static str)> {
        use schema::drops as d;
        let mut v = vec![(d::H_IMPACT_FORCE, self.impact_force.as_slice(), "N")];
        if !self.impact_force_filtered.is_empty() {
            v.push((d::H_IMPACT_FORCE_FILTERED, self.impact_force_filtered.as_slice(), "N"));
        }
        v.push((d::H_PLATE_ACCELERATION, self.plate_acceleration.as_slice(), "m/s^2"));
        v
    }
}

/// The zone layers' vertical stress through the drop being run: the history
/// `/histories/layer_stress_<layer>` and the drop's largest compression
/// `/drops/layer_stress/<layer>`. Not in a model file (each drop refills it), so a model file's
/// layout does not depend on it.
#[derive(Debug, Default)]
pub struct LayerSamples {
    /// The layers' names (the zone model's, in name order).
    pub names: Vec<String>,
    /// Per layer, its volume-mean vertical stress szz at each drop sample, tension positive [Pa].
    pub szz: Vec<Vec<f64>>,
}

impl LayerSamples {
    /// Empties the buffers for a drop of a model with the layers `names`.
    pub fn reset<'a>(&mut self, names: impl Iterator<Item = &'a String>) {
        self.names.clear();
        self.names.extend(names.cloned());
        self.szz.resize(self.names.len(), Vec::new());
        self.szz.iter_mut().for_each(Vec::clear);
    }

    /// Each layer's largest compression over the drop, `-min szz` (compression positive) [Pa].
    pub fn peak_compression(&self) -> impl Iterator<Item = (&str, f64)> {
        self.names.iter().zip(&self.szz).map(|(n, v)| (n.as_str(), -v.iter().copied().fold(0.0, f64::min)))
    }
}

/// The drops of a run so far.
#[derive(serde::Serialize, serde::Deserialize, Debug, Default)]
pub struct DropSeries {
    /// Taken at the start of the first drop.
    pub reference: Option<DropReference>,
    /// One record per completed drop.
    pub records: Vec<DropRecord>,
    /// Buffers of the drop being run.
    pub samples: DropSamples,
    /// Contact survey buffers.
    pub survey: ContactSurvey,
    /// Hammer centre height over the plate centre at the first release (where it touches) [m].
    pub hammer_offset: Option<f64>,
    /// The user probes' values of each completed drop: dataset name, value [unit], unit
    /// (kept so that `model restore` writes them with the drops' records).
    pub probe_values: Vec<Vec<(String, f64, String)>>,
}

/// A user probe (`drop probe NAME EXPR`): an expression evaluated at the end of every drop and
/// appended to `/drops/NAME`.
#[derive(Debug, Clone)]
pub struct DropProbe {
    /// Dataset name under `/drops/`.
    pub name: String,
    /// The expression.
    pub expr: impact_lang::DeferredExpr,
    /// SI unit, fixed by the first value.
    pub units: Option<String>,
}
