//! Cross-references between blocks: end effectors, affordances, objects and their
//! coordinates, postures, gaits. Each unknown name gets a "did you mean".

use crate::ast::{ContactRef, Object, Robot};
use crate::diagnostic::{Code, Diagnostic};
use crate::reader::Cx;
use crate::span::{Span, Spanned};
use crate::suggest;

pub fn unknown_name(cx: &mut Cx<'_>, what: &str, name: &Spanned<String>, candidates: &[&str]) {
    let (s, help) = suggest::help_for(&name.value, candidates, what);
    let mut d = Diagnostic::error(
        Code::UnknownReference,
        name.span,
        format!("unknown {what} `{}`", name.value),
    )
    .with_help(help);
    if let Some(s) = s {
        d = d.with_suggestion(name.span, s);
    }
    cx.error(d);
}

/// Check that `name` is an end effector of the robot (nothing to check without a robot).
pub fn end_effector(cx: &mut Cx<'_>, robot: Option<&Robot>, name: &Spanned<String>) -> bool {
    let Some(robot) = robot else { return true };
    if robot.end_effector(&name.value).is_some() {
        return true;
    }
    let names: Vec<&str> = robot
        .end_effectors
        .iter()
        .map(|e| e.name.value.as_str())
        .collect();
    unknown_name(cx, "end effector", name, &names);
    false
}

pub fn object<'o>(
    cx: &mut Cx<'_>,
    objects: &'o [Object],
    name: &Spanned<String>,
) -> Option<&'o Object> {
    if let Some(o) = objects.iter().find(|o| o.name.value == name.value) {
        return Some(o);
    }
    let names: Vec<&str> = objects.iter().map(|o| o.name.value.as_str()).collect();
    unknown_name(cx, "object", name, &names);
    None
}

/// `object.affordance` as a dotted name; returns (object, affordance) names when both exist.
pub fn affordance(
    cx: &mut Cx<'_>,
    objects: &[Object],
    path: &Spanned<Vec<String>>,
) -> Option<(Spanned<String>, Spanned<String>)> {
    if path.value.len() != 2 {
        cx.error(
            Diagnostic::error(
                Code::TypeMismatch,
                path.span,
                format!(
                    "expected `object.affordance`, found `{}`",
                    path.value.join(".")
                ),
            )
            .with_help("name the object, then the affordance: `door.handle`"),
        );
        return None;
    }
    let (os, as_) = split_spans(path.span, &path.value[0]);
    let oname = Spanned::new(path.value[0].clone(), os);
    let aname = Spanned::new(path.value[1].clone(), as_);
    let o = object(cx, objects, &oname)?;
    if o.affordance(&aname.value).is_none() {
        let names: Vec<&str> = o
            .affordances
            .iter()
            .map(|a| a.name.value.as_str())
            .collect();
        unknown_name(
            cx,
            &format!("affordance of `{}`", o.name.value),
            &aname,
            &names,
        );
        return None;
    }
    Some((oname, aname))
}

/// Spans of the two parts of `a.b` written at `span` (the first part has `first`'s length).
fn split_spans(span: Span, first: &str) -> (Span, Span) {
    let cut = (span.start + first.len() as u32).min(span.end);
    (
        Span { end: cut, ..span },
        Span {
            start: (cut + 1).min(span.end),
            ..span
        },
    )
}

/// An end effector paired with an affordance (initial contacts, `forbid`).
pub fn contact(
    cx: &mut Cx<'_>,
    robot: Option<&Robot>,
    objects: &[Object],
    ee: Spanned<String>,
    aff: &Spanned<Vec<String>>,
    span: Span,
) -> Option<ContactRef> {
    let ok = end_effector(cx, robot, &ee);
    let (object, affordance) = affordance(cx, objects, aff)?;
    ok.then_some(ContactRef {
        end_effector: ee,
        object,
        affordance,
        span,
    })
}
