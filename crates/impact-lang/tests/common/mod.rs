//! A small engine-like test host and registry shared by the integration tests.
#![allow(dead_code)]

use impact_lang::*;

/// Records what commands did, so tests can assert on the host side.
#[derive(Default, Debug)]
pub struct TestHost {
    pub log: Vec<String>,
    /// Simulated time [s].
    pub time: f64,
    pub balls: i64,
}

fn material(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    let line = format!(
        "material {} density={} kn={} ks={} friction={}",
        a.name("name"),
        a.f64("density"),
        a.f64("kn"),
        a.opt_f64("ks").unwrap_or(f64::NAN),
        a.f64("friction")
    );
    it.host.log.push(line);
    Ok(())
}

fn wall_plane(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    let line =
        format!("wall plane {:?} {:?} {}", a.vec3("origin"), a.vec3("normal"), a.opt_str("material").unwrap_or("-"));
    it.host.log.push(line);
    Ok(())
}

fn wall_cylinder(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    let line = format!("wall cylinder r={} h={}", a.f64("radius"), a.f64("height"));
    it.host.log.push(line);
    Ok(())
}

fn ball_generate(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    it.host.balls += a.int("number");
    let line = format!("ball generate n={} r={} fixed={}", a.int("number"), a.f64("radius"), a.flag("fixed"));
    it.host.log.push(line);
    Ok(())
}

fn bond_parallel(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    let line = format!("bond parallel kn={}", a.f64("kn"));
    it.host.log.push(line);
    Ok(())
}

/// `cycle N`: N steps of 1 ms, firing `cycle` with the step number after each.
fn cycle(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    for k in 1..=a.int("steps") {
        it.host.time += 1e-3;
        it.fire("cycle", &[Value::scalar(k as f64)])?;
    }
    Ok(())
}

fn set(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    let line = format!("set seed={:?} orientation={:?}", a.opt_int("seed"), a.opt_str("orientation"));
    it.host.log.push(line);
    Ok(())
}

fn history(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    let e = a.expr("value").expect("required").clone();
    let v = it.eval_deferred(&e)?;
    let line = format!("history {} = {v}", e.text);
    it.host.log.push(line);
    Ok(())
}

/// Keys spelt like units (`ks` kiloseconds, `min` minutes, `m` metres, `s` seconds), to test
/// that a unit word after a number is read as the next key when that binds.
fn probe(it: &mut Interpreter<TestHost>, a: &Args) -> Result<(), RuntimeError> {
    let line = format!(
        "probe ratio={:?} time={:?} ks={:?} m={:?} min={:?} max={:?} steps={:?} s={}",
        a.opt_f64("ratio"),
        a.opt_f64("time"),
        a.opt_f64("ks"),
        a.opt_f64("m"),
        a.opt_vec3("min"),
        a.opt_vec3("max"),
        a.opt_int("steps"),
        a.flag("s")
    );
    it.host.log.push(line);
    Ok(())
}

fn fail(_it: &mut Interpreter<TestHost>, _a: &Args) -> Result<(), RuntimeError> {
    Err(RuntimeError::host("the solver diverged (unbalanced force grew without bound)")
        .with_help("reduce the time step"))
}

fn mech_time(h: &mut TestHost, _: &[Value], _: Span) -> Result<Value, RuntimeError> {
    Ok(Value::num(h.time, Dim::TIME))
}

fn ball_count(h: &mut TestHost, _: &[Value], _: Span) -> Result<Value, RuntimeError> {
    Ok(Value::scalar(h.balls as f64))
}

fn body_pos(_h: &mut TestHost, args: &[Value], span: Span) -> Result<Value, RuntimeError> {
    match args[0].as_str() {
        Some("hammer") => Ok(Value::Vec3([0.0, 0.0, 0.5], Dim::LENGTH)),
        Some(other) => Err(RuntimeError::host(format!("no body named `{other}`")).at(span)),
        None => unreachable!("checked by the registry"),
    }
}

pub fn registry() -> Registry<TestHost> {
    let mut r = Registry::new();
    r.add_command(CommandSpec {
        path: "material",
        doc: "Define a contact material.",
        args: vec![
            ArgSpec::positional("name", ArgKind::Name, "material name"),
            ArgSpec::key("density", ArgKind::Number(Dim::DENSITY), "Density [kg/m^3]").required(),
            ArgSpec::key("kn", ArgKind::Number(Dim::STIFFNESS), "Normal stiffness [N/m]").default("1e8 N/m"),
            ArgSpec::key("ks", ArgKind::Number(Dim::STIFFNESS), "Shear stiffness [N/m]"),
            ArgSpec::key("friction", ArgKind::Number(Dim::NONE), "Friction coefficient [-]").default("0.5"),
            ArgSpec::key("damping", ArgKind::Number(Dim::NONE), "Damping ratio [-]").default("0"),
        ],
        run: material,
    });
    r.add_command(CommandSpec {
        path: "wall plane",
        doc: "An infinite plane wall.",
        args: vec![
            ArgSpec::key("origin", ArgKind::Vec3(Dim::LENGTH), "A point on the plane [m]").required(),
            ArgSpec::key("normal", ArgKind::Vec3(Dim::NONE), "Outward normal [-]").required(),
            ArgSpec::key("material", ArgKind::Name, "Material name"),
        ],
        run: wall_plane,
    });
    r.add_command(CommandSpec {
        path: "wall cylinder",
        doc: "A vertical cylindrical wall.",
        args: vec![
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "Radius [m]").required(),
            ArgSpec::key("height", ArgKind::Number(Dim::LENGTH), "Height [m]").required(),
        ],
        run: wall_cylinder,
    });
    r.add_command(CommandSpec {
        path: "ball generate",
        doc: "Generate balls.",
        args: vec![
            ArgSpec::key("number", ArgKind::Integer, "How many").required(),
            ArgSpec::key("radius", ArgKind::Number(Dim::LENGTH), "Radius [m]").default("5 mm"),
            ArgSpec::flag("fixed", "Fix them in space"),
        ],
        run: ball_generate,
    });
    r.add_command(CommandSpec {
        path: "bond parallel",
        doc: "Parallel bond parameters.",
        args: vec![
            ArgSpec::key("kn", ArgKind::Number(Dim::STIFFNESS_PER_AREA), "Normal stiffness per area [Pa/m]").required(),
        ],
        run: bond_parallel,
    });
    r.add_command(CommandSpec {
        path: "cycle",
        doc: "Run steps, firing `cycle` after each.",
        args: vec![ArgSpec::positional("steps", ArgKind::Integer, "number of steps")],
        run: cycle,
    });
    r.add_command(CommandSpec {
        path: "set",
        doc: "Global settings.",
        args: vec![
            ArgSpec::key("seed", ArgKind::Integer, "RNG seed"),
            ArgSpec::key("orientation", ArgKind::Choice(&["random", "fixed"]), "Grain orientation"),
        ],
        run: set,
    });
    r.add_command(CommandSpec {
        path: "history",
        doc: "Record an expression.",
        args: vec![ArgSpec::positional("value", ArgKind::Expr, "what to record")],
        run: history,
    });
    r.add_command(CommandSpec {
        path: "probe",
        doc: "Keys spelt like units (tests).",
        args: vec![
            ArgSpec::key("ratio", ArgKind::Number(Dim::NONE), "A ratio [-]"),
            ArgSpec::key("time", ArgKind::Number(Dim::TIME), "A duration [s]"),
            ArgSpec::key("ks", ArgKind::Number(Dim::STIFFNESS), "Shear stiffness [N/m]"),
            ArgSpec::key("m", ArgKind::Number(Dim::MASS), "Mass [kg]"),
            ArgSpec::key("min", ArgKind::Vec3(Dim::LENGTH), "Lower corner [m]"),
            ArgSpec::key("max", ArgKind::Vec3(Dim::LENGTH), "Upper corner [m]"),
            ArgSpec::key("steps", ArgKind::Integer, "Step count"),
            ArgSpec::flag("s", "A flag spelt like seconds"),
        ],
        run: probe,
    });
    r.add_command(CommandSpec { path: "fail", doc: "Always fails (tests).", args: vec![], run: fail });
    r.add_function(FunctionSpec {
        name: "mech.time",
        doc: "Simulated time [s]",
        params: vec![],
        returns: ArgKind::Number(Dim::TIME),
        run: mech_time,
    });
    r.add_function(FunctionSpec {
        name: "ball.count",
        doc: "Number of balls",
        params: vec![],
        returns: ArgKind::Number(Dim::NONE),
        run: ball_count,
    });
    r.add_function(FunctionSpec {
        name: "body.pos",
        doc: "Position of a named body [m]",
        params: vec![ParamSpec { name: "name", kind: ArgKind::Str }],
        returns: ArgKind::Vec3(Dim::LENGTH),
        run: body_pos,
    });
    r.add_event("cycle", "after every engine step; passes the step number");
    r.add_event("drop_end", "when a drop has settled");
    r.add_event("bond_break", "when a bond breaks");
    r
}

/// Run a script; returns (printed output, host log) or the rendered error.
pub fn run(name: &str, src: &str) -> Result<(String, Vec<String>), String> {
    let mut it = Interpreter::new(registry(), TestHost::default());
    let buf = SharedBuffer::new();
    it.set_output(Box::new(buf.clone()));
    match it.run_source(name, src) {
        Ok(()) => Ok((buf.contents(), it.host.log.clone())),
        Err(e) => Err(e.render_plain(80)),
    }
}

/// Static check; all diagnostics rendered.
pub fn check(name: &str, src: &str) -> Vec<Diagnostic> {
    check_source(&registry(), name, src)
}
