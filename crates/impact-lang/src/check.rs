//! The static pass behind `impact check`: names, commands, arguments, arities and dimensions,
//! inferred where statically known. Gathers every diagnostic; never stops at the first.

use crate::ast::{BinOp, Expr, ExprKind, FunDef, Program, Stmt, StmtKind};
use crate::bind::{Src, bind, choice, convert, resolve, split_unit_keys, unit_key_help, zero_arg};
use crate::diagnostics::{Diag, Diagnostic, did_you_mean};
use crate::loader::{Programs, load_root};
use crate::registry::{ArgKind, ArgSpec, Registry};
use crate::span::{FileId, SourceMap, Span};
use crate::units::{Dim, parse_unit};
use crate::value::{BUILTINS, OpError, Value, binary, call_builtin, unary, unit_component};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;

/// Check a script file (and its includes) against a registry; all diagnostics, resolved.
pub fn check_file<C>(registry: &Registry<C>, path: &Path) -> Vec<Diagnostic> {
    on_big_stack(|| check_file_here(registry, path))
}

/// Stack for the static pass: the trees it walks are depth-bounded (brackets, expressions and
/// blocks all have limits), and this makes the bound hold in any caller, e.g. 2 MiB test threads.
const CHECK_STACK: usize = 256 << 20;

/// Run `f` on a thread with a large stack (falls back to the current thread if none can start).
pub(crate) fn on_big_stack<T: Send, F: FnOnce() -> T + Send>(f: F) -> T {
    let cell = std::sync::Mutex::new(Some(f));
    let run = || cell.lock().ok().and_then(|mut g| g.take()).map(|f| f());
    let spawned = std::thread::scope(|s| {
        match std::thread::Builder::new().name("impact-check".into()).stack_size(CHECK_STACK).spawn_scoped(s, run) {
            Ok(h) => h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)),
            Err(_) => None,
        }
    });
    match spawned {
        Some(t) => t,
        None => {
            let f = cell.into_inner().ok().flatten().expect("closure not yet run");
            f()
        }
    }
}

/// The shape of a global set by the host before a run (a `Send` stand-in for its value).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Preset {
    Num(Dim),
    Bool,
    Str,
    Vec3(Dim),
    Other,
}

impl Preset {
    pub(crate) fn of(v: &Value) -> Preset {
        match v {
            Value::Num(_, d) => Preset::Num(*d),
            Value::Bool(_) => Preset::Bool,
            Value::Str(_) => Preset::Str,
            Value::Vec3(_, d) => Preset::Vec3(*d),
            _ => Preset::Other,
        }
    }
    fn shape(self) -> SV {
        match self {
            Preset::Num(d) => SV::Shape(Value::Num(1.0, d)),
            Preset::Bool => SV::Shape(Value::Bool(true)),
            Preset::Str => SV::Shape(Value::str("")),
            Preset::Vec3(d) => SV::Shape(Value::Vec3([1.0; 3], d)),
            Preset::Other => SV::Unknown,
        }
    }
}

fn check_file_here<C>(registry: &Registry<C>, path: &Path) -> Vec<Diagnostic> {
    let mut sources = SourceMap::default();
    match std::fs::read(path) {
        Ok(bytes) => check_bytes_in(registry, &mut sources, &path.display().to_string(), Some(path), &bytes),
        Err(e) => vec![unreadable(&mut sources, path, &e)],
    }
}

/// The diagnostic for a script that cannot be read at all.
pub(crate) fn unreadable(sources: &mut SourceMap, path: &Path, e: &std::io::Error) -> Diagnostic {
    let id = sources.add(path.display().to_string(), None, Arc::from(""));
    Diag::new("impact::include::not_found", Span::new(id, 0, 0), format!("cannot read `{}`: {e}", path.display()))
        .label("")
        .resolve(sources)
}

/// Check script text; `name` is shown in diagnostics, includes resolve against the current
/// directory.
pub fn check_source<C>(registry: &Registry<C>, name: &str, src: &str) -> Vec<Diagnostic> {
    check_bytes(registry, name, src.as_bytes())
}

/// Like [`check_bytes`] but on the calling thread (no helper thread): the walk is depth-bounded
/// by the nesting limits; it needs a few MiB of stack, e.g. a main thread's 8 MiB. For fuzzers.
pub fn check_bytes_here<C>(registry: &Registry<C>, name: &str, bytes: &[u8]) -> Vec<Diagnostic> {
    let mut sources = SourceMap::default();
    check_bytes_in(registry, &mut sources, name, None, bytes)
}

/// Check raw bytes (invalid UTF-8 is itself a diagnostic).
pub fn check_bytes<C>(registry: &Registry<C>, name: &str, bytes: &[u8]) -> Vec<Diagnostic> {
    on_big_stack(|| {
        let mut sources = SourceMap::default();
        check_bytes_in(registry, &mut sources, name, None, bytes)
    })
}

fn check_bytes_in<C>(
    registry: &Registry<C>,
    sources: &mut SourceMap,
    name: &str,
    path: Option<&Path>,
    bytes: &[u8],
) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let mut programs = Programs::new();
    let root = load_root(sources, &mut programs, name, path, bytes, &mut diags);
    diags.extend(check_programs(registry, sources, &programs, root, &BTreeMap::new(), &[], &BTreeSet::new()));
    sort_diags(&mut diags, sources);
    cap_diags(&mut diags);
    diags.iter().map(|d| d.resolve(sources)).collect()
}

/// Report in file order: by file (in load order), then line; within a line in the order found.
pub(crate) fn sort_diags(diags: &mut [Diag], sources: &SourceMap) {
    diags.sort_by_cached_key(|d| (d.span.file, sources.line_of(d.span)));
}

/// Most diagnostics reported for one check (a script and its includes). Past this the first
/// errors are what matters (later ones are often consequences), and a flood helps nobody.
pub const MAX_DIAGNOSTICS: usize = 50;

/// Keep the first [`MAX_DIAGNOSTICS`] (already sorted) and end with one saying how many more
/// were found, located at the first one left out.
pub(crate) fn cap_diags(diags: &mut Vec<Diag>) {
    if diags.len() <= MAX_DIAGNOSTICS {
        return;
    }
    let more = diags.len() - MAX_DIAGNOSTICS;
    let at = diags[MAX_DIAGNOSTICS].span;
    diags.truncate(MAX_DIAGNOSTICS);
    let s = if more == 1 { "" } else { "s" };
    diags.push(
        Diag::new(
            "impact::check::limit",
            at,
            format!("{more} more diagnostic{s} not shown (at most {MAX_DIAGNOSTICS} are reported)"),
        )
        .label("the first one not shown is here")
        .help("fix the errors above and check again"),
    );
}

/// A statically known value: exact (a literal), its shape only (kind and dimension; the
/// magnitude is a stand-in), or unknown.
#[derive(Clone, Debug)]
enum SV {
    Exact(Value),
    Shape(Value),
    Unknown,
}

impl SV {
    fn value(&self) -> Option<&Value> {
        match self {
            SV::Exact(v) | SV::Shape(v) => Some(v),
            SV::Unknown => None,
        }
    }
    fn demote(self) -> SV {
        match self {
            SV::Exact(v) => SV::Shape(v),
            o => o,
        }
    }
    fn same_shape(&self, o: &SV) -> bool {
        match (self.value(), o.value()) {
            (Some(a), Some(b)) => shape_key(a) == shape_key(b),
            _ => false,
        }
    }
}

fn shape_key(v: &Value) -> (u8, Dim) {
    match v {
        Value::Num(_, d) => (0, *d),
        Value::Bool(_) => (1, Dim::NONE),
        Value::Str(_) => (2, Dim::NONE),
        Value::Vec3(_, d) => (3, *d),
        Value::List(_) => (4, Dim::NONE),
        Value::None => (5, Dim::NONE),
    }
}

fn shape_of(kind: &ArgKind) -> SV {
    match kind {
        ArgKind::Number(d) => SV::Shape(Value::Num(1.0, *d)),
        ArgKind::Integer => SV::Shape(Value::scalar(1.0)),
        ArgKind::Bool | ArgKind::Flag => SV::Shape(Value::Bool(true)),
        ArgKind::Str | ArgKind::Name | ArgKind::Choice(_) => SV::Shape(Value::str("")),
        ArgKind::Vec3(d) => SV::Shape(Value::Vec3([1.0; 3], *d)),
        _ => SV::Unknown,
    }
}

struct FnScope {
    globals: BTreeSet<String>,
    env: BTreeMap<String, SV>,
    locals: BTreeSet<String>,
}

struct Checker<'a, C> {
    reg: &'a Registry<C>,
    programs: &'a Programs,
    funs: BTreeMap<String, Arc<FunDef>>,
    known_globals: BTreeSet<String>,
    /// Globals also assigned inside functions: their shape is unknown anywhere.
    poly: BTreeSet<String>,
    env: BTreeMap<String, SV>,
    scope: Option<FnScope>,
    visiting: Vec<FileId>,
    diags: Vec<Diag>,
    /// Parameters the run was given (`--set`): their `param` default is not assigned.
    pinned: BTreeSet<String>,
}

/// Run the static pass over loaded programs (used by `check_*` and before every run).
pub(crate) fn check_programs<C>(
    reg: &Registry<C>,
    _sources: &SourceMap,
    programs: &Programs,
    root: FileId,
    preset: &BTreeMap<String, Preset>,
    preset_funs: &[Arc<FunDef>],
    pinned: &BTreeSet<String>,
) -> Vec<Diag> {
    let mut c = Checker {
        pinned: pinned.clone(),
        reg,
        programs,
        funs: BTreeMap::new(),
        known_globals: preset.keys().cloned().collect(),
        poly: BTreeSet::new(),
        env: preset.iter().map(|(k, v)| (k.clone(), v.shape())).collect(),
        scope: None,
        visiting: Vec::new(),
        diags: Vec::new(),
    };
    // Functions defined by earlier runs of the same interpreter; a new definition replaces them.
    for f in preset_funs {
        c.funs.insert(f.name.clone(), f.clone());
    }
    let preset_names: BTreeSet<String> = preset_funs.iter().map(|f| f.name.clone()).collect();
    c.collect_functions(&preset_names);
    for p in programs.values() {
        collect_assigned(&p.stmts, &mut c.known_globals);
        c.known_globals.extend(p.recovered.iter().cloned());
        c.poly.extend(p.recovered.iter().cloned());
        for f in &p.funs {
            let mut g = BTreeSet::new();
            collect_globals(&f.body, &mut g);
            c.known_globals.extend(g.iter().cloned());
            c.poly.extend(g);
        }
    }
    if let Some(p) = programs.get(&root) {
        c.visiting.push(root);
        c.block(&p.stmts);
        c.visiting.pop();
    }
    let funs: Vec<Arc<FunDef>> = programs.values().flat_map(|p| p.funs.iter().cloned()).collect();
    for f in funs {
        c.function(&f);
    }
    // A value given from outside for a parameter no file declares is a typo, not a default.
    let mut declared = BTreeSet::new();
    for p in programs.values() {
        collect_params(&p.stmts, &mut declared);
    }
    for name in pinned.iter().filter(|n| !declared.contains(*n)) {
        let help = if declared.is_empty() {
            format!("the script declares no parameters; add `param {name} = <default>` at its top")
        } else {
            format!("its parameters: {}", declared.iter().map(String::as_str).collect::<Vec<_>>().join(", "))
        };
        c.diags.push(
            Diag::new(
                "impact::param::unknown",
                Span::new(root, 0, 0),
                format!("`--set {name}` gives a parameter that the script does not declare with `param {name} = ...`"),
            )
            .label("in this script")
            .help(help),
        );
    }
    c.diags
}

/// Calls `f` on every statement of `stmts` and of the `if`s and loops inside them (not the
/// bodies of functions, which are not statements here).
fn for_each_nested<'a>(stmts: &'a [Stmt], f: &mut impl FnMut(&'a Stmt)) {
    for s in stmts {
        f(s);
        match &s.kind {
            StmtKind::LoopRange { body, .. } | StmtKind::LoopWhile { body, .. } => for_each_nested(body, f),
            StmtKind::If { branches, otherwise } => {
                for (_, b) in branches {
                    for_each_nested(b, f);
                }
                if let Some(b) = otherwise {
                    for_each_nested(b, f);
                }
            }
            _ => {}
        }
    }
}

/// Names declared by `param` statements, at the top level or in its `if`s and loops.
fn collect_params(stmts: &[Stmt], out: &mut BTreeSet<String>) {
    for_each_nested(stmts, &mut |s| {
        if let StmtKind::Param { name, .. } = &s.kind {
            out.insert(name.clone());
        }
    });
}

/// Names a block assigns: assignments, parameters, loop variables, and a top-level `global a,
/// b` (variables a restored model brings, `model restore`).
fn collect_assigned(stmts: &[Stmt], out: &mut BTreeSet<String>) {
    for_each_nested(stmts, &mut |s| match &s.kind {
        StmtKind::Assign { target: name, .. }
        | StmtKind::Param { name, .. }
        | StmtKind::LoopRange { var: name, .. } => {
            out.insert(name.clone());
        }
        StmtKind::Global(names) => out.extend(names.iter().map(|(n, _)| n.clone())),
        _ => {}
    });
}

/// Names a block declares `global`.
fn collect_globals(stmts: &[Stmt], out: &mut BTreeSet<String>) {
    for_each_nested(stmts, &mut |s| {
        if let StmtKind::Global(names) = &s.kind {
            out.extend(names.iter().map(|(n, _)| n.clone()));
        }
    });
}

fn unit_hint(name: &str) -> Option<String> {
    let alpha: String = name.chars().take_while(|c| c.is_ascii_alphabetic()).collect();
    let digits = &name[alpha.len()..];
    if !alpha.is_empty()
        && !digits.is_empty()
        && digits.chars().all(|c| c.is_ascii_digit())
        && parse_unit(&alpha).is_some()
    {
        return Some(format!("did you mean the unit `{alpha}^{digits}`? Units follow the number: `2500 kg/m^3`"));
    }
    None
}

impl<C> Checker<'_, C> {
    fn collect_functions(&mut self, preset: &BTreeSet<String>) {
        let mut replaced = BTreeSet::new();
        for p in self.programs.values() {
            for f in &p.funs {
                if let Some(prev) = self.funs.get(&f.name) {
                    if Arc::ptr_eq(prev, f) {
                        continue;
                    }
                    if preset.contains(&f.name) && replaced.insert(f.name.clone()) {
                        self.funs.insert(f.name.clone(), f.clone());
                        continue;
                    }
                    let mut d = Diag::new(
                        "impact::name::duplicate",
                        f.name_span,
                        format!("function `{}` is defined twice", f.name),
                    )
                    .label("second definition");
                    if prev.name_span.file == f.name_span.file {
                        d = d.note(prev.name_span, "first definition");
                    }
                    self.diags.push(d.help("rename one of them"));
                    continue;
                }
                if BUILTINS.iter().any(|b| b.0 == f.name) || self.reg.function(&f.name).is_some() {
                    self.diags.push(
                        Diag::new(
                            "impact::name::duplicate",
                            f.name_span,
                            format!("`{}` is already a built-in function", f.name),
                        )
                        .label("shadows a built-in")
                        .help("choose another name"),
                    );
                }
                let mut seen: Vec<&str> = Vec::new();
                for (pn, ps) in &f.params {
                    if seen.contains(&pn.as_str()) {
                        self.diags.push(
                            Diag::new("impact::name::duplicate", *ps, format!("parameter `{pn}` appears twice"))
                                .label("repeated parameter"),
                        );
                    }
                    seen.push(pn);
                }
                self.funs.insert(f.name.clone(), f.clone());
            }
        }
    }

    fn function(&mut self, f: &FunDef) {
        let mut globals = BTreeSet::new();
        collect_globals(&f.body, &mut globals);
        let mut locals: BTreeSet<String> = f.params.iter().map(|(n, _)| n.clone()).collect();
        let mut assigned = BTreeSet::new();
        collect_assigned(&f.body, &mut assigned);
        locals.extend(assigned.into_iter().filter(|n| !globals.contains(n)));
        let env = f.params.iter().map(|(n, _)| (n.clone(), SV::Unknown)).collect();
        self.scope = Some(FnScope { globals, env, locals });
        self.block(&f.body);
        self.scope = None;
    }

    fn env_mut(&mut self) -> &mut BTreeMap<String, SV> {
        match &mut self.scope {
            Some(s) => &mut s.env,
            None => &mut self.env,
        }
    }

    fn assign(&mut self, name: &str, v: SV) {
        let global_in_fn = self.scope.as_ref().is_some_and(|s| s.globals.contains(name));
        if global_in_fn {
            return;
        }
        let v = if self.scope.is_none() && self.poly.contains(name) { SV::Unknown } else { v.demote() };
        self.env_mut().insert(name.to_string(), v);
    }

    /// Run `f` on a copy of the environment; returns the resulting environment.
    fn branch(&mut self, f: impl FnOnce(&mut Self)) -> BTreeMap<String, SV> {
        let saved = self.env_mut().clone();
        f(self);
        std::mem::replace(self.env_mut(), saved)
    }

    /// Keep a variable's shape only where every path agrees on it.
    fn merge(&mut self, outcomes: Vec<BTreeMap<String, SV>>) {
        let mut names: BTreeSet<String> = BTreeSet::new();
        for o in &outcomes {
            names.extend(o.keys().cloned());
        }
        let env = self.env_mut();
        for n in names {
            let vals: Vec<Option<&SV>> = outcomes.iter().map(|o| o.get(&n)).collect();
            let first = vals[0];
            let agree = first.is_some() && vals.iter().all(|v| v.is_some_and(|v| v.same_shape(first.expect("some"))));
            env.insert(n, if agree { first.expect("some").clone() } else { SV::Unknown });
        }
    }

    fn block(&mut self, stmts: &[Stmt]) {
        for s in stmts {
            self.stmt(s);
        }
    }

    fn cond(&mut self, e: &Expr) {
        let v = self.infer(e);
        if let Some(v) = v.value() {
            if !matches!(v, Value::Bool(_)) {
                self.diags.push(
                    Diag::new(
                        "impact::type::mismatch",
                        e.span,
                        format!("a condition must be true or false, got {}", v.describe()),
                    )
                    .label("not a boolean")
                    .help("compare it, e.g. `x > 0`"),
                );
            }
        }
    }

    fn stmt(&mut self, s: &Stmt) {
        match &s.kind {
            StmtKind::Assign { target, target_span, indices, value } => {
                let v = self.infer(value);
                if indices.is_empty() {
                    self.assign(target, v);
                } else {
                    self.read_var(target, *target_span);
                    for i in indices {
                        self.infer(i);
                    }
                    self.assign(target, SV::Unknown);
                }
            }
            StmtKind::Param { name, name_span, value } => self.param(name, *name_span, value),
            StmtKind::Command { items } => self.command(items, s.span),
            StmtKind::Expr(e) => {
                self.infer(e);
            }
            StmtKind::If { branches, otherwise } => {
                let mut outcomes = Vec::new();
                for (c, body) in branches {
                    self.cond(c);
                    outcomes.push(self.branch(|me| me.block(body)));
                }
                match otherwise {
                    Some(body) => outcomes.push(self.branch(|me| me.block(body))),
                    None => outcomes.push(self.env_mut().clone()),
                }
                self.merge(outcomes);
            }
            StmtKind::LoopWhile { cond, body } => {
                self.cond(cond);
                let before = self.env_mut().clone();
                let after = self.branch(|me| me.block(body));
                self.merge(vec![before, after]);
            }
            StmtKind::LoopRange { var, var_span: _, from, to, step, body } => {
                let a = self.infer(from);
                let b = self.infer(to);
                let st = step.as_ref().map(|e| (self.infer(e), e.span));
                let mut dim = None;
                match (a.value(), b.value()) {
                    (Some(Value::Num(_, da)), Some(Value::Num(_, db))) => {
                        dim = Some(*da);
                        if da != db {
                            self.diags.push(
                                Diag::new(
                                    "impact::unit::mismatch",
                                    from.span.join(to.span),
                                    format!("the loop runs from {} to {}", da.describe(), db.describe()),
                                )
                                .label("bounds of different dimensions")
                                .help("both bounds need the same unit"),
                            );
                        }
                    }
                    _ => {
                        for (v, sp) in [(&a, from.span), (&b, to.span)] {
                            if let Some(v) = v.value() {
                                if !matches!(v, Value::Num(..)) {
                                    self.diags.push(
                                        Diag::new(
                                            "impact::type::mismatch",
                                            sp,
                                            format!("a loop bound must be a number, got {}", v.describe()),
                                        )
                                        .label("not a number"),
                                    );
                                }
                            }
                        }
                    }
                }
                if let (Some(d), Some((SV::Exact(Value::Num(_, ds)) | SV::Shape(Value::Num(_, ds)), sp))) = (dim, &st) {
                    if *ds != d {
                        self.diags.push(
                            Diag::new(
                                "impact::unit::mismatch",
                                *sp,
                                format!("the loop step is {} but the bounds are {}", ds.describe(), d.describe()),
                            )
                            .label("step"),
                        );
                    }
                }
                if let (Some(d), None) = (dim, &st) {
                    if !d.is_none() {
                        self.diags.push(
                            Diag::new(
                                "impact::unit::mismatch",
                                from.span.join(to.span),
                                format!("a loop over {} needs a step", d.describe()),
                            )
                            .label("no step given")
                            .help(format!("add a third value: `loop {var} (a, b, 1 {})`", d.unit_symbol())),
                        );
                    }
                }
                let before = self.env_mut().clone();
                let after = self.branch(|me| {
                    me.assign(
                        var,
                        match dim {
                            Some(d) => SV::Shape(Value::Num(1.0, d)),
                            None => SV::Unknown,
                        },
                    );
                    me.block(body)
                });
                self.merge(vec![before, after]);
                // The loop variable exists after the loop (FISH keeps it too).
                if self.env_mut().get(var).is_none() {
                    self.assign(var, SV::Unknown);
                }
            }
            StmtKind::Return(e) => {
                if let Some(e) = e {
                    self.infer(e);
                }
            }
            StmtKind::Include { file: Some(id), .. } => {
                if !self.visiting.contains(id) {
                    if let Some(p) = self.programs.get(id) {
                        self.visiting.push(*id);
                        let p: &Program = p;
                        self.block(&p.stmts);
                        self.visiting.pop();
                    }
                }
            }
            StmtKind::Include { file: None, .. } | StmtKind::Break | StmtKind::Continue | StmtKind::Global(_) => {}
        }
    }

    fn is_variable(&self, w: &str) -> bool {
        match &self.scope {
            Some(s) => s.locals.contains(w) || self.known_globals.contains(w),
            None => self.known_globals.contains(w),
        }
    }

    fn command(&mut self, items: &[Expr], span: Span) {
        let (spec, n) = match resolve(self.reg, items) {
            Ok(x) => x,
            Err(mut d) => {
                // Help for the two usual slips: a variable or a function written as a command.
                if let Some(w) = items[0].as_word() {
                    if self.funs.contains_key(w) {
                        d = d.help(format!("`{w}` is a function: call it as `{w}(...)`"));
                    } else if items.len() == 1 && self.is_variable(w) {
                        d = d.help(format!("`{w}` is a variable: write `print {w}` to show it"));
                    }
                }
                self.diags.push(d);
                for e in &items[1..] {
                    if e.as_word().is_none() {
                        self.infer(e);
                    }
                }
                return;
            }
        };
        let is_var = |w: &str| self.is_variable(w);
        let split = split_unit_keys(spec, &items[n..]);
        let (slots, diags) = bind(spec, split.as_deref().unwrap_or(&items[n..]), span, &is_var);
        self.diags.extend(diags);
        for slot in &slots {
            let a: &ArgSpec = &spec.args[slot.arg];
            match &slot.src {
                Src::Flag => {}
                Src::Word(w) => {
                    if let ArgKind::Choice(c) = a.kind {
                        if let Err(e) = choice(spec.path, a, c, w, slot.span) {
                            self.diags.push(e.to_diag(slot.span));
                        }
                    }
                }
                Src::Many(es) => {
                    for e in es {
                        self.infer(e);
                    }
                }
                Src::Expr(e) => {
                    let v = self.infer(e);
                    if matches!(a.kind, ArgKind::Expr) || zero_arg(&a.kind, e).is_some() {
                        continue;
                    }
                    if let Some(val) = v.value() {
                        if let Err(err) = convert(spec.path, a, &a.kind, val, slot.span) {
                            let err = unit_key_help(spec, e, err);
                            let structural = err.code.starts_with("impact::unit::") || err.code == "impact::arg::kind";
                            if structural || matches!(v, SV::Exact(_)) {
                                self.diags.push(err.to_diag(slot.span));
                            }
                        }
                    }
                }
            }
        }
        if spec.path == "on" {
            for slot in &slots {
                let Src::Word(w) = slot.src else { continue };
                match spec.args[slot.arg].name {
                    "event" if self.reg.event(w).is_none() => {
                        let mut d = Diag::new("impact::name::unknown_event", slot.span, format!("unknown event `{w}`"))
                            .label("no such event");
                        let names: Vec<&str> = self.reg.events().map(|e| e.name).collect();
                        d = match did_you_mean(w, names.iter().copied()) {
                            Some(s) => d.help(format!("did you mean `{s}`?")),
                            None if names.is_empty() => d.help("no events are registered by this program"),
                            None => d.help(format!(
                                "events: {}",
                                names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
                            )),
                        };
                        self.diags.push(d);
                    }
                    "call" if !self.funs.contains_key(w) => {
                        let mut d =
                            Diag::new("impact::name::unknown_function", slot.span, format!("unknown function `{w}`"))
                                .label("not defined with `fun`");
                        if let Some(s) = did_you_mean(w, self.funs.keys().map(String::as_str)) {
                            d = d.help(format!("did you mean `{s}`?"));
                        }
                        self.diags.push(d);
                    }
                    _ => {}
                }
            }
        }
    }

    /// `param name = e`: the default's shape, or, when the run was given the value, the given
    /// one's, whose unit must be the default's (a length stays a length).
    fn param(&mut self, name: &str, name_span: Span, value: &Expr) {
        let default = self.infer(value);
        if !self.pinned.contains(name) {
            self.assign(name, default);
            return;
        }
        let given = self.env_mut().get(name).cloned().unwrap_or(SV::Unknown);
        if let (Some(Value::Num(_, dg)), Some(Value::Num(_, dd))) = (given.value(), default.value()) {
            if dg != dd {
                self.diags.push(
                    Diag::new(
                        "impact::param::units",
                        value.span,
                        format!("`{name}` was given as {} but its default here is {}", dg.describe(), dd.describe()),
                    )
                    .label(format!("the default, in {dd}"))
                    .help(format!("give {} for it, e.g. `--set {name}=\"1 {dd}\"`", dd.describe())),
                );
            }
        }
        let _ = name_span;
    }

    fn read_var(&mut self, name: &str, span: Span) -> SV {
        if let Some(s) = &self.scope {
            if !s.globals.contains(name) {
                if let Some(v) = s.env.get(name) {
                    return v.clone();
                }
                if s.locals.contains(name) {
                    return SV::Unknown;
                }
            }
            if self.known_globals.contains(name) {
                return SV::Unknown;
            }
        } else {
            if let Some(v) = self.env.get(name) {
                return v.clone();
            }
            if self.known_globals.contains(name) {
                return SV::Unknown;
            }
        }
        if name == "pi" {
            return SV::Exact(Value::scalar(std::f64::consts::PI));
        }
        if let Some(f) = self.reg.function(name) {
            if f.params.is_empty() {
                return shape_of(&f.returns);
            }
            self.diags.push(
                Diag::new("impact::arg::count", span, format!("`{name}` needs {} argument(s)", f.params.len()))
                    .label("called without arguments")
                    .help(format!(
                        "write `{name}({})`",
                        f.params.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                    )),
            );
            return SV::Unknown;
        }
        let mut d = Diag::new("impact::name::unknown_variable", span, format!("unknown variable `{name}`"))
            .label("never assigned");
        if self.funs.contains_key(name) || BUILTINS.iter().any(|b| b.0 == name) {
            d = d.help(format!("`{name}` is a function: call it as `{name}(...)`"));
        } else if let Some(h) = unit_hint(name) {
            d = d.help(h);
        } else {
            let mut cands: Vec<&str> = self.known_globals.iter().map(String::as_str).collect();
            if let Some(s) = &self.scope {
                cands.extend(s.locals.iter().map(String::as_str));
            }
            let fnames: Vec<&str> = self.reg.functions().map(|f| f.name).collect();
            cands.extend(fnames.iter().copied());
            if let Some(s) = did_you_mean(name, cands) {
                d = d.help(format!("did you mean `{s}`?"));
            } else {
                d = d.help(format!("assign it first: `{name} = ...`"));
            }
        }
        self.diags.push(d);
        SV::Unknown
    }

    fn op_result(&mut self, r: Result<Value, OpError>, exact: bool, span: Span) -> SV {
        match r {
            Ok(v) if exact => SV::Exact(v),
            Ok(v) => SV::Shape(v),
            Err(e) => {
                if exact || e.is_structural() {
                    let mut d = Diag::new(e.code, span, e.message).label(e.label);
                    d.help = e.help;
                    self.diags.push(d);
                }
                SV::Unknown
            }
        }
    }

    fn infer(&mut self, e: &Expr) -> SV {
        match &e.kind {
            ExprKind::Num(v, d, _) => SV::Exact(Value::Num(*v, *d)),
            ExprKind::Str(s) => SV::Exact(Value::Str(Rc::from(&**s))),
            ExprKind::Bool(b) => SV::Exact(Value::Bool(*b)),
            ExprKind::None => SV::Exact(Value::None),
            ExprKind::Var(n) => self.read_var(n, e.span),
            ExprKind::Call { name, name_span, args } => {
                let vals: Vec<SV> = args.iter().map(|a| self.infer(a)).collect();
                if let Some(f) = self.funs.get(name).cloned() {
                    if f.params.len() != args.len() {
                        self.diags.push(
                            Diag::new(
                                "impact::arg::count",
                                e.span,
                                format!("`{name}` takes {} argument(s), got {}", f.params.len(), args.len()),
                            )
                            .label("wrong number of arguments")
                            .note(f.name_span, "defined here"),
                        );
                    }
                    return SV::Unknown;
                }
                if let Some(b) = BUILTINS.iter().find(|b| b.0 == name) {
                    if args.len() < b.1 || args.len() > b.2 {
                        let want = if b.2 == usize::MAX {
                            format!("at least {}", b.1)
                        } else if b.1 == b.2 {
                            b.1.to_string()
                        } else {
                            format!("{} to {}", b.1, b.2)
                        };
                        self.diags.push(
                            Diag::new(
                                "impact::arg::count",
                                e.span,
                                format!("`{name}` takes {want} argument(s), got {}", args.len()),
                            )
                            .label("wrong number of arguments")
                            .help(format!("{name}: {}", b.3)),
                        );
                        return SV::Unknown;
                    }
                    if vals.iter().any(|v| matches!(v, SV::Unknown)) {
                        return SV::Unknown;
                    }
                    let exact = vals.iter().all(|v| matches!(v, SV::Exact(_)));
                    let vs: Vec<Value> = vals.iter().filter_map(|v| v.value().cloned()).collect();
                    return self.op_result(call_builtin(name, &vs), exact, e.span);
                }
                if let Some(f) = self.reg.function(name) {
                    if f.params.len() != args.len() {
                        self.diags.push(
                            Diag::new(
                                "impact::arg::count",
                                e.span,
                                format!("`{name}` takes {} argument(s), got {}", f.params.len(), args.len()),
                            )
                            .label("wrong number of arguments"),
                        );
                        return SV::Unknown;
                    }
                    for ((p, v), a) in f.params.iter().zip(&vals).zip(args) {
                        if let Some(val) = v.value() {
                            let spec = ArgSpec::positional(p.name, p.kind, "");
                            if let Err(err) = convert(name, &spec, &p.kind, val, a.span) {
                                if err.code.starts_with("impact::unit::")
                                    || err.code == "impact::arg::kind"
                                    || matches!(v, SV::Exact(_))
                                {
                                    self.diags.push(err.to_diag(a.span));
                                }
                            }
                        }
                    }
                    return shape_of(&f.returns);
                }
                let mut d =
                    Diag::new("impact::name::unknown_function", *name_span, format!("unknown function `{name}`"))
                        .label("not defined");
                if self.reg.command(name).is_some() {
                    d = d
                        .help(format!("`{name}` is a command: write `{name} value ...` with a space, not parentheses"));
                } else {
                    let mut cands: Vec<&str> = self.funs.keys().map(String::as_str).collect();
                    cands.extend(BUILTINS.iter().map(|b| b.0));
                    let hosts: Vec<&str> = self.reg.functions().map(|f| f.name).collect();
                    cands.extend(hosts.iter().copied());
                    d = match did_you_mean(name, cands) {
                        Some(s) => d.help(format!("did you mean `{s}`?")),
                        None => d.help("define it with `fun name(params) ... endfun`"),
                    };
                }
                self.diags.push(d);
                SV::Unknown
            }
            ExprKind::Vector(parts) => {
                let vals: Vec<SV> = parts.iter().map(|p| self.infer(p)).collect();
                let mut dim: Option<Dim> = None;
                let mut all_known = true;
                for (v, p) in vals.iter().zip(parts.iter()) {
                    match v.value() {
                        Some(Value::Num(_, d)) => {
                            if let Some(d0) = dim {
                                if d0 != *d {
                                    self.diags.push(
                                        Diag::new(
                                            "impact::unit::mismatch",
                                            p.span,
                                            format!(
                                                "vector components must share one dimension: {} and {}",
                                                d0.describe(),
                                                d.describe()
                                            ),
                                        )
                                        .label("differs from the first component"),
                                    );
                                    return SV::Unknown;
                                }
                            }
                            dim = Some(*d);
                        }
                        Some(other) => {
                            self.diags.push(
                                Diag::new(
                                    "impact::type::mismatch",
                                    p.span,
                                    format!("a vector component must be a number, got {}", other.describe()),
                                )
                                .label("not a number"),
                            );
                            return SV::Unknown;
                        }
                        None => all_known = false,
                    }
                }
                match (all_known, dim) {
                    (true, Some(d)) => SV::Shape(Value::Vec3([1.0; 3], d)),
                    _ => SV::Unknown,
                }
            }
            ExprKind::Scaled { inner, unit, unit_text, .. } => {
                // Each component is checked on its own, so the message points at the one that
                // already has a unit rather than at a mixed-dimension vector.
                let parts: &[Expr] = match &inner.kind {
                    ExprKind::Vector(ps) => &ps[..],
                    _ => std::slice::from_ref(&**inner),
                };
                let mut xs = [0.0; 3];
                let (mut exact, mut known) = (true, true);
                for (x, p) in xs.iter_mut().zip(parts) {
                    let v = self.infer(p);
                    let ex = matches!(v, SV::Exact(_));
                    exact &= ex;
                    match v.value().map(|val| unit_component(val, unit, unit_text)) {
                        Some(Ok(y)) => *x = y,
                        Some(Err(err)) => {
                            self.op_result(Err(err), ex, p.span);
                            known = false;
                        }
                        None => known = false,
                    }
                }
                if !known {
                    return SV::Unknown;
                }
                let v = if parts.len() == 3 { Value::Vec3(xs, unit.dim) } else { Value::Num(xs[0], unit.dim) };
                if exact { SV::Exact(v) } else { SV::Shape(v) }
            }
            ExprKind::List(items) => {
                let vals: Vec<SV> = items.iter().map(|i| self.infer(i)).collect();
                if vals.iter().all(|v| matches!(v, SV::Exact(_))) {
                    SV::Exact(Value::list(vals.iter().filter_map(|v| v.value().cloned()).collect()))
                } else if vals.iter().all(|v| v.value().is_some()) {
                    SV::Shape(Value::list(vals.iter().filter_map(|v| v.value().cloned()).collect()))
                } else {
                    SV::Unknown
                }
            }
            ExprKind::Index(b, i) => {
                let bv = self.infer(b);
                let iv = self.infer(i);
                match (bv.value(), iv.value()) {
                    (Some(Value::List(l)), Some(Value::Num(x, d))) => {
                        if !d.is_none() {
                            self.diags.push(
                                Diag::new(
                                    "impact::type::mismatch",
                                    i.span,
                                    format!("an index must be a whole number, got {}", d.describe()),
                                )
                                .label("bad index"),
                            );
                            return SV::Unknown;
                        }
                        if let (SV::Exact(_), SV::Exact(_)) = (&bv, &iv) {
                            if x.fract() != 0.0 || *x < 1.0 || *x > l.len() as f64 {
                                self.diags.push(
                                    Diag::new(
                                        "impact::index::out_of_range",
                                        i.span,
                                        format!("index {} is outside 1..={}", crate::value::fmt_number(*x), l.len()),
                                    )
                                    .label("out of range")
                                    .help("lists are indexed from 1, like FISH arrays"),
                                );
                                return SV::Unknown;
                            }
                            return SV::Exact(l[*x as usize - 1].clone());
                        }
                        SV::Unknown
                    }
                    (Some(Value::Vec3(_, d)), Some(Value::Num(..))) => SV::Shape(Value::Num(1.0, *d)),
                    (Some(other), Some(_)) if !matches!(other, Value::List(_) | Value::Vec3(..)) => {
                        self.diags.push(
                            Diag::new("impact::type::mismatch", b.span, format!("cannot index {}", other.describe()))
                                .label("not a list"),
                        );
                        SV::Unknown
                    }
                    _ => SV::Unknown,
                }
            }
            ExprKind::Unary(op, a) => {
                let v = self.infer(a);
                let exact = matches!(v, SV::Exact(_));
                match v.value() {
                    Some(val) => {
                        let r = unary(*op, val);
                        self.op_result(r, exact, e.span)
                    }
                    None => SV::Unknown,
                }
            }
            ExprKind::Binary(op, a, b) => {
                let av = self.infer(a);
                let bv = self.infer(b);
                let exact = matches!((&av, &bv), (SV::Exact(_), SV::Exact(_)));
                match (av.value(), bv.value()) {
                    (Some(x), Some(y)) => {
                        if *op == BinOp::Pow && !matches!(bv, SV::Exact(_)) {
                            if let Value::Num(_, d) = x {
                                if !d.is_none() {
                                    return SV::Unknown;
                                }
                            }
                        }
                        let r = binary(*op, x, y);
                        let span = if matches!(op, BinOp::Div | BinOp::Rem)
                            && matches!(&r, Err(er) if er.code == "impact::math::division_by_zero")
                        {
                            b.span
                        } else {
                            e.span
                        };
                        self.op_result(r, exact, span)
                    }
                    _ => SV::Unknown,
                }
            }
        }
    }
}
