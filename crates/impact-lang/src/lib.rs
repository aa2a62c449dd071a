//! The `.impact` scripting language: grammar, units, static checks, diagnostics, interpreter.
//!
//! Entry points: build a [`Registry`] (language commands included), add the host's commands,
//! functions and events, then [`check_file`] (the static pass) or [`Interpreter::run_file`].

// Errors are cold paths and carry message, label, help and span as plain public fields; boxing
// them would only complicate host code that builds them.
#![allow(clippy::result_large_err)]

pub mod ast;
pub mod bind;
pub mod block;
pub mod check;
pub mod diagnostics;
pub mod interp;
pub mod loader;
pub mod parser;
pub mod registry;
pub mod span;
pub mod units;
pub mod value;

pub use check::{MAX_DIAGNOSTICS, check_bytes, check_bytes_here, check_file, check_source};
pub use diagnostics::{CODES, Diagnostic};
pub use interp::{Interpreter, MAX_CALL_DEPTH, SharedBuffer};
pub use registry::{
    ArgKind, ArgSpec, ArgValue, Args, CommandFn, CommandSpec, DeferredExpr, EventSpec, FunctionSpec, HostFn, ParamSpec,
    Registry, RuntimeError, ScriptError,
};
pub use span::{SourceMap, Span};
pub use units::{Dim, Unit, parse_unit, unit_table};
pub use value::Value;
