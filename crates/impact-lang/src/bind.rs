//! Matching a command line's items to a registered command and its argument specs; shared by
//! the static check and the interpreter so both read a command the same way.

use crate::ast::{Expr, ExprKind, UnOp};
use crate::diagnostics::{Diag, did_you_mean};
use crate::registry::{ArgKind, ArgSpec, ArgValue, CommandSpec, Registry, RuntimeError};
use crate::span::Span;
use crate::units::Dim;
use crate::value::Value;

/// Where a bound argument's value comes from.
pub(crate) enum Src<'a> {
    Expr(&'a Expr),
    /// A bare word taken literally (for `Name` and `Choice`).
    Word(&'a str),
    Flag,
    Many(Vec<&'a Expr>),
}

pub(crate) struct Slot<'a> {
    pub arg: usize,
    pub src: Src<'a>,
    pub span: Span,
}

/// Find the longest registered keyword path at the start of `items`.
/// Returns the spec and how many items the path uses.
pub(crate) fn resolve<'r, C>(reg: &'r Registry<C>, items: &[Expr]) -> Result<(&'r CommandSpec<C>, usize), Diag> {
    let words: Vec<&str> = items.iter().map_while(|e| e.as_word()).collect();
    for n in (1..=words.len()).rev() {
        let path = words[..n].join(" ");
        if let Some(spec) = reg.command(&path) {
            return Ok((spec, n));
        }
    }
    let first = words.first().copied().unwrap_or("");
    let span = items[0].span;
    // A family such as `wall plane`, `wall cylinder` with a missing or misspelt subcommand.
    let family: Vec<&str> = reg.commands().map(|c| c.path).filter(|p| p.split(' ').next() == Some(first)).collect();
    if !family.is_empty() {
        let given = words[..words.len().min(2)].join(" ");
        let sub_span = if words.len() >= 2 { span.join(items[1].span) } else { span };
        let mut d = Diag::new("impact::name::unknown_command", sub_span, format!("unknown command `{given}`"))
            .label("no such subcommand");
        d = match did_you_mean(&given, family.iter().copied()) {
            Some(s) => d.help(format!("did you mean `{s}`?")),
            None => d.help(format!(
                "`{first}` is followed by one of: {}",
                family.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", ")
            )),
        };
        return Err(d);
    }
    let firsts: Vec<&str> = reg.commands().map(|c| c.path.split(' ').next().unwrap_or("")).collect();
    let mut d = Diag::new("impact::name::unknown_command", span, format!("unknown command `{first}`"))
        .label("not a registered command");
    if let Some(s) = did_you_mean(first, firsts.iter().copied()) {
        let full = reg.commands().map(|c| c.path).find(|p| p.split(' ').next() == Some(s)).unwrap_or(s);
        d = d.help(format!("did you mean `{full}`?"));
    } else {
        d = d.help("`impact commands` lists every command; an assignment is written `name = value`");
    }
    Err(d)
}

/// The unit written at the end of `e`, if `e` is a (signed) number literal or parenthesised
/// value with a unit: its text, dimension and span.
fn trailing_unit(e: &Expr) -> Option<(&str, Dim, Span)> {
    match &e.kind {
        ExprKind::Num(_, d, Some(w)) => Some((&w.text, *d, w.span)),
        ExprKind::Scaled { unit, unit_text, unit_span, .. } => Some((unit_text, unit.dim, *unit_span)),
        ExprKind::Unary(UnOp::Neg | UnOp::Pos, a) => trailing_unit(a),
        _ => None,
    }
}

/// `e` without its trailing unit (see [`trailing_unit`]), spanning the number part only.
fn strip_unit(e: &Expr) -> Expr {
    match &e.kind {
        ExprKind::Num(_, _, Some(w)) => Expr { kind: ExprKind::Num(w.number, Dim::NONE, None), span: w.number_span },
        ExprKind::Scaled { inner, .. } => (**inner).clone(),
        ExprKind::Unary(op, a) => {
            let a = strip_unit(a);
            Expr { span: Span::new(e.span.file, e.span.start, a.span.end), kind: ExprKind::Unary(*op, Box::new(a)) }
        }
        _ => e.clone(),
    }
}

fn keyed<'s, C>(spec: &'s CommandSpec<C>, w: &str) -> Option<&'s ArgSpec> {
    spec.args.iter().find(|a| !a.positional && a.name == w)
}

/// A unit word that is also a key of the command: `friction 0.5 ks 5e7 N/m` means friction 0.5
/// and ks 5e7 N/m, not 0.5 kiloseconds. Returns the items with every such number split into a
/// pure number and the key word, or `None` when nothing is split (the common case, no
/// allocation). A number is split only when reading the word as a key binds: the key is a flag
/// or the next item is a value for it (not another key), and the unit reading does not fit
/// where the number goes (`time 2 s` stays 2 s even if `s` is a flag). Otherwise the unit
/// reading stays and the argument check reports it, with [`unit_key_help`].
pub(crate) fn split_unit_keys<C>(spec: &CommandSpec<C>, items: &[Expr]) -> Option<Vec<Expr>> {
    let mut positional = spec.args.iter().filter(|a| a.positional);
    let mut pending: Option<&ArgSpec> = None;
    let mut splits: Vec<usize> = Vec::new();
    // Walks the items as `bind` does, to know which argument each number goes to.
    for (j, item) in items.iter().enumerate() {
        let slot = if let Some(a) = pending.take() {
            Some(&a.kind)
        } else if let Some(a) = item.as_word().and_then(|w| keyed(spec, w)) {
            if !matches!(a.kind, ArgKind::Flag) {
                pending = Some(a);
            }
            continue;
        } else if let Some(a) = positional.next() {
            if a.repeated {
                break;
            }
            Some(&a.kind)
        } else {
            None
        };
        let Some((text, dim, _)) = trailing_unit(item) else { continue };
        let Some(k) = keyed(spec, text) else { continue };
        let flag = matches!(k.kind, ArgKind::Flag);
        let has_value = flag || items.get(j + 1).is_some_and(|n| n.as_word().and_then(|w| keyed(spec, w)).is_none());
        let unit_fits = matches!(slot, Some(ArgKind::Number(d) | ArgKind::Vec3(d)) if *d == dim);
        if !has_value || unit_fits {
            continue;
        }
        splits.push(j);
        if !flag {
            pending = Some(k);
        }
    }
    if splits.is_empty() {
        return None;
    }
    let mut out = Vec::with_capacity(items.len() + splits.len());
    for (j, item) in items.iter().enumerate() {
        match trailing_unit(item) {
            Some((text, _, span)) if splits.contains(&j) => {
                out.push(strip_unit(item));
                out.push(Expr { kind: ExprKind::Var(text.to_string()), span });
            }
            _ => out.push(item.clone()),
        }
    }
    Some(out)
}

/// Help for a unit mismatch whose value ends in a unit word that is also a key of the command
/// but was kept as a unit (no value followed it): says how to start that argument instead.
pub(crate) fn unit_key_help<C>(spec: &CommandSpec<C>, e: &Expr, err: RuntimeError) -> RuntimeError {
    if err.code != "impact::unit::mismatch" {
        return err;
    }
    match trailing_unit(e) {
        Some((text, _, _)) if keyed(spec, text).is_some() => err.with_help(format!(
            "`{text}` after the number is read as its unit, since no value for the key `{text}` follows it; to set `{text}` of `{}`, write `{text} <value>`",
            spec.path
        )),
        _ => err,
    }
}

fn literal_kind(k: &ArgKind) -> bool {
    matches!(k, ArgKind::Name | ArgKind::Choice(_))
}

/// Bind items (after the command path) to `spec`'s arguments. `is_variable` tells whether a
/// bare word names a variable (so that an unknown word is reported as an unknown argument).
pub(crate) fn bind<'a, C>(
    spec: &CommandSpec<C>,
    items: &'a [Expr],
    cmd_span: Span,
    is_variable: &dyn Fn(&str) -> bool,
) -> (Vec<Slot<'a>>, Vec<Diag>) {
    let mut slots: Vec<Slot<'a>> = Vec::new();
    let mut diags = Vec::new();
    let positional: Vec<usize> = (0..spec.args.len()).filter(|&i| spec.args[i].positional).collect();
    let mut next_pos = 0;
    let mut i = 0;
    while i < items.len() {
        let item = &items[i];
        if let Some(w) = item.as_word() {
            if let Some(k) = spec.args.iter().position(|a| !a.positional && a.name == w) {
                let a = &spec.args[k];
                if let Some(prev) = slots.iter().find(|s| s.arg == k) {
                    diags.push(
                        Diag::new("impact::arg::repeated", item.span, format!("`{w}` is given twice"))
                            .label("second time")
                            .note(prev.span, "first time"),
                    );
                }
                if matches!(a.kind, ArgKind::Flag) {
                    slots.push(Slot { arg: k, src: Src::Flag, span: item.span });
                    i += 1;
                    continue;
                }
                let Some(v) = items.get(i + 1) else {
                    diags.push(
                        Diag::new(
                            "impact::arg::missing",
                            item.span,
                            format!("`{w}` needs a value: {}", a.kind.describe()),
                        )
                        .label("no value after this")
                        .help(format!("write `{w} <value>`")),
                    );
                    break;
                };
                let src = match v.as_word() {
                    Some(word) if literal_kind(&a.kind) => Src::Word(word),
                    _ => Src::Expr(v),
                };
                slots.push(Slot { arg: k, src, span: v.span });
                i += 2;
                continue;
            }
        }
        if let Some(&p) = positional.get(next_pos) {
            let a = &spec.args[p];
            if a.repeated {
                let rest: Vec<&Expr> = items[i..].iter().collect();
                let span = rest.iter().fold(item.span, |s, e| s.join(e.span));
                slots.push(Slot { arg: p, src: Src::Many(rest), span });
                break;
            }
            let src = match item.as_word() {
                Some(word) if literal_kind(&a.kind) => Src::Word(word),
                _ => Src::Expr(item),
            };
            slots.push(Slot { arg: p, src, span: item.span });
            next_pos += 1;
            i += 1;
            continue;
        }
        match item.as_word() {
            Some(w) if !is_variable(w) => {
                let keys = spec.args.iter().filter(|a| !a.positional).map(|a| a.name);
                let mut d = Diag::new(
                    "impact::name::unknown_argument",
                    item.span,
                    format!("`{}` has no argument `{w}`", spec.path),
                )
                .label("unknown argument");
                d = match did_you_mean(w, keys) {
                    Some(s) => d.help(format!("did you mean `{s}`?")),
                    None => d.help(format!("its arguments are: {}", arg_list(&spec.args))),
                };
                diags.push(d);
                // Its value most likely follows: skip it rather than report it as extra.
                if items.get(i + 1).is_some_and(|n| n.as_word().is_none()) {
                    i += 1;
                }
            }
            _ => {
                let n = positional.len();
                diags.push(
                    Diag::new("impact::arg::count", item.span, format!("too many values for `{}`", spec.path))
                        .label("unexpected value")
                        .help(format!(
                            "`{}` takes {} positional value{} then `key value` pairs: {}",
                            spec.path,
                            n,
                            if n == 1 { "" } else { "s" },
                            arg_list(&spec.args)
                        )),
                );
            }
        }
        i += 1;
    }
    for (k, a) in spec.args.iter().enumerate() {
        if a.required && a.default.is_none() && !slots.iter().any(|s| s.arg == k) {
            let form = if a.positional { format!("<{}>", a.name) } else { format!("{} <value>", a.name) };
            diags.push(
                Diag::new(
                    "impact::arg::missing",
                    cmd_span,
                    format!("`{}` needs `{}`: {}", spec.path, a.name, a.kind.describe()),
                )
                .label(format!("`{}` missing", a.name))
                .help(format!("add `{form}` ({})", a.doc)),
            );
        }
    }
    (slots, diags)
}

fn arg_list(args: &[ArgSpec]) -> String {
    if args.is_empty() {
        return "none".into();
    }
    args.iter()
        .map(|a| if a.positional { format!("<{}>", a.name) } else { format!("`{}`", a.name) })
        .collect::<Vec<_>>()
        .join(", ")
}

/// "Zero is zero in every unit": a literal zero written without a unit (`0`, `0.0`) fits a
/// `Number` argument of any dimension, and a vector of three of them (`(0, 0, 0)`) a `Vec3` of
/// any dimension. Only such literals qualify: a computed zero (`x - x`, a variable holding 0)
/// and `0 rad` keep the strict dimension check. Returns the argument value if the rule applies.
pub(crate) fn zero_arg(kind: &ArgKind, e: &Expr) -> Option<ArgValue> {
    let bare = |e: &Expr| matches!(e.kind, ExprKind::Num(v, _, None) if v == 0.0);
    match (kind, &e.kind) {
        (ArgKind::Number(_), _) if bare(e) => Some(ArgValue::Num(0.0)),
        (ArgKind::Vec3(_), ExprKind::Vector(ps)) if ps.iter().all(bare) => Some(ArgValue::Vec3([0.0; 3])),
        _ => None,
    }
}

/// Convert an evaluated value to what an argument of kind `kind` accepts.
pub(crate) fn convert(cmd: &str, a: &ArgSpec, kind: &ArgKind, v: &Value, span: Span) -> Result<ArgValue, RuntimeError> {
    let wrong = |what: String| {
        let e = RuntimeError::new(
            "impact::arg::kind",
            format!("`{}` of `{cmd}` expects {}, got {}", a.name, kind.describe(), what),
        )
        .with_label(format!("expected {}", kind.describe()))
        .at(span);
        match kind {
            ArgKind::Vec3(d) => e.with_help(format!(
                "write a vector as `(x, y, z)`, e.g. `(0, 0, 1){}`",
                if d.is_none() { String::new() } else { format!(" {}", d.unit_symbol()) }
            )),
            ArgKind::Str | ArgKind::Name => e.with_help("write text in quotes: \"like this\""),
            _ => e,
        }
    };
    match (kind, v) {
        (ArgKind::Number(want), Value::Num(x, d)) => {
            if want == d {
                Ok(ArgValue::Num(*x))
            } else {
                Err(unit_error(cmd, a, *want, *d, span, *x == 0.0))
            }
        }
        (ArgKind::Integer, Value::Num(x, d)) if d.is_none() => {
            if x.fract() == 0.0 && x.abs() < 9.0e15 {
                Ok(ArgValue::Int(*x as i64))
            } else {
                Err(RuntimeError::new(
                    "impact::arg::integer",
                    format!("`{}` of `{cmd}` must be a whole number, got {}", a.name, crate::value::fmt_number(*x)),
                )
                .with_label("not a whole number")
                .with_help("use `round(...)` or `floor(...)`")
                .at(span))
            }
        }
        (ArgKind::Bool, Value::Bool(b)) => Ok(ArgValue::Bool(*b)),
        (ArgKind::Str | ArgKind::Name, Value::Str(s)) => Ok(ArgValue::Str(s.to_string())),
        (ArgKind::Choice(c), Value::Str(s)) => choice(cmd, a, c, s, span),
        (ArgKind::Vec3(want), Value::Vec3(x, d)) => {
            if want == d {
                Ok(ArgValue::Vec3(*x))
            } else {
                Err(unit_error(cmd, a, *want, *d, span, x.iter().all(|c| *c == 0.0)))
            }
        }
        (ArgKind::List(inner), Value::List(items)) => {
            for it in items.iter() {
                convert(cmd, a, inner, it, span)?;
            }
            Ok(ArgValue::List((**items).clone()))
        }
        (ArgKind::Any, v) => Ok(ArgValue::Any(v.clone())),
        (ArgKind::Integer, Value::Num(_, d)) => Err(unit_error(cmd, a, crate::units::Dim::NONE, *d, span, false)),
        (_, v) => Err(wrong(v.describe())),
    }
}

pub(crate) fn choice(
    cmd: &str,
    a: &ArgSpec,
    c: &[&'static str],
    s: &str,
    span: Span,
) -> Result<ArgValue, RuntimeError> {
    if c.contains(&s) {
        return Ok(ArgValue::Str(s.to_string()));
    }
    let mut e = RuntimeError::new(
        "impact::arg::choice",
        format!(
            "`{}` of `{cmd}` must be one of {}, got `{s}`",
            a.name,
            c.iter().map(|w| format!("`{w}`")).collect::<Vec<_>>().join(", ")
        ),
    )
    .with_label("not an allowed word")
    .at(span);
    if let Some(m) = did_you_mean(s, c.iter().copied()) {
        e = e.with_help(format!("did you mean `{m}`?"));
    }
    Err(e)
}

/// `zero`: the value is zero (so the help explains why it is not taken as zero in any unit).
fn unit_error(
    cmd: &str,
    a: &ArgSpec,
    want: crate::units::Dim,
    got: crate::units::Dim,
    span: Span,
    zero: bool,
) -> RuntimeError {
    let mut e = RuntimeError::new(
        "impact::unit::mismatch",
        format!("`{}` of `{cmd}` expects {}, got {}", a.name, want.describe(), got.describe()),
    )
    .with_label(format!("this is {}", got.describe()))
    .at(span);
    let len = crate::units::Dim::LENGTH;
    e = if got.div(len) == Some(want) {
        e.with_help(format!(
            "a `/m` seems missing from the unit: {} is {} per length",
            want.unit_symbol(),
            got.unit_symbol()
        ))
    } else if got.is_none() && zero {
        e.with_help(format!(
            "only a zero written as a bare literal (`0`) fits any unit; give this one a unit, e.g. `0 {}`",
            want.unit_symbol()
        ))
    } else if got.is_none() {
        e.with_help(format!("give the unit after the number, e.g. `1 {}`", want.unit_symbol()))
    } else {
        e.with_help(format!("write the value in {} or a unit of the same dimension", want.unit_symbol()))
    };
    e
}
