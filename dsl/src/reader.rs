//! Reading one block of the syntax tree against a schema. Each getter names the key it wants,
//! which both reads it and records it as known; [`Reader::finish`] then reports every entry
//! nobody asked for as unknown, with a "did you mean" drawn from the recorded keys, so the
//! list of valid keys can never drift from the code that reads them. Generators (`repeat`)
//! are expanded here, with their variable bound for the entries they contain.

// Errors carry a full `Diagnostic` by value on the cold path, as in `eval`.
#![allow(clippy::result_large_err)]

use crate::ast::{Interval, Param, Vec3};
use crate::diagnostic::{Code, Diagnostic};
use crate::eval::{self, Scope, Val, Value};
use crate::source::{SourceLoader, SourceMap};
use crate::span::{Span, Spanned};
use crate::suggest;
use crate::syntax::{Block, Entry, ForbidStmt, Property};
use crate::units::Dim;
use std::collections::HashMap;
use std::rc::Rc;

/// Largest number of entries one generator may produce.
pub const MAX_GENERATED: i64 = 10_000;

/// Shared state of one lowering: constants, diagnostics, where files live.
pub struct Cx<'a> {
    pub sources: &'a SourceMap,
    pub loader: &'a dyn SourceLoader,
    pub constants: HashMap<String, Val>,
    pub diags: Vec<Diagnostic>,
}

impl Cx<'_> {
    pub fn error(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// A path written in the file of `span`, resolved through the loader.
    pub fn resolve_path(&self, span: Span, path: &str) -> String {
        self.loader.resolve(&self.sources.get(span.file).path, path)
    }
}

type Binds = Rc<Vec<(String, Val)>>;

/// A `forbid` statement: end effector name, affordance path, whole statement.
pub type ForbidNames = (Spanned<Vec<String>>, Spanned<Vec<String>>, Span);

/// Allowed range of a number: `lo` (exclusive when `strict_lo`) and `hi` (inclusive).
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub strict_lo: bool,
}

impl Bounds {
    /// Greater than zero.
    pub const POSITIVE: Bounds = Bounds {
        lo: Some(0.0),
        hi: None,
        strict_lo: true,
    };
    /// Zero or more.
    pub const NON_NEGATIVE: Bounds = Bounds {
        lo: Some(0.0),
        hi: None,
        strict_lo: false,
    };
}

struct Item<'e> {
    entry: &'e Entry,
    binds: Binds,
    used: bool,
}

/// A block found by [`Reader::blocks`], with its evaluated label and generator bindings.
pub struct BlockRef<'e> {
    pub block: &'e Block,
    pub name: Option<Spanned<String>>,
    binds: Binds,
}

impl<'e> BlockRef<'e> {
    pub fn reader(&self, cx: &mut Cx<'_>, what: &str) -> Reader<'e> {
        Reader::with_binds(
            cx,
            self.block.entries.iter(),
            self.binds.clone(),
            what,
            self.block.kind.span,
        )
    }

    pub fn span(&self) -> Span {
        self.block.span
    }

    /// The label, or an error that this block needs one (returns a placeholder name).
    pub fn require_name(&self, cx: &mut Cx<'_>) -> Spanned<String> {
        match &self.name {
            Some(n) => n.clone(),
            None => {
                let k = &self.block.kind.value;
                cx.error(
                    Diagnostic::error(
                        Code::Missing,
                        self.block.kind.span,
                        format!("this `{k}` block needs a name"),
                    )
                    .with_help(format!("write `{k} some_name {{ ... }}`")),
                );
                Spanned::new(String::new(), self.block.kind.span)
            }
        }
    }
}

pub struct Reader<'e> {
    items: Vec<Item<'e>>,
    known: Vec<&'static str>,
    what: String,
    at: Span,
}

impl<'e> Reader<'e> {
    pub fn new(
        cx: &mut Cx<'_>,
        entries: impl IntoIterator<Item = &'e Entry>,
        what: &str,
        at: Span,
    ) -> Reader<'e> {
        Self::with_binds(cx, entries, Rc::new(Vec::new()), what, at)
    }

    fn with_binds(
        cx: &mut Cx<'_>,
        entries: impl IntoIterator<Item = &'e Entry>,
        binds: Binds,
        what: &str,
        at: Span,
    ) -> Reader<'e> {
        let mut items = Vec::new();
        expand(cx, entries, binds, &mut items);
        Reader {
            items,
            known: Vec::new(),
            what: what.to_string(),
            at,
        }
    }

    pub fn span(&self) -> Span {
        self.at
    }

    fn scope_eval(cx: &Cx<'_>, binds: &Binds, e: &crate::syntax::Expr) -> Result<Val, Diagnostic> {
        eval::eval(
            e,
            &Scope {
                constants: &cx.constants,
                bindings: binds,
            },
        )
    }

    /// Evaluate an expression outside of any property (labels, forbid statements).
    fn eval_in(cx: &mut Cx<'_>, binds: &Binds, e: &crate::syntax::Expr) -> Option<Val> {
        match Self::scope_eval(cx, binds, e) {
            Ok(v) => Some(v),
            Err(d) => {
                cx.error(improve(d, cx, binds));
                None
            }
        }
    }

    /// The value of property `key` (reporting duplicates and evaluation errors).
    pub fn value(&mut self, cx: &mut Cx<'_>, key: &'static str) -> Option<(Val, Span)> {
        self.known.push(key);
        let mut found: Option<(&Property, Binds)> = None;
        for it in &mut self.items {
            if let Entry::Property(p) = it.entry
                && p.key.segments.len() == 1
                && p.key.segments[0].value == key
            {
                it.used = true;
                match &found {
                    None => found = Some((p, it.binds.clone())),
                    Some((first, _)) => cx.error(
                        Diagnostic::error(
                            Code::Duplicate,
                            p.key.span,
                            format!("`{key}` is given twice"),
                        )
                        .with_span_label("second value")
                        .with_label(first.key.span, "first value"),
                    ),
                }
            }
        }
        let (p, binds) = found?;
        Self::eval_in(cx, &binds, &p.value).map(|v| (v, p.key.span))
    }

    /// A quantity of dimension `dim` (a plain `0` is accepted for any dimension).
    pub fn quantity(&mut self, cx: &mut Cx<'_>, key: &'static str, dims: &[Dim]) -> Option<Param> {
        let (v, _) = self.value(cx, key)?;
        to_param(cx, &v, dims)
    }

    pub fn quantity_or(
        &mut self,
        cx: &mut Cx<'_>,
        key: &'static str,
        dim: Dim,
        default: f64,
    ) -> Param {
        self.quantity(cx, key, &[dim]).unwrap_or(Param {
            value: default,
            span: self.at,
            tunable: None,
        })
    }

    /// A required quantity with bounds checked only on a real value (not the placeholder).
    pub fn req_bounded(
        &mut self,
        cx: &mut Cx<'_>,
        key: &'static str,
        dims: &[Dim],
        what: &str,
        bounds: Bounds,
    ) -> Param {
        if !self.has(key) {
            self.missing(cx, key, &format!("{}", dims[0]));
        }
        match self.quantity(cx, key, dims) {
            Some(p) => {
                check_bounds(cx, &p, what, bounds.lo, bounds.hi, bounds.strict_lo);
                p
            }
            None => Param {
                value: 0.0,
                span: self.at,
                tunable: None,
            },
        }
    }

    pub fn has(&self, key: &str) -> bool {
        self.items.iter().any(|it| matches!(it.entry, Entry::Property(p) if p.key.segments.len() == 1 && p.key.segments[0].value == key))
    }

    pub fn missing(&self, cx: &mut Cx<'_>, key: &str, what: &str) {
        cx.error(
            Diagnostic::error(
                Code::Missing,
                self.at,
                format!("{} is missing `{key}`", self.what),
            )
            .with_span_label(format!("`{key}` ({what}) is required here")),
        );
    }

    /// A text value (a quoted string or a bare name).
    pub fn text(&mut self, cx: &mut Cx<'_>, key: &'static str) -> Option<Spanned<String>> {
        let (v, _) = self.value(cx, key)?;
        match v.v {
            Value::Str(s) => Some(Spanned::new(s, v.span)),
            Value::Name(n) => Some(Spanned::new(n.join("."), v.span)),
            other => {
                cx.error(type_error(v.span, "a name or quoted text", &other));
                None
            }
        }
    }

    pub fn req_text(&mut self, cx: &mut Cx<'_>, key: &'static str) -> Spanned<String> {
        if !self.has(key) {
            self.missing(cx, key, "a name");
        }
        self.text(cx, key)
            .unwrap_or_else(|| Spanned::new(String::new(), self.at))
    }

    /// One of a fixed set of words.
    pub fn choice<T: Copy>(
        &mut self,
        cx: &mut Cx<'_>,
        key: &'static str,
        options: &[(&'static str, T)],
    ) -> Option<Spanned<T>> {
        let (v, _) = self.value(cx, key)?;
        let word = match &v.v {
            Value::Name(n) if n.len() == 1 => n[0].clone(),
            Value::Str(s) => s.clone(),
            other => {
                cx.error(type_error(v.span, "a word", other));
                return None;
            }
        };
        if let Some((_, t)) = options.iter().find(|(w, _)| *w == word) {
            return Some(Spanned::new(*t, v.span));
        }
        let words: Vec<&str> = options.iter().map(|(w, _)| *w).collect();
        let (s, help) = suggest::help_for(&word, &words, "choice");
        let mut d = Diagnostic::error(
            Code::InvalidChoice,
            v.span,
            format!("`{word}` is not a valid `{key}`"),
        )
        .with_help(help);
        if let Some(s) = s {
            d = d.with_suggestion(v.span, s);
        }
        cx.error(d);
        None
    }

    pub fn boolean(&mut self, cx: &mut Cx<'_>, key: &'static str) -> Option<Spanned<bool>> {
        let (v, _) = self.value(cx, key)?;
        match v.v {
            Value::Bool(b) => Some(Spanned::new(b, v.span)),
            other => {
                cx.error(type_error(v.span, "`true` or `false`", &other));
                None
            }
        }
    }

    pub fn boolean_or(
        &mut self,
        cx: &mut Cx<'_>,
        key: &'static str,
        default: bool,
    ) -> Spanned<bool> {
        self.boolean(cx, key)
            .unwrap_or(Spanned::new(default, self.at))
    }

    /// A non-negative whole number.
    pub fn count(&mut self, cx: &mut Cx<'_>, key: &'static str) -> Option<Spanned<u64>> {
        let (v, _) = self.value(cx, key)?;
        match eval::integer(&v) {
            Ok(i) if i >= 0 => Some(Spanned::new(i as u64, v.span)),
            Ok(i) => {
                cx.error(Diagnostic::error(
                    Code::OutOfRange,
                    v.span,
                    format!("`{key}` must not be negative, found {i}"),
                ));
                None
            }
            Err(d) => {
                cx.error(d);
                None
            }
        }
    }

    pub fn vec3(&mut self, cx: &mut Cx<'_>, key: &'static str, dim: Dim) -> Option<Vec3> {
        let (v, _) = self.value(cx, key)?;
        to_vec3(cx, &v, dim)
    }

    pub fn req_vec3(&mut self, cx: &mut Cx<'_>, key: &'static str, dim: Dim) -> Vec3 {
        if !self.has(key) {
            self.missing(
                cx,
                key,
                &format!("a list of three values in {}", dim.unit()),
            );
        }
        self.vec3(cx, key, dim).unwrap_or(Vec3 {
            value: [0.0; 3],
            span: self.at,
        })
    }

    /// A range `lo..hi` (also `around(c, tol)`), or a single value as a zero-width range.
    pub fn interval(
        &mut self,
        cx: &mut Cx<'_>,
        key: &'static str,
        dims: &[Dim],
    ) -> Option<Interval> {
        let (v, _) = self.value(cx, key)?;
        to_interval(cx, &v, dims)
    }

    /// A list of (possibly dotted) names: `[gripper, LF_FOOT]`.
    pub fn names(
        &mut self,
        cx: &mut Cx<'_>,
        key: &'static str,
    ) -> Option<Vec<Spanned<Vec<String>>>> {
        let (v, _) = self.value(cx, key)?;
        let items = match v.v {
            Value::List(items) => items,
            Value::Name(_) => vec![v],
            other => {
                cx.error(type_error(v.span, "a list of names", &other));
                return None;
            }
        };
        let mut out = Vec::new();
        for it in items {
            match it.v {
                Value::Name(n) => out.push(Spanned::new(n, it.span)),
                Value::Str(s) => out.push(Spanned::new(vec![s], it.span)),
                other => cx.error(type_error(it.span, "a name", &other)),
            }
        }
        Some(out)
    }

    /// All properties of a map block (`joints { LF_HAA = 0 deg }`): key, value.
    pub fn map(&mut self, cx: &mut Cx<'_>) -> Vec<(Spanned<String>, Val)> {
        let mut out: Vec<(Spanned<String>, Val)> = Vec::new();
        for i in 0..self.items.len() {
            let Entry::Property(p) = self.items[i].entry else {
                continue;
            };
            if p.key.segments.len() != 1 {
                continue;
            }
            self.items[i].used = true;
            let key = p.key.segments[0].clone();
            if let Some((first, _)) = out.iter().find(|(k, _)| k.value == key.value) {
                cx.error(
                    Diagnostic::error(
                        Code::Duplicate,
                        key.span,
                        format!("`{}` is given twice", key.value),
                    )
                    .with_span_label("second value")
                    .with_label(first.span, "first value"),
                );
                continue;
            }
            let binds = self.items[i].binds.clone();
            if let Some(v) = Self::eval_in(cx, &binds, &p.value) {
                out.push((key, v));
            }
        }
        out
    }

    /// Every block of one kind, in order.
    pub fn blocks(&mut self, cx: &mut Cx<'_>, kind: &'static str) -> Vec<BlockRef<'e>> {
        self.known.push(kind);
        let mut out = Vec::new();
        for it in &mut self.items {
            let Entry::Block(b) = it.entry else { continue };
            if b.kind.value != kind {
                continue;
            }
            it.used = true;
            let name = match &b.label {
                None => None,
                Some(l) => match &l.index {
                    None => Some(l.name.clone()),
                    Some(ix) => {
                        Self::eval_in(cx, &it.binds, ix).and_then(|v| match eval::integer(&v) {
                            Ok(i) => Some(Spanned::new(format!("{}[{i}]", l.name.value), l.span)),
                            Err(d) => {
                                cx.error(d);
                                None
                            }
                        })
                    }
                },
            };
            out.push(BlockRef {
                block: b,
                name,
                binds: it.binds.clone(),
            });
        }
        out
    }

    /// At most one block of a kind (a second one is a duplicate).
    pub fn block(&mut self, cx: &mut Cx<'_>, kind: &'static str) -> Option<BlockRef<'e>> {
        let mut all = self.blocks(cx, kind).into_iter();
        let first = all.next()?;
        for other in all {
            cx.error(
                Diagnostic::error(
                    Code::Duplicate,
                    other.block.kind.span,
                    format!("a second `{kind}` block"),
                )
                .with_label(first.block.kind.span, "first one here")
                .with_help("merge the two blocks"),
            );
        }
        Some(first)
    }

    /// Blocks of a kind, requiring a unique name each.
    pub fn named_blocks(
        &mut self,
        cx: &mut Cx<'_>,
        kind: &'static str,
    ) -> Vec<(Spanned<String>, BlockRef<'e>)> {
        let mut out: Vec<(Spanned<String>, BlockRef<'e>)> = Vec::new();
        for b in self.blocks(cx, kind) {
            let name = b.require_name(cx);
            if name.value.is_empty() {
                continue;
            }
            if let Some((first, _)) = out.iter().find(|(n, _)| n.value == name.value) {
                cx.error(
                    Diagnostic::error(
                        Code::Duplicate,
                        name.span,
                        format!("two `{kind}` blocks are named `{}`", name.value),
                    )
                    .with_label(first.span, "first defined here"),
                );
                continue;
            }
            out.push((name, b));
        }
        out
    }

    /// `forbid a with b` statements: evaluated (end effector, affordance) names.
    pub fn forbids(&mut self, cx: &mut Cx<'_>) -> Vec<ForbidNames> {
        let mut out = Vec::new();
        for i in 0..self.items.len() {
            let Entry::Forbid(ForbidStmt {
                end_effector,
                affordance,
                span,
            }) = self.items[i].entry
            else {
                continue;
            };
            self.items[i].used = true;
            let binds = self.items[i].binds.clone();
            let a = Self::eval_in(cx, &binds, end_effector);
            let b = Self::eval_in(cx, &binds, affordance);
            if let (
                Some(Val {
                    v: Value::Name(a),
                    span: sa,
                }),
                Some(Val {
                    v: Value::Name(b),
                    span: sb,
                }),
            ) = (a, b)
            {
                out.push((Spanned::new(a, sa), Spanned::new(b, sb), *span));
            }
        }
        out
    }

    /// Mark `let` statements as read (the top level evaluates them beforehand).
    pub fn accept_lets(&mut self) {
        for it in &mut self.items {
            if matches!(it.entry, Entry::Let(_)) {
                it.used = true;
            }
        }
    }

    /// Report everything that was not read: unknown keys and blocks, misplaced statements.
    pub fn finish(self, cx: &mut Cx<'_>) {
        let known = &self.known;
        for it in self.items.iter().filter(|it| !it.used) {
            match it.entry {
                Entry::Property(p) if p.key.segments.len() > 1 => cx.error(
                    Diagnostic::error(
                        Code::Misplaced,
                        p.key.span,
                        "dotted paths are only allowed inside a `variant`",
                    )
                    .with_help("write the property inside its block"),
                ),
                Entry::Property(p) => {
                    let key = &p.key.segments[0];
                    cx.error(unknown(
                        &key.value,
                        key.span,
                        known,
                        &format!("property of {}", self.what),
                    ));
                }
                Entry::Block(b) => cx.error(unknown(
                    &b.kind.value,
                    b.kind.span,
                    known,
                    &format!("block in {}", self.what),
                )),
                Entry::Let(l) => cx.error(
                    Diagnostic::error(
                        Code::Misplaced,
                        l.span,
                        "`let` is only allowed at the top level of a file or variant",
                    )
                    .with_help("move the constant to the top of the file"),
                ),
                Entry::Use(u) => cx.error(Diagnostic::error(
                    Code::UseMisplaced,
                    u.span,
                    "`use` is only allowed at the top level of a file",
                )),
                Entry::Remove(r) => cx.error(Diagnostic::error(
                    Code::Misplaced,
                    r.span,
                    "`remove` is only allowed inside a `variant`",
                )),
                Entry::Forbid(f) => cx.error(Diagnostic::error(
                    Code::Misplaced,
                    f.span,
                    "`forbid` is only allowed inside `rules`",
                )),
                Entry::Repeat(_) | Entry::Bad(_) => {}
            }
        }
    }
}

fn unknown(name: &str, span: Span, known: &[&'static str], what: &str) -> Diagnostic {
    let mut ks: Vec<&str> = known.to_vec();
    ks.sort_unstable();
    ks.dedup();
    let (s, help) = suggest::help_for(name, &ks, what);
    let mut d = Diagnostic::error(Code::UnknownKey, span, format!("unknown {what}: `{name}`"))
        .with_help(help);
    if let Some(s) = s {
        d = d.with_suggestion(span, s);
    }
    d
}

/// Flatten generators: each `repeat` contributes its body once per index.
fn expand<'e>(
    cx: &mut Cx<'_>,
    entries: impl IntoIterator<Item = &'e Entry>,
    binds: Binds,
    out: &mut Vec<Item<'e>>,
) {
    for e in entries {
        let Entry::Repeat(r) = e else {
            out.push(Item {
                entry: e,
                binds: binds.clone(),
                used: false,
            });
            continue;
        };
        let Some(v) = Reader::eval_in(cx, &binds, &r.range) else {
            continue;
        };
        let (lo, hi) = match v.v {
            Value::Range(a, b, Dim::NONE) if a.fract() == 0.0 && b.fract() == 0.0 && a <= b => {
                (a as i64, b as i64)
            }
            ref other => {
                let found = match other {
                    Value::Range(a, b, d) => {
                        format!("`{}..{}`", eval::fmt_num(*a, *d), eval::fmt_num(*b, *d))
                    }
                    o => o.describe(),
                };
                cx.error(
                    Diagnostic::error(
                        Code::BadGenerator,
                        v.span,
                        format!("expected a whole-number range like `0..5`, found {found}"),
                    )
                    .with_help("the range is half-open: `0..5` gives 0, 1, 2, 3, 4"),
                );
                continue;
            }
        };
        if hi - lo > MAX_GENERATED {
            cx.error(Diagnostic::error(
                Code::BadGenerator,
                v.span,
                format!(
                    "this generator would produce {} copies; the limit is {MAX_GENERATED}",
                    hi - lo
                ),
            ));
            continue;
        }
        for i in lo..hi {
            let mut b = (*binds).clone();
            b.push((
                r.var.value.clone(),
                Val {
                    v: Value::Num(i as f64, Dim::NONE),
                    span: r.var.span,
                },
            ));
            expand(cx, r.entries.iter(), Rc::new(b), out);
        }
    }
}

/// Add a "did you mean" to unknown-constant errors.
fn improve(d: Diagnostic, cx: &Cx<'_>, binds: &Binds) -> Diagnostic {
    if d.code == Code::UnknownConstant && d.help.is_none() {
        let name = cx.sources.snippet(d.span).to_string();
        if let Some(h) = eval::unknown_constant_help(
            &name,
            &Scope {
                constants: &cx.constants,
                bindings: binds,
            },
        ) {
            return d.with_help(h);
        }
    }
    d
}

pub fn type_error(span: Span, expected: &str, found: &Value) -> Diagnostic {
    Diagnostic::error(
        Code::TypeMismatch,
        span,
        format!("expected {expected}, found {}", found.describe()),
    )
}

fn dim_error(span: Span, dims: &[Dim], found: Dim, value: f64) -> Diagnostic {
    let expected: Vec<String> = dims.iter().map(|d| d.to_string()).collect();
    let mut d = Diagnostic::error(
        Code::UnitMismatch,
        span,
        format!("expected {}, found {found}", expected.join(" or ")),
    )
    .with_span_label(if found == Dim::NONE {
        "this has no unit".to_string()
    } else {
        format!("this is in {}", found.unit())
    });
    if found == Dim::NONE {
        d = d.with_help(format!("add a unit, e.g. `{value} {}`", dims[0].unit()));
    }
    d
}

fn dim_ok(dims: &[Dim], d: Dim, x: f64) -> bool {
    dims.contains(&d) || (d == Dim::NONE && x == 0.0)
}

pub fn to_param(cx: &mut Cx<'_>, v: &Val, dims: &[Dim]) -> Option<Param> {
    let (x, d, tunable) = match &v.v {
        Value::Num(x, d) => (*x, *d, None),
        Value::Tunable { value, lo, hi, dim } => (*value, *dim, Some((*lo, *hi))),
        Value::Name(n) if n.len() == 1 => {
            let mut e = Diagnostic::error(
                Code::UnknownConstant,
                v.span,
                format!("unknown constant `{}`", n[0]),
            );
            if let Some(h) = eval::unknown_constant_help(
                &n[0],
                &Scope {
                    constants: &cx.constants,
                    bindings: &[],
                },
            ) {
                e = e.with_help(h);
            }
            cx.error(e);
            return None;
        }
        other => {
            cx.error(type_error(v.span, &dims[0].to_string(), other));
            return None;
        }
    };
    if !dim_ok(dims, d, x) {
        cx.error(dim_error(v.span, dims, d, x));
        return None;
    }
    Some(Param {
        value: x,
        span: v.span,
        tunable,
    })
}

pub fn to_vec3(cx: &mut Cx<'_>, v: &Val, dim: Dim) -> Option<Vec3> {
    let Value::List(items) = &v.v else {
        cx.error(type_error(
            v.span,
            &format!("a list of three values in {}", dim.unit()),
            &v.v,
        ));
        return None;
    };
    if items.len() != 3 {
        cx.error(Diagnostic::error(
            Code::TypeMismatch,
            v.span,
            format!("expected three values, found {}", items.len()),
        ));
        return None;
    }
    let mut out = [0.0; 3];
    for (o, it) in out.iter_mut().zip(items) {
        *o = to_param(cx, it, &[dim])?.value;
    }
    Some(Vec3 {
        value: out,
        span: v.span,
    })
}

pub fn to_interval(cx: &mut Cx<'_>, v: &Val, dims: &[Dim]) -> Option<Interval> {
    let (lo, hi, d) = match &v.v {
        Value::Range(a, b, d) => (*a, *b, *d),
        Value::Num(x, d) => (*x, *x, *d),
        other => {
            cx.error(type_error(v.span, "a range `lo..hi`", other));
            return None;
        }
    };
    if !dim_ok(dims, d, lo.abs().max(hi.abs())) {
        cx.error(dim_error(v.span, dims, d, lo));
        return None;
    }
    if lo > hi {
        cx.error(
            Diagnostic::error(
                Code::OutOfRange,
                v.span,
                format!(
                    "this range is empty: {} is above {}",
                    eval::fmt_num(lo, d),
                    eval::fmt_num(hi, d)
                ),
            )
            .with_help("write the smaller value first"),
        );
        return None;
    }
    Some(Interval {
        lo,
        hi,
        span: v.span,
    })
}

/// Report a value outside `[lo, hi]` (bounds inclusive unless `strict`).
pub fn check_bounds(
    cx: &mut Cx<'_>,
    p: &Param,
    what: &str,
    lo: Option<f64>,
    hi: Option<f64>,
    strict_lo: bool,
) {
    let below = lo.is_some_and(|l| if strict_lo { p.value <= l } else { p.value < l });
    let above = hi.is_some_and(|h| p.value > h);
    if below || above {
        let bound = match (lo, hi) {
            (Some(l), Some(h)) => format!("between {l} and {h}"),
            (Some(l), None) if strict_lo => format!("greater than {l}"),
            (Some(l), None) => format!("at least {l}"),
            (None, Some(h)) => format!("at most {h}"),
            (None, None) => String::new(),
        };
        cx.error(
            Diagnostic::error(Code::OutOfRange, p.span, format!("{what} must be {bound}"))
                .with_span_label(format!("this is {}", p.value)),
        );
    }
}
