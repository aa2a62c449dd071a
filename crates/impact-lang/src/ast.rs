//! The spanned syntax tree of a script: expressions, statements, functions.

use crate::span::{FileId, Span};
use crate::units::{Dim, Unit};
use std::sync::Arc;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Pos,
    Not,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Pow,
    Mul,
    Div,
    Rem,
    Add,
    Sub,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Or,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Pow => "^",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Rem => "%",
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::And => "and",
            BinOp::Or => "or",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A literal already converted to SI: `150 mm` is `Num(0.15, LENGTH, Some(..))`. The last
    /// field is the unit as written, if any (`0 rad` has one, `0` has none: only a bare literal
    /// zero counts as zero in every unit for command arguments).
    Num(f64, Dim, Option<Box<WrittenUnit>>),
    Str(Arc<str>),
    Bool(bool),
    None,
    /// A variable (or, in commands, a bare word; or a zero-argument host function).
    Var(String),
    Call {
        name: String,
        name_span: Span,
        args: Vec<Expr>,
    },
    Vector(Box<[Expr; 3]>),
    /// `(x, y, z) unit` or `(e) unit`: the unit applies to every component of `inner` (a
    /// `Vector`, or the grouped expression), each of which must be a pure number.
    /// (Boxed fields keep `Expr` as small as it was without this variant.)
    Scaled {
        inner: Box<Expr>,
        unit: Box<Unit>,
        unit_text: Box<str>,
        unit_span: Span,
    },
    List(Vec<Expr>),
    Index(Box<Expr>, Box<Expr>),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
}

/// The unit token written after a number literal, kept so that a command line can read the
/// word as the next argument's key instead (`friction 0.5 ks 5e7 N/m`, see `bind.rs`).
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenUnit {
    /// The literal's value without the unit.
    pub number: f64,
    /// Where the number alone is.
    pub number_span: Span,
    /// The unit as written (`ks`).
    pub text: Box<str>,
    pub span: Span,
}

impl Expr {
    /// The bare word if this expression is one (a command keyword, key, flag or name).
    pub fn as_word(&self) -> Option<&str> {
        match &self.kind {
            ExprKind::Var(n) => Some(n),
            _ => None,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum StmtKind {
    /// `x = e`, `define x = e`, `xs[i] = e`.
    Assign {
        target: String,
        target_span: Span,
        indices: Vec<Expr>,
        value: Expr,
    },
    /// `word item item ...`: resolved against the registry by the checker/interpreter.
    Command {
        items: Vec<Expr>,
    },
    If {
        branches: Vec<(Expr, Vec<Stmt>)>,
        otherwise: Option<Vec<Stmt>>,
    },
    LoopRange {
        var: String,
        var_span: Span,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
        body: Vec<Stmt>,
    },
    LoopWhile {
        cond: Expr,
        body: Vec<Stmt>,
    },
    Break,
    Continue,
    Return(Option<Expr>),
    /// `include "path"`; `file` is filled in by the loader when the file could be read.
    Include {
        path: String,
        path_span: Span,
        file: Option<FileId>,
    },
    Global(Vec<(String, Span)>),
    /// `param name = e` (top level only): assigns `e` unless the run was given the value
    /// (`impact run --set name=...`, [`crate::Interpreter::set_param`]).
    Param {
        name: String,
        name_span: Span,
        value: Expr,
    },
    /// A function call run for its effect.
    Expr(Expr),
}

/// `fun name(a, b) ... endfun`.
#[derive(Debug, Clone, PartialEq)]
pub struct FunDef {
    pub name: String,
    pub name_span: Span,
    pub params: Vec<(String, Span)>,
    pub body: Vec<Stmt>,
    /// The header line.
    pub span: Span,
}

/// One parsed file: its top-level statements and its functions (hoisted).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Program {
    pub file: FileId,
    pub stmts: Vec<Stmt>,
    pub funs: Vec<Arc<FunDef>>,
    /// Names assigned on lines that failed to parse (so they are not reported as unknown).
    pub recovered: Vec<String>,
}
