//! The `task` block: start state, goal region over the reference space, workspace limits,
//! manipulators, gait and planner settings.

use super::{ANGLE, LENGTH, param, refs};
use crate::ast::*;
use crate::diagnostic::{Code, Diagnostic};
use crate::eval::Value;
use crate::reader::{BlockRef, Cx, Reader, check_bounds, to_interval, to_param, type_error};
use crate::span::{Span, Spanned};
use crate::units::{Dim, is_whole_multiple};

/// Tree-extension horizon T (the paper's 1.4 s).
pub const DEFAULT_HORIZON: f64 = 1.4;
/// OCP time step, s: the grid of the polished plan.
pub const DEFAULT_TIME_STEP: f64 = 0.05;
pub const DEFAULT_TIME_BUDGET: f64 = 60.0;
pub const DEFAULT_GOAL_BIAS: f64 = 0.5;
pub const DEFAULT_HEURISTIC_WEIGHT: f64 = 3.0;
pub const DEFAULT_SWITCH_COST: f64 = 1.0;
pub const DEFAULT_MAX_EXTENSIONS: u64 = 2000;

pub fn lower(cx: &mut Cx<'_>, b: &BlockRef<'_>, robot: Option<&Robot>, objects: &[Object]) -> Task {
    let mut r = b.reader(cx, "`task`");
    let at = r.span();
    let start = match r.block(cx, "start") {
        Some(sb) => start(cx, &sb, robot, objects),
        None => Start {
            base: BasePose {
                x: param(0.0, at),
                y: param(0.0, at),
                yaw: param(0.0, at),
            },
            posture: Spanned::new("nominal".into(), at),
            objects: Vec::new(),
            contacts: Vec::new(),
        },
    };
    let goal = match r.block(cx, "goal") {
        Some(gb) => goal(cx, &gb, objects),
        None => {
            r.missing(cx, "goal", "a `goal { ... }` block");
            Goal {
                base_x: None,
                base_y: None,
                base_yaw: None,
                objects: Vec::new(),
                span: at,
            }
        }
    };
    let workspace = r.block(cx, "workspace").map(|wb| workspace(cx, &wb));
    let manipulators = match r.names(cx, "manipulators") {
        Some(list) => {
            let mut out: Vec<Spanned<String>> = Vec::new();
            for n in list {
                let n = Spanned::new(n.value.join("."), n.span);
                if out.iter().any(|o| o.value == n.value) {
                    cx.error(Diagnostic::error(
                        Code::Duplicate,
                        n.span,
                        format!("`{}` is listed twice", n.value),
                    ));
                } else if refs::end_effector(cx, robot, &n) {
                    out.push(n);
                }
            }
            out
        }
        None => robot
            .map(|r| r.end_effectors.iter().map(|e| e.name.clone()).collect())
            .unwrap_or_default(),
    };
    let gait = r.text(cx, "gait");
    if let (Some(g), Some(robot)) = (&gait, robot)
        && robot.gait(&g.value).is_none()
    {
        let names: Vec<&str> = robot.gaits.iter().map(|g| g.name.value.as_str()).collect();
        refs::unknown_name(cx, "gait", g, &names);
    }
    let gait = gait.or_else(|| {
        robot
            .and_then(|r| r.gait("stand").or(r.gaits.first()))
            .map(|g| g.name.clone())
    });
    let planner = match r.block(cx, "planner") {
        Some(pb) => {
            let pr = pb.reader(cx, "`planner`");
            planner(cx, pr)
        }
        None => {
            let pr = Reader::new(cx, &[], "`planner`", at);
            planner(cx, pr)
        }
    };
    r.finish(cx);
    Task {
        start,
        goal,
        manipulators,
        gait,
        planner,
        workspace,
        span: b.span(),
    }
}

/// `workspace { x = lo..hi  y = lo..hi }`: each range (a length) must have positive width, and
/// the block must bound at least one axis. Whether start and goal lie inside is checked by the
/// compiler (it knows the base pose in SI after lowering every variant).
fn workspace(cx: &mut Cx<'_>, b: &BlockRef<'_>) -> Workspace {
    let mut r = b.reader(cx, "`workspace`");
    let x = workspace_axis(cx, &mut r, "x");
    let y = workspace_axis(cx, &mut r, "y");
    let written = r.has("x") || r.has("y");
    r.finish(cx);
    if !written {
        cx.error(
            Diagnostic::error(
                Code::Missing,
                b.block.kind.span,
                "the workspace bounds nothing",
            )
            .with_help("give `x = lo..hi` and/or `y = lo..hi` (world frame, lengths)"),
        );
    }
    Workspace {
        x,
        y,
        span: b.span(),
    }
}

/// One axis of the workspace: a length range of positive width.
fn workspace_axis(cx: &mut Cx<'_>, r: &mut Reader<'_>, key: &'static str) -> Option<Interval> {
    let i = r.interval(cx, key, LENGTH)?;
    if i.hi <= i.lo {
        cx.error(
            Diagnostic::error(
                Code::OutOfRange,
                i.span,
                format!("the workspace range for `{key}` has zero width"),
            )
            .with_span_label("zero width")
            .with_help("give the range the base may move in, `lo..hi` with lo < hi"),
        );
        return None;
    }
    Some(i)
}

fn base_pose(cx: &mut Cx<'_>, b: &BlockRef<'_>) -> BasePose {
    let mut r = b.reader(cx, "start `base`");
    let x = r.quantity_or(cx, "x", Dim::LENGTH, 0.0);
    let y = r.quantity_or(cx, "y", Dim::LENGTH, 0.0);
    let yaw = r.quantity_or(cx, "yaw", Dim::ANGLE, 0.0);
    r.finish(cx);
    BasePose { x, y, yaw }
}

/// Values written for one object: its name, the block, (coordinate, dimensions, value).
type ObjectValues = (
    Spanned<String>,
    Span,
    Vec<(Spanned<String>, &'static [Dim], crate::eval::Val)>,
);

/// The dimension of an object's coordinate (`None` if the coordinate does not exist).
fn coordinate_dim(o: &Object, name: &str) -> Option<&'static [Dim]> {
    match &o.kind {
        ObjectKind::Articulated(j) if j.name.value == name => {
            Some(if j.kind == JointKind::Revolute {
                ANGLE
            } else {
                LENGTH
            })
        }
        ObjectKind::Planar(_) if name == "x" || name == "y" => Some(LENGTH),
        ObjectKind::Planar(_) if name == "yaw" => Some(ANGLE),
        _ => None,
    }
}

/// `object name { coord = value ... }` blocks in `start` or `goal`: (object, coordinate, value).
fn object_values(cx: &mut Cx<'_>, r: &mut Reader<'_>, objects: &[Object]) -> Vec<ObjectValues> {
    let mut out = Vec::new();
    let mut seen: Vec<Spanned<String>> = Vec::new();
    for (name, ob) in r.named_blocks(cx, "object") {
        if seen.iter().any(|s| s.value == name.value) {
            continue;
        }
        seen.push(name.clone());
        let mut or = ob.reader(cx, &format!("object `{}`", name.value));
        let entries = or.map(cx);
        or.finish(cx);
        let Some(o) = refs::object(cx, objects, &name) else {
            continue;
        };
        let mut coords = Vec::new();
        for (k, v) in entries {
            match coordinate_dim(o, &k.value) {
                Some(dims) => coords.push((k, dims, v)),
                None => refs::unknown_name(
                    cx,
                    &format!("coordinate of `{}`", o.name.value),
                    &k,
                    &o.coordinates(),
                ),
            }
        }
        out.push((name, ob.span(), coords));
    }
    out
}

fn start(cx: &mut Cx<'_>, b: &BlockRef<'_>, robot: Option<&Robot>, objects: &[Object]) -> Start {
    let mut r = b.reader(cx, "`start`");
    let at = r.span();
    let base = match r.block(cx, "base") {
        Some(bb) => base_pose(cx, &bb),
        None => BasePose {
            x: param(0.0, at),
            y: param(0.0, at),
            yaw: param(0.0, at),
        },
    };
    let posture = r
        .text(cx, "posture")
        .unwrap_or(Spanned::new("nominal".into(), at));
    if let Some(robot) = robot
        && robot.posture(&posture.value).is_none()
        && !robot.postures.is_empty()
    {
        let names: Vec<&str> = robot
            .postures
            .iter()
            .map(|p| p.name.value.as_str())
            .collect();
        refs::unknown_name(cx, "posture", &posture, &names);
    }
    let mut states = Vec::new();
    for (object, span, coords) in object_values(cx, &mut r, objects) {
        let mut coordinates = Vec::new();
        for (k, dims, v) in coords {
            if let Some(p) = to_param(cx, &v, dims) {
                coordinates.push((k, p));
            }
        }
        states.push(ObjectState {
            object,
            coordinates,
            span,
        });
    }
    // Range checks against articulated joint ranges.
    for s in &states {
        let Some(ObjectKind::Articulated(j)) = objects
            .iter()
            .find(|o| o.name.value == s.object.value)
            .map(|o| &o.kind)
        else {
            continue;
        };
        for (_, p) in &s.coordinates {
            if !j.range.contains(p.value) {
                cx.error(
                    Diagnostic::error(
                        Code::OutOfRange,
                        p.span,
                        "the start value lies outside the joint range",
                    )
                    .with_label(j.range.span, "joint range"),
                );
            }
        }
    }
    let mut contacts = Vec::new();
    if let Some(cb) = r.block(cx, "contacts") {
        let mut c = cb.reader(cx, "`contacts`");
        for (ee, v) in c.map(cx) {
            match &v.v {
                Value::Name(path) => {
                    let path = Spanned::new(path.clone(), v.span);
                    if let Some(cr) =
                        refs::contact(cx, robot, objects, ee.clone(), &path, ee.span.to(v.span))
                    {
                        contacts.push(cr);
                    }
                }
                other => cx.error(type_error(
                    v.span,
                    "an affordance `object.affordance`",
                    other,
                )),
            }
        }
        c.finish(cx);
    }
    r.finish(cx);
    Start {
        base,
        posture,
        objects: states,
        contacts,
    }
}

fn goal(cx: &mut Cx<'_>, b: &BlockRef<'_>, objects: &[Object]) -> Goal {
    let mut r = b.reader(cx, "`goal`");
    let (mut base_x, mut base_y, mut base_yaw) = (None, None, None);
    if let Some(bb) = r.block(cx, "base") {
        let mut g = bb.reader(cx, "goal `base`");
        base_x = g.interval(cx, "x", LENGTH);
        base_y = g.interval(cx, "y", LENGTH);
        base_yaw = g.interval(cx, "yaw", ANGLE);
        g.finish(cx);
    }
    let mut goals = Vec::new();
    for (object, _, coords) in object_values(cx, &mut r, objects) {
        for (k, dims, v) in coords {
            if let Some(range) = to_interval(cx, &v, dims) {
                goals.push(ObjectGoal {
                    object: object.clone(),
                    coordinate: k,
                    range,
                });
            }
        }
    }
    r.finish(cx);
    let written = b.block.entries.iter().any(|e| {
        matches!(
            e,
            crate::syntax::Entry::Block(_) | crate::syntax::Entry::Repeat(_)
        )
    });
    if !written {
        cx.error(
            Diagnostic::error(Code::Missing, b.block.kind.span, "the goal region is empty")
                .with_help("give `base { x = ... }` and/or `object name { coordinate = lo..hi }`"),
        );
    }
    Goal {
        base_x,
        base_y,
        base_yaw,
        objects: goals,
        span: b.span(),
    }
}

/// An error at `step` when the horizon is not a whole number of it (`key` names the setting).
fn whole_steps(cx: &mut Cx<'_>, horizon: &Param, step: &Param, key: &str) {
    if horizon.value > 0.0 && step.value > 0.0 && !is_whole_multiple(horizon.value, step.value) {
        cx.error(
            Diagnostic::error(
                Code::OutOfRange,
                step.span,
                format!(
                    "the horizon ({} s) is not a whole number of `{key}`s",
                    horizon.value
                ),
            )
            .with_span_label(format!("this is {} s", step.value)),
        );
    }
}

/// The written `search_time_step`, checked: within the horizon, at least the time step, and
/// a whole divisor of the horizon (`None` when not written: the compiler picks it).
fn search_step(
    cx: &mut Cx<'_>,
    r: &mut Reader<'_>,
    horizon: &Param,
    time_step: &Param,
) -> Option<Param> {
    let p = r.quantity(cx, "search_time_step", &[Dim::TIME])?;
    check_bounds(
        cx,
        &p,
        "the search time step",
        Some(0.0),
        Some(horizon.value),
        true,
    );
    if p.value > 0.0 && p.value < time_step.value * (1.0 - 1e-9) {
        cx.error(
            Diagnostic::error(
                Code::OutOfRange,
                p.span,
                format!(
                    "the search time step must be at least the time step ({} s)",
                    time_step.value
                ),
            )
            .with_span_label(format!("this is {} s", p.value))
            .with_help("polishing carries the searched plan onto the finer time step's grid"),
        );
    } else if p.value > 0.0 {
        whole_steps(cx, horizon, &p, "search_time_step");
    }
    Some(p)
}

fn planner(cx: &mut Cx<'_>, mut r: Reader<'_>) -> PlannerSettings {
    let horizon = r.quantity_or(cx, "horizon", Dim::TIME, DEFAULT_HORIZON);
    check_bounds(cx, &horizon, "the horizon", Some(0.0), None, true);
    let time_step = r.quantity_or(cx, "time_step", Dim::TIME, DEFAULT_TIME_STEP);
    check_bounds(
        cx,
        &time_step,
        "the time step",
        Some(0.0),
        Some(horizon.value),
        true,
    );
    whole_steps(cx, &horizon, &time_step, "time_step");
    let search_time_step = search_step(cx, &mut r, &horizon, &time_step);
    let seed = r.count(cx, "seed").unwrap_or(Spanned::new(0, r.span()));
    let time_budget = r.quantity_or(cx, "time_budget", Dim::TIME, DEFAULT_TIME_BUDGET);
    check_bounds(cx, &time_budget, "the time budget", Some(0.0), None, true);
    let goal_bias = r.quantity_or(cx, "goal_bias", Dim::NONE, DEFAULT_GOAL_BIAS);
    check_bounds(cx, &goal_bias, "the goal bias", Some(0.0), Some(1.0), false);
    let heuristic_weight =
        r.quantity_or(cx, "heuristic_weight", Dim::NONE, DEFAULT_HEURISTIC_WEIGHT);
    check_bounds(
        cx,
        &heuristic_weight,
        "the heuristic weight",
        Some(1.0),
        None,
        false,
    );
    let switch_cost = r.quantity_or(cx, "switch_cost", Dim::NONE, DEFAULT_SWITCH_COST);
    check_bounds(cx, &switch_cost, "the switch cost", Some(0.0), None, false);
    let max_extensions = r
        .count(cx, "max_extensions")
        .unwrap_or(Spanned::new(DEFAULT_MAX_EXTENSIONS, r.span()));
    r.finish(cx);
    PlannerSettings {
        horizon,
        time_step,
        search_time_step,
        seed,
        time_budget,
        goal_bias,
        heuristic_weight,
        switch_cost,
        max_extensions,
    }
}
