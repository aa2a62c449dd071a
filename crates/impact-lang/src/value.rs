//! Runtime values, their display, arithmetic with dimension checks, and the built-in functions.

use crate::ast::{BinOp, UnOp};
use crate::units::{Dim, Unit};
use std::fmt;
use std::rc::Rc;

/// A script value. Numbers and vectors are in SI units with their dimension.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub enum Value {
    Num(f64, Dim),
    Bool(bool),
    Str(Rc<str>),
    Vec3([f64; 3], Dim),
    /// Lists have value semantics (assignment copies); indices are 1-based as FISH arrays.
    List(Rc<Vec<Value>>),
    None,
}

impl Value {
    /// A dimensionless number.
    pub fn scalar(v: f64) -> Value {
        Value::Num(v, Dim::NONE)
    }
    pub fn num(v: f64, dim: Dim) -> Value {
        Value::Num(v, dim)
    }
    pub fn str(s: &str) -> Value {
        Value::Str(Rc::from(s))
    }
    pub fn list(v: Vec<Value>) -> Value {
        Value::List(Rc::new(v))
    }
    /// The number in SI units, if this is a number.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Num(v, _) => Some(*v),
            _ => None,
        }
    }
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::Str(s) => Some(s),
            _ => None,
        }
    }
    pub fn as_bool(&self) -> Option<bool> {
        match self {
            Value::Bool(b) => Some(*b),
            _ => None,
        }
    }
    /// Short kind name with dimension for messages: "a length [m]", "a string", ...
    pub fn describe(&self) -> String {
        match self {
            Value::Num(_, d) => d.describe(),
            Value::Bool(_) => "a boolean".into(),
            Value::Str(_) => "a string".into(),
            Value::Vec3(_, d) if d.is_none() => "a vector".into(),
            Value::Vec3(_, d) => format!("a vector of {}", strip_article(&d.describe())),
            Value::List(_) => "a list".into(),
            Value::None => "`none`".into(),
        }
    }
}

fn strip_article(s: &str) -> &str {
    s.strip_prefix("an ").or_else(|| s.strip_prefix("a ")).unwrap_or(s)
}

/// Numbers print with 6 significant digits (deterministic, readable), then their SI unit.
pub fn fmt_number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    if v.fract() == 0.0 && v.abs() < 1e15 {
        return format!("{v:.0}");
    }
    let exp = v.abs().log10().floor() as i32;
    if (-4..15).contains(&exp) {
        let decimals = (5 - exp).max(0) as usize;
        let s = format!("{v:.decimals$}");

        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    } else {
        let s = format!("{v:.5e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
        format!("{m}e{e}")
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Num(v, d) if d.is_none() => write!(f, "{}", fmt_number(*v)),
            Value::Num(v, d) => write!(f, "{} {}", fmt_number(*v), d.unit_symbol()),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Str(s) => write!(f, "{s}"),
            Value::Vec3(v, d) => {
                write!(f, "({}, {}, {})", fmt_number(v[0]), fmt_number(v[1]), fmt_number(v[2]))?;
                if !d.is_none() {
                    write!(f, " {}", d.unit_symbol())?;
                }
                Ok(())
            }
            Value::List(items) => {
                write!(f, "[")?;
                for (i, it) in items.iter().enumerate() {
                    if i > 0 {
                        write!(f, ", ")?;
                    }
                    match it {
                        Value::Str(s) => write!(f, "\"{s}\"")?,
                        other => write!(f, "{other}")?,
                    }
                }
                write!(f, "]")
            }
            Value::None => write!(f, "none"),
        }
    }
}

/// An error from an operation, before it is located (the caller adds the span).
#[derive(Debug, Clone, PartialEq)]
pub struct OpError {
    pub code: &'static str,
    pub message: String,
    pub label: String,
    pub help: Option<String>,
}

impl OpError {
    pub fn new(code: &'static str, message: impl Into<String>, label: impl Into<String>) -> Self {
        OpError { code, message: message.into(), label: label.into(), help: None }
    }
    pub fn help(mut self, h: impl Into<String>) -> Self {
        self.help = Some(h.into());
        self
    }
    /// True for errors that depend only on kinds and dimensions, not on magnitudes (the ones
    /// the static pass may report from a value's shape alone).
    pub fn is_structural(&self) -> bool {
        self.code.starts_with("impact::unit::")
            || self.code.starts_with("impact::type::")
            || self.code == "impact::arg::count"
    }
}

fn type_err(op: &str, a: &Value, b: &Value) -> OpError {
    OpError::new(
        "impact::type::mismatch",
        format!("cannot apply `{op}` to {} and {}", a.describe(), b.describe()),
        format!("`{op}` needs numbers or vectors here"),
    )
}

fn overflow() -> OpError {
    OpError::new("impact::unit::mismatch", "the resulting dimension has an exponent beyond ±127", "dimension overflow")
}

fn dims_must_match(op: &str, da: Dim, db: Dim) -> Result<(), OpError> {
    if da == db {
        return Ok(());
    }
    Err(OpError::new(
        "impact::unit::mismatch",
        format!(
            "cannot {} {} and {}",
            if op == "+" {
                "add"
            } else if op == "-" {
                "subtract"
            } else {
                "compare"
            },
            da.describe(),
            db.describe()
        ),
        format!("{} {op} {}", da, db),
    )
    .help("both sides must have the same dimension; check the units of the literals and variables"))
}

pub fn unary(op: UnOp, a: &Value) -> Result<Value, OpError> {
    match (op, a) {
        (UnOp::Neg, Value::Num(v, d)) => Ok(Value::Num(-v, *d)),
        (UnOp::Neg, Value::Vec3(v, d)) => Ok(Value::Vec3(v.map(|x| -x), *d)),
        (UnOp::Pos, Value::Num(..) | Value::Vec3(..)) => Ok(a.clone()),
        (UnOp::Not, Value::Bool(b)) => Ok(Value::Bool(!b)),
        (UnOp::Not, _) => Err(OpError::new(
            "impact::type::mismatch",
            format!("`not` needs a boolean, got {}", a.describe()),
            "not a boolean",
        )),
        _ => Err(OpError::new("impact::type::mismatch", format!("cannot negate {}", a.describe()), "not a number")),
    }
}

fn check_finite(v: f64) -> Result<f64, OpError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(OpError::new("impact::math::domain", "the result is not a finite number", "overflow or undefined"))
    }
}

/// One component under a unit written after parentheses (`(0, 0, -9.81) m/s^2`): it must be a
/// pure number, and is converted exactly as a literal written in that unit would be.
pub fn unit_component(v: &Value, unit: &Unit, unit_text: &str) -> Result<f64, OpError> {
    match v {
        Value::Num(x, d) if d.is_none() => check_finite(unit.apply(*x)),
        Value::Num(_, d) => Err(OpError::new(
            "impact::unit::twice",
            format!(
                "this is already {}, and `{unit_text}` after the parentheses would apply a second unit",
                d.describe()
            ),
            "already has a unit",
        )
        .help(format!(
            "inside `(...) {unit_text}` write pure numbers only, or drop `{unit_text}` and keep the units inside"
        ))),
        other => Err(OpError::new(
            "impact::type::mismatch",
            format!("a unit after parentheses applies to numbers, got {}", other.describe()),
            "not a number",
        )),
    }
}

/// Binary operators. `and`/`or` are handled by the caller (short-circuit) but work here too.
pub fn binary(op: BinOp, a: &Value, b: &Value) -> Result<Value, OpError> {
    use Value::*;
    let sym = op.symbol();
    match op {
        BinOp::And | BinOp::Or => match (a, b) {
            (Bool(x), Bool(y)) => Ok(Bool(if op == BinOp::And { *x && *y } else { *x || *y })),
            _ => Err(OpError::new(
                "impact::type::mismatch",
                format!("`{sym}` needs booleans, got {} and {}", a.describe(), b.describe()),
                "not booleans",
            )),
        },
        BinOp::Eq | BinOp::Ne => {
            let eq = match (a, b) {
                (Num(x, dx), Num(y, dy)) => {
                    dims_must_match("==", *dx, *dy)?;
                    x == y
                }
                (Vec3(x, dx), Vec3(y, dy)) => {
                    dims_must_match("==", *dx, *dy)?;
                    x == y
                }
                (Bool(x), Bool(y)) => x == y,
                (Str(x), Str(y)) => x == y,
                (None, None) => true,
                (List(x), List(y)) => x == y,
                _ => false,
            };
            Ok(Bool(if op == BinOp::Eq { eq } else { !eq }))
        }
        BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => match (a, b) {
            (Num(x, dx), Num(y, dy)) => {
                dims_must_match(sym, *dx, *dy)?;
                Ok(Bool(match op {
                    BinOp::Lt => x < y,
                    BinOp::Le => x <= y,
                    BinOp::Gt => x > y,
                    _ => x >= y,
                }))
            }
            (Str(x), Str(y)) => Ok(Bool(match op {
                BinOp::Lt => x < y,
                BinOp::Le => x <= y,
                BinOp::Gt => x > y,
                _ => x >= y,
            })),
            _ => Err(type_err(sym, a, b)),
        },
        BinOp::Add | BinOp::Sub => match (a, b) {
            (Num(x, dx), Num(y, dy)) => {
                dims_must_match(sym, *dx, *dy)?;
                Ok(Num(check_finite(if op == BinOp::Add { x + y } else { x - y })?, *dx))
            }
            (Vec3(x, dx), Vec3(y, dy)) => {
                dims_must_match(sym, *dx, *dy)?;
                let s = if op == BinOp::Add { 1.0 } else { -1.0 };
                Ok(Vec3([x[0] + s * y[0], x[1] + s * y[1], x[2] + s * y[2]], *dx))
            }
            (Str(x), Str(y)) if op == BinOp::Add => Ok(Value::Str(Rc::from(format!("{x}{y}")))),
            (Str(x), y) if op == BinOp::Add && !matches!(y, List(_)) => Ok(Value::Str(Rc::from(format!("{x}{y}")))),
            (List(x), List(y)) if op == BinOp::Add => {
                let mut v = (**x).clone();
                v.extend(y.iter().cloned());
                Ok(Value::list(v))
            }
            _ => Err(type_err(sym, a, b)),
        },
        BinOp::Mul => match (a, b) {
            (Num(x, dx), Num(y, dy)) => Ok(Num(check_finite(x * y)?, dx.mul(*dy).ok_or_else(overflow)?)),
            (Num(s, ds), Vec3(v, dv)) | (Vec3(v, dv), Num(s, ds)) => {
                Ok(Vec3(v.map(|c| c * s), dv.mul(*ds).ok_or_else(overflow)?))
            }
            _ => Err(type_err(sym, a, b)),
        },
        BinOp::Div | BinOp::Rem => match (a, b) {
            (Num(x, dx), Num(y, dy)) => {
                if *y == 0.0 {
                    return Err(OpError::new("impact::math::division_by_zero", "division by zero", "this is zero")
                        .help("guard the division with an `if`"));
                }
                if op == BinOp::Rem {
                    dims_must_match("%", *dx, *dy).map_err(|_| {
                        OpError::new(
                            "impact::unit::mismatch",
                            format!(
                                "`%` needs two values of the same dimension, got {} and {}",
                                dx.describe(),
                                dy.describe()
                            ),
                            "different dimensions",
                        )
                    })?;
                    return Ok(Num(x.rem_euclid(*y), *dx));
                }
                Ok(Num(check_finite(x / y)?, dx.div(*dy).ok_or_else(overflow)?))
            }
            (Vec3(v, dv), Num(s, ds)) if op == BinOp::Div => {
                if *s == 0.0 {
                    return Err(OpError::new("impact::math::division_by_zero", "division by zero", "this is zero"));
                }
                Ok(Vec3(v.map(|c| c / s), dv.div(*ds).ok_or_else(overflow)?))
            }
            _ => Err(type_err(sym, a, b)),
        },
        BinOp::Pow => match (a, b) {
            (Num(x, dx), Num(y, dy)) => {
                if !dy.is_none() {
                    return Err(OpError::new(
                        "impact::unit::not_dimensionless",
                        format!("an exponent must be a pure number, got {}", dy.describe()),
                        "exponent has a dimension",
                    ));
                }
                if dx.is_none() {
                    return Ok(Num(check_finite(x.powf(*y))?, Dim::NONE));
                }
                if y.fract() != 0.0 || y.abs() > 127.0 {
                    if y.fract() == 0.5 {
                        let twice = (*y * 2.0) as i32;
                        let sq = dx.sqrt().ok_or_else(|| odd_root(*dx))?;
                        return Ok(Num(check_finite(x.powf(*y))?, sq.powi(twice).ok_or_else(overflow)?));
                    }
                    return Err(OpError::new(
                        "impact::unit::not_dimensionless",
                        format!(
                            "{} can only be raised to a whole (or half) power, not {}",
                            dx.describe(),
                            crate::value::fmt_number(*y)
                        ),
                        "non-integer power of a dimension",
                    ));
                }
                Ok(Num(check_finite(x.powi(*y as i32))?, dx.powi(*y as i32).ok_or_else(overflow)?))
            }
            _ => Err(type_err(sym, a, b)),
        },
    }
}

fn odd_root(d: Dim) -> OpError {
    OpError::new(
        "impact::unit::odd_root",
        format!("cannot take the square root of {}: its dimension would have a fractional exponent", d.describe()),
        format!("[{}] has an odd exponent", d.base_formula()),
    )
    .help("only dimensions with even exponents (m^2, m^2/s^2, ...) have square roots")
}

/// Built-in functions: (name, min args, max args, doc). `pi` may also be written without `()`.
pub const BUILTINS: &[(&str, usize, usize, &str)] = &[
    ("sqrt", 1, 1, "square root; halves the dimension's exponents"),
    ("exp", 1, 1, "e^x, x dimensionless"),
    ("ln", 1, 1, "natural logarithm, x > 0 dimensionless"),
    ("log10", 1, 1, "base-10 logarithm, x > 0 dimensionless"),
    ("sin", 1, 1, "sine of an angle in rad (write `30 deg` for degrees)"),
    ("cos", 1, 1, "cosine"),
    ("tan", 1, 1, "tangent"),
    ("asin", 1, 1, "arc sine, in rad"),
    ("acos", 1, 1, "arc cosine, in rad"),
    ("atan", 1, 1, "arc tangent, in rad"),
    ("atan2", 2, 2, "atan2(y, x) in rad; y and x of the same dimension"),
    ("abs", 1, 1, "absolute value (keeps the dimension)"),
    ("min", 1, usize::MAX, "smallest of its arguments (same dimension), or of one list"),
    ("max", 1, usize::MAX, "largest of its arguments (same dimension), or of one list"),
    ("floor", 1, 1, "round down (keeps the dimension)"),
    ("ceil", 1, 1, "round up"),
    ("round", 1, 1, "round to nearest, halves away from zero"),
    ("pi", 0, 0, "3.14159..."),
    ("len", 1, 1, "number of items of a list, or characters of a string"),
    ("dot", 2, 2, "dot product of two vectors"),
    ("cross", 2, 2, "cross product of two vectors"),
    ("norm", 1, 1, "length of a vector"),
    ("mag", 1, 1, "magnitude: length of a vector, or absolute value of a number"),
    ("x", 1, 1, "x component of a vector"),
    ("y", 1, 1, "y component of a vector"),
    ("z", 1, 1, "z component of a vector"),
    ("vec", 3, 3, "vec(x, y, z): a vector from three numbers of one dimension"),
    ("str", 1, 1, "a value as text"),
    ("num", 1, 1, "the SI number of a quantity, without its dimension"),
];

pub fn is_builtin(name: &str) -> bool {
    BUILTINS.iter().any(|b| b.0 == name)
}

fn need_pure(name: &str, v: &Value) -> Result<f64, OpError> {
    match v {
        Value::Num(x, d) if d.is_none() => Ok(*x),
        Value::Num(_, d) => Err(OpError::new(
            "impact::unit::not_dimensionless",
            format!("`{name}` needs a pure number, got {}", d.describe()),
            "has a dimension",
        )
        .help("divide by a unit to make it dimensionless, e.g. `t / (1 s)`")),
        other => Err(OpError::new(
            "impact::type::mismatch",
            format!("`{name}` needs a number, got {}", other.describe()),
            "not a number",
        )),
    }
}

fn need_num(name: &str, v: &Value) -> Result<(f64, Dim), OpError> {
    match v {
        Value::Num(x, d) => Ok((*x, *d)),
        other => Err(OpError::new(
            "impact::type::mismatch",
            format!("`{name}` needs a number, got {}", other.describe()),
            "not a number",
        )),
    }
}

fn need_vec(name: &str, v: &Value) -> Result<([f64; 3], Dim), OpError> {
    match v {
        Value::Vec3(x, d) => Ok((*x, *d)),
        other => Err(OpError::new(
            "impact::type::mismatch",
            format!("`{name}` needs a vector, got {}", other.describe()),
            "not a vector",
        )),
    }
}

fn domain(name: &str, x: f64) -> OpError {
    OpError::new("impact::math::domain", format!("`{name}` is undefined for {}", fmt_number(x)), "outside the domain")
}

/// Call a built-in (the arity was checked by the caller against [`BUILTINS`]).
pub fn call_builtin(name: &str, args: &[Value]) -> Result<Value, OpError> {
    use Value::Num;
    let a = args.first().unwrap_or(&Value::None);
    let pure =
        |f: fn(f64) -> f64| -> Result<Value, OpError> { Ok(Value::scalar(check_finite(f(need_pure(name, a)?))?)) };
    match name {
        "sqrt" => {
            let (x, d) = need_num(name, a)?;
            let d2 = d.sqrt().ok_or_else(|| odd_root(d))?;
            if x < 0.0 {
                return Err(domain(name, x).help("sqrt needs a value >= 0"));
            }
            Ok(Num(x.sqrt(), d2))
        }
        "exp" => pure(f64::exp),
        "ln" | "log10" => {
            let x = need_pure(name, a)?;
            if x <= 0.0 {
                return Err(domain(name, x).help("logarithms need a value > 0"));
            }
            Ok(Value::scalar(if name == "ln" { x.ln() } else { x.log10() }))
        }
        "sin" => pure(f64::sin),
        "cos" => pure(f64::cos),
        "tan" => pure(f64::tan),
        "atan" => pure(f64::atan),
        "asin" | "acos" => {
            let x = need_pure(name, a)?;
            if !(-1.0..=1.0).contains(&x) {
                return Err(domain(name, x).help("the argument must lie in [-1, 1]"));
            }
            Ok(Value::scalar(if name == "asin" { x.asin() } else { x.acos() }))
        }
        "atan2" => {
            let (y, dy) = need_num(name, a)?;
            let (x, dx) = need_num(name, &args[1])?;
            dims_must_match("atan2", dy, dx)?;
            Ok(Value::scalar(y.atan2(x)))
        }
        "abs" | "floor" | "ceil" | "round" => {
            let (x, d) = need_num(name, a)?;
            Ok(Num(
                match name {
                    "abs" => x.abs(),
                    "floor" => x.floor(),
                    "ceil" => x.ceil(),
                    _ => x.round(),
                },
                d,
            ))
        }
        "min" | "max" => {
            let items: Vec<Value> = match (args.len(), a) {
                (1, Value::List(l)) => (**l).clone(),
                _ => args.to_vec(),
            };
            let mut best: Option<(f64, Dim)> = None;
            for it in &items {
                let (x, d) = need_num(name, it)?;
                best = Some(match best {
                    None => (x, d),
                    Some((b, bd)) => {
                        dims_must_match("==", bd, d).map_err(|_| {
                            OpError::new(
                                "impact::unit::mismatch",
                                format!(
                                    "`{name}` needs values of one dimension, got {} and {}",
                                    bd.describe(),
                                    d.describe()
                                ),
                                "different dimensions",
                            )
                        })?;
                        (if (name == "min") == (x < b) { x } else { b }, d)
                    }
                });
            }
            best.map(|(x, d)| Num(x, d))
                .ok_or_else(|| OpError::new("impact::arg::count", format!("`{name}` of an empty list"), "empty"))
        }
        "pi" => Ok(Value::scalar(std::f64::consts::PI)),
        "len" => match a {
            Value::List(l) => Ok(Value::scalar(l.len() as f64)),
            Value::Str(s) => Ok(Value::scalar(s.chars().count() as f64)),
            other => Err(OpError::new(
                "impact::type::mismatch",
                format!("`len` needs a list or a string, got {}", other.describe()),
                "no length",
            )),
        },
        "dot" => {
            let (u, du) = need_vec(name, a)?;
            let (v, dv) = need_vec(name, &args[1])?;
            Ok(Num(u[0] * v[0] + u[1] * v[1] + u[2] * v[2], du.mul(dv).ok_or_else(overflow)?))
        }
        "cross" => {
            let (u, du) = need_vec(name, a)?;
            let (v, dv) = need_vec(name, &args[1])?;
            Ok(Value::Vec3(
                [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]],
                du.mul(dv).ok_or_else(overflow)?,
            ))
        }
        "norm" => {
            let (u, d) = need_vec(name, a)?;
            Ok(Num((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt(), d))
        }
        "mag" => match a {
            Value::Num(x, d) => Ok(Num(x.abs(), *d)),
            _ => call_builtin("norm", args),
        },
        "x" | "y" | "z" => {
            let (u, d) = need_vec(name, a)?;
            Ok(Num(
                u[match name {
                    "x" => 0,
                    "y" => 1,
                    _ => 2,
                }],
                d,
            ))
        }
        "vec" => {
            let (x, d) = need_num(name, a)?;
            let (y, dy) = need_num(name, &args[1])?;
            let (z, dz) = need_num(name, &args[2])?;
            dims_must_match("==", d, dy)?;
            dims_must_match("==", d, dz)?;
            Ok(Value::Vec3([x, y, z], d))
        }
        "str" => Ok(Value::Str(Rc::from(a.to_string()))),
        "num" => Ok(Value::scalar(need_num(name, a)?.0)),
        _ => Err(OpError::new("impact::name::unknown_function", format!("unknown function `{name}`"), "unknown")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Printing: 6 significant digits, SI unit after the number.
    #[test]
    fn display() {
        assert_eq!(Value::num(0.15, Dim::LENGTH).to_string(), "0.15 m");
        assert_eq!(Value::num(1.7155174, Dim::VELOCITY).to_string(), "1.71552 m/s");
        assert_eq!(Value::num(4.84e11, Dim::STIFFNESS_PER_AREA).to_string(), "484000000000 Pa/m");
        assert_eq!(Value::scalar(1.5e-7).to_string(), "1.5e-7");
        assert_eq!(Value::scalar(3.0).to_string(), "3");
    }

    /// Dimension algebra of operators: m * m = m^2, m + s is an error naming both.
    #[test]
    fn arithmetic() {
        let m = Value::num(2.0, Dim::LENGTH);
        let s = Value::num(1.0, Dim::TIME);
        assert_eq!(binary(BinOp::Mul, &m, &m).unwrap(), Value::num(4.0, Dim::AREA));
        let e = binary(BinOp::Add, &m, &s).unwrap_err();
        assert_eq!(e.code, "impact::unit::mismatch");
        assert!(e.message.contains("length") && e.message.contains("time"), "{}", e.message);
        assert_eq!(binary(BinOp::Div, &m, &Value::scalar(0.0)).unwrap_err().code, "impact::math::division_by_zero");
        assert_eq!(binary(BinOp::Pow, &m, &Value::scalar(0.5)).unwrap_err().code, "impact::unit::odd_root");
        let area = Value::num(9.0, Dim::AREA);
        assert_eq!(call_builtin("sqrt", &[area]).unwrap(), Value::num(3.0, Dim::LENGTH));
        assert_eq!(call_builtin("sqrt", std::slice::from_ref(&m)).unwrap_err().code, "impact::unit::odd_root");
        assert_eq!(call_builtin("sin", &[m]).unwrap_err().code, "impact::unit::not_dimensionless");
    }
}
