//! Lowering: from the (patched) syntax tree to the typed [`Problem`], with all structural
//! checks. One module per top-level block; cross-references between blocks are checked in
//! [`refs`] once everything is built.

mod environment;
mod object;
mod refs;
mod robot;
mod rules;
mod task;

use crate::ast::{Environment, Param, Problem, Vec3};
use crate::diagnostic::{Code, Diagnostic, dedup};
use crate::document::{Document, Lowered};
use crate::eval::{self, Scope};
use crate::patch;
use crate::reader::{Cx, Reader};
use crate::source::SourceLoader;
use crate::span::{Span, Spanned};
use crate::suggest;
use crate::syntax::{Block, Entry};
use crate::units::Dim;

pub fn lower(doc: &Document, variant: Option<&str>, loader: &dyn SourceLoader) -> Lowered {
    let mut cx = Cx {
        sources: &doc.sources,
        loader,
        constants: Default::default(),
        diags: Vec::new(),
    };
    // The base task borrows the syntax trees; only a variant clones them to patch.
    let all = doc.merged_refs();
    let is_variant = |e: &&Entry| matches!(e, Entry::Block(b) if b.kind.value == "variant");
    let variants: Vec<&Block> = all
        .iter()
        .filter_map(|e| match e {
            Entry::Block(b) if b.kind.value == "variant" => Some(b),
            _ => None,
        })
        .collect();
    let mut owned: Vec<Entry> = Vec::new();
    let mut patched = false;
    let mut seen: Vec<&Spanned<String>> = Vec::new();
    for v in &variants {
        match &v.label {
            None => cx.error(
                Diagnostic::error(Code::Missing, v.kind.span, "a variant needs a name")
                    .with_help("write `variant open { ... }`"),
            ),
            Some(l) => {
                if let Some(first) = seen.iter().find(|s| s.value == l.name.value) {
                    cx.error(
                        Diagnostic::error(
                            Code::DuplicateVariant,
                            l.name.span,
                            format!("variant `{}` is defined twice", l.name.value),
                        )
                        .with_label(first.span, "first defined here"),
                    );
                } else {
                    seen.push(&l.name);
                }
            }
        }
    }
    let mut variant_name = None;
    if let Some(name) = variant {
        match variants
            .iter()
            .find(|v| v.label.as_ref().is_some_and(|l| l.name.value == name))
        {
            Some(v) => {
                owned = all
                    .iter()
                    .filter(|e| !is_variant(e))
                    .map(|e| (*e).clone())
                    .collect();
                patch::apply(&mut owned, v, &mut cx.diags);
                patched = true;
                variant_name = v.label.as_ref().map(|l| l.name.clone());
            }
            None => {
                let names: Vec<&str> = seen.iter().map(|s| s.value.as_str()).collect();
                let (_, help) = suggest::help_for(name, &names, "variant");
                cx.error(
                    Diagnostic::error(
                        Code::UnknownVariant,
                        Span::new(doc.root, 0, 0),
                        format!("there is no variant `{name}`"),
                    )
                    .with_help(help),
                );
            }
        }
    }
    let entries: Vec<&Entry> = if patched {
        owned.iter().collect()
    } else {
        all.iter().filter(|e| !is_variant(e)).copied().collect()
    };
    constants(&mut cx, &entries);
    let root_span = Span::new(doc.root, 0, 0);
    let mut top = Reader::new(&mut cx, entries.iter().copied(), "the file", root_span);
    top.accept_lets();
    let robots = top.named_blocks(&mut cx, "robot");
    if robots.len() > 1 {
        cx.error(
            Diagnostic::error(
                Code::Duplicate,
                robots[1].0.span,
                "only one `robot` per task",
            )
            .with_label(robots[0].0.span, "first robot"),
        );
    }
    let robot = robots
        .first()
        .map(|(n, b)| robot::lower(&mut cx, n.clone(), b));
    let objects: Vec<_> = top
        .named_blocks(&mut cx, "object")
        .iter()
        .map(|(n, b)| object::lower(&mut cx, n.clone(), b))
        .collect();
    let environment = match top.block(&mut cx, "environment") {
        Some(b) => environment::lower(&mut cx, &b),
        None => Environment {
            ground_height: param(0.0, root_span),
            ground_friction: param(environment::DEFAULT_GROUND_FRICTION, root_span),
            obstacles: Vec::new(),
        },
    };
    let task = top
        .block(&mut cx, "task")
        .map(|b| task::lower(&mut cx, &b, robot.as_ref(), &objects));
    let rules = match top.block(&mut cx, "rules") {
        Some(b) => rules::lower(&mut cx, &b, robot.as_ref(), &objects),
        None => rules::defaults(root_span),
    };
    let blocks = entries.iter().any(|e| matches!(e, Entry::Block(_)));
    if blocks && robot.is_none() {
        cx.error(
            Diagnostic::error(Code::Missing, root_span, "no `robot` block")
                .with_help("add `use \"robots/locobot.loco\"` or a `robot name { ... }` block"),
        );
    }
    if blocks && task.is_none() {
        cx.error(
            Diagnostic::error(Code::Missing, root_span, "no `task` block")
                .with_help("add `task { start { ... } goal { ... } }`"),
        );
    }
    top.finish(&mut cx);
    let problem = Problem {
        variant: variant_name,
        robot,
        objects,
        environment,
        task,
        rules,
    };
    Lowered {
        problem,
        diagnostics: dedup(cx.diags),
    }
}

/// Evaluate top-level `let`s in order; later ones may use earlier ones.
fn constants(cx: &mut Cx<'_>, entries: &[&Entry]) {
    let mut first: std::collections::HashMap<String, Span> = Default::default();
    for e in entries {
        let Entry::Let(l) = e else { continue };
        if let Some(s) = first.get(&l.name.value) {
            cx.error(
                Diagnostic::error(
                    Code::DuplicateConstant,
                    l.name.span,
                    format!("constant `{}` is defined twice", l.name.value),
                )
                .with_label(*s, "first defined here"),
            );
            continue;
        }
        first.insert(l.name.value.clone(), l.name.span);
        let r = eval::eval(
            &l.value,
            &Scope {
                constants: &cx.constants,
                bindings: &[],
            },
        );
        match r {
            Ok(v) => {
                cx.constants.insert(l.name.value.clone(), v);
            }
            Err(mut d) => {
                if d.code == Code::UnknownConstant {
                    let name = cx.sources.snippet(d.span).to_string();
                    if let Some(h) = eval::unknown_constant_help(
                        &name,
                        &Scope {
                            constants: &cx.constants,
                            bindings: &[],
                        },
                    ) {
                        d = d.with_help(h);
                    }
                }
                cx.error(d);
            }
        }
    }
}

pub(crate) fn param(value: f64, span: Span) -> Param {
    Param {
        value,
        span,
        tunable: None,
    }
}

pub(crate) fn vec3(value: [f64; 3], span: Span) -> Vec3 {
    Vec3 { value, span }
}

/// Normalise a direction; zero vectors are an error (returned as +z).
pub(crate) fn unit_vector(cx: &mut Cx<'_>, v: Vec3, what: &str) -> Vec3 {
    let n = v.value.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n < 1e-9 {
        cx.error(
            Diagnostic::error(Code::OutOfRange, v.span, format!("{what} must not be zero"))
                .with_span_label("zero vector"),
        );
        return vec3([0.0, 0.0, 1.0], v.span);
    }
    vec3([v.value[0] / n, v.value[1] / n, v.value[2] / n], v.span)
}

pub(crate) const LENGTH: &[Dim] = &[Dim::LENGTH];
pub(crate) const ANGLE: &[Dim] = &[Dim::ANGLE];
pub(crate) const PLAIN: &[Dim] = &[Dim::NONE];
