//! Parsing one logical line with pest into a line AST; the ONE place where pest rules and
//! errors become plain words. Also the pre-scan that splits logical lines and guards nesting.

use crate::ast::{BinOp, Expr, ExprKind, UnOp, WrittenUnit};
use crate::diagnostics::Diag;
use crate::span::{FileId, Span};
use crate::units::{Dim, parse_unit};
use pest::Parser as _;
use pest::iterators::Pair;
use std::sync::Arc;

#[derive(pest_derive::Parser)]
#[grammar = "../../grammar/impact.pest"]
struct ImpactParser;

/// Deepest bracket nesting accepted in one line (deeper input gets a clear diagnostic instead
/// of overflowing pest's recursive descent).
pub const MAX_BRACKET_DEPTH: usize = 100;
/// Deepest expression tree accepted (long operator chains are trees as deep as they are long).
pub const MAX_EXPR_DEPTH: usize = 128;

/// One parsed logical line.
#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    Empty,
    FunHead {
        name: String,
        name_span: Span,
        params: Vec<(String, Span)>,
    },
    EndFun,
    Return(Option<Expr>),
    If(Expr),
    ElseIf(Expr),
    Else,
    EndIf,
    LoopWhile(Expr),
    LoopRange {
        var: String,
        var_span: Span,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
    },
    EndLoop,
    Break,
    Continue,
    Include {
        path: String,
        path_span: Span,
    },
    Global(Vec<(String, Span)>),
    Param {
        name: String,
        name_span: Span,
        value: Expr,
    },
    Assign {
        target: String,
        target_span: Span,
        indices: Vec<Expr>,
        value: Expr,
    },
    Command(Vec<Expr>),
    /// A bare call run for its effect.
    Call(Expr),
}

/// A logical line: byte range in the file (continuations joined).
#[derive(Debug, Clone, Copy)]
pub struct LogicalLine {
    pub start: usize,
    pub end: usize,
}

/// Split a source into logical lines and pre-scan each for unterminated strings and bracket
/// balance/depth. Lines with such a problem get a diagnostic and are not handed to pest.
pub fn split_lines(file: FileId, src: &str, diags: &mut Vec<Diag>) -> Vec<(LogicalLine, bool)> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    let mut pos = 0;
    let mut scan = Scan::default();
    while pos <= bytes.len() {
        let nl = src[pos..].find('\n').map(|i| pos + i).unwrap_or(bytes.len());
        let phys = &src[pos..nl];
        let continued = scan.physical_line(file, pos, phys, diags);
        if continued && nl < bytes.len() {
            pos = nl + 1;
            continue;
        }
        let ok = scan.finish(file, diags);
        let end = if phys.ends_with('\r') { nl - 1 } else { nl };
        out.push((LogicalLine { start, end: end.max(start) }, ok));
        scan = Scan::default();
        pos = nl + 1;
        start = pos;
    }
    out
}

#[derive(Default)]
struct Scan {
    /// Open brackets: (char, byte offset).
    stack: Vec<(char, usize)>,
    bad: bool,
    reported_depth: bool,
}

impl Scan {
    /// Scan one physical line; returns true if it ends with a continuation marker.
    fn physical_line(&mut self, file: FileId, base: usize, text: &str, diags: &mut Vec<Diag>) -> bool {
        let mut in_str: Option<(char, usize)> = None;
        let mut escaped = false;
        let mut code_end = text.len();
        for (i, c) in text.char_indices() {
            if let Some((q, _)) = in_str {
                if escaped {
                    escaped = false;
                } else if c == '\\' {
                    escaped = true;
                } else if c == q {
                    in_str = None;
                }
                continue;
            }
            match c {
                '"' | '\'' => in_str = Some((c, i)),
                ';' => {
                    code_end = i;
                    break;
                }
                '(' | '[' => {
                    self.stack.push((c, base + i));
                    if self.stack.len() > MAX_BRACKET_DEPTH && !self.reported_depth {
                        self.reported_depth = true;
                        self.bad = true;
                        diags.push(
                            Diag::new(
                                "impact::parse::nesting",
                                Span::new(file, base + i, base + i + 1),
                                format!("brackets are nested more than {MAX_BRACKET_DEPTH} deep"),
                            )
                            .label("this bracket is too deep")
                            .help("split the expression into variables"),
                        );
                    }
                }
                ')' | ']' => {
                    let want = if c == ')' { '(' } else { '[' };
                    match self.stack.pop() {
                        Some((o, _)) if o == want => {}
                        Some((o, at)) => {
                            if !self.bad {
                                let close = if o == '(' { ')' } else { ']' };
                                diags.push(
                                    Diag::new(
                                        "impact::parse::unmatched",
                                        Span::new(file, base + i, base + i + 1),
                                        format!("`{c}` does not match the open `{o}`"),
                                    )
                                    .label(format!("expected `{close}` here"))
                                    .note(Span::new(file, at, at + 1), "opened here"),
                                );
                            }
                            self.bad = true;
                        }
                        None => {
                            if !self.bad {
                                diags.push(
                                    Diag::new(
                                        "impact::parse::unmatched",
                                        Span::new(file, base + i, base + i + 1),
                                        format!("`{c}` closes nothing"),
                                    )
                                    .label("no open bracket before this")
                                    .help(format!("remove it, or add the missing `{want}`")),
                                );
                            }
                            self.bad = true;
                        }
                    }
                }
                _ => {}
            }
        }
        if let Some((q, at)) = in_str {
            if !self.bad {
                diags.push(
                    Diag::new(
                        "impact::parse::unclosed",
                        Span::new(file, base + at, base + text.trim_end().len().max(at + 1)),
                        "this string is never closed",
                    )
                    .label("the string starts here and runs to the end of the line")
                    .help(format!("add a closing {q} (strings cannot span lines)")),
                );
            }
            self.bad = true;
            return false;
        }
        let code = text[..code_end].trim_end();
        code.ends_with("...") || code.ends_with('\\')
    }

    fn finish(&mut self, file: FileId, diags: &mut Vec<Diag>) -> bool {
        if !self.bad {
            if let Some(&(o, at)) = self.stack.first() {
                let close = if o == '(' { ')' } else { ']' };
                let n = self.stack.len();
                let what = if n == 1 {
                    format!("this `{o}` is never closed")
                } else {
                    format!("{n} brackets are never closed; the first is this `{o}`")
                };
                diags.push(
                    Diag::new("impact::parse::unclosed", Span::new(file, at, at + 1), what)
                        .label("opened here")
                        .help(format!("add `{close}` before the end of the line")),
                );
                self.bad = true;
            }
        }
        !self.bad
    }
}

/// Parse the text of one logical line (`text` starts at byte `base` of `file`).
pub fn parse_line(file: FileId, base: usize, text: &str) -> Result<Line, Diag> {
    let mut pairs = ImpactParser::parse(Rule::line, text).map_err(|e| pest_error(file, base, text, e))?;
    let line = pairs.next().expect("line rule");
    let b = Builder { file, base };
    match line.into_inner().find(|p| p.as_rule() != Rule::EOI) {
        None => Ok(Line::Empty),
        Some(stmt) => b.statement(stmt),
    }
}

/// Parse a registry default (`"1 mm"`) into an expression located in the `<builtin>` file.
pub fn parse_default(text: &str) -> Result<Expr, String> {
    let src = format!("x = {text}");
    match parse_line(0, 0, &src) {
        Ok(Line::Assign { value, indices, .. }) if indices.is_empty() => Ok(value),
        Ok(_) => Err("not an expression".into()),
        Err(d) => Err(d.message),
    }
}

/// Plain words for grammar rules (used in "expected ..." messages).
fn rule_words(rule: Rule) -> &'static str {
    use Rule::*;
    match rule {
        EOI => "the end of the line",
        expr | operand | postfix | quantity | number | string | name | call | tuple | group | list | true_lit
        | false_lit | none_lit | cmd_operand | prefix | neg | pos | not => "a value",
        cmd_arg => "an argument",
        pow | mul | div | rem | add | sub | eq | ne | le | ge | lt | gt | and | or => "an operator",
        assign_op => "`=`",
        params | word => "a name",
        index => "`[`",
        call_args => "`(`",
        unit | unit_atom | unit_name => "a unit",
        cmd_word => "a command",
        kw_then => "`then`",
        kw_if | kw_else | kw_endif | kw_loop | kw_while | kw_endloop | kw_fun | kw_endfun | kw_return | kw_include
        | kw_define | kw_global | kw_param | kw_break | kw_continue => "a statement",
        keyword => "a name",
        fun_head | endfun | return_stmt | if_head | else_if | else_stmt | endif | loop_while | loop_range | endloop
        | break_stmt | continue_stmt | include_stmt | global_stmt | param_stmt | assignment | command | call_stmt
        | statement | lvalue => "a statement",
        _ => "something else",
    }
}

fn describe_found(text: &str, pos: usize) -> String {
    let rest = &text[pos.min(text.len())..];
    match rest.chars().next() {
        None | Some('\n') | Some('\r') => "the end of the line".to_string(),
        Some(' ') | Some('\t') => "a space".to_string(),
        Some(c) if c.is_control() => format!("the control character U+{:04X}", c as u32),
        Some(c) if c.is_alphanumeric() || c == '_' => {
            let w: String =
                rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.').take(20).collect();
            format!("`{w}`")
        }
        Some(c) => format!("`{c}`"),
    }
}

fn pest_error(file: FileId, base: usize, text: &str, e: pest::error::Error<Rule>) -> Diag {
    let pos = match e.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<&str> = Vec::new();
    if let pest::error::ErrorVariant::ParsingError { positives, .. } = &e.variant {
        for r in positives {
            let w = rule_words(*r);
            if w != "something else" && !expected.contains(&w) {
                expected.push(w);
            }
        }
    }
    let found = describe_found(text, pos);
    let expected_text = match expected.len() {
        0 => String::new(),
        1 => expected[0].to_string(),
        n => format!("{} or {}", expected[..n - 1].join(", "), expected[n - 1]),
    };
    let message = if expected_text.is_empty() {
        format!("unexpected {found}")
    } else {
        format!("expected {expected_text}, found {found}")
    };
    let end = text[pos.min(text.len())..].chars().next().map(|c| pos + c.len_utf8()).unwrap_or(pos);
    let mut d = Diag::new("impact::parse::syntax", Span::new(file, base + pos, base + end), message)
        .label(if expected_text.is_empty() { "here".to_string() } else { format!("expected {expected_text}") });
    let rest = &text[pos.min(text.len())..];
    let trimmed = text.trim_start();
    if rest.starts_with('=')
        && !rest.starts_with("==")
        && pos > 0
        && !text[..pos].contains('=')
        && expected.contains(&"an operator")
    {
        d = d.help("to compare two values use `==`; `=` only assigns at the start of a line");
    } else if pos == text.len() - trimmed.len() && trimmed.starts_with(|c: char| c.is_ascii_digit()) {
        d = d.help("a line starts with a command, an assignment (`x = ...`) or a keyword such as `if` or `loop`");
    } else if rest.starts_with(['-', '+'])
        || (rest.starts_with([' ', '\t']) && text[..pos.min(text.len())].ends_with(['-', '+', '*', '/', '^']))
    {
        d = d.help(
            "write an operator either tight (`a-b`) or with spaces on both sides (`a - b`); `a -b` is two arguments",
        );
    } else if rest.starts_with(|c: char| c.is_control() || !c.is_ascii()) {
        d = d.help("scripts are plain text; this character cannot appear outside a string or comment");
    }
    d
}

struct Builder {
    file: FileId,
    base: usize,
}

/// Shunting-yard tokens: iterative, so long chains never recurse.
enum Tok {
    Operand(Expr, usize),
    Prefix(UnOp, Span),
    Infix(BinOp, Span),
}

fn infix_prec(op: BinOp) -> (u8, bool) {
    // (precedence, right-associative)
    match op {
        BinOp::Or => (1, false),
        BinOp::And => (2, false),
        BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => (4, false),
        BinOp::Add | BinOp::Sub => (5, false),
        BinOp::Mul | BinOp::Div | BinOp::Rem => (6, false),
        BinOp::Pow => (8, true),
    }
}

fn prefix_prec(op: UnOp) -> u8 {
    match op {
        UnOp::Not => 3,
        UnOp::Neg | UnOp::Pos => 7,
    }
}

impl Builder {
    fn span(&self, p: &Pair<Rule>) -> Span {
        let s = p.as_span();
        Span::new(self.file, self.base + s.start(), self.base + s.end())
    }

    fn statement(&self, p: Pair<Rule>) -> Result<Line, Diag> {
        let rule = p.as_rule();
        let mut it = p.clone().into_inner().filter(|q| !is_keyword(q.as_rule()));
        Ok(match rule {
            Rule::fun_head => {
                let n = it.next().expect("name");
                let params = match it.next() {
                    Some(ps) => ps.into_inner().map(|w| (w.as_str().to_string(), self.span(&w))).collect(),
                    None => Vec::new(),
                };
                Line::FunHead { name: n.as_str().to_string(), name_span: self.span(&n), params }
            }
            Rule::endfun => Line::EndFun,
            Rule::return_stmt => Line::Return(it.next().map(|e| self.expr(e)).transpose()?),
            Rule::if_head => Line::If(self.expr(it.next().expect("cond"))?),
            Rule::else_if => Line::ElseIf(self.expr(it.next().expect("cond"))?),
            Rule::else_stmt => Line::Else,
            Rule::endif => Line::EndIf,
            Rule::loop_while => Line::LoopWhile(self.expr(it.next().expect("cond"))?),
            Rule::loop_range => {
                let v = it.next().expect("var");
                let from = self.expr(it.next().expect("from"))?;
                let to = self.expr(it.next().expect("to"))?;
                let step = it.next().map(|e| self.expr(e)).transpose()?;
                Line::LoopRange { var: v.as_str().to_string(), var_span: self.span(&v), from, to, step }
            }
            Rule::endloop => Line::EndLoop,
            Rule::break_stmt => Line::Break,
            Rule::continue_stmt => Line::Continue,
            Rule::include_stmt => {
                let s = it.next().expect("string");
                Line::Include { path: unescape(inner_str(&s)), path_span: self.span(&s) }
            }
            Rule::global_stmt => Line::Global(it.map(|w| (w.as_str().to_string(), self.span(&w))).collect()),
            Rule::param_stmt => {
                let w = it.next().expect("name");
                let _op = it.next();
                let value = self.expr(it.next().expect("value"))?;
                Line::Param { name: w.as_str().to_string(), name_span: self.span(&w), value }
            }
            Rule::assignment => {
                let lv = it.next().expect("lvalue");
                let _op = it.next();
                let value = self.expr(it.next().expect("value"))?;
                let mut lvi = lv.into_inner();
                let w = lvi.next().expect("word");
                let indices = lvi.map(|ix| self.index(ix)).collect::<Result<Vec<_>, _>>()?;
                Line::Assign { target: w.as_str().to_string(), target_span: self.span(&w), indices, value }
            }
            Rule::call_stmt => Line::Call(self.primary(it.next().expect("call"))?),
            Rule::command => {
                let mut items = Vec::new();
                for part in it {
                    match part.as_rule() {
                        Rule::cmd_word => {
                            items.push(Expr { kind: ExprKind::Var(part.as_str().to_string()), span: self.span(&part) })
                        }
                        _ => items.push(self.expr(part)?),
                    }
                }
                Line::Command(items)
            }
            _ => unreachable!("statement rule {rule:?}"),
        })
    }

    fn index(&self, p: Pair<Rule>) -> Result<Expr, Diag> {
        self.expr(p.into_inner().next().expect("index expr"))
    }

    fn index_d(&self, p: Pair<Rule>) -> Result<(Expr, usize), Diag> {
        self.expr_d(p.into_inner().next().expect("index expr"))
    }

    fn expr(&self, p: Pair<Rule>) -> Result<Expr, Diag> {
        self.expr_d(p).map(|(e, _)| e)
    }

    /// `expr` or `cmd_arg`: operands (with their prefixes) and infix operators, flat.
    /// Returns the tree and its depth (bounded by MAX_EXPR_DEPTH, so later passes may recurse).
    fn expr_d(&self, p: Pair<Rule>) -> Result<(Expr, usize), Diag> {
        let whole = self.span(&p);
        let mut toks = Vec::new();
        for part in p.into_inner() {
            match part.as_rule() {
                Rule::operand | Rule::cmd_operand => {
                    for q in part.into_inner() {
                        match q.as_rule() {
                            Rule::prefix => {
                                let sp = self.span(&q);
                                let op = match q.into_inner().next().map(|x| x.as_rule()) {
                                    Some(Rule::neg) => UnOp::Neg,
                                    Some(Rule::pos) => UnOp::Pos,
                                    _ => UnOp::Not,
                                };
                                toks.push(Tok::Prefix(op, sp));
                            }
                            _ => {
                                let (e, d) = self.postfix(q)?;
                                toks.push(Tok::Operand(e, d));
                            }
                        }
                    }
                }
                r => {
                    let op = match r {
                        Rule::pow => BinOp::Pow,
                        Rule::mul => BinOp::Mul,
                        Rule::div => BinOp::Div,
                        Rule::rem => BinOp::Rem,
                        Rule::add => BinOp::Add,
                        Rule::sub => BinOp::Sub,
                        Rule::eq => BinOp::Eq,
                        Rule::ne => BinOp::Ne,
                        Rule::le => BinOp::Le,
                        Rule::ge => BinOp::Ge,
                        Rule::lt => BinOp::Lt,
                        Rule::gt => BinOp::Gt,
                        Rule::and => BinOp::And,
                        _ => BinOp::Or,
                    };
                    toks.push(Tok::Infix(op, self.span(&part)));
                }
            }
        }
        self.shunt(toks, whole)
    }

    fn shunt(&self, toks: Vec<Tok>, whole: Span) -> Result<(Expr, usize), Diag> {
        // Output holds (expr, depth) so depth checks never recurse.
        let mut out: Vec<(Expr, usize)> = Vec::new();
        let mut ops: Vec<Tok> = Vec::new();
        let too_deep = |span: Span| {
            Diag::new(
                "impact::parse::nesting",
                span,
                format!("this expression is nested more than {MAX_EXPR_DEPTH} levels deep"),
            )
            .label("too deep")
            .help("split it into several assignments")
        };
        let apply = |out: &mut Vec<(Expr, usize)>, t: Tok| -> Result<(), Diag> {
            match t {
                Tok::Prefix(op, sp) => {
                    let (a, d) = out.pop().expect("operand");
                    if d + 1 > MAX_EXPR_DEPTH {
                        return Err(too_deep(sp));
                    }
                    let span = sp.join(a.span);
                    out.push((Expr { kind: ExprKind::Unary(op, Box::new(a)), span }, d + 1));
                }
                Tok::Infix(op, sp) => {
                    let (b, db) = out.pop().expect("rhs");
                    let (a, da) = out.pop().expect("lhs");
                    let d = da.max(db) + 1;
                    if d > MAX_EXPR_DEPTH {
                        return Err(too_deep(sp));
                    }
                    let span = a.span.join(b.span);
                    out.push((Expr { kind: ExprKind::Binary(op, Box::new(a), Box::new(b)), span }, d));
                }
                Tok::Operand(..) => unreachable!(),
            }
            Ok(())
        };
        for t in toks {
            match t {
                Tok::Operand(e, d) => out.push((e, d)),
                Tok::Prefix(..) => ops.push(t),
                Tok::Infix(op, sp) => {
                    let (p, right) = infix_prec(op);
                    while let Some(top) = ops.last() {
                        let pop = match top {
                            Tok::Prefix(u, _) => prefix_prec(*u) >= p,
                            Tok::Infix(o, _) => {
                                let (q, _) = infix_prec(*o);
                                q > p || (q == p && !right)
                            }
                            Tok::Operand(..) => false,
                        };
                        if !pop {
                            break;
                        }
                        let t = ops.pop().expect("op");
                        apply(&mut out, t)?;
                    }
                    ops.push(Tok::Infix(op, sp));
                }
            }
        }
        while let Some(t) = ops.pop() {
            apply(&mut out, t)?;
        }
        let (mut e, d) = out.pop().expect("expression");
        e.span = e.span.join(whole);
        Ok((e, d))
    }

    fn postfix(&self, p: Pair<Rule>) -> Result<(Expr, usize), Diag> {
        let mut it = p.into_inner();
        let (mut e, mut depth) = self.primary_d(it.next().expect("primary"))?;
        for ix in it {
            let span = e.span.join(self.span(&ix));
            let (i, di) = self.index_d(ix)?;
            depth = depth.max(di) + 1;
            if depth > MAX_EXPR_DEPTH {
                return Err(Diag::new(
                    "impact::parse::nesting",
                    span,
                    format!("this expression is nested more than {MAX_EXPR_DEPTH} levels deep"),
                )
                .label("too deep"));
            }
            e = Expr { kind: ExprKind::Index(Box::new(e), Box::new(i)), span };
        }
        Ok((e, depth))
    }

    fn primary(&self, p: Pair<Rule>) -> Result<Expr, Diag> {
        self.primary_d(p).map(|(e, _)| e)
    }

    /// Children of calls, vectors and lists count towards the depth limit too.
    fn children(&self, p: Pair<Rule>, depth: &mut usize) -> Result<Vec<Expr>, Diag> {
        let span = self.span(&p);
        let mut out = Vec::new();
        for a in p.into_inner() {
            let (e, d) = self.expr_d(a)?;
            *depth = (*depth).max(d + 1);
            out.push(e);
        }
        if *depth > MAX_EXPR_DEPTH {
            return Err(Diag::new(
                "impact::parse::nesting",
                span,
                format!("this expression is nested more than {MAX_EXPR_DEPTH} levels deep"),
            )
            .label("too deep"));
        }
        Ok(out)
    }

    fn primary_d(&self, p: Pair<Rule>) -> Result<(Expr, usize), Diag> {
        let span = self.span(&p);
        let mut depth = 1;
        let kind = match p.as_rule() {
            Rule::quantity => {
                let mut it = p.into_inner();
                let num = it.next().expect("number");
                let v: f64 = num.as_str().parse().map_err(|_| {
                    Diag::new("impact::parse::syntax", span, "this is not a number").label("not a number")
                })?;
                let (si, dim, written) = match it.next() {
                    Some(u) => {
                        let unit = self.unit(&u)?;
                        let w = WrittenUnit {
                            number: v,
                            number_span: self.span(&num),
                            text: u.as_str().into(),
                            span: self.span(&u),
                        };
                        (unit.apply(v), unit.dim, Some(Box::new(w)))
                    }
                    None => (v, Dim::NONE, None),
                };
                if !si.is_finite() {
                    return Err(Diag::new(
                        "impact::parse::syntax",
                        span,
                        "this number is too large for a 64-bit float",
                    )
                    .label("overflows to infinity"));
                }
                ExprKind::Num(si, dim, written)
            }
            Rule::group => {
                let mut it = p.into_inner();
                let (inner, d) = self.tuple(it.next().expect("tuple"))?;
                let Some(u) = it.next() else {
                    return Ok((inner, d));
                };
                let unit = self.unit(&u)?;
                let unit_span = self.span(&u);
                let unit_text = u.as_str().to_string();
                let parts: Vec<&Expr> = match &inner.kind {
                    ExprKind::Vector(ps) => ps.iter().collect(),
                    _ => vec![&inner],
                };
                // A unit inside and one outside: multiplying them would silently square the
                // dimension, so it is refused with both places shown.
                if let Some(lit) = parts.iter().find_map(|p| unit_literal(p)) {
                    let what = if parts.len() == 3 { "this component" } else { "the value in parentheses" };
                    let example = if parts.len() == 3 {
                        format!("`(1, 2, 3) {unit_text}`")
                    } else {
                        format!("`(2 + 3) {unit_text}`")
                    };
                    return Err(Diag::new(
                        "impact::unit::twice",
                        lit,
                        format!(
                            "{what} already has a unit, and `{unit_text}` after the parentheses applies to it again"
                        ),
                    )
                    .label("has its own unit")
                    .note(unit_span, "applies to every component")
                    .help(format!(
                        "write the unit once: either after the parentheses, {example}, or on each value inside"
                    )));
                }
                depth = d + 1;
                if depth > MAX_EXPR_DEPTH {
                    return Err(Diag::new(
                        "impact::parse::nesting",
                        span,
                        format!("this expression is nested more than {MAX_EXPR_DEPTH} levels deep"),
                    )
                    .label("too deep"));
                }
                ExprKind::Scaled {
                    inner: Box::new(inner),
                    unit: Box::new(unit),
                    unit_text: unit_text.into_boxed_str(),
                    unit_span,
                }
            }
            Rule::string => ExprKind::Str(Arc::from(unescape(inner_str(&p)))),
            Rule::true_lit => ExprKind::Bool(true),
            Rule::false_lit => ExprKind::Bool(false),
            Rule::none_lit => ExprKind::None,
            Rule::name => ExprKind::Var(p.as_str().to_string()),
            Rule::call => {
                let mut it = p.into_inner();
                let n = it.next().expect("name");
                let args_pair = it.next().expect("args");
                let args = self.children(args_pair, &mut depth)?;
                ExprKind::Call { name: n.as_str().to_string(), name_span: self.span(&n), args }
            }
            Rule::list => ExprKind::List(self.children(p, &mut depth)?),
            r => unreachable!("primary {r:?}"),
        };
        Ok((Expr { kind, span }, depth))
    }
}

impl Builder {
    fn unit(&self, u: &Pair<Rule>) -> Result<crate::units::Unit, Diag> {
        parse_unit(u.as_str()).ok_or_else(|| {
            Diag::new("impact::parse::syntax", self.span(u), format!("unknown unit `{}`", u.as_str()))
                .label("unknown unit")
        })
    }

    /// `(e)` is `e` (grouping), `(x, y, z)` a vector; other counts are an error.
    fn tuple(&self, p: Pair<Rule>) -> Result<(Expr, usize), Diag> {
        let span = self.span(&p);
        let mut depth = 1;
        let mut parts = self.children(p, &mut depth)?;
        match parts.len() {
            1 => {
                let mut e = parts.pop().expect("one");
                e.span = span;
                Ok((e, depth - 1))
            }
            3 => {
                let z = parts.pop().expect("z");
                let y = parts.pop().expect("y");
                let x = parts.pop().expect("x");
                Ok((Expr { kind: ExprKind::Vector(Box::new([x, y, z])), span }, depth))
            }
            n => Err(Diag::new("impact::parse::vector", span, format!("a vector has 3 components, this one has {n}"))
                .label(format!("{n} components"))
                .help("write `(x, y, z)`; use `[a, b]` for a list of any length")),
        }
    }
}

/// The span of a number literal written with a unit, if `e` is one (signs allowed: `-2 mm`).
fn unit_literal(e: &Expr) -> Option<Span> {
    match &e.kind {
        ExprKind::Num(_, _, Some(_)) => Some(e.span),
        ExprKind::Unary(_, a) => unit_literal(a),
        _ => None,
    }
}

fn is_keyword(r: Rule) -> bool {
    use Rule::*;
    matches!(
        r,
        kw_if
            | kw_then
            | kw_else
            | kw_endif
            | kw_loop
            | kw_while
            | kw_endloop
            | kw_fun
            | kw_endfun
            | kw_return
            | kw_include
            | kw_define
            | kw_global
            | kw_param
            | kw_break
            | kw_continue
    )
}

fn inner_str<'a>(p: &Pair<'a, Rule>) -> &'a str {
    p.clone().into_inner().next().map(|i| i.as_str()).unwrap_or("")
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next() {
            Some('n') => out.push('\n'),
            Some('t') => out.push('\t'),
            Some(o) => out.push(o),
            None => out.push('\\'),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(s: &str) -> Line {
        parse_line(0, 0, s).unwrap_or_else(|d| panic!("{s}: {}", d.message))
    }

    fn rpn(e: &Expr) -> String {
        match &e.kind {
            ExprKind::Num(v, _, _) => format!("{v}"),
            ExprKind::Var(n) => n.clone(),
            ExprKind::Unary(op, a) => format!("({op:?} {})", rpn(a)),
            ExprKind::Binary(op, a, b) => format!("({} {} {})", rpn(a), op.symbol(), rpn(b)),
            other => format!("{other:?}"),
        }
    }

    fn assigned(s: &str) -> String {
        match line(s) {
            Line::Assign { value, .. } => rpn(&value),
            other => panic!("{other:?}"),
        }
    }

    /// Usual precedence: ^ (right-assoc) > unary minus > * / > + - > comparisons > not > and > or.
    #[test]
    fn precedence() {
        assert_eq!(assigned("x = 1 + 2 * 3"), "(1 + (2 * 3))");
        assert_eq!(assigned("x = 2 ^ 3 ^ 2"), "(2 ^ (3 ^ 2))");
        assert_eq!(assigned("x = -2 ^ 2"), "(Neg (2 ^ 2))");
        assert_eq!(assigned("x = 1 - 2 - 3"), "((1 - 2) - 3)");
        assert_eq!(assigned("x = a < b and c or d"), "(((a < b) and c) or d)");
        assert_eq!(assigned("x = not a == b"), "(Not (a == b))");
        assert_eq!(assigned("x = 2 ^ -1"), "(2 ^ (Neg 1))");
    }

    /// Units bind to the literal before them, as one tight token.
    #[test]
    fn quantities() {
        assert_eq!(assigned("x = 150 mm"), "0.15");
        assert_eq!(assigned("x = 4.84e8 kPa/m"), "484000000000");
        assert_eq!(assigned("x = 2 m * s"), "(2 * s)");
        assert!(parse_line(0, 0, "x = 5 mass").is_err());
        assert_eq!(assigned("x = 2 ms"), "0.002");
    }

    /// A unit after `)` belongs to the parenthesised item (one command item), not across a
    /// comma and not before `(`; a literal with its own unit inside is refused.
    #[test]
    fn units_after_parentheses() {
        let count = |s: &str| match line(s) {
            Line::Command(items) => items.len(),
            other => panic!("{other:?}"),
        };
        assert_eq!(count("gravity (0, 0, -9.81) m/s^2"), 2);
        assert_eq!(count("wall plane origin (0.1, 0, 0.2) m normal (0, 0, 1)"), 6);
        assert_eq!(count("print (1, 2, 3), m"), 3);
        assert_eq!(count("print (2) min(3, 4)"), 3);
        match line("x = (2 + 3) mm") {
            Line::Assign { value: Expr { kind: ExprKind::Scaled { unit, unit_text, .. }, .. }, .. } => {
                assert_eq!((unit.dim, &*unit_text), (Dim::LENGTH, "mm"));
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(parse_line(0, 0, "x = (1 m, 0, 0) m").map_err(|d| d.code), Err("impact::unit::twice"));
        assert_eq!(parse_line(0, 0, "x = (1, 2) m").map_err(|d| d.code), Err("impact::parse::vector"));
    }

    /// Commands split on spaces; `x -1` is two items but `x - 1` and `x-1` are one.
    #[test]
    fn command_items() {
        let items = |s: &str| match line(s) {
            Line::Command(items) => items.iter().map(rpn).collect::<Vec<_>>(),
            other => panic!("{other:?}"),
        };
        assert_eq!(items("material ballast kn k ks k/2"), ["material", "ballast", "kn", "k", "ks", "(k / 2)"]);
        assert_eq!(items("cmd x -1"), ["cmd", "x", "(Neg 1)"]);
        assert_eq!(items("cmd x - 1"), ["cmd", "(x - 1)"]);
        assert_eq!(items("cmd x-1"), ["cmd", "(x - 1)"]);
        assert_eq!(items("print \"a\", b"), ["print", "Str(\"a\")", "b"]);
    }
}
