//! `history` (an expression sampled during cycling) and `record` (one value appended now).

use crate::session::{History, Record, Session};
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Interpreter, Registry, RuntimeError, Value};

type Interp = Interpreter<Session>;

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "history",
        doc: "Sample an expression every N steps of `cycle`/`solve` into /histories/NAME/{time,value}.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "dataset name"),
            ArgSpec::positional(
                "value",
                ArgKind::Expr,
                "expression to sample, e.g. `ball.vel(1)` components or `energy.kinetic`",
            ),
            ArgSpec::key("every", ArgKind::Integer, "sampling interval in steps").default("100"),
        ],
        run: history,
    });
    r.add_command(CommandSpec {
        path: "record",
        doc: "Append a number to /records/NAME (one value per call, e.g. once per drop).",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "dataset name"),
            ArgSpec::positional("value", ArgKind::Any, "a number (its unit goes to the `units` attribute)"),
        ],
        run: record,
    });
}

fn valid_name(a: &Args) -> Result<String, RuntimeError> {
    let name = a.name("name");
    let ok = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
    if ok {
        Ok(name.to_string())
    } else {
        Err(RuntimeError::new("impact::output::name", format!("`{name}` cannot name a dataset"))
            .at(a.span("name"))
            .with_help("use letters, digits, `_`, `-` and `.`"))
    }
}

fn history(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = valid_name(a)?;
    if it.host.histories.iter().any(|h| h.name == name) {
        return Err(RuntimeError::new(
            "impact::history::duplicate",
            format!("a history named `{name}` exists already"),
        )
        .at(a.span("name")));
    }
    let every = a.int("every");
    if every < 1 {
        return Err(RuntimeError::new("impact::arg::range", format!("`every` must be at least 1, got {every}"))
            .at(a.span("every")));
    }
    let expr = a.expr("value").cloned().expect("`value` is a required expression");
    it.host.histories.push(History { name, expr, every: every as u64, units: None, pending: Vec::new() });
    Ok(())
}

fn record(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = valid_name(a)?;
    let Some(Value::Num(v, dim)) = a.value("value").cloned() else {
        let got = a.value("value").map(Value::describe).unwrap_or_else(|| "nothing".into());
        return Err(
            RuntimeError::new("impact::arg::kind", format!("`record` takes a number, got {got}")).at(a.span("value"))
        );
    };
    let units = dim.unit_symbol();
    let entry =
        it.host.records.entry(name.clone()).or_insert_with(|| Record { units: units.clone(), pending: Vec::new() });
    if entry.units != units {
        return Err(RuntimeError::new(
            "impact::history::units_changed",
            format!("record `{name}` holds {} values; this one is in {units}", entry.units),
        )
        .at(a.span("value")));
    }
    entry.pending.push(v);
    Ok(())
}
