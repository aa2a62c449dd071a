//! Model-wide commands: seed, gravity, domain, time step, and the stepping commands
//! `cycle` and `solve` (which also sample histories and fire `cycle` callbacks).

use super::{engine_error, v3};
use crate::session::Session;
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Dim, Interpreter, Registry, RuntimeError, Value};

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "set seed",
        doc: "Seed of every random choice of the run (a `--seed` on the command line wins).",
        args: vec![ArgSpec::positional("seed", ArgKind::Integer, "a whole number >= 0")],
        run: set_seed,
    });
    r.add_command(CommandSpec {
        path: "gravity",
        doc: "Gravitational acceleration acting on every body.",
        args: vec![ArgSpec::positional(
            "g",
            ArgKind::Vec3(Dim::ACCELERATION),
            "acceleration vector, e.g. (0, 0, -9.81) m/s^2",
        )],
        run: gravity,
    });
    r.add_command(CommandSpec {
        path: "domain",
        doc: "Bounds of the model: a sphere whose centre leaves them stops the run with an error.",
        args: vec![
            ArgSpec::key("min", ArgKind::Vec3(Dim::LENGTH), "lower corner").required(),
            ArgSpec::key("max", ArgKind::Vec3(Dim::LENGTH), "upper corner").required(),
        ],
        run: domain,
    });
    r.add_command(CommandSpec {
        path: "timestep fix",
        doc: "A fixed time step; an error if it is above the critical step estimate.",
        args: vec![ArgSpec::positional("dt", ArgKind::Number(Dim::TIME), "the step")],
        run: timestep_fix,
    });
    r.add_command(CommandSpec {
        path: "timestep auto",
        doc: "Time step = safety x the critical step estimate (min over free spheres of sqrt(m/k), over rigid bodies of 1/omega of their stiffest mode on their contacts), re-estimated at every neighbour rebuild.",
        args: vec![ArgSpec::key("safety", ArgKind::Number(Dim::NONE), "fraction of the critical step, in (0, 1]").default("0.2")],
        run: timestep_auto,
    });
    r.add_command(CommandSpec {
        path: "cycle",
        doc: "Run N time steps (PFC `cycle`); histories are sampled and `cycle` callbacks fired.",
        args: vec![ArgSpec::positional("steps", ArgKind::Integer, "number of steps")],
        run: cycle,
    });
    r.add_command(CommandSpec {
        path: "solve",
        doc: "Cycle until the mean unbalanced-force ratio falls below `ratio` (PFC `solve ratio`).",
        args: vec![
            ArgSpec::key("ratio", ArgKind::Number(Dim::NONE), "target mean unbalanced-force ratio").default("1e-5"),
            ArgSpec::key("max_steps", ArgKind::Integer, "give up after this many steps").default("1000000"),
            ArgSpec::flag("strict", "stop with an error if the target is not reached"),
        ],
        run: solve,
    });
}

fn set_seed(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let seed = a.int("seed");
    let seed = u64::try_from(seed)
        .map_err(|_| RuntimeError::new("impact::arg::range", format!("seed {seed} is negative")).at(a.span("seed")))?;
    if !it.host.seed_fixed {
        it.host.seed = seed;
    }
    Ok(())
}

fn gravity(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    it.host.world.set_gravity(v3(a.vec3("g")));
    Ok(())
}

fn domain(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let (lo, hi) = (a.vec3("min"), a.vec3("max"));
    if (0..3).any(|k| lo[k] >= hi[k]) {
        return Err(RuntimeError::new(
            "impact::arg::range",
            "the domain's min corner must be below its max corner on every axis",
        )
        .at(a.span("max")));
    }
    it.host.world.settings.domain = Some((v3(lo), v3(hi)));
    Ok(())
}

fn timestep_fix(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    it.host.world.set_timestep(a.f64("dt")).map_err(|e| engine_error(e).at(a.span("dt")))
}

fn timestep_auto(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    it.host.world.set_auto_timestep(a.f64("safety")).map(|_| ()).map_err(|e| engine_error(e).at(a.span("safety")))
}

fn cycle(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let n = a.int("steps");
    let n = u64::try_from(n)
        .map_err(|_| RuntimeError::new("impact::arg::range", format!("cannot cycle {n} steps")).at(a.span("steps")))?;
    run_steps(it, n)?;
    flush(it, "running")
}

fn solve(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let target = a.f64("ratio");
    let max_steps = u64::try_from(a.int("max_steps")).unwrap_or(0);
    if !(target > 0.0) {
        return Err(RuntimeError::new("impact::arg::range", "the ratio must be positive").at(a.span("ratio")));
    }
    let mut steps = 0;
    let mut ratio = f64::INFINITY;
    // Histories and callbacks need the step-by-step path; otherwise the engine's own loop.
    while steps < max_steps {
        let chunk = next_chunk(it, max_steps - steps).min(1000);
        let outcome = it.host.solve_ratio(target, chunk)?;
        steps += outcome.steps;
        ratio = outcome.ratio;
        after_steps(it)?;
        if outcome.converged {
            break;
        }
    }
    flush(it, "running")?;
    if ratio >= target && a.flag("strict") {
        return Err(RuntimeError::new(
            "impact::engine::not_converged",
            format!("unbalanced-force ratio {ratio:.3e} still above {target:.3e} after {steps} steps"),
        )
        .with_help("raise `max_steps`, add local damping, or relax the ratio"));
    }
    Ok(())
}

/// Runs `n` steps in chunks that end exactly where a history is due or a callback fires.
pub(crate) fn run_steps(it: &mut Interp, n: u64) -> Result<(), RuntimeError> {
    let mut done = 0;
    while done < n {
        let chunk = next_chunk(it, n - done);
        it.host.advance(chunk)?;
        done += chunk;
        after_steps(it)?;
    }
    Ok(())
}

/// Wall time between flushes of the results file while stepping: a run killed inside a long
/// `cycle`, `solve` or drop keeps its histories, records and breaks up to a minute old.
pub(crate) const FLUSH_EVERY: std::time::Duration = std::time::Duration::from_secs(60);

/// Most steps between two looks at the clock (for [`FLUSH_EVERY`]); stepping in chunks does not
/// change the steps taken.
const MAX_CHUNK: u64 = 2_000;

/// Steps until the next history sample or callback, at most `left`.
fn next_chunk(it: &Interp, left: u64) -> u64 {
    if it.subscribed("cycle") || it.subscribed("bond_break") {
        return 1;
    }
    let step = it.host.world.step_count();
    it.host.histories.iter().map(|h| h.every - step % h.every).fold(left.min(MAX_CHUNK), u64::min).max(1)
}

/// Samples the histories that are due and fires `cycle` callbacks.
fn after_steps(it: &mut Interp) -> Result<(), RuntimeError> {
    let step = it.host.world.step_count();
    let time = it.host.world.time();
    for k in 0..it.host.histories.len() {
        if step % it.host.histories[k].every != 0 {
            continue;
        }
        let expr = it.host.histories[k].expr.clone();
        let value = it.eval_deferred(&expr)?;
        let Value::Num(v, dim) = value else {
            return Err(RuntimeError::new(
                "impact::history::not_number",
                format!(
                    "history `{}` must be a number, its expression gave {}",
                    it.host.histories[k].name,
                    value.describe()
                ),
            )
            .at(expr.span));
        };
        let h = &mut it.host.histories[k];
        let units = dim.unit_symbol();
        match &h.units {
            None => h.units = Some(units),
            Some(u) if *u != units => {
                return Err(RuntimeError::new(
                    "impact::history::units_changed",
                    format!("history `{}` changed unit from {u} to {units}", h.name),
                )
                .at(expr.span));
            }
            Some(_) => {}
        }
        h.pending.push((time, v));
    }
    if it.subscribed("cycle") {
        it.fire("cycle", &[Value::scalar(step as f64)])?;
    }
    super::bond::fire_breaks(it)?;
    if it.host.last_flush.elapsed() >= FLUSH_EVERY {
        flush(it, "running")?;
    }
    Ok(())
}

/// Writes pending results; an output failure stops the run.
pub(crate) fn flush(it: &mut Interp, status: &str) -> Result<(), RuntimeError> {
    it.host.flush(status).map_err(|e| RuntimeError::new("impact::output::write", e.to_string()))
}
