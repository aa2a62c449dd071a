//! `sieve` and `sample generate cylinder`: grading curves in the script and ballast samples
//! of scaled mesh grains (rigid clumps) compacted to a target void ratio
//! (`impact_grains::compact`), with the functions `sample.void_ratio`, `sample.passing`,
//! `sample.grains`, `sample.solid_volume` and `sample.inside`.

use super::grain::{Grain, GrainKind, NewGrain, add_cluster, place_grain};
use super::{engine_error, v3};
use crate::output::sample_file::SampleRecord;
use crate::session::Session;
use impact_dem::trimesh::TriMesh;
use impact_dem::{ModelKind, PairLaw, Vec3};
use impact_grains::GrainPlacement;
use impact_grains::{
    Envelope, FillParams, PackingTemplate, Sample, SampleSpec, SieveTable, fill_mesh, generate_sample, grown_to_volume,
    percent_passing, scaled_clump, with_rest_damping,
};
use impact_lang::{
    ArgKind, ArgSpec, Args, CommandSpec, Dim, FunctionSpec, Interpreter, ParamSpec, Registry, RuntimeError, Span, Value,
};
use std::ops::Range;

type Interp = Interpreter<Session>;

/// Pressure [Pa].
const PRESSURE: Dim = Dim([-1, 1, -2, 0]);

/// The generated sample the `sample.*` functions report on.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct SampleState {
    /// Centre of the mould's floor [m].
    pub base: Vec3,
    /// Mould radius [m].
    pub radius: f64,
    /// Each grain's member spheres (engine indices), in generation order.
    pub spheres: Vec<Range<usize>>,
    /// Sieve size of each grain [m].
    pub sizes: Vec<f64>,
    /// Mesh volume of each grain [m^3].
    pub volumes: Vec<f64>,
    /// Sum of `volumes` [m^3].
    pub solid_volume: f64,
    /// What `sample save` writes: the templates and the poses the grains were placed at.
    pub record: SampleRecord,
}

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "sieve",
        doc: "A named grading curve: sieve sizes and percent passing by mass (any order, rising with size). \
              `sample generate ... gradation NAME` draws from it; it must run from 0 % to 100 %.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the curve's name"),
            ArgSpec::key("sizes", ArgKind::List(&ArgKind::Number(Dim::LENGTH)), "sieve apertures").required(),
            ArgSpec::key("passing", ArgKind::List(&ArgKind::Number(Dim::NONE)), "percent passing at each sieve [%]")
                .required(),
        ],
        run: sieve,
    });
    r.add_command(CommandSpec {
        path: "sample generate cylinder",
        doc: "A ballast sample in a vertical cylindrical mould: grains are the given meshes filled with spheres, \
              scaled to sieve sizes drawn from the gradation (the mass in each sieve interval follows it within one \
              grain), chosen and turned at random (seeded), deposited without overlap, pressed by a top platen to \
              the void ratio (mesh volumes; the height is that of a plate resting on the highest grain) and brought \
              to rest, all in a private world with rigid clumps, a floor and a rigid wall at the mould; the grains \
              at rest are then added, as rigid clumps (mesh mass and inertia) or, with `templates` and `kind bonded`, \
              as bonded clusters (`grain create`). Add the floor and wall (or membrane) yourself and `solve`.",
        args: vec![
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "inner radius of the mould").required(),
            ArgSpec::key("height", ArgKind::Number(Dim::LENGTH), "sample height at the target void ratio").required(),
            ArgSpec::key("void_ratio", ArgKind::Number(Dim::NONE), "target void ratio (voids over mesh volume)").required(),
            ArgSpec::key("gradation", ArgKind::Str, "a `sieve` name, or \"AS2758.7\" (mid-line of the envelope, nothing below 19 mm)").required(),
            ArgSpec::key("meshes", ArgKind::List(&ArgKind::Str), "grain mesh files (STL/OBJ, relative to the script), any scale (or give `templates`)").optional(),
            ArgSpec::key("spheres", ArgKind::Integer, "spheres filling each mesh of `meshes`").default("10"),
            ArgSpec::key("fill_volume", ArgKind::Number(Dim::NONE), "grow each mesh's spheres (radii times one factor) until their union has this many times the mesh's volume (1: the mesh's); default: the inscribed fill").optional(),
            ArgSpec::key("templates", ArgKind::List(&ArgKind::Str), "names of `grain template`s (instead of `meshes`)").optional(),
            ArgSpec::key("material", ArgKind::Name, "material of the grains (density, contact law, friction, local damping)").required(),
            ArgSpec::key("kind", ArgKind::Name, "`rigid` (clumps, the default) or `bonded` (clusters joined by `bond`; needs `templates`)").optional(),
            ArgSpec::key("bond", ArgKind::Name, "bond property of bonded grains (`bond property`)").optional(),
            ArgSpec::key("gap", ArgKind::Number(Dim::LENGTH), "bonded grains: bond members whose surfaces are at most this far apart").default("0 m"),
            ArgSpec::key("fragments", ArgKind::Integer, FRAGMENTS_DOC).optional(),
            ArgSpec::key("base", ArgKind::Vec3(Dim::LENGTH), "centre of the mould's floor").default("(0 m, 0 m, 0 m)"),
            ArgSpec::key("compaction_friction", ArgKind::Number(Dim::NONE), "lowest friction allowed while pressing").default("0.1"),
            ArgSpec::key("stiffness_scale", ArgKind::Number(Dim::NONE), "contact stiffness factor while pressing and resting (longer steps); the true stiffness is restored at the end").default("1"),
            ArgSpec::key("max_stress", ArgKind::Number(PRESSURE), "platen stress at which it stops advancing").default("20 kPa"),
            ArgSpec::key("platen_speed", ArgKind::Number(Dim::VELOCITY), "largest platen speed").default("0.5 m/s"),
            ArgSpec::key("ratio", ArgKind::Number(Dim::NONE), "unbalanced-force ratio of the final rest").default("1e-5"),
            ArgSpec::key("rest_damping", ArgKind::Number(Dim::NONE), "contact dashpots (normal and shear) while pressing and resting, fraction of critical (stiff clump packs creep for millions of steps on local damping alone); 0 = off").default("0.5"),
            ArgSpec::flag("keep_rest_damping", "keep the rest dashpot: in the final rest check, and on the grain material's contacts of the session's world afterwards (else both use the material's own law)"),
            ArgSpec::key("density_scale", ArgKind::Number(Dim::NONE), "largest factor on a grain's inertia while pressing and resting (small grains made heavier so they do not set the step; gravity stays on the true mass); 1 = true inertia").default("10"),
            ArgSpec::key("stage_damping", ArgKind::Number(Dim::NONE), "local damping of the grains while pressing and resting (the material's is restored for the final check); default the material's").optional(),
            ArgSpec::key("deposit_damping", ArgKind::Number(Dim::NONE), "local damping of the grains while they fall from the loose placement and the platen first presses them (higher: a gentler, looser deposit); default `stage_damping`").optional(),
            ArgSpec::flag("calm", "kinetic damping (dynamic relaxation, PFC's `calm` at kinetic-energy peaks) in the rests: every grain is stopped each time the grains' kinetic energy passes a peak; a numerical device of the rest (the state at rest does not depend on it)"),
            ArgSpec::flag("trace", "print each stage's end and every 20,000 steps of a rest (ratio, void ratio, energies, and the grains most out of balance) to standard error"),
            ArgSpec::key("safety", ArgKind::Number(Dim::NONE), "time step of the private world, fraction of critical").default("0.3"),
            ArgSpec::key("rest_safety", ArgKind::Number(Dim::NONE), "time step, fraction of critical, from the stiffness ramp on (the rest at the true stiffness, most of the steps); default `safety`").optional(),
            ArgSpec::key("max_steps", ArgKind::Integer, "step budget of the whole compaction").default("3000000"),
            ArgSpec::key("shake_cycles", ArgKind::Integer, "cycles of vertical shaking of the mould after the last rest at the scaled stiffness (small grains wedged by the soft overlaps fall through while the steps are long); 0 = none").default("0"),
            ArgSpec::key("shake_amplitude", ArgKind::Number(Dim::NONE), "peak acceleration of the shaking, a fraction of gravity").default("1"),
            ArgSpec::key("shake_frequency", ArgKind::Number(Dim::FREQUENCY), "frequency of the shaking").default("25 Hz"),
            ArgSpec::key("ramp_steps", ArgKind::Integer, "steps each doubling of the stiffness takes on the way back from `stiffness_scale` (in eight factors 2^(1/8))").default("1000"),
        ],
        run: generate,
    });
    let scalar = |name, doc, returns, run| FunctionSpec { name, doc, params: vec![], returns, run };
    r.add_function(scalar(
        "sample.void_ratio",
        "void ratio of the generated sample now: mould volume under a plate on its highest sphere over the grains' mesh volume, minus 1",
        ArgKind::Number(Dim::NONE),
        |s, _, sp| {
            let st = state(s, sp)?;
            Ok(Value::scalar(current_void_ratio(s, st)))
        },
    ));
    r.add_function(scalar(
        "sample.grains",
        "number of grains of the generated sample",
        ArgKind::Number(Dim::NONE),
        |s, _, sp| Ok(Value::scalar(state(s, sp)?.spheres.len() as f64)),
    ));
    r.add_function(scalar(
        "sample.solid_volume",
        "sum of the grains' mesh volumes [m^3]",
        ArgKind::Number(Dim([3, 0, 0, 0])),
        |s, _, sp| Ok(Value::num(state(s, sp)?.solid_volume, Dim([3, 0, 0, 0]))),
    ));
    r.add_function(FunctionSpec {
        name: "sample.passing",
        doc: "percent by mass of the generated sample passing a sieve of the given size [%]",
        params: vec![ParamSpec { name: "size", kind: ArgKind::Number(Dim::LENGTH) }],
        returns: ArgKind::Number(Dim::NONE),
        run: |s, a, sp| {
            let st = state(s, sp)?;
            let size = a.first().and_then(Value::as_f64).unwrap_or(0.0);
            let m: f64 = st.sizes.iter().zip(&st.volumes).filter(|(d, _)| **d <= size).map(|(_, v)| v).sum();
            Ok(Value::scalar(100.0 * (m + 0.0) / st.solid_volume))
        },
    });
    r.add_function(FunctionSpec {
        name: "sample.inside",
        doc: "1 when the generated sample's grading lies within the named envelope (\"AS2758.7\") at every sieve, else 0",
        params: vec![ParamSpec { name: "envelope", kind: ArgKind::Str }],
        returns: ArgKind::Number(Dim::NONE),
        run: |s, a, sp| {
            let st = state(s, sp)?;
            let name = a.first().and_then(Value::as_str).unwrap_or("");
            let env = Envelope::by_name(name).ok_or_else(|| unknown_grading(name, sp))?;
            let achieved = percent_passing(&st.sizes, &st.volumes, env.sizes()).map_err(|e| grading_error(e, sp))?;
            Ok(Value::scalar(if env.check(&achieved).inside() { 1.0 } else { 0.0 }))
        },
    });
}

fn state(s: &Session, span: Span) -> Result<&SampleState, RuntimeError> {
    s.sample.as_ref().ok_or_else(|| {
        RuntimeError::new("impact::sample::none", "no sample was generated")
            .at(span)
            .with_help("run `sample generate cylinder ...` first")
    })
}

fn unknown_grading(name: &str, span: Span) -> RuntimeError {
    RuntimeError::new("impact::sample::gradation", format!("no sieve table or grading named `{name}`"))
        .at(span)
        .with_help("define one with `sieve NAME sizes (...) mm passing (...)`, or use \"AS2758.7\"")
}

fn grading_error(e: impl std::fmt::Display, span: Span) -> RuntimeError {
    RuntimeError::new("impact::sample::gradation", e.to_string()).at(span)
}

/// Void ratio of the sample in the session's world now (see `impact_grains::compact`).
fn current_void_ratio(s: &Session, st: &SampleState) -> f64 {
    let (pos, radii) = (s.world.positions(), s.world.radii());
    let top = st.spheres.iter().flat_map(|r| r.clone()).map(|m| pos[m].z + radii[m] - st.base.z).fold(0.0, f64::max);
    impact_grains::void_ratio(st.radius, top, st.solid_volume)
}

fn sieve(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let sizes: Vec<f64> = a.list("sizes").iter().filter_map(Value::as_f64).collect();
    let passing: Vec<f64> = a.list("passing").iter().filter_map(Value::as_f64).collect();
    let table = SieveTable::new(&sizes, &passing).map_err(|e| grading_error(e, a.span("passing")))?;
    it.host.sieves.insert(a.name("name").to_string(), table);
    Ok(())
}

/// The grading curve named `name`: a script `sieve`, or an envelope's mid-line without fines.
fn curve(s: &Session, name: &str, span: Span) -> Result<SieveTable, RuntimeError> {
    if let Some(t) = s.sieves.get(name) {
        return Ok(t.clone());
    }
    // NOTE: DEM samples start at a smallest grain; 19 mm is AS 2758.7's lowest sieve with a
    // non-zero upper limit that is not a fines limit.
    Envelope::by_name(name).map(|e| e.mid_curve(0.019)).ok_or_else(|| unknown_grading(name, span))
}

/// Templates from `templates` (names of `grain template`s) or from `meshes` (filled here).
fn templates(it: &Interp, a: &Args) -> Result<(Vec<PackingTemplate>, Option<Vec<String>>), RuntimeError> {
    match (a.has("templates"), a.has("meshes")) {
        (true, false) => {
            let names: Vec<String> = a.list("templates").iter().filter_map(Value::as_str).map(str::to_string).collect();
            if names.is_empty() {
                return Err(
                    RuntimeError::new("impact::arg::range", "give at least one template").at(a.span("templates"))
                );
            }
            let mut out = Vec::with_capacity(names.len());
            for n in &names {
                let t = it.host.templates.get(n).ok_or_else(|| {
                    RuntimeError::new("impact::grain::unknown_template", format!("no grain template named `{n}`"))
                        .at(a.span("templates"))
                })?;
                out.push(PackingTemplate::new(&t.mesh, &t.fill).map_err(|e| grading_error(e, a.span("templates")))?);
            }
            Ok((out, Some(names)))
        }
        (false, true) => Ok((mesh_templates(it, a)?, None)),
        _ => {
            Err(RuntimeError::new("impact::arg::combination", "give either `meshes` or `templates`")
                .at(a.command_span()))
        }
    }
}

fn mesh_templates(it: &Interp, a: &Args) -> Result<Vec<PackingTemplate>, RuntimeError> {
    let spheres = a.int("spheres");
    if !(1..=1000).contains(&spheres) {
        return Err(RuntimeError::new("impact::arg::range", format!("{spheres} spheres per grain: use 1 to 1000"))
            .at(a.span("spheres")));
    }
    let files: Vec<&str> = a.list("meshes").iter().filter_map(Value::as_str).collect();
    if files.is_empty() {
        return Err(RuntimeError::new("impact::arg::range", "give at least one mesh").at(a.span("meshes")));
    }
    files
        .iter()
        .map(|f| {
            let path = it.host.script_dir.join(f);
            let mesh = TriMesh::read(&path).map_err(|e| {
                RuntimeError::new("impact::engine::mesh", e.to_string())
                    .at(a.span("meshes"))
                    .with_help("paths are relative to the script's directory")
            })?;
            // Minimum radius: a hundredth of the grain's size, whatever the mesh's units.
            let (lo, hi) = mesh.world_bounds();
            let fill = fill_mesh(&mesh, &FillParams::new(spheres as usize, 0.01 * (hi - lo).min()))
                .map_err(|e| RuntimeError::new("impact::engine::mesh", e.to_string()).at(a.span("meshes")))?;
            let fill = match a.opt_f64("fill_volume") {
                None => fill,
                Some(v) => grown_to_volume(&mesh, &fill, v, PackingTemplate::UNION_GRID).map_err(|e| {
                    RuntimeError::new("impact::arg::range", e.to_string()).at(a.span("fill_volume")).with_help(
                        "1 grows the spheres to the mesh's volume; the inscribed fill of 10 spheres has about 0.7",
                    )
                })?,
            };
            PackingTemplate::new(&mesh, &fill)
                .map_err(|e| RuntimeError::new("impact::engine::mesh", e.to_string()).at(a.span("meshes")))
        })
        .collect()
}

fn spec(it: &Interp, a: &Args, material: impact_dem::MaterialId) -> Result<SampleSpec, RuntimeError> {
    let w = &it.host.world;
    let m = *w
        .material(material)
        .ok_or_else(|| RuntimeError::new("impact::engine::unknown_material", "no such material"))?;
    let model = match w.pair_law(material, material).map_err(engine_error)? {
        PairLaw::Linear { .. } => ModelKind::Linear,
        PairLaw::Hertz { .. } => ModelKind::HertzMindlin,
    };
    let g = w.gravity().norm();
    let mut spec = SampleSpec::new(a.f64("radius"), a.f64("height"), a.f64("void_ratio"), m, 0);
    spec.model = model;
    spec.gravity = if g > 0.0 { g } else { 9.81 };
    spec.compaction_friction = a.f64("compaction_friction");
    spec.stiffness_scale = a.f64("stiffness_scale");
    spec.max_stress = a.f64("max_stress");
    spec.platen_speed = a.f64("platen_speed");
    spec.ratio = a.f64("ratio");
    spec.rest_damping = a.f64("rest_damping");
    spec.keep_rest_damping = a.flag("keep_rest_damping");
    spec.density_scale = a.f64("density_scale");
    spec.stage_damping = a.opt_f64("stage_damping");
    spec.deposit_damping = a.opt_f64("deposit_damping");
    for (key, what, value, help) in [
        (
            "stage_damping",
            "stage damping",
            spec.stage_damping,
            "the paper's local damping is 0.7; 0.3 rests the soft stages faster (docs/grains.md)",
        ),
        (
            "deposit_damping",
            "deposit damping",
            spec.deposit_damping,
            "0.7 lets the grains fall at 0.3 g and land gentler, for a looser deposit (docs/grains.md)",
        ),
    ] {
        if let Some(d) = value
            && !(0.0..1.0).contains(&d)
        {
            return Err(RuntimeError::new(
                "impact::arg::range",
                format!("{what} {d}: a local damping coefficient is in [0, 1)"),
            )
            .at(a.span(key))
            .with_help(help));
        }
    }
    spec.calm = a.flag("calm");
    spec.trace = a.flag("trace");
    spec.safety = a.f64("safety");
    spec.rest_safety = a.opt_f64("rest_safety");
    for (key, value) in [("safety", Some(spec.safety)), ("rest_safety", spec.rest_safety)] {
        if let Some(s) = value
            && !(s > 0.0 && s <= 1.0)
        {
            return Err(RuntimeError::new("impact::arg::range", format!("{key} {s}: a fraction of the critical step is in (0, 1]"))
                .at(a.span(key))
                .with_help("make_sample.impact runs the soft stages at 0.5 and the rest at the true stiffness at 0.75 (docs/grains.md)"));
        }
    }
    spec.max_steps = u64::try_from(a.int("max_steps")).unwrap_or(0);
    spec.ramp_steps = u64::try_from(a.int("ramp_steps")).unwrap_or(0);
    spec.shake_cycles = u64::try_from(a.int("shake_cycles")).map_err(|_| {
        RuntimeError::new(
            "impact::arg::range",
            format!("shake_cycles {}: a number of cycles is >= 0", a.int("shake_cycles")),
        )
        .at(a.span("shake_cycles"))
        .with_help("0 = no shaking; 25 cycles at 25 Hz shake the mould for one second")
    })?;
    spec.shake_amplitude = a.f64("shake_amplitude");
    spec.shake_frequency = a.f64("shake_frequency");
    Ok(spec)
}

fn generate(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    if it.host.sample.is_some() {
        return Err(RuntimeError::new("impact::sample::exists", "a sample was generated already").at(a.command_span()));
    }
    let material = it.host.material(a.name("material")).map_err(|e| e.at(a.span("material")))?;
    let curve = curve(&it.host, a.str("gradation"), a.span("gradation"))?;
    let (templates, names) = templates(it, a)?;
    let kind = grain_kind(it, a)?;
    let mut spec = spec(it, a, material)?;
    spec.seed = it.host.next_seed();
    let sample = generate_sample(&templates, &curve, &spec).map_err(|e| {
        RuntimeError::new("impact::sample::generation", e.to_string())
            .at(a.command_span())
            .with_help("see the message: raise `max_steps` or `max_stress`, or lower `compaction_friction`")
    })?;
    let record = SampleRecord {
        templates,
        template_names: names,
        grains: sample.grains.clone(),
        mould_radius: spec.radius,
        void_ratio: sample.void_ratio,
        ratio: sample.ratio,
        seed: spec.seed,
        script_source: it.host.script_source.clone(),
    };
    let placement = Placement { kind, material, base: v3(a.vec3("base")) };
    it.host.sample = Some(place_record(it, a, record, placement)?);
    if spec.keep_rest_damping {
        keep_rest_damping(it, a, material, spec.rest_damping)?;
    }
    report(it, &sample, &spec)
}

/// The grain material's contacts in the session's world get the rest dashpots (normal and
/// shear ratio `beta`, never below the material's own; a pulling normal dashpot force is cut).
fn keep_rest_damping(
    it: &mut Interp,
    a: &Args,
    material: impact_dem::MaterialId,
    beta: f64,
) -> Result<(), RuntimeError> {
    let w = &mut it.host.world;
    let law = with_rest_damping(w.pair_law(material, material).map_err(engine_error)?, beta);
    w.set_pair_law(material, material, law).map_err(|e| engine_error(e).at(a.span("keep_rest_damping")))
}

/// Rigid (default) or bonded with the named bond property (clusters of the `grain template`s'
/// fills, or of the sample's own member spheres), with `fragments N` as N bonded rigid
/// fragments each. Shared by `sample generate`, `sample load` and `grain create`.
pub(super) fn grain_kind(it: &Interp, a: &Args) -> Result<GrainKind, RuntimeError> {
    let fragments = a.opt_int("fragments");
    match a.opt_str("kind").unwrap_or("rigid") {
        "rigid" => {
            if fragments.is_some() {
                return Err(RuntimeError::new("impact::arg::combination", "`fragments` needs `kind bonded`")
                    .at(a.span("fragments"))
                    .with_help("rigid grains do not break: give `kind bonded bond NAME fragments N`"));
            }
            Ok(GrainKind::Rigid)
        }
        "bonded" => {
            let Some(bond) = a.opt_str("bond") else {
                return Err(RuntimeError::new("impact::arg::combination", "bonded grains need `bond NAME`")
                    .at(a.span("kind"))
                    .with_help("define the bond with `bond property NAME kn ... ks ... tensile ... cohesion ...`"));
            };
            let bond = it.host.bond_property(bond).map_err(|e| e.at(a.span("bond")))?;
            let gap = a.f64("gap");
            match fragments {
                None => Ok(GrainKind::Bonded { bond, gap }),
                Some(n) if (1..=10_000).contains(&n) => Ok(GrainKind::Fragments { bond, gap, count: n as u32 }),
                Some(n) => Err(RuntimeError::new(
                    "impact::arg::range",
                    format!("`fragments` must be 1 to 10000 (at most the grain's spheres), got {n}"),
                )
                .at(a.span("fragments"))
                .with_help(
                    "5 fragments of a 10-sphere grain break between platens, 2 do not (docs/grains.md); as many as \
                     its spheres is the bonded cluster",
                )),
            }
        }
        other => Err(RuntimeError::new("impact::sample::kind", format!("unknown grain kind `{other}`"))
            .at(a.span("kind"))
            .with_help("`rigid` or `bonded`")),
    }
}

/// The `fragments` key of `sample generate`, `sample load` and `grain create`.
pub(super) const FRAGMENTS_DOC: &str = "bonded grains as this many rigid fragments each (slabs of the member spheres \
     across the grain's long axis, bonded where they touch): breakable at 2-3 times the free spheres' time step; \
     default: every member a free sphere";

/// How `sample generate` or `sample load` adds the grains to the session's world.
#[derive(Clone, Copy)]
pub(super) struct Placement {
    /// Rigid clumps or bonded clusters.
    pub kind: GrainKind,
    /// Material of the grains.
    pub material: impact_dem::MaterialId,
    /// Centre of the mould's floor [m].
    pub base: Vec3,
}

/// Adds the grains of `record` at their poses (offset by `p.base`): through `place_grain` when
/// the record names `grain template`s (rigid clumps or bonded clusters), else as rigid clumps of
/// its own templates.
pub(super) fn place_record(
    it: &mut Interp,
    a: &Args,
    record: SampleRecord,
    p: Placement,
) -> Result<SampleState, RuntimeError> {
    let mut st = SampleState {
        base: p.base,
        radius: record.mould_radius,
        spheres: Vec::new(),
        sizes: Vec::new(),
        volumes: Vec::new(),
        solid_volume: 0.0,
        record,
    };
    match st.record.template_names.clone() {
        Some(names) => place_templates(it, a, &names, &mut st, p)?,
        None => place(it, &mut st, p)?,
    }
    Ok(st)
}

/// Adds the grains at rest through `place_grain` (rigid clumps or bonded clusters of the
/// named templates).
fn place_templates(
    it: &mut Interp,
    a: &Args,
    names: &[String],
    st: &mut SampleState,
    p: Placement,
) -> Result<(), RuntimeError> {
    for k in 0..st.record.grains.len() {
        let g: GrainPlacement = st.record.grains[k];
        let grain = NewGrain {
            template: &names[g.template],
            at: p.base + g.position,
            size: g.size,
            rotation: g.orientation,
            kind: p.kind,
            material: p.material,
        };
        let id = place_grain(&mut it.host, &grain).map_err(|e| e.at(a.command_span()))?;
        let placed = &it.host.grains[id.0 as usize];
        let volume = it.host.templates[&names[g.template]].unit_properties.volume * g.scale.powi(3);
        st.spheres.push(placed.spheres.clone());
        st.sizes.push(g.size);
        st.volumes.push(volume);
        st.solid_volume += volume;
    }
    Ok(())
}

/// Adds the grains at rest to the session's world as rigid clumps.
fn place(it: &mut Interp, st: &mut SampleState, p: Placement) -> Result<(), RuntimeError> {
    let density = it.host.world.material(p.material).map_or(0.0, |m| m.density);
    for k in 0..st.record.grains.len() {
        let g = st.record.grains[k];
        let clump = scaled_clump(&st.record.templates[g.template], g.scale, density)
            .map_err(|e| RuntimeError::new("impact::sample::generation", e.to_string()))?;
        let first = it.host.world.sphere_count();
        match p.kind {
            GrainKind::Rigid => {
                it.host
                    .world
                    .add_clump(&clump, p.base + g.position, g.orientation, p.material)
                    .map_err(engine_error)?;
            }
            GrainKind::Bonded { .. } | GrainKind::Fragments { .. } => {
                let t = &st.record.templates[g.template];
                let fill = impact_grains::SphereFill {
                    centres: t.centres.iter().map(|c| c * g.scale).collect(),
                    radii: t.radii.iter().map(|r| r * g.scale).collect(),
                    voxel_size: 0.0,
                };
                place_breakable(it, &clump.properties, &fill, g, p)?
            }
        }
        st.spheres.push(first..it.host.world.sphere_count());
        st.sizes.push(g.size);
        st.volumes.push(clump.properties.volume);
        st.solid_volume += clump.properties.volume;
    }
    Ok(())
}

/// Places grain `g` of a breakable kind from its members `fill` (mesh frame about the
/// centroid, at the grain's scale; `props` the mesh's mass properties there), as `grain create`
/// places it, and registers it as a session grain (numbered in `/bonds/breaks`): a bonded
/// cluster (free spheres at the member density that gives the grain its mesh mass, bonded
/// where at most `gap` apart) or bonded rigid fragments (`fragments N`).
fn place_breakable(
    it: &mut Interp,
    props: &impact_dem::rigid::MassProperties,
    fill: &impact_grains::SphereFill,
    g: GrainPlacement,
    p: Placement,
) -> Result<(), RuntimeError> {
    let generation = |e: impact_grains::GrainError| RuntimeError::new("impact::sample::generation", e.to_string());
    let id = it.host.grains.len() as u32;
    let w = &mut it.host.world;
    let first = w.sphere_count();
    let pose = (p.base + g.position, g.orientation);
    let bonds = match p.kind {
        GrainKind::Bonded { bond, gap } => {
            let cluster = impact_grains::BondedClusterTemplate::from_fill(props, fill, gap).map_err(generation)?;
            add_cluster(w, &cluster, pose, (p.material, bond), id)?;
            cluster.bonds.len()
        }
        GrainKind::Fragments { bond, gap, count } => {
            let cut = super::grain::Fragmented { props, fill, count, gap };
            super::grain::add_fragments(w, &cut, pose, (p.material, bond), id)?
        }
        GrainKind::Rigid => {
            return Err(RuntimeError::new(
                "impact::sample::generation",
                "a rigid grain is a clump, not a breakable grain",
            ));
        }
    };
    let spheres = first..w.sphere_count();
    it.host.grains.push(Grain {
        template: format!("sample template {}", g.template + 1),
        kind: p.kind,
        body: None,
        spheres,
        bonds,
        size: g.size,
        mass: props.mass,
    });
    Ok(())
}

/// A warning when the sample ended outside the target's band (`VOID_RATIO_TOLERANCE`), with
/// the likely cause: denser after the soft stages (a deposit the platen cannot loosen), denser
/// only after the rest at the true stiffness (creep), or looser (the press fell short).
fn band_warning(s: &Sample, spec: &SampleSpec) -> Option<String> {
    let tol = impact_grains::compact::VOID_RATIO_TOLERANCE;
    let (e, low) = (s.void_ratio, spec.void_ratio - tol);
    let why = if e < low && s.soft_void_ratio >= low {
        format!(
            "the pack crept into a denser packing in the rest at the true stiffness (from {:.4} at the end of \
             the soft stages): draw another seed, or give the grains more rolling resistance (docs/grains.md)",
            s.soft_void_ratio
        )
    } else if e < low {
        "the grains settled denser than the target, which the platen cannot undo (it only presses): \
         land them gentler (deposit_damping 0.7), give them more rolling resistance (10-sphere clumps of \
         the shipped meshes rest near e 0.74 at rolling_friction 0.6) or draw another seed (docs/grains.md)"
            .to_string()
    } else if e > spec.void_ratio + tol {
        "the press rounds did not bring it down: raise max_stress or lower compaction_friction (docs/grains.md)"
            .to_string()
    } else {
        return None;
    };
    Some(format!("sample: warning: void ratio {e:.4} is outside the target's band {} +- {tol}: {why}", spec.void_ratio))
}

fn report(it: &mut Interp, s: &Sample, spec: &SampleSpec) -> Result<(), RuntimeError> {
    let steps = s.steps.total();
    it.print_line(&format!(
        "sample: {} grains ({} spheres), void ratio {:.4} (target {}; {:.4} over the spheres' volume, {:.4} under the mean surface), loose {:.3}, ratio {:.2e} after {steps} steps",
        s.grains.len(),
        s.spheres,
        s.void_ratio,
        spec.void_ratio,
        s.sphere_void_ratio,
        s.surface_void_ratio,
        s.loose_void_ratio,
        s.ratio,
    ))?;
    if let Some(warning) = band_warning(s, spec) {
        it.print_line(&warning)?;
    }
    let rows: Vec<String> = s
        .passing
        .sizes()
        .iter()
        .zip(s.passing.passing())
        .map(|(d, p)| format!("{:.1} mm {:.1} %", d * 1e3, p))
        .collect();
    it.print_line(&format!("sample passing: {}", rows.join(", ")))
}

#[cfg(test)]
mod tests {
    use super::band_warning;
    use impact_dem::Material;
    use impact_grains::SieveTable;
    use impact_grains::compact::{Sample, SampleSpec, StageSteps};

    /// A sample that ended at `e` after the soft stages left it at `soft` (the rest unused).
    fn sample(e: f64, soft: f64) -> Sample {
        Sample {
            grains: Vec::new(),
            solid_volume: 1.0,
            sphere_volume: 1.0,
            bed_height: 1.0,
            surface_void_ratio: e,
            void_ratio: e,
            sphere_void_ratio: e,
            loose_void_ratio: 1.4,
            pressed_void_ratio: soft,
            soft_void_ratio: soft,
            pressing_friction: 0.85,
            passing: SieveTable::new(&[0.01, 0.02], &[0.0, 100.0]).unwrap(),
            ratio: 1e-6,
            steps: StageSteps::default(),
            dt: 1e-5,
            spheres: 0,
            column: 0.04,
        }
    }

    /// Each way out of the band names its own cause; inside it there is no warning.
    #[test]
    fn the_band_warning_names_the_cause() {
        let spec = SampleSpec::new(0.147, 0.4, 0.74, Material::default(), 1);
        assert_eq!(band_warning(&sample(0.745, 0.741), &spec), None);
        let crept = band_warning(&sample(0.7085, 0.7405), &spec).unwrap();
        assert!(crept.contains("0.7085") && crept.contains("crept") && crept.contains("from 0.7405"), "{crept}");
        let settled = band_warning(&sample(0.675, 0.680), &spec).unwrap();
        assert!(settled.contains("settled denser") && !settled.contains("crept"), "{settled}");
        let loose = band_warning(&sample(0.80, 0.80), &spec).unwrap();
        assert!(loose.contains("max_stress"), "{loose}");
    }
}
