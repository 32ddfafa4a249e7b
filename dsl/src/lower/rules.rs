//! The `rules` block: contact-switching rules the compiler turns into its action table.
//! Vocabulary (agreed with the compiler): `min_locomoting_feet`, `disabled`,
//! `no_immediate_undo`, `reach { enabled, default_radius, radius { EE = r } }`,
//! `forbid EE with object.affordance`, `max_closed_contacts`.

use super::{param, refs};
use crate::ast::*;
use crate::diagnostic::{Code, Diagnostic};
use crate::reader::{BlockRef, Cx, check_bounds, to_param};
use crate::span::{Span, Spanned};
use crate::units::Dim;

pub const DEFAULT_MIN_LOCOMOTING_FEET: u64 = 3;
pub const DEFAULT_REACH_RADIUS: f64 = 1.5;

pub fn defaults(at: Span) -> Rules {
    Rules {
        min_locomoting_feet: Spanned::new(DEFAULT_MIN_LOCOMOTING_FEET, at),
        disabled: Vec::new(),
        no_immediate_undo: Spanned::new(true, at),
        reach: ReachGate {
            enabled: Spanned::new(true, at),
            radii: Vec::new(),
            default_radius: param(DEFAULT_REACH_RADIUS, at),
        },
        forbid: Vec::new(),
        max_closed_contacts: None,
        span: at,
    }
}

pub fn lower(
    cx: &mut Cx<'_>,
    b: &BlockRef<'_>,
    robot: Option<&Robot>,
    objects: &[Object],
) -> Rules {
    let mut r = b.reader(cx, "`rules`");
    let at = r.span();
    let mut rules = defaults(at);
    rules.span = b.span();
    if let Some(n) = r.count(cx, "min_locomoting_feet") {
        if let Some(robot) = robot {
            let feet = robot
                .end_effectors
                .iter()
                .filter(|e| e.category.value == Category::Foot)
                .count() as u64;
            if n.value > feet {
                cx.error(
                    Diagnostic::error(
                        Code::OutOfRange,
                        n.span,
                        format!("the robot has only {feet} feet"),
                    )
                    .with_span_label(format!("asks for {}", n.value)),
                );
            }
        }
        rules.min_locomoting_feet = n;
    }
    if let Some(list) = r.names(cx, "disabled") {
        for n in list {
            let n = Spanned::new(n.value.join("."), n.span);
            if refs::end_effector(cx, robot, &n) {
                rules.disabled.push(n);
            }
        }
    }
    if let Some(b) = r.boolean(cx, "no_immediate_undo") {
        rules.no_immediate_undo = b;
    }
    if let Some(rb) = r.block(cx, "reach") {
        let mut g = rb.reader(cx, "`reach`");
        rules.reach.enabled = g.boolean_or(cx, "enabled", true);
        rules.reach.default_radius =
            g.quantity_or(cx, "default_radius", Dim::LENGTH, DEFAULT_REACH_RADIUS);
        check_bounds(
            cx,
            &rules.reach.default_radius,
            "a reach radius",
            Some(0.0),
            None,
            true,
        );
        if let Some(radb) = g.block(cx, "radius") {
            let mut m = radb.reader(cx, "`radius`");
            for (ee, v) in m.map(cx) {
                let Some(p) = to_param(cx, &v, &[Dim::LENGTH]) else {
                    continue;
                };
                check_bounds(cx, &p, "a reach radius", Some(0.0), None, true);
                if refs::end_effector(cx, robot, &ee) {
                    rules.reach.radii.push((ee, p));
                }
            }
            m.finish(cx);
        }
        g.finish(cx);
    }
    for (ee, aff, span) in r.forbids(cx) {
        if ee.value.len() != 1 {
            cx.error(Diagnostic::error(
                Code::TypeMismatch,
                ee.span,
                "expected an end effector name",
            ));
            continue;
        }
        let ee = Spanned::new(ee.value[0].clone(), ee.span);
        if let Some(c) = refs::contact(cx, robot, objects, ee, &aff, span) {
            rules.forbid.push(c);
        }
    }
    rules.max_closed_contacts = r.count(cx, "max_closed_contacts");
    if let Some(m) = &rules.max_closed_contacts
        && m.value == 0
    {
        cx.error(Diagnostic::warning(
            Code::OutOfRange,
            m.span,
            "a cap of 0 closed contacts forbids all manipulation",
        ));
    }
    r.finish(cx);
    rules
}
