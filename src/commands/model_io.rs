//! `model save` and `model restore` (PFC's commands of the same names): the whole model written
//! to a model file and brought back in a later run, bit for bit, so a long run continues where
//! it stopped and a settled model is re-run from its saved state (`crate::output::model_file`).
//!
//! What a model file holds (the model): the DEM world with its contacts, shear histories, bonds
//! and energy ledger; the continuum (zones, membrane, couplings); every name (materials, walls,
//! bodies, bond properties, grain templates, sieves); the grains and the sample; the drops so
//! far; the seed; and the script's global variables. What it does not hold is what the
//! restoring script declares itself: functions, callbacks, histories and drop probes.

use crate::commands::SampleState;
use crate::commands::grain::Grain;
use crate::output::model_file::{self, ModelFileError, ModelInfo};
use crate::probes::drops::DropSeries;
use crate::session::Session;
use crate::zones::Zones;
use impact_dem::{BodyId, BondParamsId, MaterialId, WallId, World};
use impact_grains::{GrainTemplate, SieveTable};
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Interpreter, Registry, RuntimeError, Value};
use std::collections::BTreeMap;

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "model save",
        doc: "Writes the whole model to an HDF5 model file (relative to the script's directory): the DEM world with \
              its contacts, shear histories, bonds and energy ledger, the zones and membrane, every name, the grains, \
              the drops so far, the seed and the script's global variables. `model restore` in another run brings it \
              back bit for bit (PFC `model save`). The file is for the impact build that wrote it.",
        args: vec![ArgSpec::positional("file", ArgKind::Str, "the model file to write (created or replaced)")],
        run: save,
    });
    r.add_command(CommandSpec {
        path: "model restore",
        doc: "Replaces the model with the one in a file written by `model save`, so the run goes on exactly as the \
              saving run went on after its save: stepping after a restore gives the same numbers, bit for bit, at \
              any thread count. The script's global variables take the saved values (others stay); functions, \
              callbacks, histories and drop probes are the restoring script's own. The saved drops are written to \
              this run's `/drops/` first, so its drop series continues the saved one (PFC `model restore`).",
        args: vec![ArgSpec::positional("file", ArgKind::Str, "the model file (relative to the script's directory)")],
        run: restore,
    });
}

/// The session fields a model file holds, in file order, then the script's globals:
/// `SavedRef` borrows them for `model save`, `Saved` owns them for `model restore`. One list
/// makes both, so the two cannot drift apart.
macro_rules! saved_model {
    ($($field:ident: $ty:ty),* $(,)?) => {
        #[derive(serde::Serialize)]
        struct SavedRef<'a> {
            $($field: &'a $ty,)*
            globals: BTreeMap<&'a str, &'a Value>,
        }

        #[derive(serde::Deserialize)]
        struct Saved {
            $($field: $ty,)*
            globals: BTreeMap<String, Value>,
        }

        impl<'a> SavedRef<'a> {
            fn of(s: &'a Session, globals: BTreeMap<&'a str, &'a Value>) -> Self {
                SavedRef { $($field: &s.$field,)* globals }
            }
        }

        impl Saved {
            /// Moves the saved fields into `s`; returns the globals, which the interpreter holds.
            fn put_back(self, s: &mut Session) -> BTreeMap<String, Value> {
                $(s.$field = self.$field;)*
                self.globals
            }
        }

        /// The names of the session fields a model file holds, in file order (the layout
        /// test pins them with the types' formats).
        pub fn saved_fields() -> &'static [&'static str] {
            &[$(stringify!($field),)* "globals"]
        }
    };
}

saved_model!(
    world: World,
    zones: Option<Zones>,
    materials: BTreeMap<String, MaterialId>,
    walls: BTreeMap<String, WallId>,
    bodies: BTreeMap<String, BodyId>,
    bond_params: BTreeMap<String, BondParamsId>,
    templates: BTreeMap<String, GrainTemplate>,
    grains: Vec<Grain>,
    sieves: BTreeMap<String, SieveTable>,
    sample: Option<SampleState>,
    drops: DropSeries,
    seed: u64,
    generations: u64,
);

fn file_error(e: ModelFileError) -> RuntimeError {
    let help = match &e {
        ModelFileError::Write { .. } => "check that the directory exists and is writable",
        ModelFileError::Read { .. } | ModelFileError::Missing { .. } => {
            "paths are relative to the script's directory; write the file with `model save`"
        }
        ModelFileError::Format { .. } => {
            "give a file written by `model save` of this impact build (sample and results files are not model files)"
        }
    };
    RuntimeError::new("impact::model::file", e.to_string()).with_help(help)
}

fn info(s: &Session) -> ModelInfo {
    ModelInfo { time: s.world.time(), steps: s.world.step_count(), drops: s.drops.records.len() as u64 }
}

fn describe(file: &str, i: &ModelInfo) -> String {
    let s = if i.drops == 1 { "" } else { "s" };
    format!("{file} (time {:.6e} s, step {}, {} drop{s})", i.time, i.steps, i.drops)
}

fn save(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let s = &it.host;
    let state = SavedRef::of(s, it.globals().collect());
    let bytes = postcard::to_stdvec(&state).map_err(|e| {
        RuntimeError::new("impact::model::encode", format!("cannot encode the model: {e}")).at(a.command_span())
    })?;
    let path = s.script_dir.join(a.str("file"));
    let info = info(s);
    model_file::write(&path, &bytes, &info, &s.script_source).map_err(|e| file_error(e).at(a.span("file")))?;
    // The file as the script names it: printed output must not depend on the checkout.
    let line = format!("model: saved to {}", describe(a.str("file"), &info));
    it.print_line(&line)
}

fn restore(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    if !it.host.drops.records.is_empty() {
        return Err(RuntimeError::new("impact::model::after_drops", "`model restore` after this run's own drops")
            .at(a.command_span())
            .with_help("restore before the first `drop`: the saved drops start this run's /drops/ series"));
    }
    let path = it.host.script_dir.join(a.str("file"));
    let (bytes, info) = model_file::read(&path).map_err(|e| file_error(e).at(a.span("file")))?;
    let layout = |detail: String| file_error(ModelFileError::Format { path: path.clone(), detail }).at(a.span("file"));
    let saved: Saved = match postcard::take_from_bytes::<Saved>(&bytes) {
        Ok((saved, [])) => saved,
        Ok((_, rest)) => {
            return Err(layout(format!("{} bytes left after the model: another build's layout", rest.len())));
        }
        Err(e) => return Err(layout(format!("its state does not decode ({e}): another build's layout"))),
    };
    // What this run sampled before the restore belongs to the world it replaces.
    super::model::flush(it, "running")?;
    let s = &mut it.host;
    let globals = saved.put_back(s);
    s.pending_breaks.clear();
    s.progress = None;
    // The saved drops open this run's drop series, as if it had run them.
    if let Some(out) = s.results.as_mut() {
        let write = |e: crate::output::OutputError| RuntimeError::new("impact::output::write", e.to_string());
        for (k, record) in s.drops.records.iter().enumerate() {
            for (name, v, unit) in record.datasets() {
                out.append(&name, &[v], unit).map_err(write)?;
            }
            for (name, v, unit) in s.drops.probe_values.get(k).into_iter().flatten() {
                out.append(name, &[*v], unit).map_err(write)?;
            }
        }
    }
    // A parameter given on the command line (`--set`) keeps its value: the restored run is
    // the saved one with that change (e.g. more drops).
    for (name, value) in globals {
        if !it.is_param_given(&name) {
            it.set_global(&name, value);
        }
    }
    // The saved drops are in the file from here on, even if this run stops before its first.
    super::model::flush(it, "running")?;
    let line = format!("model: restored {}", describe(a.str("file"), &info));
    it.print_line(&line)
}
