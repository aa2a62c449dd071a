//! Names and version of the HDF5 results layout, in one place (docs/hdf5.md describes them).

/// Version of the results layout; bump on any incompatible change of names or meanings.
pub const SCHEMA_VERSION: &str = "0.1.0";

/// Root attribute: the program version that wrote the file.
pub const ATTR_IMPACT_VERSION: &str = "impact_version";
/// Root attribute: [`SCHEMA_VERSION`].
pub const ATTR_SCHEMA_VERSION: &str = "schema_version";
/// Root attribute: the full text of the main script.
pub const ATTR_SCRIPT_SOURCE: &str = "script_source";
/// Root attribute: the path of the main script as given on the command line.
pub const ATTR_SCRIPT_PATH: &str = "script_path";
/// Root attribute: the run's random seed.
pub const ATTR_SEED: &str = "seed";
/// Root attribute: the command line that started the run.
pub const ATTR_COMMAND_LINE: &str = "command_line";
/// Root attribute: `running`, `completed` or `failed: <reason>`; rewritten at every flush.
pub const ATTR_STATUS: &str = "status";
/// Attribute on every dataset: its unit in SI (`m`, `N`, `J`, `1` for dimensionless).
pub const ATTR_UNITS: &str = "units";

/// Group of time histories: `/histories/<name>/time` and `/histories/<name>/value`.
pub const GROUP_HISTORIES: &str = "histories";
/// Group of values recorded by the `record` command: `/records/<name>`.
pub const GROUP_RECORDS: &str = "records";
/// Dataset name of a history's sample times.
pub const DS_TIME: &str = "time";
/// Dataset name of a history's sampled values.
pub const DS_VALUE: &str = "value";

/// Group of bond breakages, one row per broken bond in (step, bond) order, appended at every
/// flush: `/bonds/breaks/<field>` for each of [`BREAK_FIELDS`].
pub const GROUP_BREAKS: &str = "bonds/breaks";
/// Datasets of [`GROUP_BREAKS`] with their units: time of the step, contact point, the two
/// sphere ids (1-based), grain number (1-based, 0 for none), mode (1 tension, 2 shear),
/// bond strain energy released.
pub const BREAK_FIELDS: &[(&str, &str)] = &[
    ("time", "s"),
    ("x", "m"),
    ("y", "m"),
    ("z", "m"),
    ("sphere_1", "1"),
    ("sphere_2", "1"),
    ("grain", "1"),
    ("mode", "1"),
    ("energy", "J"),
];

/// Root attributes that differ between otherwise identical runs (paths, the command line),
/// left out of digests and determinism comparisons.
pub const VOLATILE_ATTRS: &[&str] = &[ATTR_COMMAND_LINE, ATTR_SCRIPT_PATH];

/// Group of per-drop results of the drop-weight test: `/drops/<name>`, one value per drop.
pub const GROUP_DROPS: &str = "drops";
/// Group of snapshots: `/snapshots/<k>/...` (k = 1, 2, ...).
pub const GROUP_SNAPSHOTS: &str = "snapshots";

/// Names under `/drops/` (docs/hdf5.md gives meanings and units) and the histories a drop writes.
pub mod drops {
    /// Drop height h_d [m].
    pub const HEIGHT: &str = "drops/height";
    /// Simulated time at the start of each drop [s].
    pub const START_TIME: &str = "drops/start_time";
    /// Simulated duration of each drop [s].
    pub const DURATION: &str = "drops/duration";
    /// Plate settlement S_v since before the first drop, positive down [m].
    pub const SETTLEMENT: &str = "drops/settlement";
    /// Mean radial displacement of the sample outline over the three bands, L_d [m].
    pub const LATERAL_DISPLACEMENT: &str = "drops/lateral_displacement";
    /// Change of the outline's circumference, 2 pi L_d [m].
    pub const CIRCUMFERENCE_CHANGE: &str = "drops/circumference_change";
    /// Radial displacement per band: `drops/lateral/{bottom,middle,top}` [m].
    pub const LATERAL_GROUP: &str = "drops/lateral";
    /// Peak hammer-plate force of the drop (filtered when a filter is set) [N].
    pub const PEAK_IMPACT_FORCE: &str = "drops/peak_impact_force";
    /// Peak of the raw samples [N].
    pub const PEAK_IMPACT_FORCE_RAW: &str = "drops/peak_impact_force_raw";
    /// Width of the force's peak at half its height (the paper's P1 length, Fig. 11) [s].
    pub const PULSE_WIDTH: &str = "drops/pulse_width";
    /// Time integral of the hammer-plate force over the drop [N s].
    pub const IMPULSE: &str = "drops/impulse";
    /// Touching pairs between sample particles [-].
    pub const N_CONTACTS: &str = "drops/n_contacts";
    /// Largest contact force in the sample, F_max [N].
    pub const MAX_CONTACT_FORCE: &str = "drops/max_contact_force";
    /// Coordination number C_n [-].
    pub const COORDINATION_NUMBER: &str = "drops/coordination_number";
    /// Cumulative broken bonds [-].
    pub const BROKEN_BONDS: &str = "drops/broken_bonds";
    /// Energy components: `drops/energy/<name>` [J].
    pub const ENERGY_GROUP: &str = "drops/energy";
    pub const E_W_EXT: &str = "W_ext";
    pub const E_K: &str = "E_k";
    pub const E_STRAIN: &str = "E_strain";
    pub const E_STRAIN_END: &str = "E_strain_end";
    pub const E_PB: &str = "E_pb";
    pub const E_F: &str = "E_f";
    pub const E_D: &str = "E_d";
    /// Energy balance residual (supplied minus accounted for) [J].
    pub const E_BALANCE_ERROR: &str = "balance_error";
    /// The residual relative to the energy supplied [-].
    pub const BALANCE_ERROR_RELATIVE: &str = "drops/balance_error_relative";
    /// Histories written by `drop` (under `/histories/`).
    pub const H_IMPACT_FORCE: &str = "impact_force";
    pub const H_IMPACT_FORCE_FILTERED: &str = "impact_force_filtered";
    pub const H_PLATE_ACCELERATION: &str = "plate_acceleration";
    /// Prefix of the zone layers' vertical stress histories, `layer_stress_<layer>`.
    pub const H_LAYER_STRESS: &str = "layer_stress";
    /// Group (under `/drops/`) of each zone layer's largest compression during the drop.
    pub const LAYER_STRESS: &str = "layer_stress";
}
