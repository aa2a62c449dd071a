//! The host a script drives: the DEM world, named materials and walls, histories, records,
//! the results file, and the run's seed.

use crate::output::{OutputError, ResultsFile};
use impact_dem::{MaterialId, WallId, World};
use impact_lang::{DeferredExpr, RuntimeError};
use std::collections::BTreeMap;

/// A time history: an expression sampled every `every` steps during `cycle` and `solve`.
pub struct History {
    /// Dataset name under `/histories/`.
    pub name: String,
    /// The expression sampled.
    pub expr: DeferredExpr,
    /// Sampling interval [steps].
    pub every: u64,
    /// SI unit of the values, fixed by the first sample.
    pub units: Option<String>,
    /// Samples not yet written: (time [s], value [unit]).
    pub pending: Vec<(f64, f64)>,
}

/// Values appended by `record NAME VALUE`, waiting to be written.
pub struct Record {
    /// SI unit of the values.
    pub units: String,
    /// Values not yet written [unit].
    pub pending: Vec<f64>,
}

/// Everything the engine commands act on. One per run.
pub struct Session {
    /// The discrete element world.
    pub world: World,
    /// Material names -> engine ids, in name order (deterministic listing).
    pub materials: BTreeMap<String, MaterialId>,
    /// Wall names -> engine ids.
    pub walls: BTreeMap<String, WallId>,
    /// Histories in the order they were declared.
    pub histories: Vec<History>,
    /// Records by name.
    pub records: BTreeMap<String, Record>,
    /// The open results file, if the run writes one.
    pub results: Option<ResultsFile>,
    /// The run's random seed.
    pub seed: u64,
    /// True when the seed came from the command line, which wins over `set seed`.
    pub seed_fixed: bool,
    /// Counter mixed into the seed of each generation command, so two `ball generate`
    /// commands draw different but reproducible spheres.
    pub generations: u64,
    /// The continuum part (zone materials, layers, zones, membrane), once a zone command ran.
    pub zones: Option<crate::zones::Zones>,
    /// Rigid body names (`body create`, `clump create ... name`) -> engine ids.
    pub bodies: BTreeMap<String, impact_dem::BodyId>,
    /// Directory of the main script: relative file names in commands resolve against it.
    pub script_dir: std::path::PathBuf,
    /// Text of the main script (provenance written into sample files).
    pub script_source: String,
    /// Grain templates (`grain template`): filled meshes placed by `grain create`.
    pub templates: BTreeMap<String, impact_grains::GrainTemplate>,
    /// Grains placed so far; a grain's `GrainId` is its index.
    pub grains: Vec<crate::commands::grain::Grain>,
    /// Parallel-bond parameter names (`bond property`) -> engine ids.
    pub bond_params: BTreeMap<String, impact_dem::BondParamsId>,
    /// Bond breakages taken from the world, not yet written to the results file.
    pub pending_breaks: Vec<impact_dem::BreakRecord>,
    /// Grading curves defined by `sieve`, by name.
    pub sieves: BTreeMap<String, impact_grains::SieveTable>,
    /// The sample of `sample generate`, once generated.
    pub sample: Option<crate::commands::SampleState>,
    /// The drop test's drops so far (`drop`).
    pub drops: crate::probes::drops::DropSeries,
    /// User probes evaluated at the end of every drop (`drop probe`).
    pub drop_probes: Vec<crate::probes::drops::DropProbe>,
    /// The zone layers' stress through the drop being run.
    pub layer_samples: crate::probes::drops::LayerSamples,
    /// Snapshots written so far (`snapshot`), for the XDMF sidecar.
    pub snapshots: Vec<crate::output::snapshot::SnapshotInfo>,
    /// Progress line of a run of drops (drawn only on a terminal).
    pub progress: Option<crate::probes::DropProgress>,
    /// When the results file was last flushed (wall clock): long stepping flushes it every
    /// [`crate::commands::model::FLUSH_EVERY`], so a run killed mid-command keeps its recent
    /// histories.
    pub last_flush: std::time::Instant,
}

impl Session {
    /// A new session with an empty world. `seed` from the command line, if given, is fixed.
    pub fn new(seed: Option<u64>, results: Option<ResultsFile>) -> Self {
        Session {
            world: World::new(),
            materials: BTreeMap::new(),
            walls: BTreeMap::new(),
            histories: Vec::new(),
            records: BTreeMap::new(),
            results,
            seed: seed.unwrap_or(0),
            seed_fixed: seed.is_some(),
            generations: 0,
            zones: None,
            bodies: BTreeMap::new(),
            script_dir: std::path::PathBuf::new(),
            script_source: String::new(),
            templates: BTreeMap::new(),
            grains: Vec::new(),
            bond_params: BTreeMap::new(),
            pending_breaks: Vec::new(),
            sieves: BTreeMap::new(),
            sample: None,
            drops: Default::default(),
            drop_probes: Vec::new(),
            layer_samples: Default::default(),
            snapshots: Vec::new(),
            progress: None,
            last_flush: std::time::Instant::now(),
        }
    }

    /// The engine id of material `name`, or an error with the known names.
    pub fn material(&self, name: &str) -> Result<MaterialId, RuntimeError> {
        self.materials.get(name).copied().ok_or_else(|| {
            let known: Vec<&str> = self.materials.keys().map(String::as_str).collect();
            let help = if known.is_empty() {
                "define one first: `material NAME density ... kn ... ks ...`".to_string()
            } else {
                format!("known materials: {}", known.join(", "))
            };
            RuntimeError::new("impact::engine::unknown_material", format!("no material named `{name}`")).with_help(help)
        })
    }

    /// Advances the model by `n` steps: the one place where every engine part moves in
    /// time together: the DEM world takes the steps, then the continuum catches up to the
    /// world's time in its own stable sub-steps (uncoupled for now; see `crate::zones`).
    pub fn advance(&mut self, n: u64) -> Result<(), RuntimeError> {
        crate::zones::advance(self, n)
    }

    /// Steps until the DEM's mean unbalanced-force ratio (and the continuum's, if any) is
    /// below `target`, at most `max_steps`.
    pub fn solve_ratio(&mut self, target: f64, max_steps: u64) -> Result<impact_dem::SolveOutcome, RuntimeError> {
        crate::zones::solve_ratio(self, target, max_steps)
    }

    /// The next seed for a random generation command: the run seed mixed with a counter.
    pub fn next_seed(&mut self) -> u64 {
        self.generations += 1;
        // SplitMix64 step: well-spread, reproducible seeds from (seed, counter).
        let mut z = self.seed.wrapping_add(self.generations.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Writes pending history samples and records, then flushes the file with `status`.
    pub fn flush(&mut self, status: &str) -> Result<(), OutputError> {
        self.last_flush = std::time::Instant::now();
        self.take_breaks();
        let Some(out) = self.results.as_mut() else {
            self.pending_breaks.clear();
            for h in &mut self.histories {
                h.pending.clear();
            }
            for r in self.records.values_mut() {
                r.pending.clear();
            }
            return Ok(());
        };
        for h in &mut self.histories {
            if h.pending.is_empty() {
                continue;
            }
            let units = h.units.clone().unwrap_or_else(|| "1".into());
            let (t, v): (Vec<f64>, Vec<f64>) = h.pending.drain(..).unzip();
            out.append(&format!("histories/{}/time", h.name), &t, "s")?;
            out.append(&format!("histories/{}/value", h.name), &v, &units)?;
        }
        for (name, r) in &mut self.records {
            if r.pending.is_empty() {
                continue;
            }
            out.append(&format!("records/{name}"), &r.pending, &r.units)?;
            r.pending.clear();
        }
        if !self.pending_breaks.is_empty() {
            write_breaks(out, &self.pending_breaks)?;
            self.pending_breaks.clear();
        }
        out.flush(status)
    }
}

/// Appends bond breakages to `/bonds/breaks/*` (names and units in `schema::BREAK_FIELDS`).
fn write_breaks(out: &mut ResultsFile, breaks: &[impact_dem::BreakRecord]) -> Result<(), OutputError> {
    use crate::commands::bond::{grain_number, mode_code};
    for &(field, units) in crate::output::schema::BREAK_FIELDS {
        let column: Vec<f64> = breaks
            .iter()
            .map(|b| match field {
                "time" => b.time,
                "x" => b.event.position.x,
                "y" => b.event.position.y,
                "z" => b.event.position.z,
                "sphere_1" => b.spheres[0] as f64 + 1.0,
                "sphere_2" => b.spheres[1] as f64 + 1.0,
                "grain" => grain_number(b.grain),
                "mode" => mode_code(b.event.mode),
                _ => b.event.energy,
            })
            .collect();
        out.append(&format!("{}/{field}", crate::output::schema::GROUP_BREAKS), &column, units)?;
    }
    Ok(())
}
