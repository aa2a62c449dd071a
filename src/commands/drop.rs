//! `drop` (one hammer drop of the drop-weight test, run until the sample settles, its probes
//! written to `/drops/`), `drop probe` (a user probe per drop), the `drop.*` functions and the
//! `drop_end` event.
//!
//! A drop, in order:
//! 1. Before the first drop the reference is taken: plate height, the sample outline (see
//!    `probes::lateral`) with its axis through the plate centre.
//! 2. The hammer is released. `start contact` (default): the hammer keeps its position (placed
//!    by the script touching the plate, or resting on it after the previous drop) and gets the
//!    impact velocity -sqrt(2 g h_d), so the free fall is not simulated. `start rest`: the hammer
//!    is lifted by h_d at rest and falls (the lab's procedure, 0.14-0.23 s of free fall more).
//! 3. Steps run in chunks of one sampling interval (at least `rate` samples a second); each
//!    sample records the hammer-plate force `|F_body - m g|` of the hammer, its filtered value
//!    (4th-order Butterworth, `filter FC`) and the plate's vertical acceleration.
//! 4. The drop ends (the default criterion) when, after `min_time`, the hammer has rested on the
//!    plate (carrying at least half its weight), the mean unbalanced-force ratio has been below
//!    `settle` (0: not checked) and the kinetic energy of everything below `ke` times the impact
//!    energy m g h_d, all without a break for `hold` (the hammer stops for an instant at full
//!    compression); or after a fixed `time`; at the latest at `max_time`.
//!    The hammer then rests on the plate; with `catch` it is instead stopped at its first
//!    rebound (when it leaves the plate moving up), lifted 50 mm and held, so the sample settles
//!    and is measured without it (the lab raises the hammer between drops); the next `drop`
//!    puts it back at its first-release height over the plate.
//! 5. The probes are measured, appended to `/drops/`, the file is flushed (a run stopped later
//!    keeps every completed drop), and `drop_end` fires with the drop number.

use super::model::{flush, run_steps};
use crate::output::schema;
use crate::probes::drops::{DropEnergy, DropProbe, DropRecord, DropReference, EnergyState};
use crate::probes::lateral::{Outline, displacements};
use crate::probes::{Butterworth, DropProgress, pulse};
use crate::session::Session;
use impact_dem::BodyId;
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Dim, FunctionSpec, Interpreter, Registry, RuntimeError, Value};

type Interp = Interpreter<Session>;

/// Built-in dataset names under `/drops/` that a user probe may not take.
const RESERVED: &[&str] = &[
    "height",
    "layer_stress",
    "start_time",
    "duration",
    "settlement",
    "lateral_displacement",
    "circumference_change",
    "lateral",
    "peak_impact_force",
    "peak_impact_force_raw",
    "pulse_width",
    "impulse",
    "n_contacts",
    "max_contact_force",
    "coordination_number",
    "broken_bonds",
    "energy",
    "balance_error_relative",
];

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "drop",
        doc: "One drop of the hammer body onto the plate body from `height`, run until the sample \
              settles; per-drop probes go to /drops/, the force history to /histories/impact_force \
              and, with zones, each layer's vertical stress to /histories/layer_stress_LAYER; \
              fires `drop_end`. Repeat in a loop for repeated drops.",
        args: vec![
            ArgSpec::key("hammer", ArgKind::Name, "the hammer (a rigid body)").required(),
            ArgSpec::key("plate", ArgKind::Name, "the loading plate (a rigid body or clump)").required(),
            ArgSpec::key("height", ArgKind::Number(Dim::LENGTH), "drop height h_d").required(),
            ArgSpec::key("start", ArgKind::Choice(&["contact", "rest"]), "`contact`: released where it is at sqrt(2 g h_d); `rest`: lifted by h_d and released at rest").default("\"contact\""),
            ArgSpec::key("settle", ArgKind::Number(Dim::NONE), "end when the mean unbalanced-force ratio is below this (0: not checked)").default("1e-3"),
            ArgSpec::key("ke", ArgKind::Number(Dim::NONE), "... and the kinetic energy below this fraction of m g h_d").default("1e-3"),
            ArgSpec::key("time", ArgKind::Number(Dim::TIME), "a fixed drop duration instead of the settle criterion").optional(),
            ArgSpec::key("min_time", ArgKind::Number(Dim::TIME), "shortest drop").default("2 ms"),
            ArgSpec::key("hold", ArgKind::Number(Dim::TIME), "the settle test must hold this long without a break (the hammer stops for an instant at full compression)").default("10 ms"),
            ArgSpec::key("max_time", ArgKind::Number(Dim::TIME), "longest drop").default("1 s"),
            ArgSpec::key("rate", ArgKind::Number(Dim::FREQUENCY), "lowest sampling rate of the force history").default("20000 Hz"),
            ArgSpec::key("filter", ArgKind::Number(Dim::FREQUENCY), "cutoff of a 4th-order low-pass Butterworth on the force").optional(),
            ArgSpec::key("total", ArgKind::Integer, "drops planned, for the progress line").optional(),
            ArgSpec::flag("snapshot", "also write a snapshot at the end of the drop"),
            ArgSpec::flag("catch", "catch the hammer at its first rebound and hold it 50 mm up (the lab raises it between drops): the sample settles and is measured without its weight"),
        ],
        run: drop,
    });
    r.add_command(CommandSpec {
        path: "drop probe",
        doc: "A per-drop probe: the expression is evaluated at the end of every drop into /drops/NAME.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "dataset name under /drops/"),
            ArgSpec::positional("value", ArgKind::Expr, "the expression, e.g. `z(body.pos(\"plate\"))`"),
        ],
        run: drop_probe,
    });
    r.add_event("drop_end", "after every `drop`; the function gets the drop number");
    let last = |name, doc, returns, run| FunctionSpec { name, doc, params: vec![], returns, run };
    r.add_function(last("drop.count", "drops completed", ArgKind::Number(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.drops.records.len() as f64))
    }));
    r.add_function(last(
        "drop.settlement",
        "plate settlement after the last drop [m]",
        ArgKind::Number(Dim::LENGTH),
        |s, _, _| Ok(Value::num(last_record(s).settlement, Dim::LENGTH)),
    ));
    r.add_function(last(
        "drop.lateral",
        "lateral displacement L_d after the last drop [m]",
        ArgKind::Number(Dim::LENGTH),
        |s, _, _| Ok(Value::num(last_record(s).lateral_displacement, Dim::LENGTH)),
    ));
    r.add_function(last(
        "drop.peak_force",
        "peak impact force of the last drop [N]",
        ArgKind::Number(Dim::FORCE),
        |s, _, _| Ok(Value::num(last_record(s).peak_impact_force, Dim::FORCE)),
    ));
    r.add_function(last(
        "drop.pulse_width",
        "width of the last drop's force peak at half its height [s]",
        ArgKind::Number(Dim::TIME),
        |s, _, _| Ok(Value::num(last_record(s).pulse_width, Dim::TIME)),
    ));
    r.add_function(last(
        "drop.impulse",
        "time integral of the last drop's hammer-plate force [N s]",
        ArgKind::Number(Dim::MOMENTUM),
        |s, _, _| Ok(Value::num(last_record(s).impulse, Dim::MOMENTUM)),
    ));
    r.add_function(last(
        "drop.max_contact_force",
        "largest contact force after the last drop [N]",
        ArgKind::Number(Dim::FORCE),
        |s, _, _| Ok(Value::num(last_record(s).max_contact_force, Dim::FORCE)),
    ));
    r.add_function(last(
        "drop.contacts",
        "contacts in the sample after the last drop",
        ArgKind::Number(Dim::NONE),
        |s, _, _| Ok(Value::scalar(last_record(s).n_contacts)),
    ));
    r.add_function(last(
        "drop.coordination",
        "coordination number after the last drop",
        ArgKind::Number(Dim::NONE),
        |s, _, _| Ok(Value::scalar(last_record(s).coordination_number)),
    ));
    r.add_function(last(
        "drop.work",
        "work supplied during the last drop W_ext [J]",
        ArgKind::Number(Dim::ENERGY),
        |s, _, _| Ok(Value::num(last_record(s).energy.w_ext, Dim::ENERGY)),
    ));
    r.add_function(last(
        "drop.duration",
        "simulated duration of the last drop [s]",
        ArgKind::Number(Dim::TIME),
        |s, _, _| Ok(Value::num(last_record(s).duration, Dim::TIME)),
    ));
}

fn last_record(s: &Session) -> DropRecord {
    s.drops.records.last().copied().unwrap_or_default()
}

/// The parsed arguments of one `drop`.
struct DropSpec {
    hammer: BodyId,
    plate: BodyId,
    height: f64,
    from_rest: bool,
    end: EndRule,
    rate: f64,
    filter: Option<f64>,
    snapshot: bool,
    catch: bool,
}

/// When a drop ends.
struct EndRule {
    /// Fixed duration [s], replacing the settle test.
    fixed: Option<f64>,
    /// Unbalanced-force ratio to reach [-].
    ratio: f64,
    /// Kinetic energy to reach, as a fraction of m g h_d [-].
    ke_fraction: f64,
    /// Shortest and longest drop [s].
    min_time: f64,
    /// How long the settle test must hold without a break [s].
    hold: f64,
    max_time: f64,
}

fn err(code: &'static str, msg: impl Into<String>) -> RuntimeError {
    RuntimeError::new(code, msg)
}

fn named_body(it: &Interp, a: &Args, key: &str) -> Result<BodyId, RuntimeError> {
    let name = a.name(key);
    let id = it.host.bodies.get(name).copied().ok_or_else(|| {
        err("impact::engine::unknown_body", format!("no body named `{name}`"))
            .at(a.span(key))
            .with_help("name bodies with `body create NAME ...` or `clump create ... name NAME`")
    })?;
    if it.host.world.rigid_body(id).is_none() {
        return Err(err("impact::drop::not_rigid", format!("`{name}` is not a rigid body")).at(a.span(key)));
    }
    Ok(id)
}

fn parse(it: &Interp, a: &Args) -> Result<DropSpec, RuntimeError> {
    let positive = |key: &str| -> Result<f64, RuntimeError> {
        let v = a.f64(key);
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(err("impact::arg::range", format!("`{key}` must be positive")).at(a.span(key)))
        }
    };
    let non_negative = |key: &str| -> Result<f64, RuntimeError> {
        let v = a.f64(key);
        if v >= 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(err("impact::arg::range", format!("`{key}` must be zero or positive")).at(a.span(key)))
        }
    };
    let height = positive("height")?;
    let fixed = if a.has("time") { Some(positive("time")?) } else { None };
    let end = EndRule {
        fixed,
        ratio: non_negative("settle")?,
        ke_fraction: positive("ke")?,
        min_time: a.f64("min_time").max(0.0),
        hold: a.f64("hold").max(0.0),
        max_time: positive("max_time")?,
    };
    let filter = if a.has("filter") { Some(positive("filter")?) } else { None };
    let hammer = named_body(it, a, "hammer")?;
    let plate = named_body(it, a, "plate")?;
    if hammer == plate {
        return Err(
            err("impact::arg::combination", "the hammer and the plate must be different bodies").at(a.span("plate"))
        );
    }
    if it.host.world.dt() <= 0.0 {
        return Err(err("impact::drop::no_timestep", "a drop needs a time step")
            .with_help("use `timestep auto` or `timestep fix`"));
    }
    if it.host.world.gravity().z >= 0.0 {
        return Err(
            err("impact::drop::no_gravity", "a drop needs gravity pointing down (negative z)").at(a.command_span())
        );
    }
    Ok(DropSpec {
        hammer,
        plate,
        height,
        from_rest: a.str("start") == "rest",
        end,
        rate: positive("rate")?,
        filter,
        snapshot: a.flag("snapshot"),
        catch: a.flag("catch"),
    })
}

/// Which spheres belong to the sample (all but the hammer's and the plate's members) and the
/// particle each belongs to (a rigid body's members are one particle, and so are a bonded
/// grain's spheres or fragments, even once bonds broke: grains are counted after bodies).
fn sample_particles(s: &Session, exclude: [BodyId; 2]) -> Vec<Option<u32>> {
    let w = &s.world;
    let n = w.sphere_count();
    let mut particle: Vec<Option<u32>> = (0..n as u32).map(Some).collect();
    for b in 0..w.body_count() {
        let Some(link) = w.body_link(BodyId(b as u32)) else { continue };
        let id = if exclude.contains(&BodyId(b as u32)) { None } else { Some(n as u32 + b as u32) };
        for &m in &link.members {
            particle[m as usize] = id;
        }
    }
    let first_grain = (n + w.body_count()) as u32;
    for (g, grain) in s.grains.iter().enumerate() {
        for i in grain.spheres.clone().filter(|&i| i < n) {
            if particle[i].is_some() {
                particle[i] = Some(first_grain + g as u32);
            }
        }
    }
    particle
}

fn plate_z(s: &Session, plate: BodyId) -> f64 {
    s.world.rigid_body(plate).map(|b| b.position.z).unwrap_or(0.0)
}

fn reference(s: &Session, spec: &DropSpec, include: &[bool]) -> Result<DropReference, RuntimeError> {
    let p = s.world.rigid_body(spec.plate).map(|b| b.position).unwrap_or_default();
    let w = &s.world;
    let outline = Outline::of_sample(w.positions(), w.radii(), include, [p.x, p.y]).ok_or_else(|| {
        err(
            "impact::drop::no_sample",
            "there is no sample under the plate: no sphere besides the hammer's and the plate's",
        )
    })?;
    Ok(DropReference { plate_z: p.z, outline, band_radii: outline.band_radii(w.positions(), w.radii(), include) })
}

/// Hammer-plate contact force now: the hammer's load without its weight [N].
fn impact_force(s: &Session, hammer: BodyId) -> f64 {
    let g = s.world.gravity();
    s.world.rigid_body(hammer).map(|b| (b.force - b.mass() * g).norm()).unwrap_or(0.0)
}

fn plate_acceleration(s: &Session, plate: BodyId) -> f64 {
    s.world.rigid_body(plate).map(|b| b.force.z / b.mass()).unwrap_or(0.0)
}

/// How far a caught hammer is lifted above where it separated from the plate [m].
const CATCH_LIFT: f64 = 0.05;

fn release(it: &mut Interp, spec: &DropSpec) -> Result<f64, RuntimeError> {
    let plate = plate_z(&it.host, spec.plate);
    let hammer_z = it.host.world.rigid_body(spec.hammer).map(|b| b.position.z).unwrap_or(0.0);
    // NOTE: the hammer's height over the plate at the first release is where it touches the
    // plate; a caught hammer goes back there, over the plate's new height, for the next drop.
    let offset = *it.host.drops.hammer_offset.get_or_insert(hammer_z - plate);
    let w = &mut it.host.world;
    if let Some(b) = w.rigid_body_mut(spec.hammer)
        && b.prescribed_velocity.is_some()
    {
        b.prescribed_velocity = None;
        b.position.z = plate + offset;
        seat_on_plate(w, spec.hammer).map_err(super::engine_error)?;
    }
    let g = w.gravity().z.abs();
    let v = (2.0 * g * spec.height).sqrt();
    if spec.from_rest {
        if let Some(b) = w.rigid_body_mut(spec.hammer) {
            b.position.z += spec.height;
            b.velocity = impact_dem::Vec3::zeros();
        }
    } else {
        w.set_body_velocity(spec.hammer, impact_dem::Vec3::new(0.0, 0.0, -v)).map_err(super::engine_error)?;
    }
    // NOTE: a caught hammer put back at `plate + offset` may overlap the plate (the offset holds
    // drop 1's static overlap, the plate may have tilted); that contact energy is supplied by the
    // placement, not by gravity, and is booked as such.
    w.book_edit_energy().map_err(super::engine_error)?;
    let m = w.rigid_body(spec.hammer).map(|b| b.mass()).unwrap_or(0.0);
    Ok(m * g * spec.height)
}

fn energy_state(s: &Session) -> EnergyState {
    let (supplied, accounted) = crate::zones::session_energy(&s.world, s.zones.as_ref());
    EnergyState {
        dem: *s.world.energy(),
        zone_damping: s.zones.as_ref().map_or(0.0, crate::zones::Zones::damping_energy),
        supplied,
        accounted,
    }
}

fn drop(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let spec = parse(it, a)?;
    let particle = sample_particles(&it.host, [spec.hammer, spec.plate]);
    let include: Vec<bool> = particle.iter().map(Option::is_some).collect();
    if it.host.drops.reference.is_none() {
        it.host.drops.reference = Some(reference(&it.host, &spec, &include)?);
    }
    let k = it.host.drops.records.len() as u64 + 1;
    if it.host.progress.is_none() {
        let total = a.opt_int("total").map(|t| t.max(1) as u64).unwrap_or(k);
        it.host.progress = Some(DropProgress::new(total));
    }
    if let Some(p) = it.host.progress.as_mut() {
        p.start_drop(k);
    }
    let start_energy = energy_state(&it.host);
    let start_time = it.host.world.time();
    let impact_energy = release(it, &spec)?;
    let peaks = run_drop(it, &spec, impact_energy, start_time)?;
    let end_energy = energy_state(&it.host);
    let s = &mut it.host;
    let reference = s.drops.reference.expect("set above");
    let band_now = reference.outline.band_radii(s.world.positions(), s.world.radii(), &include);
    let (lateral, mean) = displacements(&reference.band_radii, &band_now);
    s.drops.survey.run(&s.world, &particle);
    let mut record = DropRecord {
        height: spec.height,
        start_time,
        duration: s.world.time() - start_time,
        settlement: reference.plate_z - plate_z(s, spec.plate),
        lateral,
        lateral_displacement: mean,
        peak_impact_force: peaks.force,
        peak_impact_force_raw: peaks.force_raw,
        pulse_width: peaks.width,
        impulse: peaks.impulse,
        broken_bonds: s.world.broken_bond_count() as f64,
        energy: DropEnergy::between(&start_energy, &end_energy, peaks.kinetic, peaks.strain),
        ..Default::default()
    };
    record.set_contacts(&s.drops.survey);
    s.drops.records.push(record);
    write_drop(it, &record)?;
    if spec.snapshot {
        super::snapshot::write_snapshot(it)?;
    }
    flush(it, "running")?;
    if let Some(p) = it.host.progress.as_mut() {
        p.end_drop();
    }
    it.fire("drop_end", &[Value::scalar(k as f64)])
}

/// Extremes of one drop's samples.
struct DropPeaks {
    /// Peak impact force, filtered if a filter is set [N].
    force: f64,
    /// Peak impact force of the raw samples [N].
    force_raw: f64,
    /// Width of the force's peak at half its height, of the signal `force` is taken from [s].
    width: f64,
    /// Time integral of the raw force over the drop [N s].
    impulse: f64,
    /// Largest kinetic energy [J].
    kinetic: f64,
    /// Largest contact strain energy [J].
    strain: f64,
}

/// Steps the drop until its end rule holds; returns its peaks.
fn run_drop(it: &mut Interp, spec: &DropSpec, impact_energy: f64, t0: f64) -> Result<DropPeaks, RuntimeError> {
    let dt = it.host.world.dt();
    let every = ((1.0 / (spec.rate * dt)).floor() as u64).max(1);
    let filter =
        match spec.filter {
            Some(fc) => Some(Butterworth::lowpass(4, fc, 1.0 / (every as f64 * dt)).map_err(|e| {
                err("impact::drop::filter", e.to_string()).with_help("lower the cutoff or raise `rate`")
            })?),
            None => None,
        };
    it.host.drops.samples.clear();
    let s = &mut it.host;
    let layers = s.zones.as_ref().and_then(|z| z.body.as_ref()).map(|b| &b.layer_zones);
    s.layer_samples.reset(layers.into_iter().flat_map(|l| l.keys()));
    // The force at release (the hammer may rest on the plate), where the impulse starts.
    let force_at_release = impact_force(&it.host, spec.hammer);
    let (mut peak_raw, mut max_ke, mut max_strain) = (0.0f64, 0.0f64, 0.0f64);
    let hammer_weight =
        it.host.world.rigid_body(spec.hammer).map(|b| b.mass()).unwrap_or(0.0) * it.host.world.gravity().norm();
    // Time since when the settle test has held without a break [s].
    let mut quiet_since: Option<f64> = None;
    let (mut loaded, mut caught) = (false, false);
    loop {
        run_steps(it, every)?;
        let s = &mut it.host;
        let t = s.world.time();
        let f = impact_force(s, spec.hammer);
        let acc = plate_acceleration(s, spec.plate);
        let e = *s.world.energy();
        max_ke = max_ke.max(e.kinetic());
        max_strain = max_strain.max(e.strain);
        peak_raw = peak_raw.max(f);
        let smp = &mut s.drops.samples;
        smp.time.push(t);
        smp.impact_force.push(f);
        smp.plate_acceleration.push(acc);
        sample_layers(s)?;
        if let Some(p) = s.progress.as_mut() {
            p.set_sim_time(t);
        }
        loaded |= f > 0.5 * hammer_weight;
        let rising = s.world.rigid_body(spec.hammer).is_some_and(|b| b.velocity.z > 0.0);
        if spec.catch && loaded && !caught && f < 1e-9 * hammer_weight && rising {
            catch_hammer(s, spec.hammer)?;
            caught = true;
        }
        let elapsed = t - t0;
        let r = &spec.end;
        let done = match r.fixed {
            Some(d) => elapsed >= d,
            None => {
                // NOTE: the hammer must rest on the plate (carry at least half its weight), or
                // the slow top of a rebound would pass for rest.
                let resting = caught || f > 0.5 * hammer_weight;
                let quiet = resting
                    && (r.ratio == 0.0 || s.world.unbalanced_ratio() < r.ratio)
                    && e.kinetic() < r.ke_fraction * impact_energy;
                quiet_since = if quiet { quiet_since.or(Some(t)) } else { None };
                elapsed >= r.min_time && quiet_since.is_some_and(|t1| t - t1 >= r.hold)
            }
        };
        if done || elapsed >= r.max_time {
            break;
        }
    }
    // NOTE: filtered after the drop, causally from rest (the 4th-order response itself; a
    // forward-backward pass would square it); the peak is that of the filtered signal.
    let smp = &mut it.host.drops.samples;
    let measured = match &filter {
        Some(bw) => {
            smp.impact_force_filtered = bw.filter(&smp.impact_force);
            &smp.impact_force_filtered
        }
        None => &smp.impact_force,
    };
    // NOTE: without a filter this is `peak_raw` (a max is exact in any order).
    let peak = measured.iter().copied().fold(0.0, f64::max);
    let width = pulse::half_peak_width(&smp.time, measured);
    let impulse = pulse::impulse(t0, force_at_release, &smp.time, &smp.impact_force);
    Ok(DropPeaks { force: peak, force_raw: peak_raw, width, impulse, kinetic: max_ke, strain: max_strain })
}

/// Appends each zone layer's mean vertical stress now to the drop's layer samples.
fn sample_layers(s: &mut Session) -> Result<(), RuntimeError> {
    let Some(body) = s.zones.as_ref().and_then(|z| z.body.as_ref()) else { return Ok(()) };
    for (zones, szz) in body.layer_zones.values().zip(s.layer_samples.szz.iter_mut()) {
        szz.push(body.mean_szz(zones).map_err(crate::zones::zone_error)?);
    }
    Ok(())
}

/// Raises a hammer put back at `plate + offset` until its face just clears the plate (within
/// 1e-7 m): the offset holds drop 1's overlap under the resting (or not yet rested) hammer, and
/// the plate may have tilted, so the caught hammer would start the next drop pressed into the
/// plate with contact energy the drop height does not give. The sample is unloaded at that
/// moment, so touching without overlap is the release at contact.
fn seat_on_plate(w: &mut impact_dem::World, hammer: BodyId) -> Result<(), impact_dem::DemError> {
    let Some(z0) = w.rigid_body(hammer).map(|b| b.position.z) else { return Ok(()) };
    let touching_at = |w: &mut impact_dem::World, dz: f64| -> Result<bool, impact_dem::DemError> {
        if let Some(b) = w.rigid_body_mut(hammer) {
            b.position.z = z0 + dz;
        }
        w.prime_forces()?;
        let g = w.gravity();
        // The contact load only: the body force holds the hammer's weight too.
        Ok(w.rigid_body(hammer).is_some_and(|b| (b.force - b.mass() * g).norm() > 1e-9 * b.mass() * g.norm()))
    };
    if !touching_at(w, 0.0)? {
        return Ok(());
    }
    // Bracket the clearing lift by doubling (up to CATCH_LIFT), then bisect it.
    let (mut lo, mut hi) = (0.0, 1e-6);
    while touching_at(w, hi)? {
        lo = hi;
        hi *= 2.0;
        if hi > CATCH_LIFT {
            break;
        }
    }
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        if touching_at(w, mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    touching_at(w, hi)?;
    Ok(())
}

/// Stops the hammer (its kinetic energy leaves the ledger as energy taken out), lifts it clear
/// of the plate and holds it there until the next release.
fn catch_hammer(s: &mut Session, hammer: BodyId) -> Result<(), RuntimeError> {
    s.world.set_body_velocity(hammer, impact_dem::Vec3::zeros()).map_err(super::engine_error)?;
    if let Some(b) = s.world.rigid_body_mut(hammer) {
        b.position.z += CATCH_LIFT;
        b.prescribed_velocity = Some(impact_dem::Vec3::zeros());
    }
    // Lifting ends any contact the hammer still had: its strain energy leaves the ledger here.
    s.world.book_edit_energy().map_err(super::engine_error)
}

/// Appends the record, the user probes and the drop's histories to the results file.
fn write_drop(it: &mut Interp, record: &DropRecord) -> Result<(), RuntimeError> {
    let mut probe_values = Vec::with_capacity(it.host.drop_probes.len());
    for k in 0..it.host.drop_probes.len() {
        let expr = it.host.drop_probes[k].expr.clone();
        let v = it.eval_deferred(&expr)?;
        let Value::Num(x, dim) = v else {
            return Err(err(
                "impact::history::not_number",
                format!("drop probe `{}` gave {}, not a number", it.host.drop_probes[k].name, v.describe()),
            )
            .at(expr.span));
        };
        let p = &mut it.host.drop_probes[k];
        let units = dim.unit_symbol();
        match &p.units {
            None => p.units = Some(units.clone()),
            Some(u) if *u != units => {
                return Err(err(
                    "impact::history::units_changed",
                    format!("drop probe `{}` changed unit from {u} to {units}", p.name),
                )
                .at(expr.span));
            }
            Some(_) => {}
        }
        probe_values.push((format!("drops/{}", p.name), x, units));
    }
    let s = &mut it.host;
    // The layers' largest compression goes with the user probes: the model file keeps them
    // for a restore to write back.
    for (layer, compression) in s.layer_samples.peak_compression() {
        probe_values.push((format!("drops/{}/{layer}", schema::drops::LAYER_STRESS), compression, "Pa".into()));
    }
    s.drops.probe_values.push(probe_values);
    let drop_index = s.drops.probe_values.len() - 1;
    let Some(out) = s.results.as_mut() else { return Ok(()) };
    let write = |e: crate::output::OutputError| err("impact::output::write", e.to_string());
    for (name, v, unit) in record.datasets() {
        out.append(&name, &[v], unit).map_err(write)?;
    }
    for (name, v, unit) in s.drops.probe_values.last().into_iter().flatten() {
        out.append_at(name, drop_index, *v, unit).map_err(write)?;
    }
    let smp = &s.drops.samples;
    for (name, values, unit) in smp.histories() {
        out.append(&format!("histories/{name}/time"), &smp.time, "s").map_err(write)?;
        out.append(&format!("histories/{name}/value"), values, unit).map_err(write)?;
    }
    let layers = &s.layer_samples;
    for (layer, values) in layers.names.iter().zip(&layers.szz) {
        let name = format!("histories/{}_{layer}", schema::drops::H_LAYER_STRESS);
        out.append(&format!("{name}/time"), &smp.time, "s").map_err(write)?;
        out.append(&format!("{name}/value"), values, "Pa").map_err(write)?;
    }
    Ok(())
}

fn drop_probe(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = a.name("name").to_string();
    let ok = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
    if !ok || RESERVED.contains(&name.as_str()) {
        return Err(err("impact::output::name", format!("`{name}` cannot name a drop probe"))
            .at(a.span("name"))
            .with_help("use letters, digits, `_`, `-`, `.`, and none of the built-in /drops/ names"));
    }
    if it.host.drop_probes.iter().any(|p| p.name == name) {
        return Err(
            err("impact::history::duplicate", format!("a drop probe named `{name}` exists already")).at(a.span("name"))
        );
    }
    let expr = a.expr("value").cloned().expect("`value` is a required expression");
    it.host.drop_probes.push(DropProbe { name, expr, units: None });
    Ok(())
}
