//! Assembling parsed lines into blocks (`if`/`loop`/`fun` ... `end...`) and a [`Program`].

use crate::ast::Expr;
use crate::ast::{FunDef, Program, Stmt, StmtKind};
use crate::diagnostics::Diag;
use crate::parser::{Line, parse_line, split_lines};
use crate::span::{FileId, Span};
use std::sync::Arc;

/// Deepest block nesting accepted (keeps the tree, and every pass over it, shallow).
pub const MAX_BLOCK_DEPTH: usize = 64;

#[allow(clippy::large_enum_variant)] // a handful live at once, on the block stack
enum Open {
    Fun {
        name: String,
        name_span: Span,
        params: Vec<(String, Span)>,
    },
    If {
        branches: Vec<(Expr, Vec<Stmt>)>,
        cond: Option<Expr>,
        in_else: bool,
    },
    LoopWhile(Expr),
    LoopRange {
        var: String,
        var_span: Span,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
    },
    /// A block whose header line had a syntax error: it still pairs with its `end...` (so one
    /// bad header gives one diagnostic, not a cascade), and its body is dropped.
    Broken(&'static str),
}

struct Frame {
    open: Open,
    head: Span,
    body: Vec<Stmt>,
}

impl Frame {
    fn what(&self) -> (&'static str, &'static str) {
        match self.open {
            Open::Fun { .. } => ("fun", "endfun"),
            Open::If { .. } => ("if", "endif"),
            Open::LoopWhile(_) | Open::LoopRange { .. } => ("loop", "endloop"),
            Open::Broken("fun") => ("fun", "endfun"),
            Open::Broken("if") => ("if", "endif"),
            Open::Broken(_) => ("loop", "endloop"),
        }
    }
}

/// Parse a whole file into a program; syntax and block diagnostics are appended to `diags`
/// (every bad line is reported, the rest still parsed).
pub fn parse_program(file: FileId, src: &str, diags: &mut Vec<Diag>) -> Program {
    let mut stack: Vec<Frame> = Vec::new();
    let mut top: Vec<Stmt> = Vec::new();
    let mut funs: Vec<Arc<FunDef>> = Vec::new();
    let mut depth_reported = false;
    // Blocks past MAX_BLOCK_DEPTH are only counted (for balance); their lines are dropped.
    let mut skipped = 0usize;
    let mut recovered: Vec<String> = Vec::new();
    for (ll, ok) in split_lines(file, src, diags) {
        let text = &src[ll.start..ll.end];
        if !ok {
            recover(text, &mut stack, &mut recovered, &mut skipped);
            continue;
        }
        let line = match parse_line(file, ll.start, text) {
            Ok(l) => l,
            Err(d) => {
                diags.push(d);
                recover(text, &mut stack, &mut recovered, &mut skipped);
                continue;
            }
        };
        if skipped > 0 {
            match line {
                Line::FunHead { .. } | Line::If(_) | Line::LoopWhile(_) | Line::LoopRange { .. } => skipped += 1,
                Line::EndFun | Line::EndIf | Line::EndLoop => skipped -= 1,
                _ => {}
            }
            continue;
        }
        let lead = text.len() - text.trim_start().len();
        let code_end = text.find(';').unwrap_or(text.len());
        let code_end = lead.max(text[..code_end].trim_end().len());
        let span = Span::new(file, ll.start + lead, ll.start + code_end);
        let in_fun = stack.iter().any(|f| matches!(f.open, Open::Fun { .. } | Open::Broken("fun")));
        let in_loop = stack
            .iter()
            .rev()
            .take_while(|f| !matches!(f.open, Open::Fun { .. } | Open::Broken("fun")))
            .any(|f| matches!(f.open, Open::LoopWhile(_) | Open::LoopRange { .. } | Open::Broken("loop")));
        let mut push = |stack: &mut Vec<Frame>, open: Open, diags: &mut Vec<Diag>, reported: &mut bool| {
            if stack.len() >= MAX_BLOCK_DEPTH {
                if !*reported {
                    *reported = true;
                    diags.push(
                        Diag::new(
                            "impact::parse::nesting",
                            span,
                            format!("blocks are nested more than {MAX_BLOCK_DEPTH} deep"),
                        )
                        .label("too deep")
                        .help("move the inner part into a function"),
                    );
                }
                skipped += 1;
                return;
            }
            stack.push(Frame { open, head: span, body: Vec::new() });
        };
        let stmt = |kind| Stmt { kind, span };
        let simple: Option<Stmt> = match line {
            Line::Empty => None,
            Line::FunHead { name, name_span, params } => {
                if !stack.is_empty() {
                    diags.push(
                        Diag::new(
                            "impact::parse::misplaced",
                            span,
                            "a function can only be defined at the top level of a file",
                        )
                        .label("inside another block")
                        .note(stack[stack.len() - 1].head, "this block is still open"),
                    );
                }
                push(&mut stack, Open::Fun { name, name_span, params }, diags, &mut depth_reported);
                None
            }
            Line::If(c) => {
                push(
                    &mut stack,
                    Open::If { branches: Vec::new(), cond: Some(c), in_else: false },
                    diags,
                    &mut depth_reported,
                );
                None
            }
            Line::LoopWhile(c) => {
                push(&mut stack, Open::LoopWhile(c), diags, &mut depth_reported);
                None
            }
            Line::LoopRange { var, var_span, from, to, step } => {
                push(&mut stack, Open::LoopRange { var, var_span, from, to, step }, diags, &mut depth_reported);
                None
            }
            Line::ElseIf(c) => {
                else_branch(&mut stack, Some(c), span, diags);
                None
            }
            Line::Else => {
                else_branch(&mut stack, None, span, diags);
                None
            }
            Line::EndIf | Line::EndLoop | Line::EndFun => {
                let want = match line {
                    Line::EndIf => "if",
                    Line::EndLoop => "loop",
                    _ => "fun",
                };
                let end_word = &text[lead..code_end];
                match stack.last() {
                    None => {
                        diags.push(
                            Diag::new("impact::parse::block", span, format!("`{end_word}` without an open `{want}`"))
                                .label("nothing to close here".to_string())
                                .help(format!("remove it, or add the missing `{want}` above")),
                        );
                        None
                    }
                    Some(f) if f.what().0 != want => {
                        let (open_word, close_word) = f.what();
                        diags.push(
                            Diag::new(
                                "impact::parse::block",
                                span,
                                format!(
                                    "`{end_word}` closes a `{want}`, but the innermost open block is {}",
                                    article(open_word)
                                ),
                            )
                            .label(format!("expected `{close_word}` first"))
                            .note(f.head, format!("this `{open_word}` is still open")),
                        );
                        None
                    }
                    Some(_) => {
                        let f = stack.pop().expect("frame");
                        close(f, &mut stack, &mut top, &mut funs)
                    }
                }
            }
            Line::Return(e) => {
                if !in_fun {
                    diags.push(
                        Diag::new("impact::parse::misplaced", span, "`return` outside a function")
                            .label("not inside `fun ... endfun`"),
                    );
                }
                Some(stmt(StmtKind::Return(e)))
            }
            Line::Break | Line::Continue => {
                let is_break = matches!(line, Line::Break);
                if !in_loop {
                    let w = if is_break { "break" } else { "continue" };
                    diags.push(
                        Diag::new("impact::parse::misplaced", span, format!("`{w}` outside a loop"))
                            .label("not inside `loop ... endloop`"),
                    );
                }
                Some(stmt(if is_break { StmtKind::Break } else { StmtKind::Continue }))
            }
            Line::Include { path, path_span } => {
                if !stack.is_empty() {
                    diags.push(
                        Diag::new(
                            "impact::parse::misplaced",
                            span,
                            "`include` can only be used at the top level of a file",
                        )
                        .label("inside a block"),
                    );
                }
                Some(stmt(StmtKind::Include { path, path_span, file: None }))
            }
            // Inside a function: assignments go to the globals. At the top level: globals that
            // come from outside the program (a restored model), known to the static check.
            Line::Global(names) => Some(stmt(StmtKind::Global(names))),
            Line::Param { name, name_span, value } => {
                if stack.iter().any(|f| matches!(f.open, Open::Fun { .. } | Open::Broken("fun"))) {
                    diags.push(
                        Diag::new("impact::parse::misplaced", span, "`param` can only be used outside functions")
                            .label("inside a function")
                            .help("declare the parameter at the top of the script; functions read it as a global"),
                    );
                }
                Some(stmt(StmtKind::Param { name, name_span, value }))
            }
            Line::Assign { target, target_span, indices, value } => {
                Some(stmt(StmtKind::Assign { target, target_span, indices, value }))
            }
            Line::Command(items) => Some(stmt(StmtKind::Command { items })),
            Line::Call(e) => Some(stmt(StmtKind::Expr(e))),
        };
        if let Some(s) = simple {
            match stack.last_mut() {
                Some(f) => f.body.push(s),
                None => top.push(s),
            }
        }
    }
    // Unclosed blocks: one diagnostic at the innermost, naming how many are open (as for
    // brackets), so deep unclosed nesting cannot flood the report.
    let open: Vec<Span> = stack.iter().filter(|f| !matches!(f.open, Open::Broken(_))).map(|f| f.head).collect();
    if let Some(f) = stack.iter().rev().find(|f| !matches!(f.open, Open::Broken(_))) {
        let (open_word, close_word) = f.what();
        let d = if open.len() == 1 {
            Diag::new("impact::parse::block", f.head, format!("this `{open_word}` is never closed"))
                .label("opened here")
                .help(format!("add `{close_word}` after its last line"))
        } else {
            Diag::new(
                "impact::parse::block",
                f.head,
                format!("{} blocks are never closed; the innermost is this `{open_word}`", open.len()),
            )
            .label("opened here")
            .note(open[0], "the outermost open block")
            .help(format!("add `{close_word}` after its last line, then close each enclosing block"))
        };
        diags.push(d);
    }
    while let Some(f) = stack.pop() {
        if matches!(f.open, Open::Broken(_)) {
            continue;
        }
        close(f, &mut stack, &mut top, &mut funs);
    }
    Program { file, stmts: top, funs, recovered }
}

/// After a syntax error: keep block structure and assigned names so that one bad line gives
/// one diagnostic.
fn recover(text: &str, stack: &mut Vec<Frame>, recovered: &mut Vec<String>, skipped: &mut usize) {
    let t = text.trim_start();
    let first: String = t.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    let rest = t[first.len()..].trim_start();
    let opener = match first.as_str() {
        "fun" => Some("fun"),
        "if" => Some("if"),
        "loop" => Some("loop"),
        _ => None,
    };
    if let Some(kind) = opener {
        if kind == "loop" {
            let var: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            if !var.is_empty() && var != "while" {
                recovered.push(var);
            }
        }
        if *skipped > 0 || stack.len() >= MAX_BLOCK_DEPTH {
            *skipped += 1;
        } else {
            stack.push(Frame { open: Open::Broken(kind), head: Span::default(), body: Vec::new() });
        }
        return;
    }
    let (name, rest) = if first == "define" {
        let r = rest;
        let n: String = r.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        let after = r[n.len()..].trim_start().to_string();
        (n, after)
    } else {
        (first, rest.to_string())
    };
    if !name.is_empty() && rest.starts_with('=') && !rest.starts_with("==") {
        recovered.push(name);
    }
}

fn else_branch(stack: &mut [Frame], cond: Option<Expr>, span: Span, diags: &mut Vec<Diag>) {
    let word = if cond.is_some() { "else if" } else { "else" };
    match stack.last_mut() {
        Some(Frame { open: Open::If { branches, cond: c, in_else }, body, .. }) => {
            if *in_else {
                diags.push(
                    Diag::new("impact::parse::block", span, format!("`{word}` after `else`"))
                        .label("the `else` branch must come last"),
                );
                return;
            }
            if let Some(prev) = c.take() {
                branches.push((prev, std::mem::take(body)));
            }
            match cond {
                Some(nc) => *c = Some(nc),
                None => *in_else = true,
            }
        }
        Some(Frame { open: Open::Broken("if"), .. }) => {}
        Some(f) => {
            let (o, close) = f.what();
            diags.push(
                Diag::new("impact::parse::block", span, format!("`{word}` inside {} block, not an `if`", article(o)))
                    .label("no `if` to continue")
                    .note(f.head, format!("close this `{o}` with `{close}` first")),
            );
        }
        None => diags.push(
            Diag::new("impact::parse::block", span, format!("`{word}` without an open `if`"))
                .label("no `if` to continue"),
        ),
    }
}

fn close(f: Frame, stack: &mut [Frame], top: &mut Vec<Stmt>, funs: &mut Vec<Arc<FunDef>>) -> Option<Stmt> {
    let span = f.head;
    let kind = match f.open {
        Open::Fun { name, name_span, params } => {
            funs.push(Arc::new(FunDef { name, name_span, params, body: f.body, span }));
            return None;
        }
        Open::If { mut branches, cond, in_else } => {
            let mut otherwise = None;
            match (cond, in_else) {
                (Some(c), false) => branches.push((c, f.body)),
                (_, true) => otherwise = Some(f.body),
                (None, false) => {}
            }
            StmtKind::If { branches, otherwise }
        }
        Open::LoopWhile(cond) => StmtKind::LoopWhile { cond, body: f.body },
        Open::LoopRange { var, var_span, from, to, step } => {
            StmtKind::LoopRange { var, var_span, from, to, step, body: f.body }
        }
        Open::Broken(_) => return None,
    };
    let s = Stmt { kind, span };
    match stack.last_mut() {
        Some(p) => p.body.push(s),
        None => top.push(s),
    }
    None
}

fn article(word: &str) -> String {
    if word == "if" { "an `if`".into() } else { format!("a `{word}`") }
}
