//! `bond property` (named parallel-bond parameters, the paper's Table 2 units as written),
//! `bond group` (bond touching spheres of an id range), the `bond.*` and `energy.bond*`
//! functions, and the `bond_break` event's arguments.

use super::engine_error;
use crate::session::Session;
use impact_dem::{BondParams, BondParamsId, BreakMode, BreakRecord, NO_GRAIN};
use impact_lang::{ArgKind, ArgSpec, Args, CommandSpec, Dim, FunctionSpec, Interpreter, Registry, RuntimeError, Value};

type Interp = Interpreter<Session>;

impl Session {
    /// Takes the world's breakages since the last call into `pending_breaks`; returns their
    /// indices there.
    pub fn take_breaks(&mut self) -> std::ops::Range<usize> {
        let start = self.pending_breaks.len();
        self.pending_breaks.extend_from_slice(self.world.drain_bond_breaks());
        start..self.pending_breaks.len()
    }

    /// The engine id of bond property `name`, or an error with the known names.
    pub fn bond_property(&self, name: &str) -> Result<BondParamsId, RuntimeError> {
        self.bond_params.get(name).copied().ok_or_else(|| {
            let known: Vec<&str> = self.bond_params.keys().map(String::as_str).collect();
            let help = if known.is_empty() {
                "define one first: `bond property NAME kn ... ks ... tensile ... cohesion ...`".to_string()
            } else {
                format!("known bond properties: {}", known.join(", "))
            };
            RuntimeError::new("impact::bond::unknown", format!("no bond property named `{name}`")).with_help(help)
        })
    }
}

pub(super) fn register(r: &mut Registry<Session>) {
    r.add_command(CommandSpec {
        path: "bond property",
        doc: "Named linear parallel-bond parameters (Potyondy & Cundall 2004): stiffness per area, tensile \
              strength, cohesion (shear strength c - sigma tan(phi)), radius multiplier. Table 2 of the \
              paper: `kn 4.84e8 kPa/m ks 4.84e8 kPa/m tensile 842e3 kPa cohesion 842e3 kPa multiplier 0.5`.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "the bond property's name"),
            ArgSpec::key("kn", ArgKind::Number(Dim::STIFFNESS_PER_AREA), "normal stiffness per area").required(),
            ArgSpec::key("ks", ArgKind::Number(Dim::STIFFNESS_PER_AREA), "shear stiffness per area").required(),
            ArgSpec::key("tensile", ArgKind::Number(Dim::PRESSURE), "tensile strength").required(),
            ArgSpec::key("cohesion", ArgKind::Number(Dim::PRESSURE), "cohesion of the shear strength").required(),
            ArgSpec::key(
                "friction_angle",
                ArgKind::Number(Dim::NONE),
                "friction angle of the shear strength [rad; write deg]",
            )
            .default("0"),
            ArgSpec::key(
                "multiplier",
                ArgKind::Number(Dim::NONE),
                "radius multiplier: bond radius = multiplier * min(R1, R2)",
            )
            .default("1"),
            ArgSpec::key(
                "moment_factor",
                ArgKind::Number(Dim::NONE),
                "moment contribution to the peak stresses, in [0, 1]",
            )
            .default("1"),
        ],
        run: bond_property,
    });
    r.add_command(CommandSpec {
        path: "bond group",
        doc: "Bond every pair of free spheres with ids in `from`..`to` (1-based, inclusive) whose surfaces are at \
              most `gap` apart; the pair's current overlap becomes its contact's reference (force-free).",
        args: vec![
            ArgSpec::key("from", ArgKind::Integer, "first sphere id").required(),
            ArgSpec::key("to", ArgKind::Integer, "last sphere id").required(),
            ArgSpec::key("bond", ArgKind::Name, "bond property name").required(),
            ArgSpec::key("gap", ArgKind::Number(Dim::LENGTH), "largest surface gap bonded").default("0 m"),
        ],
        run: bond_group,
    });
    let scalar = |name, doc, returns, run| FunctionSpec { name, doc, params: vec![], returns, run };
    r.add_function(scalar(
        "bond.count",
        "parallel bonds, broken ones included",
        ArgKind::Number(Dim::NONE),
        |s, _, _| Ok(Value::scalar(s.world.bond_count() as f64)),
    ));
    r.add_function(scalar("bond.broken", "broken parallel bonds", ArgKind::Number(Dim::NONE), |s, _, _| {
        Ok(Value::scalar(s.world.broken_bond_count() as f64))
    }));
    r.add_function(scalar(
        "bond.utilisation",
        "largest peak stress / strength over intact bonds (a bond breaks at 1) [-]",
        ArgKind::Number(Dim::NONE),
        |s, _, _| Ok(Value::scalar(s.world.bond_utilisation())),
    ));
    r.add_function(scalar(
        "energy.bond",
        "parallel-bond strain energy stored now (paper eq. 13) [J]",
        ArgKind::Number(Dim::ENERGY),
        |s, _, _| Ok(Value::num(s.world.energy().bond, Dim::ENERGY)),
    ));
    r.add_function(scalar(
        "energy.breakage",
        "bond strain energy lost in bond breakages, accumulated [J]",
        ArgKind::Number(Dim::ENERGY),
        |s, _, _| Ok(Value::num(s.world.energy().bond_breakage, Dim::ENERGY)),
    ));
}

fn bond_property(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let name = a.name("name").to_string();
    if it.host.bond_params.contains_key(&name) {
        return Err(RuntimeError::new(
            "impact::bond::duplicate",
            format!("a bond property named `{name}` exists already"),
        )
        .at(a.span("name")));
    }
    let p = BondParams {
        normal_stiffness: a.f64("kn"),
        shear_stiffness: a.f64("ks"),
        tensile_strength: a.f64("tensile"),
        cohesion: a.f64("cohesion"),
        friction_angle: a.f64("friction_angle"),
        radius_multiplier: a.f64("multiplier"),
        moment_factor: a.f64("moment_factor"),
    };
    let id = it.host.world.add_bond_params(p).map_err(|e| engine_error(e).at(a.command_span()))?;
    it.host.bond_params.insert(name, id);
    Ok(())
}

fn bond_group(it: &mut Interp, a: &Args) -> Result<(), RuntimeError> {
    let bond = it.host.bond_property(a.name("bond")).map_err(|e| e.at(a.span("bond")))?;
    let n = it.host.world.sphere_count() as i64;
    let (from, to) = (a.int("from"), a.int("to"));
    if from < 1 || to > n || from > to {
        return Err(RuntimeError::new("impact::arg::range", format!("sphere ids {from}..{to} are not within 1..{n}"))
            .at(a.span("from")));
    }
    let ids: Vec<usize> = (from as usize - 1..to as usize).collect();
    it.host
        .world
        .bond_touching(&ids, bond, a.f64("gap"), NO_GRAIN)
        .map_err(|e| engine_error(e).at(a.command_span()))?;
    Ok(())
}

/// Moves the world's new breakages to the session (for the results file) and, when a script
/// listens, fires `bond_break` once per breakage in (step, bond) order.
pub(crate) fn fire_breaks(it: &mut Interp) -> Result<(), RuntimeError> {
    let new = it.host.take_breaks();
    if new.is_empty() || !it.subscribed("bond_break") {
        return Ok(());
    }
    // NOTE: copied out: a callback may run `cycle`, whose flush empties `pending_breaks`.
    let new: Vec<BreakRecord> = it.host.pending_breaks[new].to_vec();
    for b in new {
        let args = [
            Value::scalar(b.spheres[0] as f64 + 1.0),
            Value::scalar(b.spheres[1] as f64 + 1.0),
            Value::str(mode_name(b.event.mode)),
            Value::scalar(grain_number(b.grain)),
        ];
        it.fire("bond_break", &args)?;
    }
    Ok(())
}

/// `tension` or `shear`.
pub(crate) fn mode_name(m: BreakMode) -> &'static str {
    match m {
        BreakMode::Tension => "tension",
        BreakMode::Shear => "shear",
    }
}

/// Mode as stored in `/bonds/breaks/mode`: 1 tension, 2 shear.
pub(crate) fn mode_code(m: BreakMode) -> f64 {
    match m {
        BreakMode::Tension => 1.0,
        BreakMode::Shear => 2.0,
    }
}

/// A bond's grain as scripts and the results file number it: 1-based, 0 for none.
pub(crate) fn grain_number(grain: u32) -> f64 {
    if grain == NO_GRAIN { 0.0 } else { grain as f64 + 1.0 }
}
