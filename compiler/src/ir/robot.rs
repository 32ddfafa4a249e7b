//! Lowering the `robot` block against its URDF: load it through the source loader, bind end
//! effectors to frames (with "did you mean"), resolve posture joints, joint-limit overrides and
//! self-collision links, and find each limb's root for the reach gate.

use locoman_dsl::ast;
use locoman_dsl::source::join_relative;
use locoman_dsl::suggest::help_for;
use locoman_dsl::{Code, Diagnostic, SourceLoader, Span};
use locoman_model::{FrameKind, RobotModel};

use super::data::*;
use super::models::{limb_root_frame, robot_model};
use crate::contact::{ContactType, LimbCategory};

/// Robot models already built from a URDF (and SRDF) text, so the variants of one document
/// load their URDF once, and a long-lived caller (`locoman watch`, through
/// [`super::lower::lower_with_cache`]) does not rebuild the model when an edit leaves the URDF
/// and SRDF unchanged. Keyed by the texts themselves, so a changed file is always rebuilt.
#[derive(Default)]
pub struct RobotCache {
    models: Vec<(String, Option<String>, RobotModel)>,
    builds: usize,
}

/// Models a [`RobotCache`] keeps (the most recent ones): enough for a document's variants and
/// an edit back and forth, bounded so a long watch session does not grow without end.
const ROBOT_CACHE_CAPACITY: usize = 4;

impl RobotCache {
    /// How many robot models this cache had to build from a URDF (cache misses), for callers
    /// that report or test the reuse.
    pub fn builds(&self) -> usize {
        self.builds
    }
}

/// "`typed` is not a {what} of the URDF" with a did-you-mean suggestion.
pub(crate) fn unknown(
    span: Span,
    typed: &str,
    what: &str,
    candidates: &[&str],
    context: &str,
) -> Diagnostic {
    let (best, help) = help_for(typed, candidates, what);
    let mut d = Diagnostic::error(
        Code::UnknownReference,
        span,
        format!("`{typed}` is not a {what} {context}"),
    )
    .with_span_label(format!("unknown {what}"))
    .with_help(help);
    if let Some(b) = best {
        d = d.with_suggestion(span, b);
    }
    d
}

/// The URDF and SRDF texts, read through the loader.
fn read_sources(
    r: &ast::Robot,
    loader: &dyn SourceLoader,
    diags: &mut Vec<Diagnostic>,
) -> Option<(String, Option<String>)> {
    let path = &r.urdf.value;
    let bytes = match loader.load(path) {
        Ok(b) => b,
        Err(why) => {
            diags.push(
                Diagnostic::error(
                    Code::UseNotFound,
                    r.urdf.span,
                    format!("cannot read the URDF `{path}`: {why}"),
                )
                .with_span_label("the robot's URDF")
                .with_help("the path is relative to the file it is written in"),
            );
            return None;
        }
    };
    let Ok(text) = String::from_utf8(bytes) else {
        diags.push(Diagnostic::error(
            Code::InvalidUtf8,
            r.urdf.span,
            format!("the URDF `{path}` is not valid UTF-8"),
        ));
        return None;
    };
    // Where ROS packages put the SRDF: `name.srdf` beside the URDF, or `../srdf/name.srdf`.
    let stem = path.rsplit('/').next().unwrap_or(path);
    let stem = stem.strip_suffix(".urdf").unwrap_or(stem);
    let srdf = [format!("{stem}.srdf"), format!("../srdf/{stem}.srdf")]
        .iter()
        .find_map(|c| loader.load(&join_relative(path, c)).ok())
        .and_then(|b| String::from_utf8(b).ok());
    Some((text, srdf))
}

/// Lowers the robot; `None` when the URDF cannot be used at all.
pub(crate) fn lower_robot(
    r: &ast::Robot,
    task: &ast::Task,
    reach: &ast::ReachGate,
    loader: &dyn SourceLoader,
    cache: &mut RobotCache,
    diags: &mut Vec<Diagnostic>,
) -> Option<(RobotIr, RobotModel)> {
    let (urdf_text, srdf_text) = read_sources(r, loader, diags)?;
    let cached = cache
        .models
        .iter()
        .find(|(u, s, _)| *u == urdf_text && *s == srdf_text)
        .map(|(_, _, m)| m.clone());
    let built = match cached {
        Some(m) => Ok(m),
        None => {
            cache.builds += 1;
            robot_model(&urdf_text, srdf_text.as_deref())
        }
    };
    let model = match built {
        Ok(m) => {
            if !cache
                .models
                .iter()
                .any(|(u, s, _)| *u == urdf_text && *s == srdf_text)
            {
                if cache.models.len() >= ROBOT_CACHE_CAPACITY {
                    cache.models.remove(0);
                }
                cache
                    .models
                    .push((urdf_text.clone(), srdf_text.clone(), m.clone()));
            }
            m
        }
        Err(e) => {
            diags.push(
                Diagnostic::error(
                    Code::Inconsistent,
                    r.urdf.span,
                    format!("the URDF `{}` does not load: {e}", r.urdf.value),
                )
                .with_span_label("this URDF"),
            );
            return None;
        }
    };
    for w in &model.warnings {
        diags.push(Diagnostic::warning(
            Code::Inconsistent,
            r.urdf.span,
            format!("URDF: {w}"),
        ));
    }
    check_base_link(r, &model, diags);
    let end_effectors = end_effectors(r, task, reach, &model, diags);
    // Joints a posture does not name keep their `nominal` value (then 0).
    let nominal = r
        .postures
        .iter()
        .find(|p| p.name.value == "nominal")
        .map(|p| posture(p, &model, vec![0.0; model.joints.len()], &mut Vec::new()).joints);
    let base = nominal.unwrap_or_else(|| vec![0.0; model.joints.len()]);
    let postures = r
        .postures
        .iter()
        .map(|p| posture(p, &model, base.clone(), diags))
        .collect();
    let gaits = r.gaits.iter().map(|g| gait(g, r)).collect();
    let joint_limits = joint_limits(&r.joint_limits, &model, diags);
    let self_collision = self_collision(&r.self_collision, &model, diags);
    let ir = RobotIr {
        name: r.name.value.clone(),
        urdf_path: r.urdf.value.clone(),
        urdf_text,
        srdf_text,
        base_link: model.bodies[0].link.clone(),
        end_effectors,
        postures,
        gaits,
        joint_limits,
        self_collision,
    };
    Some((ir, model))
}

fn check_base_link(r: &ast::Robot, model: &RobotModel, diags: &mut Vec<Diagnostic>) {
    let root = &model.bodies[0].link;
    let name = &r.base_link.value;
    if name == root {
        return;
    }
    if model.links.iter().any(|l| &l.name == name) {
        diags.push(
            Diagnostic::error(
                Code::Inconsistent,
                r.base_link.span,
                format!("`{name}` is not the URDF's root link"),
            )
            .with_span_label("the floating base must be the root")
            .with_help(format!("the root link of this URDF is `{root}`"))
            .with_suggestion(r.base_link.span, root.clone()),
        );
    } else {
        let links: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
        diags.push(unknown(
            r.base_link.span,
            name,
            "link",
            &links,
            "of the URDF",
        ));
    }
}

fn end_effectors(
    r: &ast::Robot,
    task: &ast::Task,
    reach: &ast::ReachGate,
    model: &RobotModel,
    diags: &mut Vec<Diagnostic>,
) -> Vec<EndEffectorIr> {
    let frames: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
    let all_manipulate = task.manipulators.is_empty();
    r.end_effectors
        .iter()
        .map(|e| {
            let frame_id = model.frame_id(&e.frame.value);
            if frame_id.is_none() {
                let mut d = unknown(e.frame.span, &e.frame.value, "frame", &frames, "of the URDF (links and fixed joints)");
                if e.frame.span == e.name.span {
                    d = d.with_label(e.name.span, "the frame defaults to the end effector's name; set `frame = \"...\"`");
                }
                diags.push(d);
            }
            let root = frame_id.and_then(|f| limb_root_frame(model, f));
            if let (Some(f), None) = (frame_id, root) {
                diags.push(
                    Diagnostic::error(Code::Inconsistent, e.frame.span, format!("frame `{}` is fixed to the base `{}`", e.frame.value, model.frames[f].name))
                        .with_span_label("not on a limb")
                        .with_help("an end effector is the tip of a limb: name a link below a hip or shoulder joint"),
                );
            }
            let radius = reach.radii.iter().find(|(n, _)| n.value == e.name.value).map_or(reach.default_radius.value, |(_, p)| p.value);
            EndEffectorIr {
                name: e.name.value.clone(),
                frame: e.frame.value.clone(),
                frame_id: frame_id.unwrap_or(0),
                limb_root_frame: root.unwrap_or(0),
                category: match e.category.value {
                    ast::Category::Foot => LimbCategory::Foot,
                    ast::Category::Arm => LimbCategory::Arm,
                },
                contact: match e.contact.value {
                    ast::ContactType::Prehensile => ContactType::Prehensile,
                    ast::ContactType::Nonprehensile => ContactType::Nonprehensile,
                },
                radius: e.radius.value,
                max_force: e.max_force.value,
                max_torque: e.max_torque.map(|t| t.value),
                manipulator: all_manipulate || task.manipulators.iter().any(|m| m.value == e.name.value),
                reach_radius: reach.enabled.value.then_some(radius),
            }
        })
        .collect()
}

/// A joint name that is not an actuated joint: a fixed joint gets its own message.
fn unknown_joint(model: &RobotModel, name: &str, span: Span) -> Diagnostic {
    if model
        .frames
        .iter()
        .any(|f| f.kind == FrameKind::FixedJoint && f.name == name)
    {
        return Diagnostic::error(
            Code::Inconsistent,
            span,
            format!("`{name}` is a fixed joint of the URDF; it has no position"),
        )
        .with_span_label("fixed joint")
        .with_help("only actuated (revolute, continuous, prismatic) joints can be set");
    }
    let joints: Vec<&str> = model.joint_names().collect();
    unknown(
        span,
        name,
        "joint",
        &joints,
        "of the URDF (actuated joints)",
    )
}

fn posture(
    p: &ast::Posture,
    model: &RobotModel,
    mut joints: Vec<f64>,
    diags: &mut Vec<Diagnostic>,
) -> PostureIr {
    for (name, value) in &p.joints {
        match model.joint_id(&name.value) {
            Some(j) => joints[j] = value.value,
            None => diags.push(unknown_joint(model, &name.value, name.span)),
        }
    }
    PostureIr {
        name: p.name.value.clone(),
        base_height: p.base_height.value,
        joints,
    }
}

fn gait(g: &ast::Gait, r: &ast::Robot) -> GaitIr {
    let kind = match &g.kind {
        ast::GaitKind::Standing => GaitKindIr::Standing,
        ast::GaitKind::Periodic {
            period,
            duty_factor,
            phases,
        } => GaitKindIr::Periodic {
            period: period.value,
            duty_factor: duty_factor.value,
            phases: r
                .end_effectors
                .iter()
                .map(|e| {
                    phases
                        .iter()
                        .find(|(n, _)| n.value == e.name.value)
                        .map(|(_, p)| p.value)
                })
                .collect(),
        },
    };
    GaitIr {
        name: g.name.value.clone(),
        kind,
    }
}

fn joint_limits(
    l: &ast::JointLimits,
    model: &RobotModel,
    diags: &mut Vec<Diagnostic>,
) -> JointLimitsIr {
    let scale = l.scale.value;
    let mut position: Vec<[f64; 2]> = model
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower, j.limits.upper);
            if lo.is_finite() && hi.is_finite() {
                let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo) * scale);
                [c - h, c + h]
            } else {
                [lo, hi]
            }
        })
        .collect();
    for o in &l.overrides {
        let Some(j) = model.joint_id(&o.joint.value) else {
            diags.push(unknown_joint(model, &o.joint.value, o.joint.span));
            continue;
        };
        if let Some(lo) = o.lower {
            position[j][0] = lo.value;
        }
        if let Some(hi) = o.upper {
            position[j][1] = hi.value;
        }
        if position[j][0] > position[j][1] {
            diags.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    o.span,
                    format!(
                        "joint `{}`: the limits become [{}, {}], an empty range",
                        o.joint.value, position[j][0], position[j][1]
                    ),
                )
                .with_help(format!(
                    "the URDF range is [{}, {}]",
                    model.joints[j].limits.lower, model.joints[j].limits.upper
                )),
            );
        }
    }
    JointLimitsIr {
        enabled: l.enabled.value,
        position,
        velocity: model.joints.iter().map(|j| j.limits.velocity).collect(),
        effort: model.joints.iter().map(|j| j.limits.effort).collect(),
    }
}

fn self_collision(
    s: &ast::SelfCollision,
    model: &RobotModel,
    diags: &mut Vec<Diagnostic>,
) -> SelfCollisionIr {
    let links: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
    let mut excluded = Vec::new();
    let mut margins = Vec::new();
    for p in &s.pairs {
        let mut ok = true;
        for l in &p.links {
            if !links.contains(&l.value.as_str()) {
                diags.push(unknown(l.span, &l.value, "link", &links, "of the URDF"));
                ok = false;
            }
        }
        if !ok {
            continue;
        }
        let (a, b) = (p.links[0].value.clone(), p.links[1].value.clone());
        let pair = if a <= b { [a, b] } else { [b, a] };
        if p.enabled {
            margins.push((
                pair,
                p.min_distance.map_or(s.min_distance.value, |m| m.value),
            ));
        } else {
            excluded.push(pair);
        }
    }
    SelfCollisionIr {
        enabled: s.enabled.value,
        min_distance: s.min_distance.value,
        excluded,
        margins,
    }
}
