//! The command registry: keyword paths -> argument schemas -> handlers; host functions; events.
//! Generic over the host type `C` (the engine glue), which this crate knows nothing about.

use crate::ast::Expr;
use crate::interp::Interpreter;
use crate::span::Span;
use crate::units::Dim;
use crate::value::Value;
use std::collections::BTreeMap;
use std::fmt;
use std::rc::Rc;

/// What a command argument (or host-function parameter) accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArgKind {
    /// A number of this dimension, delivered in SI units.
    Number(Dim),
    /// A dimensionless whole number.
    Integer,
    Bool,
    /// A keyword present or absent (takes no value).
    Flag,
    Str,
    /// A bare identifier taken literally (a material or group name), or a string.
    Name,
    /// A 3-vector `(x, y, z)` of this dimension, in SI units.
    Vec3(Dim),
    /// A list whose items are all of the inner kind.
    List(&'static ArgKind),
    /// One of these words (bare or quoted).
    Choice(&'static [&'static str]),
    /// An expression kept unevaluated, for the host to evaluate later (e.g. histories).
    Expr,
    /// Any value.
    Any,
}

impl ArgKind {
    /// "a stiffness [N/m]", "a whole number", ... for messages and `impact commands`.
    pub fn describe(&self) -> String {
        match self {
            ArgKind::Number(d) => d.describe(),
            ArgKind::Integer => "a whole number".into(),
            ArgKind::Bool => "a boolean".into(),
            ArgKind::Flag => "a flag (no value)".into(),
            ArgKind::Str => "a string".into(),
            ArgKind::Name => "a name".into(),
            ArgKind::Vec3(d) if d.is_none() => "a vector (x, y, z)".into(),
            ArgKind::Vec3(d) => {
                format!("a vector (x, y, z) of {}", d.describe().trim_start_matches("an ").trim_start_matches("a "))
            }
            ArgKind::List(k) => {
                format!("a list of {}", k.describe().trim_start_matches("an ").trim_start_matches("a "))
            }
            ArgKind::Choice(c) => {
                format!("one of {}", c.iter().map(|w| format!("`{w}`")).collect::<Vec<_>>().join(", "))
            }
            ArgKind::Expr => "an expression (evaluated later)".into(),
            ArgKind::Any => "any value".into(),
        }
    }
}

/// One argument of a command.
#[derive(Debug, Clone)]
pub struct ArgSpec {
    pub name: &'static str,
    pub kind: ArgKind,
    /// Must be given (ignored when `default` is set).
    pub required: bool,
    /// Default as script text (e.g. `"0.5"`, `"1 mm"`), parsed when the command is registered.
    pub default: Option<&'static str>,
    /// Given by position (`wall plane ORIGIN`), not by `name value`.
    pub positional: bool,
    /// A positional argument that takes all remaining values (e.g. `print`'s values).
    pub repeated: bool,
    pub doc: &'static str,
}

impl ArgSpec {
    /// A keyed argument `name value`, optional with no default unless marked.
    pub fn key(name: &'static str, kind: ArgKind, doc: &'static str) -> Self {
        ArgSpec { name, kind, required: false, default: None, positional: false, repeated: false, doc }
    }
    /// A flag: the bare word present or not.
    pub fn flag(name: &'static str, doc: &'static str) -> Self {
        ArgSpec::key(name, ArgKind::Flag, doc)
    }
    /// A positional argument (required unless marked otherwise).
    pub fn positional(name: &'static str, kind: ArgKind, doc: &'static str) -> Self {
        ArgSpec { name, kind, required: true, default: None, positional: true, repeated: false, doc }
    }
    pub fn required(mut self) -> Self {
        self.required = true;
        self
    }
    pub fn optional(mut self) -> Self {
        self.required = false;
        self
    }
    pub fn default(mut self, text: &'static str) -> Self {
        self.default = Some(text);
        self.required = false;
        self
    }
    pub fn repeated(mut self) -> Self {
        self.repeated = true;
        self.required = false;
        self
    }
}

/// Handler of a command.
pub type CommandFn<C> = fn(&mut Interpreter<C>, &Args) -> Result<(), RuntimeError>;
/// Host function callable in expressions.
pub type HostFn<C> = fn(&mut C, &[Value], Span) -> Result<Value, RuntimeError>;

/// A command: its keyword path (`"wall plane"`), doc, arguments and handler.
pub struct CommandSpec<C> {
    pub path: &'static str,
    pub doc: &'static str,
    pub args: Vec<ArgSpec>,
    pub run: CommandFn<C>,
}

impl<C> Clone for CommandSpec<C> {
    fn clone(&self) -> Self {
        CommandSpec { path: self.path, doc: self.doc, args: self.args.clone(), run: self.run }
    }
}

/// A host function parameter.
#[derive(Debug, Clone)]
pub struct ParamSpec {
    pub name: &'static str,
    pub kind: ArgKind,
}

/// A host function such as `mech.time` or `body.pos("hammer")`. With no parameters it may be
/// written without parentheses. Arguments are checked against `params` before `run` is called.
pub struct FunctionSpec<C> {
    pub name: &'static str,
    pub doc: &'static str,
    pub params: Vec<ParamSpec>,
    /// What it returns (used by the static pass to infer dimensions); `ArgKind::Any` if unknown.
    pub returns: ArgKind,
    pub run: HostFn<C>,
}

impl<C> Clone for FunctionSpec<C> {
    fn clone(&self) -> Self {
        FunctionSpec {
            name: self.name,
            doc: self.doc,
            params: self.params.clone(),
            returns: self.returns,
            run: self.run,
        }
    }
}

/// An engine event that `on EVENT call f` can subscribe to.
#[derive(Debug, Clone)]
pub struct EventSpec {
    pub name: &'static str,
    pub doc: &'static str,
}

/// All commands, host functions and events known to scripts.
pub struct Registry<C> {
    commands: BTreeMap<&'static str, CommandSpec<C>>,
    pub(crate) defaults: BTreeMap<(&'static str, &'static str), Expr>,
    functions: BTreeMap<&'static str, FunctionSpec<C>>,
    events: BTreeMap<&'static str, EventSpec>,
}

impl<C> Default for Registry<C> {
    fn default() -> Self {
        Self::new()
    }
}

impl<C> Registry<C> {
    /// A registry holding the language-level commands `print`, `assert` and `on`, and the
    /// language-level event `end`.
    pub fn new() -> Self {
        let mut r = Registry {
            commands: BTreeMap::new(),
            defaults: BTreeMap::new(),
            functions: BTreeMap::new(),
            events: BTreeMap::new(),
        };
        crate::interp::register_language_commands(&mut r);
        r.add_event("end", "after the last line of the script given to run_file/run_source has run");
        r
    }

    /// Register a command. Panics on a duplicate path, an invalid path or an unparsable default:
    /// these are programming errors of the host, found the first time it starts.
    pub fn add_command(&mut self, spec: CommandSpec<C>) {
        assert!(
            !spec.path.is_empty()
                && spec
                    .path
                    .split(' ')
                    .all(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')),
            "invalid command path {:?}",
            spec.path
        );
        assert!(!self.commands.contains_key(spec.path), "command `{}` registered twice", spec.path);
        let mut seen = Vec::new();
        for a in &spec.args {
            assert!(!seen.contains(&a.name), "argument `{}` of `{}` declared twice", a.name, spec.path);
            seen.push(a.name);
            if let Some(text) = a.default {
                let e = crate::parser::parse_default(text)
                    .unwrap_or_else(|m| panic!("default {:?} of `{} {}` does not parse: {m}", text, spec.path, a.name));
                self.defaults.insert((spec.path, a.name), e);
            }
        }
        self.commands.insert(spec.path, spec);
    }

    /// Register a host function. Panics on a duplicate or a name that shadows a built-in.
    pub fn add_function(&mut self, spec: FunctionSpec<C>) {
        assert!(!self.functions.contains_key(spec.name), "function `{}` registered twice", spec.name);
        assert!(!crate::value::is_builtin(spec.name), "function `{}` shadows a built-in", spec.name);
        self.functions.insert(spec.name, spec);
    }

    /// Register an event name accepted by `on EVENT call f`.
    pub fn add_event(&mut self, name: &'static str, doc: &'static str) {
        assert!(!self.events.contains_key(name), "event `{name}` registered twice");
        self.events.insert(name, EventSpec { name, doc });
    }

    /// Commands in path order (for `impact commands` and generated docs).
    pub fn commands(&self) -> impl Iterator<Item = &CommandSpec<C>> {
        self.commands.values()
    }
    pub fn functions(&self) -> impl Iterator<Item = &FunctionSpec<C>> {
        self.functions.values()
    }
    pub fn events(&self) -> impl Iterator<Item = &EventSpec> {
        self.events.values()
    }
    pub fn command(&self, path: &str) -> Option<&CommandSpec<C>> {
        self.commands.get(path)
    }
    pub fn function(&self, name: &str) -> Option<&FunctionSpec<C>> {
        self.functions.get(name)
    }
    pub fn event(&self, name: &str) -> Option<&EventSpec> {
        self.events.get(name)
    }

    /// A plain-text reference of every command, function and event (what `impact commands`
    /// prints).
    pub fn reference(&self) -> String {
        let mut s = String::new();
        s.push_str("COMMANDS\n");
        for c in self.commands() {
            s.push_str(&format!("\n{}\n    {}\n", c.path, c.doc));
            for a in &c.args {
                let form = if a.positional {
                    format!("<{}>{}", a.name, if a.repeated { "..." } else { "" })
                } else if matches!(a.kind, ArgKind::Flag) {
                    a.name.to_string()
                } else {
                    format!("{} <value>", a.name)
                };
                let req = if let Some(d) = a.default {
                    format!("default {d}")
                } else if a.required {
                    "required".into()
                } else {
                    "optional".into()
                };
                s.push_str(&format!("    {form:<24} {} ({req}): {}\n", a.kind.describe(), a.doc));
            }
        }
        s.push_str("\nFUNCTIONS\n");
        for f in self.functions() {
            let ps: Vec<_> = f.params.iter().map(|p| p.name).collect();
            s.push_str(&format!("    {}({})  {}\n", f.name, ps.join(", "), f.doc));
        }
        for (n, min, max, doc) in crate::value::BUILTINS {
            let arity = if *max == usize::MAX {
                format!("{min}+ args")
            } else if min == max {
                format!("{min} args")
            } else {
                format!("{min}-{max} args")
            };
            s.push_str(&format!("    {n} ({arity})  {doc}\n"));
        }
        s.push_str("\nEVENTS\n");
        for e in self.events() {
            s.push_str(&format!("    {:<16} {}\n", e.name, e.doc));
        }
        s
    }
}

/// An expression kept for later evaluation by the host (`ArgKind::Expr`), e.g. a history.
#[derive(Debug, Clone, PartialEq)]
pub struct DeferredExpr {
    pub(crate) expr: Rc<Expr>,
    /// The expression's source text, e.g. for naming a recorded history.
    pub text: String,
    pub span: Span,
}

/// A typed, validated argument value (SI units).
#[derive(Debug, Clone, PartialEq)]
pub enum ArgValue {
    Num(f64),
    Int(i64),
    Bool(bool),
    Flag(bool),
    Str(String),
    Vec3([f64; 3]),
    List(Vec<Value>),
    Deferred(DeferredExpr),
    Any(Value),
    /// A repeated positional argument.
    Many(Vec<Value>),
}

#[derive(Debug, Clone)]
struct ArgEntry {
    name: &'static str,
    value: ArgValue,
    span: Span,
}

/// The arguments a command handler receives, already checked against its [`ArgSpec`]s.
/// Accessors panic only when the handler asks for an argument its own spec does not declare
/// with that kind (a programming error, not a user error).
#[derive(Debug, Clone)]
pub struct Args {
    pub(crate) command: &'static str,
    pub(crate) span: Span,
    entries: Vec<ArgEntry>,
}

impl Args {
    pub(crate) fn new(command: &'static str, span: Span) -> Self {
        Args { command, span, entries: Vec::new() }
    }
    pub(crate) fn push(&mut self, name: &'static str, value: ArgValue, span: Span) {
        self.entries.push(ArgEntry { name, value, span });
    }
    fn get(&self, name: &str) -> Option<&ArgEntry> {
        self.entries.iter().find(|e| e.name == name)
    }
    fn must(&self, name: &str) -> &ArgValue {
        match self.get(name) {
            Some(e) => &e.value,
            None => {
                panic!("command `{}`: argument `{name}` is optional or undeclared; use an opt_ accessor", self.command)
            }
        }
    }
    fn wrong(&self, name: &str, want: &str) -> ! {
        panic!("command `{}`: argument `{name}` is not declared as {want}", self.command)
    }
    /// The command's path (`"wall plane"`).
    pub fn command(&self) -> &'static str {
        self.command
    }
    /// Span of the whole command line.
    pub fn command_span(&self) -> Span {
        self.span
    }
    /// Was the argument given (or defaulted)?
    pub fn has(&self, name: &str) -> bool {
        self.get(name).is_some()
    }
    /// Span of an argument's value (the command's span if it was defaulted or absent).
    pub fn span(&self, name: &str) -> Span {
        self.get(name).map(|e| e.span).unwrap_or(self.span)
    }
    /// A `Number` argument in SI units.
    pub fn f64(&self, name: &str) -> f64 {
        self.opt_f64(name).unwrap_or_else(|| {
            self.must(name);
            self.wrong(name, "a number")
        })
    }
    pub fn opt_f64(&self, name: &str) -> Option<f64> {
        match self.get(name).map(|e| &e.value) {
            Some(ArgValue::Num(v)) => Some(*v),
            Some(ArgValue::Int(i)) => Some(*i as f64),
            None => None,
            Some(_) => self.wrong(name, "a number"),
        }
    }
    pub fn int(&self, name: &str) -> i64 {
        match self.must(name) {
            ArgValue::Int(i) => *i,
            _ => self.wrong(name, "an integer"),
        }
    }
    pub fn opt_int(&self, name: &str) -> Option<i64> {
        self.get(name).map(|_| self.int(name))
    }
    pub fn bool(&self, name: &str) -> bool {
        match self.must(name) {
            ArgValue::Bool(b) => *b,
            _ => self.wrong(name, "a bool"),
        }
    }
    /// A `Flag`: true when the word was given.
    pub fn flag(&self, name: &str) -> bool {
        match self.get(name).map(|e| &e.value) {
            Some(ArgValue::Flag(b)) => *b,
            None => false,
            Some(_) => self.wrong(name, "a flag"),
        }
    }
    /// A `Str`, `Name` or `Choice` argument.
    pub fn str(&self, name: &str) -> &str {
        self.opt_str(name).unwrap_or_else(|| {
            self.must(name);
            self.wrong(name, "a string")
        })
    }
    pub fn opt_str(&self, name: &str) -> Option<&str> {
        match self.get(name).map(|e| &e.value) {
            Some(ArgValue::Str(s)) => Some(s),
            None => None,
            Some(_) => self.wrong(name, "a string"),
        }
    }
    /// Same as [`Args::str`], reads better for `Name` arguments.
    pub fn name(&self, name: &str) -> &str {
        self.str(name)
    }
    pub fn vec3(&self, name: &str) -> [f64; 3] {
        self.opt_vec3(name).unwrap_or_else(|| {
            self.must(name);
            self.wrong(name, "a vector")
        })
    }
    pub fn opt_vec3(&self, name: &str) -> Option<[f64; 3]> {
        match self.get(name).map(|e| &e.value) {
            Some(ArgValue::Vec3(v)) => Some(*v),
            None => None,
            Some(_) => self.wrong(name, "a vector"),
        }
    }
    pub fn list(&self, name: &str) -> &[Value] {
        match self.get(name).map(|e| &e.value) {
            Some(ArgValue::List(v)) | Some(ArgValue::Many(v)) => v,
            None => &[],
            Some(_) => self.wrong(name, "a list"),
        }
    }
    /// An `Expr` argument, unevaluated.
    pub fn expr(&self, name: &str) -> Option<&DeferredExpr> {
        match self.get(name).map(|e| &e.value) {
            Some(ArgValue::Deferred(d)) => Some(d),
            None => None,
            Some(_) => self.wrong(name, "an expression"),
        }
    }
    /// An `Any` argument.
    pub fn value(&self, name: &str) -> Option<&Value> {
        match self.get(name).map(|e| &e.value) {
            Some(ArgValue::Any(v)) => Some(v),
            None => None,
            Some(_) => self.wrong(name, "any value"),
        }
    }
    /// The raw typed value.
    pub fn raw(&self, name: &str) -> Option<&ArgValue> {
        self.get(name).map(|e| &e.value)
    }
}

/// An error raised while running a script, by the language or by a host handler.
/// Host code creates it with [`RuntimeError::host`] (or `new` with a specific code); the
/// interpreter locates it at the command's (or call's) span and adds the call chain.
#[derive(Debug, Clone, PartialEq)]
pub struct RuntimeError {
    pub code: &'static str,
    pub message: String,
    pub label: Option<String>,
    pub help: Option<String>,
    /// Where; `None` means "at the command or call that raised it".
    pub span: Option<Span>,
    /// Call sites, innermost first.
    pub(crate) chain: Vec<Span>,
}

impl RuntimeError {
    pub fn new(code: &'static str, message: impl Into<String>) -> Self {
        RuntimeError { code, message: message.into(), label: None, help: None, span: None, chain: Vec::new() }
    }
    /// An engine failure (code `impact::runtime::host`).
    pub fn host(message: impl Into<String>) -> Self {
        Self::new("impact::runtime::host", message)
    }
    pub fn with_help(mut self, h: impl Into<String>) -> Self {
        self.help = Some(h.into());
        self
    }
    pub fn with_label(mut self, l: impl Into<String>) -> Self {
        self.label = Some(l.into());
        self
    }
    pub fn at(mut self, span: Span) -> Self {
        self.span = Some(span);
        self
    }
    pub(crate) fn from_op(e: crate::value::OpError, span: Span) -> Self {
        RuntimeError {
            code: e.code,
            message: e.message,
            label: Some(e.label),
            help: e.help,
            span: Some(span),
            chain: Vec::new(),
        }
    }
    pub(crate) fn to_diag(&self, fallback: Span) -> crate::diagnostics::Diag {
        let mut d = crate::diagnostics::Diag::new(self.code, self.span.unwrap_or(fallback), self.message.clone())
            .label(self.label.clone().unwrap_or_default());
        d.help = self.help.clone();
        d.chain = self.chain.clone();
        d
    }
}

impl fmt::Display for RuntimeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.code, self.message)
    }
}

impl std::error::Error for RuntimeError {}

/// What `run_file`/`run_source` return on failure: all static diagnostics, or the one
/// runtime error (with its call chain), each renderable with miette.
#[derive(Debug, Clone)]
pub struct ScriptError {
    pub diagnostics: Vec<crate::diagnostics::Diagnostic>,
}

impl ScriptError {
    /// All diagnostics rendered without colour at a fixed width, separated by blank lines.
    pub fn render_plain(&self, width: usize) -> String {
        self.diagnostics.iter().map(|d| d.render_plain(width)).collect::<Vec<_>>().join("\n")
    }
}

impl fmt::Display for ScriptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.diagnostics.as_slice() {
            [one] => write!(f, "{}: {}", one.code, one.message),
            many => write!(
                f,
                "{} errors; the first: {}",
                many.len(),
                many.first().map(|d| d.message.as_str()).unwrap_or("")
            ),
        }
    }
}

impl std::error::Error for ScriptError {}
