//! The interpreter: runs checked programs, owns variables, functions, callbacks and output;
//! hands commands to their registry handlers with typed arguments.

use crate::ast::{BinOp, Expr, ExprKind, FunDef, Program, Stmt, StmtKind, UnOp};
use crate::bind::{Src, bind, choice, convert, resolve, split_unit_keys, unit_key_help, zero_arg};
use crate::diagnostics::Diag;
use crate::loader::{Programs, load_root};
use crate::registry::{
    ArgKind, ArgSpec, ArgValue, Args, CommandSpec, DeferredExpr, Registry, RuntimeError, ScriptError,
};
use crate::span::{FileId, SourceMap, Span};
use crate::value::{BUILTINS, Value, binary, call_builtin, unary, unit_component};
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::Path;
use std::rc::Rc;

/// Deepest chain of user-function calls (guards the Rust stack against runaway recursion).
pub const MAX_CALL_DEPTH: usize = 64;

/// A `Write` sink that collects output in memory (for tests and captured runs).
#[derive(Clone, Default)]
pub struct SharedBuffer(Rc<RefCell<Vec<u8>>>);

impl SharedBuffer {
    pub fn new() -> Self {
        Self::default()
    }
    /// Everything written so far, as text.
    pub fn contents(&self) -> String {
        String::from_utf8_lossy(&self.0.borrow()).into_owned()
    }
}

impl Write for SharedBuffer {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

struct Frame {
    locals: BTreeMap<String, Value>,
    globals: Vec<String>,
}

enum Flow {
    Normal,
    Break,
    Continue,
    Return(Value),
}

struct Callback {
    event: String,
    function: String,
    site: Span,
}

/// Runs scripts against a host `C`.
pub struct Interpreter<C> {
    /// The engine state that command handlers and host functions act on.
    pub host: C,
    registry: Rc<Registry<C>>,
    sources: SourceMap,
    programs: BTreeMap<FileId, Rc<Program>>,
    functions: BTreeMap<String, std::sync::Arc<FunDef>>,
    globals: BTreeMap<String, Value>,
    frames: Vec<Frame>,
    callbacks: Vec<Callback>,
    out: Box<dyn Write>,
    /// Parameters given from outside the script ([`Interpreter::set_param`]).
    pinned: BTreeSet<String>,
}

impl<C> Interpreter<C> {
    pub fn new(registry: Registry<C>, host: C) -> Self {
        Interpreter {
            host,
            registry: Rc::new(registry),
            sources: SourceMap::default(),
            programs: BTreeMap::new(),
            functions: BTreeMap::new(),
            globals: BTreeMap::new(),
            frames: Vec::new(),
            callbacks: Vec::new(),
            out: Box::new(std::io::stdout()),
            pinned: BTreeSet::new(),
        }
    }

    pub fn registry(&self) -> &Registry<C> {
        &self.registry
    }

    /// Where `print` writes (stdout by default); pass a [`SharedBuffer`] to capture.
    pub fn set_output(&mut self, sink: Box<dyn Write>) {
        self.out = sink;
    }

    /// A variable's value after (or during) a run.
    pub fn global(&self, name: &str) -> Option<&Value> {
        self.globals.get(name)
    }

    /// Set a global variable before a run (e.g. parameters from the command line).
    pub fn set_global(&mut self, name: &str, value: Value) {
        self.globals.insert(name.to_string(), value);
    }

    /// Give a parameter its value from outside the script (`impact run --set name=value`): the
    /// script's `param name = ...` then keeps it instead of its default. The script must declare
    /// the parameter (`impact::param::unknown` otherwise), in the default's unit.
    pub fn set_param(&mut self, name: &str, value: Value) {
        self.set_global(name, value);
        self.pinned.insert(name.to_string());
    }

    /// Whether `name` was given from outside ([`Interpreter::set_param`]).
    pub fn is_param_given(&self, name: &str) -> bool {
        self.pinned.contains(name)
    }

    /// Evaluates the text of one expression (`200 mm`, `[1, 2]`) in the global scope: how
    /// `--set` values are read.
    pub fn eval_text(&mut self, text: &str) -> Result<Value, String> {
        let e = crate::parser::parse_default(text)?;
        let saved = std::mem::take(&mut self.frames);
        let r = self.eval(&e);
        self.frames = saved;
        r.map_err(|e| e.message)
    }

    /// All global variables, in name order.
    pub fn globals(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.globals.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// The sources loaded so far (to render diagnostics).
    pub fn sources(&self) -> &SourceMap {
        &self.sources
    }

    /// Parse, check and run a script file.
    pub fn run_file(&mut self, path: &Path) -> Result<(), ScriptError> {
        let name = path.display().to_string();
        let bytes = std::fs::read(path)
            .map_err(|e| ScriptError { diagnostics: vec![crate::check::unreadable(&mut self.sources, path, &e)] })?;
        self.run_bytes(&name, Some(path), &bytes)
    }

    /// Parse, check and run script text (includes resolve against the current directory).
    pub fn run_source(&mut self, name: &str, src: &str) -> Result<(), ScriptError> {
        self.run_bytes(name, None, src.as_bytes())
    }

    fn run_bytes(&mut self, name: &str, path: Option<&Path>, bytes: &[u8]) -> Result<(), ScriptError> {
        let mut diags = Vec::new();
        let mut programs = Programs::new();
        let root = load_root(&mut self.sources, &mut programs, name, path, bytes, &mut diags);
        let preset: BTreeMap<String, crate::check::Preset> =
            self.globals.iter().map(|(k, v)| (k.clone(), crate::check::Preset::of(v))).collect();
        let known: Vec<std::sync::Arc<FunDef>> = self.functions.values().cloned().collect();
        let (reg, sources, progs, pinned) = (&*self.registry, &self.sources, &programs, &self.pinned);
        diags.extend(crate::check::on_big_stack(move || {
            crate::check::check_programs(reg, sources, progs, root, &preset, &known, pinned)
        }));
        crate::check::sort_diags(&mut diags, &self.sources);
        crate::check::cap_diags(&mut diags);
        if !diags.is_empty() {
            return Err(ScriptError { diagnostics: diags.iter().map(|d| d.resolve(&self.sources)).collect() });
        }
        for (id, p) in programs {
            for f in &p.funs {
                self.functions.insert(f.name.clone(), f.clone());
            }
            self.programs.insert(id, Rc::new(p));
        }
        let prog = self.programs[&root].clone();
        let r = self.exec_block(&prog.stmts).and_then(|_| self.fire("end", &[]));
        r.map_err(|e| self.to_script_error(&e))
    }

    /// Turn a runtime error (e.g. from [`Interpreter::fire`] called by the host) into a
    /// renderable diagnostic.
    pub fn to_script_error(&self, e: &RuntimeError) -> ScriptError {
        ScriptError { diagnostics: vec![e.to_diag(Span::default()).resolve(&self.sources)] }
    }

    /// Call every function registered with `on EVENT call f`, in registration order.
    /// A callback takes either no parameters or exactly `args.len()`.
    pub fn fire(&mut self, event: &str, args: &[Value]) -> Result<(), RuntimeError> {
        let subs: Vec<(String, Span)> =
            self.callbacks.iter().filter(|c| c.event == event).map(|c| (c.function.clone(), c.site)).collect();
        for (f, site) in subs {
            let def = self.functions.get(&f).cloned().ok_or_else(|| {
                RuntimeError::new("impact::name::unknown_function", format!("callback `{f}` does not exist")).at(site)
            })?;
            let given: Vec<Value> = if def.params.is_empty() { Vec::new() } else { args.to_vec() };
            if given.len() != def.params.len() {
                return Err(RuntimeError::new(
                    "impact::arg::count",
                    format!("event `{event}` passes {} value(s) but `{f}` takes {}", args.len(), def.params.len()),
                )
                .with_label("registered here")
                .with_help(format!("give `{f}` {} parameter(s), or none", args.len()))
                .at(site));
            }
            self.call_user(&def, given, site)?;
        }
        Ok(())
    }

    /// Evaluate an `ArgKind::Expr` argument now, in the global scope.
    pub fn eval_deferred(&mut self, e: &DeferredExpr) -> Result<Value, RuntimeError> {
        let saved = std::mem::take(&mut self.frames);
        let r = self.eval(&e.expr);
        self.frames = saved;
        r
    }

    /// Names of the events with at least one callback.
    pub fn subscribed(&self, event: &str) -> bool {
        self.callbacks.iter().any(|c| c.event == event)
    }

    /// Write a line to the output sink (what `print` does).
    pub fn print_line(&mut self, text: &str) -> Result<(), RuntimeError> {
        writeln!(self.out, "{text}").map_err(|e| RuntimeError::host(format!("cannot write output: {e}")))
    }

    fn exec_block(&mut self, stmts: &[Stmt]) -> Result<Flow, RuntimeError> {
        for s in stmts {
            match self.exec(s)? {
                Flow::Normal => {}
                other => return Ok(other),
            }
        }
        Ok(Flow::Normal)
    }

    fn exec(&mut self, s: &Stmt) -> Result<Flow, RuntimeError> {
        match &s.kind {
            StmtKind::Assign { target, indices, value, target_span } => {
                let v = self.eval(value)?;
                if indices.is_empty() {
                    self.assign(target, v);
                } else {
                    let idx = indices
                        .iter()
                        .map(|i| Ok((self.eval(i)?, i.span)))
                        .collect::<Result<Vec<_>, RuntimeError>>()?;
                    let mut cur = self.lookup(target).cloned().ok_or_else(|| unassigned(target, *target_span))?;
                    set_index(&mut cur, &idx, v)?;
                    self.assign(target, cur);
                }
                Ok(Flow::Normal)
            }
            StmtKind::Command { items } => {
                self.command(items, s.span)?;
                Ok(Flow::Normal)
            }
            StmtKind::Expr(e) => {
                self.eval(e)?;
                Ok(Flow::Normal)
            }
            StmtKind::If { branches, otherwise } => {
                for (cond, body) in branches {
                    if self.truth(cond)? {
                        return self.exec_block(body);
                    }
                }
                match otherwise {
                    Some(body) => self.exec_block(body),
                    None => Ok(Flow::Normal),
                }
            }
            StmtKind::LoopWhile { cond, body } => {
                while self.truth(cond)? {
                    match self.exec_block(body)? {
                        Flow::Break => break,
                        Flow::Return(v) => return Ok(Flow::Return(v)),
                        _ => {}
                    }
                }
                Ok(Flow::Normal)
            }
            StmtKind::LoopRange { var, from, to, step, body, .. } => {
                let (a, da) = self.number(from)?;
                let (b, db) = self.number(to)?;
                if da != db {
                    return Err(RuntimeError::from_op(
                        crate::value::binary(BinOp::Lt, &Value::Num(a, da), &Value::Num(b, db)).unwrap_err(),
                        from.span.join(to.span),
                    ));
                }
                let (st, ds) = match step {
                    Some(e) => self.number(e)?,
                    None => (1.0, da),
                };
                if ds != da {
                    let e = step.as_ref().map(|e| e.span).unwrap_or(from.span);
                    return Err(RuntimeError::new(
                        "impact::unit::mismatch",
                        format!("the loop step is {} but the bounds are {}", ds.describe(), da.describe()),
                    )
                    .with_label("step")
                    .at(e));
                }
                if st == 0.0 {
                    let e = step.as_ref().map(|e| e.span).unwrap_or(from.span);
                    return Err(RuntimeError::new("impact::math::domain", "a loop step of zero never ends")
                        .with_label("zero step")
                        .at(e));
                }
                // Count iterations up front (FISH semantics: bounds inclusive), so float steps
                // cannot drift past the end.
                let n = ((b - a) / st + 1e-9).floor();
                let n = if n.is_finite() && n >= 0.0 { n as u64 + 1 } else { 0 };
                for k in 0..n {
                    self.assign(var, Value::Num(a + k as f64 * st, da));
                    match self.exec_block(body)? {
                        Flow::Break => break,
                        Flow::Return(v) => return Ok(Flow::Return(v)),
                        _ => {}
                    }
                }
                Ok(Flow::Normal)
            }
            StmtKind::Break => Ok(Flow::Break),
            StmtKind::Continue => Ok(Flow::Continue),
            StmtKind::Return(e) => Ok(Flow::Return(match e {
                Some(e) => self.eval(e)?,
                None => Value::None,
            })),
            StmtKind::Include { file, .. } => {
                if let Some(id) = file {
                    let prog = self.programs.get(id).cloned();
                    if let Some(p) = prog {
                        self.exec_block(&p.stmts)?;
                    }
                }
                Ok(Flow::Normal)
            }
            StmtKind::Param { name, value, .. } => {
                // A value given from outside (`--set`) stands; the script's is the default.
                if !self.pinned.contains(name) {
                    let v = self.eval(value)?;
                    self.assign(name, v);
                }
                Ok(Flow::Normal)
            }
            StmtKind::Global(names) => {
                if let Some(f) = self.frames.last_mut() {
                    for (n, _) in names {
                        f.locals.remove(n);
                        f.globals.push(n.clone());
                    }
                }
                Ok(Flow::Normal)
            }
        }
    }

    fn command(&mut self, items: &[Expr], span: Span) -> Result<(), RuntimeError> {
        let reg = self.registry.clone();
        let (spec, n) = resolve(&reg, items).map_err(diag_to_runtime)?;
        let is_var = |w: &str| self.lookup(w).is_some();
        let split = split_unit_keys(spec, &items[n..]);
        let (slots, diags) = bind(spec, split.as_deref().unwrap_or(&items[n..]), span, &is_var);
        if let Some(d) = diags.into_iter().next() {
            return Err(diag_to_runtime(d));
        }
        let mut args = Args::new(spec.path, span);
        for slot in &slots {
            let a = &spec.args[slot.arg];
            let v = self.slot_value(spec, a, &slot.src, slot.span)?;
            args.push(a.name, v, slot.span);
        }
        for a in &spec.args {
            if args.has(a.name) {
                continue;
            }
            if let Some(e) = reg.defaults.get(&(spec.path, a.name)) {
                if let Some(z) = zero_arg(&a.kind, e) {
                    args.push(a.name, z, span);
                    continue;
                }
                let v = self.eval(e)?;
                let v = convert(spec.path, a, &a.kind, &v, span)?;
                args.push(a.name, v, span);
            }
        }
        let run = spec.run;
        run(self, &args).map_err(|mut e| {
            if e.span.is_none() {
                e.span = Some(span);
            }
            e
        })
    }

    fn slot_value(
        &mut self,
        spec: &CommandSpec<C>,
        a: &ArgSpec,
        src: &Src,
        span: Span,
    ) -> Result<ArgValue, RuntimeError> {
        match src {
            Src::Flag => Ok(ArgValue::Flag(true)),
            Src::Word(w) => match a.kind {
                ArgKind::Choice(c) => choice(spec.path, a, c, w, span),
                _ => Ok(ArgValue::Str(w.to_string())),
            },
            Src::Many(es) => {
                let mut vs = Vec::new();
                for e in es {
                    vs.push(self.eval(e)?);
                }
                Ok(ArgValue::Many(vs))
            }
            Src::Expr(e) => {
                if matches!(a.kind, ArgKind::Expr) {
                    return Ok(ArgValue::Deferred(DeferredExpr {
                        expr: Rc::new((*e).clone()),
                        text: self.sources.snippet(e.span).to_string(),
                        span: e.span,
                    }));
                }
                if let Some(z) = zero_arg(&a.kind, e) {
                    return Ok(z);
                }
                let v = self.eval(e)?;
                convert(spec.path, a, &a.kind, &v, span).map_err(|err| unit_key_help(spec, e, err))
            }
        }
    }

    fn lookup(&self, name: &str) -> Option<&Value> {
        if let Some(f) = self.frames.last() {
            if !f.globals.iter().any(|g| g == name) {
                if let Some(v) = f.locals.get(name) {
                    return Some(v);
                }
            }
        }
        self.globals.get(name)
    }

    fn assign(&mut self, name: &str, v: Value) {
        if let Some(f) = self.frames.last_mut() {
            if !f.globals.iter().any(|g| g == name) {
                f.locals.insert(name.to_string(), v);
                return;
            }
        }
        self.globals.insert(name.to_string(), v);
    }

    fn truth(&mut self, e: &Expr) -> Result<bool, RuntimeError> {
        match self.eval(e)? {
            Value::Bool(b) => Ok(b),
            other => Err(RuntimeError::new(
                "impact::type::mismatch",
                format!("a condition must be a boolean, got {}", other.describe()),
            )
            .with_label("not true or false")
            .with_help("compare it, e.g. `x > 0`")
            .at(e.span)),
        }
    }

    fn number(&mut self, e: &Expr) -> Result<(f64, crate::units::Dim), RuntimeError> {
        match self.eval(e)? {
            Value::Num(v, d) => Ok((v, d)),
            other => {
                Err(RuntimeError::new("impact::type::mismatch", format!("expected a number, got {}", other.describe()))
                    .with_label("not a number")
                    .at(e.span))
            }
        }
    }

    fn eval(&mut self, e: &Expr) -> Result<Value, RuntimeError> {
        let op = |r: Result<Value, crate::value::OpError>, span: Span| r.map_err(|x| RuntimeError::from_op(x, span));
        match &e.kind {
            ExprKind::Num(v, d, _) => Ok(Value::Num(*v, *d)),
            ExprKind::Str(s) => Ok(Value::Str(Rc::from(&**s))),
            ExprKind::Bool(b) => Ok(Value::Bool(*b)),
            ExprKind::None => Ok(Value::None),
            ExprKind::Var(name) => {
                if let Some(v) = self.lookup(name) {
                    return Ok(v.clone());
                }
                if name == "pi" {
                    return Ok(Value::scalar(std::f64::consts::PI));
                }
                let reg = self.registry.clone();
                if let Some(f) = reg.function(name) {
                    if f.params.is_empty() {
                        let run = f.run;
                        return run(&mut self.host, &[], e.span).map_err(|x| locate(x, e.span));
                    }
                }
                Err(unassigned(name, e.span))
            }
            ExprKind::Call { name, name_span, args } => {
                let mut vals = Vec::with_capacity(args.len());
                for a in args {
                    vals.push(self.eval(a)?);
                }
                if let Some(def) = self.functions.get(name).cloned() {
                    if def.params.len() != vals.len() {
                        return Err(RuntimeError::new(
                            "impact::arg::count",
                            format!("`{name}` takes {} arguments, got {}", def.params.len(), vals.len()),
                        )
                        .at(e.span));
                    }
                    return self.call_user(&def, vals, e.span);
                }
                if let Some(b) = BUILTINS.iter().find(|b| b.0 == name) {
                    if vals.len() < b.1 || vals.len() > b.2 {
                        return Err(RuntimeError::new(
                            "impact::arg::count",
                            format!("`{name}` takes {} arguments, got {}", b.1, vals.len()),
                        )
                        .at(e.span));
                    }
                    return op(call_builtin(name, &vals), e.span);
                }
                let reg = self.registry.clone();
                if let Some(f) = reg.function(name) {
                    if f.params.len() != vals.len() {
                        return Err(RuntimeError::new(
                            "impact::arg::count",
                            format!("`{name}` takes {} arguments, got {}", f.params.len(), vals.len()),
                        )
                        .at(e.span));
                    }
                    for (p, (v, a)) in f.params.iter().zip(vals.iter().zip(args)) {
                        let spec = ArgSpec::positional(p.name, p.kind, "");
                        convert(name, &spec, &p.kind, v, a.span)?;
                    }
                    let run = f.run;
                    return run(&mut self.host, &vals, e.span).map_err(|x| locate(x, e.span));
                }
                Err(RuntimeError::new("impact::name::unknown_function", format!("unknown function `{name}`"))
                    .at(*name_span))
            }
            ExprKind::Vector(parts) => {
                let mut xs = [0.0; 3];
                let mut dim = None;
                for (i, p) in parts.iter().enumerate() {
                    let (v, d) = self.number(p)?;
                    if let Some(d0) = dim {
                        if d0 != d {
                            return Err(RuntimeError::new(
                                "impact::unit::mismatch",
                                format!(
                                    "vector components must share one dimension: {} and {}",
                                    crate::units::Dim::describe(d0),
                                    d.describe()
                                ),
                            )
                            .with_label("differs from the first component")
                            .at(p.span));
                        }
                    }
                    dim = Some(d);
                    xs[i] = v;
                }
                Ok(Value::Vec3(xs, dim.unwrap_or_default()))
            }
            ExprKind::Scaled { inner, unit, unit_text, .. } => {
                let parts: &[Expr] = match &inner.kind {
                    ExprKind::Vector(ps) => &ps[..],
                    _ => std::slice::from_ref(&**inner),
                };
                let mut xs = [0.0; 3];
                for (x, p) in xs.iter_mut().zip(parts) {
                    let v = self.eval(p)?;
                    *x = unit_component(&v, unit, unit_text).map_err(|e| RuntimeError::from_op(e, p.span))?;
                }
                Ok(if parts.len() == 3 { Value::Vec3(xs, unit.dim) } else { Value::Num(xs[0], unit.dim) })
            }
            ExprKind::List(items) => {
                let mut vs = Vec::with_capacity(items.len());
                for it in items {
                    vs.push(self.eval(it)?);
                }
                Ok(Value::list(vs))
            }
            ExprKind::Index(base, idx) => {
                let b = self.eval(base)?;
                let i = self.eval(idx)?;
                get_index(&b, &i, idx.span)
            }
            ExprKind::Unary(u, a) => {
                let v = self.eval(a)?;
                op(unary(*u, &v), e.span)
            }
            ExprKind::Binary(bop, a, b) => {
                let av = self.eval(a)?;
                if matches!(bop, BinOp::And | BinOp::Or) {
                    if let Value::Bool(x) = av {
                        if (*bop == BinOp::And && !x) || (*bop == BinOp::Or && x) {
                            return Ok(Value::Bool(x));
                        }
                    }
                }
                let bv = self.eval(b)?;
                let span = if matches!(bop, BinOp::Div | BinOp::Rem) { b.span } else { e.span };
                op(binary(*bop, &av, &bv), span)
            }
        }
    }

    fn call_user(&mut self, def: &std::sync::Arc<FunDef>, args: Vec<Value>, site: Span) -> Result<Value, RuntimeError> {
        if self.frames.len() >= MAX_CALL_DEPTH {
            return Err(RuntimeError::new(
                "impact::runtime::recursion",
                format!("functions are nested more than {MAX_CALL_DEPTH} calls deep"),
            )
            .with_label(format!("call to `{}`", def.name))
            .with_help("does the recursion have a base case?")
            .at(site));
        }
        let locals = def.params.iter().map(|(n, _)| n.clone()).zip(args).collect();
        self.frames.push(Frame { locals, globals: Vec::new() });
        let r = self.exec_block(&def.body);
        self.frames.pop();
        match r {
            Ok(Flow::Return(v)) => Ok(v),
            Ok(_) => Ok(Value::None),
            Err(mut e) => {
                if e.span.is_none() {
                    e.span = Some(site);
                } else {
                    e.chain.push(site);
                }
                Err(e)
            }
        }
    }
}

fn locate(mut e: RuntimeError, span: Span) -> RuntimeError {
    if e.span.is_none() {
        e.span = Some(span);
    }
    e
}

fn unassigned(name: &str, span: Span) -> RuntimeError {
    RuntimeError::new("impact::runtime::unassigned", format!("variable `{name}` has no value yet"))
        .with_label("read before any assignment")
        .at(span)
}

fn diag_to_runtime(d: Diag) -> RuntimeError {
    let mut e = RuntimeError::new(d.code, d.message).with_label(d.label).at(d.span);
    e.help = d.help;
    e
}

fn list_index(list_len: usize, i: &Value, span: Span) -> Result<usize, RuntimeError> {
    match i {
        Value::Num(x, d) if d.is_none() && x.fract() == 0.0 => {
            if *x >= 1.0 && *x <= list_len as f64 {
                Ok(*x as usize - 1)
            } else {
                Err(RuntimeError::new(
                    "impact::index::out_of_range",
                    format!("index {} is outside 1..={list_len}", crate::value::fmt_number(*x)),
                )
                .with_label("out of range")
                .with_help("lists are indexed from 1, like FISH arrays")
                .at(span))
            }
        }
        other => Err(RuntimeError::new(
            "impact::type::mismatch",
            format!("an index must be a whole number, got {}", other.describe()),
        )
        .with_label("bad index")
        .at(span)),
    }
}

fn get_index(b: &Value, i: &Value, span: Span) -> Result<Value, RuntimeError> {
    match b {
        Value::List(l) => Ok(l[list_index(l.len(), i, span)?].clone()),
        Value::Vec3(v, d) => Ok(Value::Num(v[list_index(3, i, span)?], *d)),
        other => Err(RuntimeError::new("impact::type::mismatch", format!("cannot index {}", other.describe()))
            .with_label("not a list")
            .at(span)),
    }
}

fn set_index(cur: &mut Value, idx: &[(Value, Span)], v: Value) -> Result<(), RuntimeError> {
    let Some(((i, span), rest)) = idx.split_first() else {
        *cur = v;
        return Ok(());
    };
    match cur {
        Value::List(l) => {
            let k = list_index(l.len(), i, *span)?;
            set_index(&mut Rc::make_mut(l)[k], rest, v)
        }
        other => Err(RuntimeError::new("impact::type::mismatch", format!("cannot index {}", other.describe()))
            .with_label("not a list")
            .at(*span)),
    }
}

// ---- language-level commands ---------------------------------------------------------------

fn cmd_print<C>(it: &mut Interpreter<C>, args: &Args) -> Result<(), RuntimeError> {
    let text = args.list("values").iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" ");
    it.print_line(&text)
}

fn cmd_assert<C>(_it: &mut Interpreter<C>, args: &Args) -> Result<(), RuntimeError> {
    if args.bool("condition") {
        return Ok(());
    }
    let msg = args.opt_str("message").unwrap_or("assertion failed");
    Err(RuntimeError::new("impact::runtime::assert", format!("assertion failed: {msg}"))
        .with_label("this is false")
        .at(args.span("condition")))
}

fn cmd_on<C>(it: &mut Interpreter<C>, args: &Args) -> Result<(), RuntimeError> {
    let event = args.name("event");
    let function = args.name("call");
    if it.registry.event(event).is_none() {
        return Err(
            RuntimeError::new("impact::name::unknown_event", format!("unknown event `{event}`")).at(args.span("event"))
        );
    }
    if !it.functions.contains_key(function) {
        return Err(RuntimeError::new("impact::name::unknown_function", format!("unknown function `{function}`"))
            .at(args.span("call")));
    }
    it.callbacks.push(Callback { event: event.to_string(), function: function.to_string(), site: args.command_span() });
    Ok(())
}

pub(crate) fn register_language_commands<C>(r: &mut Registry<C>) {
    r.add_command(CommandSpec {
        path: "print",
        doc: "Print values separated by spaces (numbers in SI with their unit).",
        args: vec![
            ArgSpec::positional("values", ArgKind::Any, "values to print, separated by spaces or commas").repeated(),
        ],
        run: cmd_print::<C>,
    });
    r.add_command(CommandSpec {
        path: "assert",
        doc: "Stop with an error unless the condition is true.",
        args: vec![
            ArgSpec::positional("condition", ArgKind::Bool, "must be true"),
            ArgSpec::positional("message", ArgKind::Str, "shown when it is false").optional(),
        ],
        run: cmd_assert::<C>,
    });
    r.add_command(CommandSpec {
        path: "on",
        doc: "Call a user function whenever the engine fires an event: `on cycle call report`.",
        args: vec![
            ArgSpec::positional("event", ArgKind::Name, "event name (see EVENTS)"),
            ArgSpec::key("call", ArgKind::Name, "the function to call").required(),
        ],
        run: cmd_on::<C>,
    });
}

// `UnOp` is used through `unary`; keep the import explicit for readers of `eval`.
#[allow(dead_code)]
const _UNOP: Option<UnOp> = None;
