//! The `robot` block: URDF, end effectors, postures, gaits, joint-limit and self-collision
//! overrides. Names that need the URDF (frames, joints, links) are checked by the compiler.

use super::{LENGTH, PLAIN, param};
use crate::ast::*;
use crate::diagnostic::{Code, Diagnostic};
use crate::reader::{BlockRef, Bounds, Cx, check_bounds, to_param};
use crate::span::Spanned;
use crate::units::Dim;

/// Default self-collision distance, m.
pub const DEFAULT_MIN_DISTANCE: f64 = 0.05;

pub fn lower(cx: &mut Cx<'_>, name: Spanned<String>, b: &BlockRef<'_>) -> Robot {
    let mut r = b.reader(cx, "a `robot` block");
    let urdf = r.req_text(cx, "urdf");
    let urdf = Spanned::new(
        if urdf.value.is_empty() {
            String::new()
        } else {
            cx.resolve_path(urdf.span, &urdf.value)
        },
        urdf.span,
    );
    let base_link = r.req_text(cx, "base_link");
    let end_effectors = r
        .named_blocks(cx, "end_effector")
        .into_iter()
        .map(|(n, eb)| end_effector(cx, n, &eb))
        .collect::<Vec<_>>();
    if end_effectors.is_empty() {
        cx.error(
            Diagnostic::error(
                Code::Missing,
                r.span(),
                "the robot has no `end_effector` blocks",
            )
            .with_help("declare feet and the arm: `end_effector LF_FOOT { ... }`"),
        );
    }
    let postures: Vec<Posture> = r
        .named_blocks(cx, "posture")
        .into_iter()
        .map(|(n, pb)| posture(cx, n, &pb))
        .collect();
    if !postures.iter().any(|p| p.name.value == "nominal") {
        cx.error(
            Diagnostic::error(
                Code::Missing,
                r.span(),
                "the robot has no `posture nominal` block",
            )
            .with_span_label("the nominal posture is required"),
        );
    }
    let gaits: Vec<Gait> = r
        .named_blocks(cx, "gait")
        .into_iter()
        .map(|(n, gb)| gait(cx, n, &gb))
        .collect();
    let joint_limits = match r.block(cx, "joint_limits") {
        Some(jb) => joint_limits(cx, &jb),
        None => JointLimits {
            enabled: Spanned::new(true, r.span()),
            scale: param(1.0, r.span()),
            overrides: Vec::new(),
        },
    };
    let self_collision = match r.block(cx, "self_collision") {
        Some(sb) => self_collision(cx, &sb),
        None => SelfCollision {
            enabled: Spanned::new(true, r.span()),
            min_distance: param(DEFAULT_MIN_DISTANCE, r.span()),
            pairs: Vec::new(),
        },
    };
    check_gait_phases(cx, &end_effectors, &gaits);
    r.finish(cx);
    Robot {
        name,
        urdf,
        base_link,
        end_effectors,
        postures,
        gaits,
        joint_limits,
        self_collision,
        span: b.span(),
    }
}

fn end_effector(cx: &mut Cx<'_>, name: Spanned<String>, b: &BlockRef<'_>) -> EndEffector {
    let mut r = b.reader(cx, &format!("end effector `{}`", name.value));
    let frame = r.text(cx, "frame").unwrap_or_else(|| name.clone());
    if !r.has("category") {
        r.missing(cx, "category", "`foot` or `arm`");
    }
    let category = r
        .choice(
            cx,
            "category",
            &[("foot", Category::Foot), ("arm", Category::Arm)],
        )
        .unwrap_or(Spanned::new(Category::Foot, r.span()));
    if !r.has("contact") {
        r.missing(cx, "contact", "`prehensile` or `nonprehensile`");
    }
    let contact = r
        .choice(
            cx,
            "contact",
            &[
                ("prehensile", ContactType::Prehensile),
                ("nonprehensile", ContactType::Nonprehensile),
            ],
        )
        .unwrap_or(Spanned::new(ContactType::Nonprehensile, r.span()));
    let radius = r.quantity_or(cx, "radius", Dim::LENGTH, 0.0);
    check_bounds(cx, &radius, "a contact radius", Some(0.0), None, false);
    let max_force = r.req_bounded(
        cx,
        "max_force",
        &[Dim::FORCE],
        "a force limit",
        Bounds::POSITIVE,
    );
    let max_torque = r.quantity(cx, "max_torque", &[Dim::TORQUE]);
    if let Some(t) = &max_torque {
        check_bounds(cx, t, "a torque limit", Some(0.0), None, true);
        if contact.value == ContactType::Nonprehensile {
            cx.error(
                Diagnostic::error(
                    Code::Inconsistent,
                    t.span,
                    "a nonprehensile contact transmits no torque",
                )
                .with_label(contact.span, "declared nonprehensile here")
                .with_help("remove `max_torque` or make the contact prehensile"),
            );
        }
    }
    r.finish(cx);
    EndEffector {
        name,
        frame,
        category,
        contact,
        radius,
        max_force,
        max_torque,
        span: b.span(),
    }
}

fn posture(cx: &mut Cx<'_>, name: Spanned<String>, b: &BlockRef<'_>) -> Posture {
    let mut r = b.reader(cx, &format!("posture `{}`", name.value));
    let base_height = r.req_bounded(
        cx,
        "base_height",
        LENGTH,
        "the base height",
        Bounds::POSITIVE,
    );
    let mut joints = Vec::new();
    if let Some(jb) = r.block(cx, "joints") {
        let mut jr = jb.reader(cx, "`joints`");
        for (k, v) in jr.map(cx) {
            if let Some(p) = to_param(cx, &v, &[Dim::ANGLE, Dim::LENGTH]) {
                joints.push((k, p));
            }
        }
        jr.finish(cx);
    }
    r.finish(cx);
    Posture {
        name,
        base_height,
        joints,
        span: b.span(),
    }
}

fn gait(cx: &mut Cx<'_>, name: Spanned<String>, b: &BlockRef<'_>) -> Gait {
    let mut r = b.reader(cx, &format!("gait `{}`", name.value));
    let standing = r.boolean(cx, "standing");
    let kind = if standing.as_ref().is_some_and(|s| s.value) {
        GaitKind::Standing
    } else {
        let period = r.req_bounded(
            cx,
            "period",
            &[Dim::TIME],
            "a gait period",
            Bounds::POSITIVE,
        );
        let duty_factor = r.req_bounded(
            cx,
            "duty_factor",
            PLAIN,
            "a duty factor",
            Bounds {
                lo: Some(0.0),
                hi: Some(1.0),
                strict_lo: true,
            },
        );
        let mut phases = Vec::new();
        match r.block(cx, "phases") {
            Some(pb) => {
                let mut pr = pb.reader(cx, "`phases`");
                for (k, v) in pr.map(cx) {
                    if let Some(p) = to_param(cx, &v, PLAIN) {
                        if !(0.0..1.0).contains(&p.value) {
                            cx.error(
                                Diagnostic::error(
                                    Code::OutOfRange,
                                    p.span,
                                    "a phase offset must be in [0, 1)",
                                )
                                .with_span_label(format!("this is {}", p.value)),
                            );
                        }
                        phases.push((k, p));
                    }
                }
                pr.finish(cx);
            }
            None => r.missing(cx, "phases", "a `phases { FOOT = offset ... }` block"),
        }
        GaitKind::Periodic {
            period,
            duty_factor,
            phases,
        }
    };
    r.finish(cx);
    Gait {
        name,
        kind,
        span: b.span(),
    }
}

fn joint_limits(cx: &mut Cx<'_>, b: &BlockRef<'_>) -> JointLimits {
    let mut r = b.reader(cx, "`joint_limits`");
    let enabled = r.boolean_or(cx, "enabled", true);
    let scale = r.quantity_or(cx, "scale", Dim::NONE, 1.0);
    check_bounds(
        cx,
        &scale,
        "a joint-limit scale",
        Some(0.0),
        Some(1.0),
        true,
    );
    let mut overrides = Vec::new();
    for (joint, jb) in r.named_blocks(cx, "joint") {
        let mut jr = jb.reader(cx, &format!("joint limit `{}`", joint.value));
        let dims = [Dim::ANGLE, Dim::LENGTH];
        let lower = jr.quantity(cx, "lower", &dims);
        let upper = jr.quantity(cx, "upper", &dims);
        if lower.is_none() && upper.is_none() && !jr.has("lower") && !jr.has("upper") {
            jr.missing(cx, "lower` or `upper", "a joint position");
        }
        if let (Some(l), Some(u)) = (&lower, &upper)
            && l.value > u.value
        {
            cx.error(
                Diagnostic::error(
                    Code::OutOfRange,
                    u.span,
                    "the upper limit is below the lower limit",
                )
                .with_label(l.span, "lower limit"),
            );
        }
        jr.finish(cx);
        overrides.push(JointLimitOverride {
            joint,
            lower,
            upper,
            span: jb.span(),
        });
    }
    r.finish(cx);
    JointLimits {
        enabled,
        scale,
        overrides,
    }
}

fn self_collision(cx: &mut Cx<'_>, b: &BlockRef<'_>) -> SelfCollision {
    let mut r = b.reader(cx, "`self_collision`");
    let enabled = r.boolean_or(cx, "enabled", true);
    let min_distance = r.quantity_or(cx, "min_distance", Dim::LENGTH, DEFAULT_MIN_DISTANCE);
    check_bounds(
        cx,
        &min_distance,
        "a minimum distance",
        Some(0.0),
        None,
        false,
    );
    let mut pairs = Vec::new();
    for pb in r.blocks(cx, "pair") {
        let mut pr = pb.reader(cx, "a collision `pair`");
        let links = pr.names(cx, "links");
        if links.is_none() && !pr.has("links") {
            pr.missing(cx, "links", "a list of two link names");
        }
        let enabled = pr.boolean_or(cx, "enabled", true).value;
        let min_distance = pr.quantity(cx, "min_distance", LENGTH);
        pr.finish(cx);
        let Some(links) = links else { continue };
        if links.len() != 2 {
            cx.error(Diagnostic::error(
                Code::TypeMismatch,
                pb.block.kind.span,
                format!("a pair names exactly two links, found {}", links.len()),
            ));
            continue;
        }
        let l: Vec<Spanned<String>> = links
            .into_iter()
            .map(|s| Spanned::new(s.value.join("."), s.span))
            .collect();
        pairs.push(CollisionPair {
            links: [l[0].clone(), l[1].clone()],
            enabled,
            min_distance,
            span: pb.span(),
        });
    }
    r.finish(cx);
    SelfCollision {
        enabled,
        min_distance,
        pairs,
    }
}

/// Every periodic gait gives a phase to each foot, and only to feet.
fn check_gait_phases(cx: &mut Cx<'_>, ees: &[EndEffector], gaits: &[Gait]) {
    let feet: Vec<&str> = ees
        .iter()
        .filter(|e| e.category.value == Category::Foot)
        .map(|e| e.name.value.as_str())
        .collect();
    for g in gaits {
        let GaitKind::Periodic { phases, .. } = &g.kind else {
            continue;
        };
        for (k, _) in phases {
            if !feet.contains(&k.value.as_str()) {
                super::refs::unknown_name(cx, "foot", k, &feet);
            }
        }
        let missing: Vec<&str> = feet
            .iter()
            .copied()
            .filter(|f| !phases.iter().any(|(k, _)| k.value == *f))
            .collect();
        if !missing.is_empty() && !phases.is_empty() {
            cx.error(Diagnostic::error(
                Code::Missing,
                g.name.span,
                format!(
                    "gait `{}` gives no phase to {}",
                    g.name.value,
                    missing.join(", ")
                ),
            ));
        }
    }
}
