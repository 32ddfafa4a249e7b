//! Evaluation of expressions to values. Numbers are converted to SI and carry a [`Dim`];
//! arithmetic checks dimensions. Names that are not constants evaluate to [`Value::Name`]
//! so the checker can read them as choices (`revolute`) or references (`door.handle`); using
//! such a name in arithmetic is an unknown-constant error. Iterative over chains, recursive
//! only over brackets (whose depth the parser bounds).

// Errors carry a full `Diagnostic` by value: they are the cold path (one per bad expression)
// and boxing would only add noise at every `?`.
#![allow(clippy::result_large_err)]

use crate::diagnostic::{Code, Diagnostic};
use crate::span::Span;
use crate::suggest;
use crate::syntax::{BinOp, Expr, ExprKind, RefSeg};
use crate::units::{Dim, parse_unit};
use std::collections::HashMap;

/// An evaluated value with the span of the expression it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Val {
    pub v: Value,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// SI value and dimension.
    Num(f64, Dim),
    Bool(bool),
    Str(String),
    /// A dotted name that is not a constant (`foot`, `door.handle`, `valve.rim[2]`).
    Name(Vec<String>),
    List(Vec<Val>),
    /// `lo..hi`, both in SI with the same dimension.
    Range(f64, f64, Dim),
    /// `tunable(value, lo..hi)`: a number the browser panel may change within the range.
    Tunable {
        value: f64,
        lo: f64,
        hi: f64,
        dim: Dim,
    },
}

impl Value {
    /// What kind of value this is, for messages.
    pub fn describe(&self) -> String {
        match self {
            Value::Num(_, d) => d.to_string(),
            Value::Bool(_) => "`true` or `false`".into(),
            Value::Str(_) => "a quoted text".into(),
            Value::Name(n) => format!("the name `{}`", n.join(".")),
            Value::List(l) => format!("a list of {} items", l.len()),
            Value::Range(_, _, d) => format!("a range of {}", d.unit()),
            Value::Tunable { dim, .. } => format!("a tunable {}", dim.unit()),
        }
    }
}

/// Named values visible to an expression: constants, then generator variables on top.
#[derive(Clone, Copy, Debug)]
pub struct Scope<'a> {
    pub constants: &'a HashMap<String, Val>,
    pub bindings: &'a [(String, Val)],
}

impl Scope<'_> {
    pub fn lookup(&self, name: &str) -> Option<&Val> {
        self.bindings
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
            .or_else(|| self.constants.get(name))
    }

    fn names(&self) -> Vec<&str> {
        self.constants
            .keys()
            .map(String::as_str)
            .chain(self.bindings.iter().map(|(n, _)| n.as_str()))
            .collect()
    }
}

const BUILTIN_CONSTANTS: &[(&str, f64)] = &[("pi", std::f64::consts::PI)];
const FUNCTIONS: &[&str] = &[
    "sin", "cos", "tan", "atan2", "sqrt", "abs", "min", "max", "around", "tunable",
];

type R = Result<Val, Diagnostic>;

pub fn eval(e: &Expr, scope: &Scope<'_>) -> R {
    let span = e.span;
    let v = match &e.kind {
        ExprKind::Number { text, unit } => {
            let x: f64 = text
                .parse()
                .map_err(|_| Diagnostic::error(Code::Arithmetic, span, "invalid number"))?;
            let (f, d) = match unit {
                None => (1.0, Dim::NONE),
                Some(u) => parse_unit(&u.value).map_err(|err| {
                    let s = Span { start: u.span.start + err.start as u32, end: u.span.start + err.end as u32, ..u.span };
                    let mut d = Diagnostic::error(Code::UnknownUnit, s, err.message).with_span_label("not a unit");
                    d = match err.suggestion {
                        Some(c) => d.with_help(format!("did you mean `{c}`?")).with_suggestion(s, c),
                        None => d.with_help("units: m cm mm km kg g s ms min Hz rad deg rev N kN, combined with * / ^ (no spaces)"),
                    };
                    d
                })?,
            };
            finite(Value::Num(x * f, d), span)?
        }
        ExprKind::Str(s) => Value::Str(s.clone()),
        ExprKind::Bool(b) => Value::Bool(*b),
        ExprKind::Ref(segs) => return reference(segs, span, scope),
        ExprKind::Paren(inner) => return eval(inner, scope).map(|v| Val { span, ..v }),
        ExprKind::Neg(inner) => {
            let v = eval(inner, scope)?;
            let (x, d) = number(&v)?;
            Value::Num(-x, d)
        }
        ExprKind::Chain { first, rest } => {
            let mut acc = eval(first, scope)?;
            for (op, rhs) in rest {
                let r = eval(rhs, scope)?;
                acc = Val {
                    v: binary(*op, &acc, &r, span)?,
                    span: acc.span.to(r.span),
                };
            }
            acc.v
        }
        ExprKind::Range { lo, hi } => {
            let (a, da) = number(&eval(lo, scope)?)?;
            let (b, db) = number(&eval(hi, scope)?)?;
            let d = unify(da, a, db, b, span)?;
            Value::Range(a, b, d)
        }
        ExprKind::List(items) => Value::List(
            items
                .iter()
                .map(|i| eval(i, scope))
                .collect::<Result<_, _>>()?,
        ),
        ExprKind::Call { name, args } => call(&name.value, name.span, args, span, scope)?,
    };
    Ok(Val { v, span })
}

fn reference(segs: &[RefSeg], span: Span, scope: &Scope<'_>) -> R {
    // Fast path: a single name that is a constant needs no allocation.
    if let [RefSeg::Name(n)] = segs
        && let Some(v) = scope.lookup(&n.value)
    {
        return Ok(Val {
            v: v.v.clone(),
            span,
        });
    }
    let mut names = Vec::with_capacity(segs.len());
    for seg in segs {
        match seg {
            RefSeg::Name(n) => names.push(n.value.clone()),
            RefSeg::Index(e) => {
                let i = integer(&eval(e, scope)?)?;
                match names.last_mut() {
                    Some(last) => last.push_str(&format!("[{i}]")),
                    None => names.push(format!("[{i}]")),
                }
            }
        }
    }
    if names.len() == 1 {
        if let Some(v) = scope.lookup(&names[0]) {
            return Ok(Val {
                v: v.v.clone(),
                span,
            });
        }
        if let Some((_, x)) = BUILTIN_CONSTANTS.iter().find(|(n, _)| *n == names[0]) {
            return Ok(Val {
                v: Value::Num(*x, Dim::NONE),
                span,
            });
        }
    }
    Ok(Val {
        v: Value::Name(names),
        span,
    })
}

/// The number in a value, or an error naming what was found instead.
pub fn number(v: &Val) -> Result<(f64, Dim), Diagnostic> {
    match &v.v {
        Value::Num(x, d) => Ok((*x, *d)),
        Value::Tunable { value, dim, .. } => Ok((*value, *dim)),
        Value::Name(n) if n.len() == 1 => Err(Diagnostic::error(
            Code::UnknownConstant,
            v.span,
            format!("unknown constant `{}`", n[0]),
        )
        .with_span_label("not defined by `let` or `repeat`")),
        other => Err(Diagnostic::error(
            Code::TypeMismatch,
            v.span,
            format!("expected a number, found {}", other.describe()),
        )),
    }
}

/// A dimensionless integer (generator indices and ranges).
pub fn integer(v: &Val) -> Result<i64, Diagnostic> {
    let (x, d) = number(v)?;
    if d != Dim::NONE || x.fract() != 0.0 || x.abs() > 1e9 {
        return Err(Diagnostic::error(
            Code::TypeMismatch,
            v.span,
            format!(
                "expected a whole number without unit, found {}",
                fmt_num(x, d)
            ),
        ));
    }
    Ok(x as i64)
}

pub fn fmt_num(x: f64, d: Dim) -> String {
    if d == Dim::NONE {
        format!("{x}")
    } else {
        format!("{x} {}", d.unit())
    }
}

fn finite(v: Value, span: Span) -> Result<Value, Diagnostic> {
    match v {
        Value::Num(x, _) if !x.is_finite() => Err(Diagnostic::error(
            Code::Arithmetic,
            span,
            "this arithmetic has no finite result",
        )
        .with_span_label("overflow or division by zero")),
        v => Ok(v),
    }
}

/// Addition needs equal dimensions; a plain `0` adapts to the other side.
fn unify(da: Dim, a: f64, db: Dim, b: f64, span: Span) -> Result<Dim, Diagnostic> {
    if da == db {
        Ok(da)
    } else if da == Dim::NONE && a == 0.0 {
        Ok(db)
    } else if db == Dim::NONE && b == 0.0 {
        Ok(da)
    } else {
        Err(Diagnostic::error(
            Code::UnitMismatch,
            span,
            format!("cannot combine {da} with {db}"),
        )
        .with_span_label("the two sides have different units"))
    }
}

fn binary(op: BinOp, l: &Val, r: &Val, span: Span) -> Result<Value, Diagnostic> {
    let (a, da) = number(l)?;
    let (b, db) = number(r)?;
    let v = match op {
        BinOp::Add => Value::Num(a + b, unify(da, a, db, b, span)?),
        BinOp::Sub => Value::Num(a - b, unify(da, a, db, b, span)?),
        BinOp::Mul => Value::Num(a * b, dim_checked(da * db, span)?),
        BinOp::Div => {
            if b == 0.0 {
                return Err(
                    Diagnostic::error(Code::Arithmetic, r.span, "division by zero")
                        .with_span_label("this is zero"),
                );
            }
            Value::Num(a / b, dim_checked(da / db, span)?)
        }
    };
    finite(v, span)
}

fn dim_checked(d: Dim, span: Span) -> Result<Dim, Diagnostic> {
    let ok = |e: i8| (-12..=12).contains(&e);
    if ok(d.m) && ok(d.kg) && ok(d.s) && ok(d.rad) {
        Ok(d)
    } else {
        Err(Diagnostic::error(
            Code::Arithmetic,
            span,
            "unit powers grow beyond 12",
        ))
    }
}

fn call(
    name: &str,
    name_span: Span,
    args: &[Expr],
    span: Span,
    scope: &Scope<'_>,
) -> Result<Value, Diagnostic> {
    let arity = |n: usize| {
        if args.len() == n {
            Ok(())
        } else {
            Err(Diagnostic::error(
                Code::TypeMismatch,
                span,
                format!("`{name}` takes {n} argument(s), found {}", args.len()),
            ))
        }
    };
    let arg = |i: usize| eval(&args[i], scope);
    let angle_or_plain = |v: &Val| -> Result<f64, Diagnostic> {
        let (x, d) = number(v)?;
        if d == Dim::ANGLE || d == Dim::NONE {
            Ok(x)
        } else {
            Err(Diagnostic::error(
                Code::UnitMismatch,
                v.span,
                format!("expected an angle, found {d}"),
            ))
        }
    };
    let v = match name {
        "sin" | "cos" | "tan" => {
            arity(1)?;
            let x = angle_or_plain(&arg(0)?)?;
            let y = match name {
                "sin" => x.sin(),
                "cos" => x.cos(),
                _ => x.tan(),
            };
            Value::Num(y, Dim::NONE)
        }
        "atan2" => {
            arity(2)?;
            let (y, dy) = number(&arg(0)?)?;
            let (x, dx) = number(&arg(1)?)?;
            unify(dy, y, dx, x, span)?;
            Value::Num(y.atan2(x), Dim::ANGLE)
        }
        "sqrt" => {
            arity(1)?;
            let v = arg(0)?;
            let (x, d) = number(&v)?;
            if x < 0.0 {
                return Err(Diagnostic::error(
                    Code::Arithmetic,
                    v.span,
                    "square root of a negative number",
                ));
            }
            let d = d.sqrt().ok_or_else(|| {
                Diagnostic::error(
                    Code::UnitMismatch,
                    v.span,
                    format!("the square root of {d} has no unit"),
                )
            })?;
            Value::Num(x.sqrt(), d)
        }
        "abs" => {
            arity(1)?;
            let (x, d) = number(&arg(0)?)?;
            Value::Num(x.abs(), d)
        }
        "min" | "max" => {
            if args.is_empty() {
                return Err(Diagnostic::error(
                    Code::TypeMismatch,
                    span,
                    format!("`{name}` needs at least one argument"),
                ));
            }
            let (mut acc, d0) = number(&arg(0)?)?;
            for i in 1..args.len() {
                let (x, d) = number(&arg(i)?)?;
                unify(d0, acc, d, x, span)?;
                acc = if name == "min" {
                    acc.min(x)
                } else {
                    acc.max(x)
                };
            }
            Value::Num(acc, d0)
        }
        "around" => {
            arity(2)?;
            let (c, dc) = number(&arg(0)?)?;
            let tv = arg(1)?;
            let (t, dt) = number(&tv)?;
            let d = unify(dc, c, dt, t, span)?;
            if t < 0.0 {
                return Err(Diagnostic::error(
                    Code::OutOfRange,
                    tv.span,
                    "a tolerance cannot be negative",
                ));
            }
            Value::Range(c - t, c + t, d)
        }
        "tunable" => {
            arity(2)?;
            let vv = arg(0)?;
            let (x, dx) = number(&vv)?;
            let rv = arg(1)?;
            let Value::Range(lo, hi, dr) = rv.v else {
                return Err(Diagnostic::error(
                    Code::TypeMismatch,
                    rv.span,
                    format!("expected a range `lo..hi`, found {}", rv.v.describe()),
                ));
            };
            let dim = unify(dx, x, dr, lo.max(hi), span)?;
            if !(lo <= x && x <= hi) {
                return Err(Diagnostic::error(
                    Code::OutOfRange,
                    vv.span,
                    "the value lies outside its tunable range",
                )
                .with_label(rv.span, "range"));
            }
            Value::Tunable {
                value: x,
                lo,
                hi,
                dim,
            }
        }
        _ => {
            let (s, help) = suggest::help_for(name, FUNCTIONS, "function");
            let mut d = Diagnostic::error(
                Code::UnknownConstant,
                name_span,
                format!("unknown function `{name}`"),
            )
            .with_help(help);
            if let Some(s) = s {
                d = d.with_suggestion(name_span, s);
            }
            return Err(d);
        }
    };
    finite(v, span)
}

/// "did you mean" over constants for an unknown name.
pub fn unknown_constant_help(name: &str, scope: &Scope<'_>) -> Option<String> {
    let names = scope.names();
    suggest::closest(
        name,
        names
            .iter()
            .copied()
            .chain(BUILTIN_CONSTANTS.iter().map(|(n, _)| *n)),
    )
    .map(|c| format!("did you mean `{c}`?"))
}
