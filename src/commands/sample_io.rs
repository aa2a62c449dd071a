//! `sample save` and `sample load`: a generated sample written to a file and placed again in
//! a later run, bit for bit as `sample generate` placed it (`crate::output::sample_file`).

use super::sample::{Placement, SampleState, grain_kind, place_record};
use super::v3;
use crate::output::sample_file::{self, SampleFileError, SampleRecord};
use crate::session::Session;
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Dim, Interpreter, Registry, RuntimeError};

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "sample save",
        doc: "Writes the generated sample (grain templates, poses, scales and sizes as `sample generate` placed them, \
              with the script that made it) to an HDF5 sample file, relative to the script's directory. \
              `sample load` in another run places the same grains again without generating them.",
        args: vec![ArgSpec::positional("file", ArgKind::Str, "the sample file to write (created or replaced)")],
        run: save,
    });
    r.add_command(CommandSpec {
        path: "sample load",
        doc: "Places the grains of a sample file written by `sample save`, exactly (bit for bit) where `sample generate` \
              placed them, and draws the seed that `sample generate` would have drawn, so the rest of the script runs \
              the same as after generating. Samples made from `templates` need the same `grain template`s defined.",
        args: vec![
            ArgSpec::positional("file", ArgKind::Str, "the sample file (relative to the script's directory)"),
            ArgSpec::key("material", ArgKind::Name, "material of the grains").required(),
            ArgSpec::key("kind", ArgKind::Name, "`rigid` (clumps, the default) or `bonded` (clusters joined by `bond`: of the `grain template`s' fills, or of the file's own member spheres)").optional(),
            ArgSpec::key("bond", ArgKind::Name, "bond property of bonded grains (`bond property`)").optional(),
            ArgSpec::key("gap", ArgKind::Number(Dim::LENGTH), "bonded grains: bond members whose surfaces are at most this far apart").default("0 m"),
            ArgSpec::key("fragments", ArgKind::Integer, super::sample::FRAGMENTS_DOC).optional(),
            ArgSpec::key("base", ArgKind::Vec3(Dim::LENGTH), "centre of the mould's floor").default("(0 m, 0 m, 0 m)"),
        ],
        run: load,
    });
}

fn file_error(e: SampleFileError) -> RuntimeError {
    let help = match &e {
        SampleFileError::Write { .. } => "check that the directory exists and is writable",
        SampleFileError::Read { .. } => {
            "paths are relative to the script's directory; write the file with `sample save`"
        }
        SampleFileError::Format { .. } => "give a file written by `sample save` (results files are not sample files)",
    };
    RuntimeError::new("impact::sample::file", e.to_string()).with_help(help)
}

fn save(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let Some(st) = it.host.sample.as_ref() else {
        return Err(RuntimeError::new("impact::sample::none", "no sample to save")
            .at(a.command_span())
            .with_help("run `sample generate cylinder ...` (or `sample load`) first"));
    };
    let path = it.host.script_dir.join(a.str("file"));
    sample_file::write(&path, &st.record).map_err(|e| file_error(e).at(a.span("file")))?;
    let n = st.record.grains.len();
    // The file as the script names it: printed output must not depend on the checkout.
    it.print_line(&format!("sample: {n} grains saved to {}", a.str("file")))
}

fn load(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    if it.host.sample.is_some() {
        return Err(RuntimeError::new("impact::sample::exists", "a sample was generated or loaded already")
            .at(a.command_span()));
    }
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let path = it.host.script_dir.join(a.str("file"));
    let record = sample_file::read(&path).map_err(|e| file_error(e).at(a.span("file")))?;
    check_templates(it, a, &record)?;
    let kind = grain_kind(it, a)?;
    // NOTE: the seed generate would draw, so later generation commands see the same streams.
    let _ = it.host.next_seed();
    let placement = Placement { kind, material, base: v3(a.vec3("base")) };
    let state: SampleState = place_record(it, a, record, placement)?;
    let r = &state.record;
    let line = format!(
        "sample: {} grains ({} spheres) loaded from {}: void ratio {:.4} and ratio {:.2e} at generation (seed {})",
        r.grains.len(),
        state.spheres.iter().map(|s| s.len()).sum::<usize>(),
        a.str("file"),
        r.void_ratio,
        r.ratio,
        r.seed
    );
    it.host.sample = Some(state);
    it.print_line(&line)
}

/// A sample made from `grain template`s needs those templates, of the same volume.
fn check_templates(it: &Interp, a: &Args, record: &SampleRecord) -> Result<(), RuntimeError> {
    let Some(names) = &record.template_names else { return Ok(()) };
    for (name, saved) in names.iter().zip(&record.templates) {
        let Some(t) = it.host.templates.get(name) else {
            return Err(RuntimeError::new(
                "impact::grain::unknown_template",
                format!("the sample was made from grain template `{name}`, which is not defined"),
            )
            .at(a.span("file"))
            .with_help("define the same `grain template`s before `sample load`"));
        };
        if (t.unit_properties.volume - saved.volume).abs() > 1e-9 * saved.volume.abs() {
            return Err(RuntimeError::new(
                "impact::sample::file",
                format!(
                    "grain template `{name}` has mesh volume {:e} m^3, the sample's had {:e} m^3",
                    t.unit_properties.volume, saved.volume
                ),
            )
            .at(a.span("file"))
            .with_help("define the template from the same mesh as when the sample was generated"));
        }
    }
    Ok(())
}
