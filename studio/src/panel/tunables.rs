//! The tunable values of a task file, found in its syntax tree: every `tunable(value, lo..hi)`
//! call, named after its `let` (`let goal_x = tunable(…)`) or its block path
//! (`task.goal.base.x`), with the byte range of the value's number so an override or a save
//! replaces exactly that text.
//!
//! Invariants: only the watched file's own text is scanned (the panel writes nothing else);
//! a tunable is adjustable only when its value is a number literal (optionally negated, with
//! a unit) — anything else is listed with the reason it is fixed; ranges are evaluated with
//! the document's constants (any file), in the value's written unit.

use locoman_dsl::eval::{Scope, Val, Value, eval};
use locoman_dsl::syntax::{Entry, Expr, ExprKind, RefSeg, SyntaxFile};
use locoman_dsl::units::parse_unit;
use locoman_dsl::{FileId, SourceMap, parser};
use std::collections::HashMap;

/// One `tunable(…)` of the task file.
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    pub name: String,
    /// The value in the written unit.
    pub value: f64,
    pub unit: String,
    /// Range in the written unit (NaN when it cannot be evaluated).
    pub lo: f64,
    pub hi: f64,
    /// Byte range of the value's number text (sign included), in the file's text.
    pub start: usize,
    pub end: usize,
    /// 1-based line and column of `start`.
    pub line: usize,
    pub column: usize,
    /// Why it cannot be changed, if it cannot.
    pub fixed: Option<String>,
}

/// The byte-order mark editors may write first; spans are past it.
fn body(text: &str) -> (&str, usize) {
    match text.strip_prefix('\u{feff}') {
        Some(rest) => (rest, 3),
        None => (text, 0),
    }
}

/// The tunables of `text` (the watched file), with constants from every file in `sources`
/// (the compilation's sources; may be empty).
pub fn find(text: &str, sources: &SourceMap) -> Vec<Found> {
    let (src, offset) = body(text);
    let (tree, _) = parser::parse(FileId(0), src);
    let constants = constants(&tree, sources);
    let mut out = Vec::new();
    walk(&tree.entries, &mut Vec::new(), &constants, &mut out);
    // Names are unique: a repeated path gets `#2`, `#3`…
    let mut seen: HashMap<String, usize> = HashMap::new();
    for f in &mut out {
        let n = seen.entry(f.name.clone()).or_default();
        *n += 1;
        if *n > 1 {
            f.name = format!("{}#{n}", f.name);
        }
        f.start += offset;
        f.end += offset;
        let (line, column) = line_col(text, f.start);
        f.line = line;
        f.column = column;
    }
    out
}

fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Top-level `let`s of the task file and of every other source, evaluated to a fixpoint (so
/// the order of files does not matter; a constant that cannot be evaluated is left out).
fn constants(tree: &SyntaxFile, sources: &SourceMap) -> HashMap<String, Val> {
    let mut lets: Vec<(String, Expr)> = Vec::new();
    let mut collect = |t: &SyntaxFile| {
        for e in &t.entries {
            if let Entry::Let(l) = e {
                lets.push((l.name.value.clone(), l.value.clone()));
            }
        }
    };
    collect(tree);
    for (id, f) in sources.files() {
        collect(&parser::parse(id, body(&f.text).0).0);
    }
    let mut known: HashMap<String, Val> = HashMap::new();
    loop {
        let mut progress = false;
        for (name, e) in &lets {
            if known.contains_key(name) {
                continue;
            }
            let scope = Scope {
                constants: &known,
                bindings: &[],
            };
            if let Ok(v) = eval(e, &scope) {
                known.insert(name.clone(), v);
                progress = true;
            }
        }
        if !progress {
            return known;
        }
    }
}

fn walk(
    entries: &[Entry],
    path: &mut Vec<String>,
    constants: &HashMap<String, Val>,
    out: &mut Vec<Found>,
) {
    for e in entries {
        match e {
            Entry::Let(l) => {
                let name = if matches!(&l.value.kind, ExprKind::Call { name, .. } if name.value == "tunable")
                    && path.is_empty()
                {
                    l.name.value.clone()
                } else {
                    join(path, &l.name.value)
                };
                expr(&l.value, &name, constants, out);
            }
            Entry::Property(p) => expr(&p.value, &join(path, &p.key.text()), constants, out),
            Entry::Block(b) => {
                let seg = match &b.label {
                    Some(l) if b.kind.value == "task" || b.kind.value == "variant" => {
                        format!("{}.{}", b.kind.value, l.name.value)
                    }
                    Some(l) => l.name.value.clone(),
                    None => b.kind.value.clone(),
                };
                path.push(seg);
                walk(&b.entries, path, constants, out);
                path.pop();
            }
            Entry::Repeat(r) => {
                path.push(format!("repeat {}", r.var.value));
                walk(&r.entries, path, constants, out);
                path.pop();
            }
            Entry::Use(_) | Entry::Remove(_) | Entry::Forbid(_) | Entry::Bad(_) => {}
        }
    }
}

fn join(path: &[String], last: &str) -> String {
    let mut s = path.join(".");
    if !s.is_empty() {
        s.push('.');
    }
    s.push_str(last);
    s
}

/// Finds `tunable(…)` calls anywhere in `e` (a list of three may hold several).
fn expr(e: &Expr, name: &str, constants: &HashMap<String, Val>, out: &mut Vec<Found>) {
    match &e.kind {
        ExprKind::Call { name: f, args } if f.value == "tunable" => {
            if args.len() == 2 {
                out.push(tunable(&args[0], &args[1], name, constants));
            }
        }
        ExprKind::Call { args, .. } => {
            for a in args {
                expr(a, name, constants, out);
            }
        }
        ExprKind::List(items) => {
            for (i, a) in items.iter().enumerate() {
                expr(a, &format!("{name}[{i}]"), constants, out);
            }
        }
        ExprKind::Paren(x) | ExprKind::Neg(x) => expr(x, name, constants, out),
        ExprKind::Chain { first, rest } => {
            expr(first, name, constants, out);
            for (_, x) in rest {
                expr(x, name, constants, out);
            }
        }
        ExprKind::Range { lo, hi } => {
            expr(lo, name, constants, out);
            expr(hi, name, constants, out);
        }
        ExprKind::Ref(segs) => {
            for s in segs {
                if let RefSeg::Index(x) = s {
                    expr(x, name, constants, out);
                }
            }
        }
        ExprKind::Number { .. } | ExprKind::Str(_) | ExprKind::Bool(_) => {}
    }
}

/// A literal number: (value as written, unit text, byte range of sign and digits).
fn literal(e: &Expr) -> Option<(f64, String, usize, usize)> {
    let (neg, inner) = match &e.kind {
        ExprKind::Neg(x) => (true, x.as_ref()),
        _ => (false, e),
    };
    let ExprKind::Number { text, unit } = &inner.kind else {
        return None;
    };
    let x: f64 = text.parse().ok()?;
    let start = e.span.start as usize;
    let end = inner.span.start as usize + text.len();
    let unit = unit.as_ref().map_or(String::new(), |u| u.value.clone());
    Some((if neg { -x } else { x }, unit, start, end))
}

fn tunable(value: &Expr, range: &Expr, name: &str, constants: &HashMap<String, Val>) -> Found {
    let scope = Scope {
        constants,
        bindings: &[],
    };
    let mut f = Found {
        name: name.to_string(),
        value: f64::NAN,
        unit: String::new(),
        lo: f64::NAN,
        hi: f64::NAN,
        start: value.span.start as usize,
        end: value.span.end as usize,
        line: 0,
        column: 0,
        fixed: None,
    };
    let Some((x, unit, start, end)) = literal(value) else {
        f.fixed = Some("its value is an expression, not a number".into());
        if let Ok(Val {
            v: Value::Num(x, _),
            ..
        }) = eval(value, &scope)
        {
            f.value = x;
        }
        return f;
    };
    (f.value, f.start, f.end) = (x, start, end);
    let factor = match parse_unit(&unit) {
        Ok((k, _)) if !unit.is_empty() => k,
        _ => 1.0,
    };
    match eval(range, &scope) {
        Ok(Val {
            v: Value::Range(lo, hi, d),
            ..
        }) => {
            let unit_dim = if unit.is_empty() {
                locoman_dsl::units::Dim::NONE
            } else {
                parse_unit(&unit).map_or(d, |(_, ud)| ud)
            };
            if unit_dim != d {
                f.fixed = Some(format!(
                    "write the value with the range's unit ({})",
                    d.unit()
                ));
            }
            f.lo = lo / factor;
            f.hi = hi / factor;
        }
        _ => f.fixed = Some("its range cannot be evaluated".into()),
    }
    f.unit = unit;
    f
}

/// A number as the panel writes it: at most 9 significant decimals, no exponent, no
/// trailing zeros (`1.25`, `-0.5`, `3`).
pub fn format_number(x: f64) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// `text` with the tunables named in `values` replaced (in memory; for overrides).
/// Unknown names and fixed tunables are ignored; values are clamped to the range.
pub fn patched(text: &str, found: &[Found], values: &[(String, f64)]) -> String {
    let mut edits: Vec<(usize, usize, String)> = values
        .iter()
        .filter_map(|(n, v)| {
            let f = found.iter().find(|f| &f.name == n && f.fixed.is_none())?;
            Some((f.start, f.end, format_number(v.clamp(f.lo, f.hi))))
        })
        .collect();
    edits.sort_by_key(|e| std::cmp::Reverse(e.0));
    let mut out = text.to_string();
    for (s, e, t) in edits {
        out.replace_range(s..e, &t);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const TASK: &str = "// walk\nlet lim = 3 m\nlet goal_x = tunable(1.5 m, 0.5 m..lim) // goal\n\
        task {\n  planner {\n    seed = tunable(7, 0..10)\n  }\n  box {\n    size = [tunable(-20 cm, -50 cm..0 cm), 1 m, tunable(lim, 0 m..5 m)]\n  }\n}\n";

    #[test]
    fn finds_named_tunables_with_spans_units_and_ranges() {
        let f = find(TASK, &SourceMap::default());
        let names: Vec<&str> = f.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "goal_x",
                "task.planner.seed",
                "task.box.size[0]",
                "task.box.size[2]"
            ]
        );
        let g = &f[0];
        assert_eq!((g.value, g.unit.as_str(), g.lo, g.hi), (1.5, "m", 0.5, 3.0));
        assert_eq!(&TASK[g.start..g.end], "1.5");
        assert_eq!((g.line, g.column), (3, 22));
        assert_eq!(f[1].value, 7.0);
        assert_eq!(f[1].fixed, None);
        let b = &f[2];
        assert_eq!(&TASK[b.start..b.end], "-20");
        assert!((b.lo + 50.0).abs() < 1e-9 && b.hi.abs() < 1e-9, "{b:?}");
        assert!(f[3].fixed.as_deref().unwrap().contains("expression"));
    }

    #[test]
    fn patches_only_the_number_text() {
        let f = find(TASK, &SourceMap::default());
        let out = patched(
            TASK,
            &f,
            &[("goal_x".into(), 2.25), ("task.box.size[0]".into(), -5.0)],
        );
        assert!(
            out.contains("let goal_x = tunable(2.25 m, 0.5 m..lim) // goal\n"),
            "{out}"
        );
        assert!(out.contains("[tunable(-5 cm, -50 cm..0 cm), 1 m"), "{out}");
        assert_eq!(
            out.replace("2.25", "1.5")
                .replace("tunable(-5 cm", "tunable(-20 cm"),
            TASK
        );
        // Clamped to the range.
        let out = patched(TASK, &f, &[("goal_x".into(), 99.0)]);
        assert!(out.contains("tunable(3 m,"), "{out}");
    }

    #[test]
    fn formats_numbers_plainly() {
        assert_eq!(format_number(1.0), "1");
        assert_eq!(format_number(0.1 + 0.2), "0.3");
        assert_eq!(format_number(-0.5), "-0.5");
        assert_eq!(format_number(-0.0), "0");
        assert_eq!(format_number(12.000000001), "12.000000001");
    }
}
