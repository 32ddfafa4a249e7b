//! Lowering: dsl [`Problem`] + URDF → [`ProblemIr`], with the semantic checks the dsl cannot
//! make without the robot and object models. Every check reports a [`Diagnostic`] pointing into
//! the task file; lowering never fails with `Err` and never panics on bad input. A problem with
//! errors yields no IR (its diagnostics say why).
//!
//! Checks, in order: the URDF loads (through the loader; the SRDF beside it is optional); the
//! base link is its root; end-effector frames exist (did-you-mean) and lie on a limb; posture,
//! joint-limit and collision-pair names exist; affordances lie on their object's shapes within
//! [`ON_SURFACE_TOLERANCE`] (prehensile points within [`HANDLE_STANDOFF`], since handles are
//! often not modelled as shapes); goal intervals have positive width and meet their
//! coordinate's range; the start base lies inside the task's workspace and base goal intervals
//! meet it; the start posture is within the joint limits, object coordinates within
//! their ranges, the start contact state is allowed by the rules, and robot, objects and
//! obstacles do not overlap at the start.

use locoman_dsl::ast::{self, Problem};
use locoman_dsl::diagnostic::dedup;
use locoman_dsl::{Code, Diagnostic, Document, SourceLoader, Span};

use super::ProblemIr;
use super::data::*;
use super::geometry::{centroid, signed_distance};
use super::models::{object_model, rpy_rotation};
use super::robot::{RobotCache, lower_robot};
use super::start::{check_collisions, check_joints, configuration, object_coordinates};
use crate::contact::{Affordance, AffordanceKind, Catalog, ContactState, EndEffector};
use crate::rules::{ContactCap, ForbidPairing, RuleConfig, RuleSet};

/// Largest distance (m) between a nonprehensile affordance and its object's surface.
pub const ON_SURFACE_TOLERANCE: f64 = 0.02;
/// Largest distance (m) between a prehensile point and its object's surface: a handle's
/// standoff from the door it is mounted on.
pub const HANDLE_STANDOFF: f64 = 0.08;

/// One problem's lowering: the IR when there were no errors, and the diagnostics.
#[derive(Debug)]
pub struct Lowering {
    /// The IR, when no error was found.
    pub ir: Option<ProblemIr>,
    /// Semantic diagnostics (the dsl's are not repeated here).
    pub diagnostics: Vec<Diagnostic>,
}

/// One variant of a document: dsl and compiler diagnostics together.
#[derive(Debug)]
pub struct VariantLowering {
    /// `None` for the base task.
    pub variant: Option<String>,
    /// The IR, when neither the dsl nor the compiler found an error.
    pub ir: Option<ProblemIr>,
    /// The dsl's and the compiler's diagnostics for this variant.
    pub diagnostics: Vec<Diagnostic>,
}

/// The base task and every variant of a document.
#[derive(Debug)]
pub struct CompiledDocument {
    /// Base task first, then variants in definition order.
    pub variants: Vec<VariantLowering>,
    /// All diagnostics (reading, parsing, every variant), sorted, repeats removed.
    pub diagnostics: Vec<Diagnostic>,
}

impl CompiledDocument {
    /// Whether any diagnostic is an error (then some variant has no IR).
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The lowering of a variant (`None`: the base task).
    pub fn variant(&self, name: Option<&str>) -> Option<&VariantLowering> {
        self.variants.iter().find(|v| v.variant.as_deref() == name)
    }
}

/// Lowers the base task and every variant of `doc`.
pub fn compile_document(doc: &Document, loader: &dyn SourceLoader) -> CompiledDocument {
    let mut names: Vec<Option<String>> = vec![None];
    for v in doc.variants() {
        if !names.iter().any(|n| n.as_deref() == Some(v.value.as_str())) {
            names.push(Some(v.value));
        }
    }
    let mut all = doc.diagnostics.clone();
    let parse_errors = doc.diagnostics.iter().any(Diagnostic::is_error);
    let mut variants = Vec::new();
    let mut cache = RobotCache::default();
    for name in names {
        let lowered = doc.lower(name.as_deref(), loader);
        let mut diagnostics = lowered.diagnostics;
        let mut ir = None;
        if !parse_errors && !diagnostics.iter().any(Diagnostic::is_error) {
            let l = lower_cached(&lowered.problem, loader, &mut cache);
            diagnostics.extend(l.diagnostics);
            ir = l.ir;
        }
        all.extend(diagnostics.iter().cloned());
        variants.push(VariantLowering {
            variant: name,
            ir,
            diagnostics: dedup(diagnostics),
        });
    }
    CompiledDocument {
        variants,
        diagnostics: dedup(all),
    }
}

/// Lowers one problem (as built by [`Document::lower`] without errors).
pub fn lower(problem: &Problem, loader: &dyn SourceLoader) -> Lowering {
    lower_cached(problem, loader, &mut RobotCache::default())
}

/// [`lower`] with robot models reused from (and added to) `cache`: a caller that lowers the
/// same task again and again (the watch loop) keeps one cache, so an edit that leaves the URDF
/// and SRDF unchanged does not rebuild the robot model.
pub fn lower_with_cache(
    problem: &Problem,
    loader: &dyn SourceLoader,
    cache: &mut RobotCache,
) -> Lowering {
    lower_cached(problem, loader, cache)
}

fn lower_cached(problem: &Problem, loader: &dyn SourceLoader, cache: &mut RobotCache) -> Lowering {
    let mut diags = Vec::new();
    let ir = build(problem, loader, cache, &mut diags);
    let ir = if diags.iter().any(Diagnostic::is_error) {
        None
    } else {
        ir
    };
    Lowering {
        ir,
        diagnostics: diags,
    }
}

fn build(
    problem: &Problem,
    loader: &dyn SourceLoader,
    cache: &mut RobotCache,
    diags: &mut Vec<Diagnostic>,
) -> Option<ProblemIr> {
    let (Some(robot), Some(task)) = (&problem.robot, &problem.task) else {
        return None; // the dsl has reported the missing block
    };
    let (robot_ir, model) = lower_robot(robot, task, &problem.rules.reach, loader, cache, diags)?;
    let mut objects: Vec<ObjectIr> = problem
        .objects
        .iter()
        .map(|o| lower_object(o, diags))
        .collect();
    qualify_affordance_names(&mut objects);
    let environment = EnvironmentIr {
        ground_height: problem.environment.ground_height.value,
        ground_friction: problem.environment.ground_friction.value,
        obstacles: problem
            .environment
            .obstacles
            .iter()
            .map(|s| shape(s, [0.0; 3]))
            .collect(),
    };
    let goal = lower_goal(&task.goal, problem, &objects, diags);
    let workspace = lower_workspace(task, diags);
    let gait = gait_index(robot, task, diags)?;
    let posture = robot
        .postures
        .iter()
        .position(|p| p.name.value == task.start.posture.value)?;
    let start_span = task.start.posture.span;
    check_joints(
        &robot.postures[posture],
        &robot_ir.postures[posture],
        &robot_ir.joint_limits,
        &model,
        start_span,
        diags,
    );
    let base = [
        task.start.base.x.value,
        task.start.base.y.value,
        task.start.base.yaw.value,
    ];
    let q = configuration(
        &model,
        base,
        environment.ground_height,
        &robot_ir.postures[posture],
    );
    let start_objects = object_coordinates(task, problem, &objects, diags);
    let rules = lower_rules(&problem.rules, robot, &robot_ir, &objects, diags)?;
    let rule_set = match RuleSet::new(rules.catalog.clone(), rules.config.clone()) {
        Ok(s) => s,
        Err(e) => {
            diags.push(Diagnostic::error(
                Code::Inconsistent,
                problem.rules.span,
                format!("the rules do not resolve: {e}"),
            ));
            return None;
        }
    };
    let contacts = start_contacts(task, &robot_ir, &objects, diags)?;
    let state = start_state_index(&rule_set, &contacts, task, diags)?;
    let t = &task.planner;
    let search_time_step = match &t.search_time_step {
        Some(p) => p.value,
        None => crate::ocp::default_search_step(
            t.horizon.value,
            t.time_step.value,
            &robot_ir.gaits[gait].kind,
            robot_ir.end_effectors.len(),
        ),
    };
    let data = IrData {
        variant: problem.variant.as_ref().map(|v| v.value.clone()),
        robot: robot_ir,
        objects,
        environment,
        start: StartIr {
            base,
            posture,
            q,
            objects: start_objects,
            contacts,
            state,
        },
        goal,
        workspace,
        gait,
        rules,
        planner: PlannerIr {
            horizon: t.horizon.value,
            time_step: t.time_step.value,
            search_time_step,
            seed: t.seed.value,
            time_budget: t.time_budget.value,
            goal_bias: t.goal_bias.value,
            heuristic_weight: t.heuristic_weight.value,
            switch_cost: t.switch_cost.value,
            max_extensions: t.max_extensions.value,
        },
    };
    if diags.iter().any(Diagnostic::is_error) {
        return None;
    }
    let ir = match ProblemIr::with_robot(data, model) {
        Ok(ir) => ir,
        Err(e) => {
            diags.push(Diagnostic::error(
                Code::Inconsistent,
                problem_span(problem, robot),
                format!("the problem does not validate: {e}"),
            ));
            return None;
        }
    };
    let obstacle_spans: Vec<Span> = problem
        .environment
        .obstacles
        .iter()
        .map(|s| s.span)
        .collect();
    check_collisions(&ir, start_span, &obstacle_spans, diags);
    Some(ir)
}

fn problem_span(problem: &Problem, robot: &ast::Robot) -> Span {
    problem.task.as_ref().map_or(robot.span, |t| t.span)
}

fn gait_index(robot: &ast::Robot, task: &ast::Task, diags: &mut Vec<Diagnostic>) -> Option<usize> {
    if robot.gaits.is_empty() {
        diags.push(
            Diagnostic::error(Code::Missing, robot.span, "the robot has no `gait` blocks")
                .with_help("add `gait stand { standing = true }`"),
        );
        return None;
    }
    Some(match &task.gait {
        Some(g) => robot.gaits.iter().position(|x| x.name.value == g.value)?,
        None => robot
            .gaits
            .iter()
            .position(|x| x.name.value == "stand")
            .unwrap_or(0),
    })
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn shape(s: &ast::Shape, offset: [f64; 3]) -> ShapeIr {
    let geometry = match &s.geometry {
        ast::Geometry::Box { size } => GeometryIr::Box { size: size.value },
        ast::Geometry::Cylinder { radius, length } => GeometryIr::Cylinder {
            radius: radius.value,
            length: length.value,
        },
        ast::Geometry::Sphere { radius } => GeometryIr::Sphere {
            radius: radius.value,
        },
        ast::Geometry::Capsule { radius, length } => GeometryIr::Capsule {
            radius: radius.value,
            length: length.value,
        },
        ast::Geometry::Mesh { file, scale } => GeometryIr::Mesh {
            file: file.value.clone(),
            scale: scale.value,
        },
    };
    ShapeIr {
        name: s.name.value.clone(),
        geometry,
        position: sub(s.pose.position.value, offset),
        rpy: s.pose.rpy.value,
    }
}

/// The body-frame origin in the task file's frame (see the module doc of [`super`]).
fn body_offset(o: &ast::Object) -> [f64; 3] {
    match &o.kind {
        ast::ObjectKind::Articulated(j) => j.anchor.value,
        ast::ObjectKind::Planar(_) => [0.0; 3],
    }
}

fn lower_object(o: &ast::Object, diags: &mut Vec<Diagnostic>) -> ObjectIr {
    let offset = body_offset(o);
    let shapes: Vec<ShapeIr> = o.shapes.iter().map(|s| shape(s, offset)).collect();
    let kind = match &o.kind {
        ast::ObjectKind::Articulated(j) => ObjectKindIr::Articulated {
            coordinate: j.name.value.clone(),
            prismatic: j.kind == ast::JointKind::Prismatic,
            anchor: j.anchor.value,
            axis: j.axis.value,
            range: [j.range.lo, j.range.hi],
        },
        ast::ObjectKind::Planar(p) => ObjectKindIr::Planar {
            ground_friction: p.ground_friction.value,
            support_points: p
                .contact_points
                .iter()
                .map(|c| [c.value[0], c.value[1]])
                .collect(),
        },
    };
    let affordances = o
        .affordances
        .iter()
        .filter_map(|a| lower_affordance(o, a, &shapes, offset, diags))
        .collect();
    let d = &o.dynamics;
    let ir = ObjectIr {
        name: o.name.value.clone(),
        kind,
        mass: o.mass.value,
        inertia: o.inertia.value,
        dynamics: DynamicsIr {
            damping: d.damping.value,
            coulomb: d.coulomb.value,
            stiction: d.stiction.value,
            stiffness: d.stiffness.value,
            rest: d.rest.value,
            smoothing: d.smoothing.value,
        },
        com: centroid(&shapes).unwrap_or([0.0; 3]),
        shapes,
        affordances,
    };
    if let Err(e) = object_model(&ir) {
        diags.push(
            Diagnostic::error(
                Code::Inconsistent,
                o.name.span,
                format!("object `{}` is not a valid model: {e}", o.name.value),
            )
            .with_span_label("this object"),
        );
    }
    ir
}

fn lower_affordance(
    o: &ast::Object,
    a: &ast::Affordance,
    shapes: &[ShapeIr],
    offset: [f64; 3],
    diags: &mut Vec<Diagnostic>,
) -> Option<AffordanceIr> {
    let (kind, points, tolerance, at) = match &a.kind {
        ast::AffordanceKind::PrehensilePoint { position, approach } => {
            let p = sub(position.value, offset);
            (
                AffordanceKindIr::PrehensilePoint {
                    position: p,
                    approach: approach.map(|v| v.value),
                },
                vec![p],
                HANDLE_STANDOFF,
                position.span,
            )
        }
        ast::AffordanceKind::NonprehensilePoint { position, normal } => {
            let p = sub(position.value, offset);
            (
                AffordanceKindIr::NonprehensilePoint {
                    position: p,
                    normal: normal.value,
                },
                vec![p],
                ON_SURFACE_TOLERANCE,
                position.span,
            )
        }
        ast::AffordanceKind::NonprehensileSurface(ast::Surface::Face { shape, face }) => {
            let Some(s) = o.shapes.iter().find(|s| s.name.value == shape.value) else {
                return None; // the dsl reported the unknown shape
            };
            let ast::Geometry::Box { size } = &s.geometry else {
                diags.push(
                    Diagnostic::error(
                        Code::Inconsistent,
                        shape.span,
                        format!(
                            "`{}` is not a box: only box faces can be surfaces",
                            shape.value
                        ),
                    )
                    .with_label(s.span, "this shape"),
                );
                return None;
            };
            // A box face lies on its box by construction: nothing to check.
            (
                face_surface(
                    size.value,
                    sub(s.pose.position.value, offset),
                    s.pose.rpy.value,
                    face.value,
                ),
                Vec::new(),
                ON_SURFACE_TOLERANCE,
                a.span,
            )
        }
        ast::AffordanceKind::NonprehensileSurface(ast::Surface::Rectangle {
            center,
            normal,
            width_axis,
            size,
        }) => {
            let c = sub(center.value, offset);
            let (n, w) = (normal.value, width_axis.value);
            let h = cross(n, w);
            let (hw, hh) = (0.5 * size[0].value, 0.5 * size[1].value);
            let mut pts = vec![c];
            for (sw, sh) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
                pts.push([0, 1, 2].map(|k| c[k] + sw * hw * w[k] + sh * hh * h[k]));
            }
            let kind = AffordanceKindIr::NonprehensileSurface {
                centre: c,
                normal: n,
                first_side: w,
                half_extents: [hw, hh],
            };
            (kind, pts, ON_SURFACE_TOLERANCE, center.span)
        }
    };
    check_on_shapes(o, a, shapes, &points, tolerance, at, diags);
    Some(AffordanceIr {
        name: a.name.value.clone(),
        catalog_name: a.name.value.clone(),
        kind,
        friction: a.friction.value,
    })
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The rectangle of one face of a box with full `size`, posed at `position`, `rpy`.
fn face_surface(
    size: [f64; 3],
    position: [f64; 3],
    rpy: [f64; 3],
    face: ast::Face,
) -> AffordanceKindIr {
    use ast::Face::*;
    let (k, sign) = match face {
        PosX => (0, 1.0),
        NegX => (0, -1.0),
        PosY => (1, 1.0),
        NegY => (1, -1.0),
        PosZ => (2, 1.0),
        NegZ => (2, -1.0),
    };
    let (i, j) = match k {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let r = rpy_rotation(rpy);
    let axis = |m: usize| {
        let mut e = locoman_model::nalgebra::Vector3::zeros();
        e[m] = 1.0;
        r * e
    };
    let n = axis(k) * sign;
    let c = locoman_model::nalgebra::Vector3::from(position) + n * (0.5 * size[k]);
    AffordanceKindIr::NonprehensileSurface {
        centre: c.into(),
        normal: n.into(),
        first_side: axis(i).into(),
        half_extents: [0.5 * size[i], 0.5 * size[j]],
    }
}

fn check_on_shapes(
    o: &ast::Object,
    a: &ast::Affordance,
    shapes: &[ShapeIr],
    points: &[[f64; 3]],
    tolerance: f64,
    at: Span,
    diags: &mut Vec<Diagnostic>,
) {
    if points.is_empty() {
        return;
    }
    if shapes.is_empty() {
        diags.push(
            Diagnostic::warning(Code::Missing, a.name.span, format!("object `{}` has no shapes: affordance `{}` cannot be checked", o.name.value, a.name.value))
                .with_help("give the object its shapes (box, cylinder, ...); they are also used for collision checks"),
        );
        return;
    }
    let mut worst: Option<(f64, usize)> = None;
    for p in points {
        let best = shapes
            .iter()
            .enumerate()
            .filter_map(|(k, s)| signed_distance(s, *p).map(|d| (d.abs(), k)))
            .min_by(|x, y| x.0.total_cmp(&y.0));
        let Some(best) = best else { return }; // only meshes: not checkable here
        if worst.is_none_or(|w| best.0 > w.0) {
            worst = Some(best);
        }
    }
    let Some((d, k)) = worst else { return };
    if d <= tolerance {
        return;
    }
    let what = if points.len() > 1 {
        "a corner or the centre of the surface"
    } else {
        "the point"
    };
    diags.push(
        Diagnostic::error(Code::Inconsistent, at, format!("affordance `{}` is {d:.3} m from the surface of object `{}` (tolerance {tolerance} m)", a.name.value, o.name.value))
            .with_span_label(format!("{what} is off the object"))
            .with_label(o.shapes[k].span, "nearest shape")
            .with_help(format!(
                "affordances must lie on their object's shapes: within {ON_SURFACE_TOLERANCE} m for pushed contacts, {HANDLE_STANDOFF} m for grasp points; positions of articulated objects are in the world frame at the zero joint position, of planar bodies in the body frame"
            )),
    );
}

/// Catalog names are unique over all objects: a name used by two objects becomes `object.name`.
fn qualify_affordance_names(objects: &mut [ObjectIr]) {
    let names: Vec<String> = objects
        .iter()
        .flat_map(|o| o.affordances.iter().map(|a| a.name.clone()))
        .collect();
    for o in objects.iter_mut() {
        for a in &mut o.affordances {
            if names.iter().filter(|n| **n == a.name).count() > 1 {
                a.catalog_name = format!("{}.{}", o.name, a.name);
            }
        }
    }
}

fn interval(i: &ast::Interval, what: &str, diags: &mut Vec<Diagnostic>) -> [f64; 2] {
    if i.hi <= i.lo {
        diags.push(
            Diagnostic::error(
                Code::OutOfRange,
                i.span,
                format!("the goal interval for {what} is empty: it has zero width"),
            )
            .with_span_label("zero width")
            .with_help("give a tolerance, e.g. `around(x, 0.1 m)` or `lo..hi` with lo < hi"),
        );
    }
    [i.lo, i.hi]
}

fn lower_goal(
    g: &ast::Goal,
    problem: &Problem,
    objects: &[ObjectIr],
    diags: &mut Vec<Diagnostic>,
) -> GoalIr {
    let base_x = g.base_x.as_ref().map(|i| interval(i, "base x", diags));
    let base_y = g.base_y.as_ref().map(|i| interval(i, "base y", diags));
    let base_yaw = g.base_yaw.as_ref().map(|i| interval(i, "base yaw", diags));
    let mut out = Vec::new();
    for og in &g.objects {
        let Some(oi) = objects.iter().position(|o| o.name == og.object.value) else {
            continue;
        };
        let coords = objects[oi].coordinates();
        let Some(ci) = coords.iter().position(|c| *c == og.coordinate.value) else {
            continue;
        };
        let what = format!("`{}.{}`", og.object.value, og.coordinate.value);
        let range = interval(&og.range, &what, diags);
        if let Some([lo, hi]) = objects[oi].ranges()[ci]
            && (range[1] < lo || range[0] > hi)
        {
            let mut d = Diagnostic::error(Code::OutOfRange, og.range.span, format!("the goal for {what} lies outside its range [{lo:.4}, {hi:.4}]: no state reaches it"))
                .with_span_label("unreachable goal interval");
            if let Some(ast::ObjectKind::Articulated(j)) =
                problem.object(&og.object.value).map(|o| &o.kind)
            {
                d = d.with_label(j.range.span, "the coordinate's range");
            }
            diags.push(d);
        }
        out.push(ObjectGoalIr {
            object: oi,
            coordinate: ci,
            range,
        });
    }
    if base_x.is_none() && base_y.is_none() && base_yaw.is_none() && out.is_empty() {
        diags.push(
            Diagnostic::warning(
                Code::Missing,
                g.span,
                "the goal constrains nothing: every state is a goal",
            )
            .with_help("constrain the base (`base { x = ... }`) or an object coordinate"),
        );
    }
    GoalIr {
        base_x,
        base_y,
        base_yaw,
        objects: out,
    }
}

/// The workspace limits, checked against the start base (error when outside) and each base
/// goal interval (error when disjoint: no state reaches the goal; warning when it sticks out:
/// only the part inside is reachable).
fn lower_workspace(task: &ast::Task, diags: &mut Vec<Diagnostic>) -> WorkspaceIr {
    let Some(w) = &task.workspace else {
        return WorkspaceIr::default();
    };
    let pair = |i: &Option<ast::Interval>| i.as_ref().map(|i| [i.lo, i.hi]);
    let ir = WorkspaceIr {
        x: pair(&w.x),
        y: pair(&w.y),
    };
    let start = [&task.start.base.x, &task.start.base.y];
    let goal = [&task.goal.base_x, &task.goal.base_y];
    for (axis, (name, bound)) in [("x", &w.x), ("y", &w.y)].into_iter().enumerate() {
        let Some(b) = bound else { continue };
        let s = start[axis];
        if !b.contains(s.value) {
            diags.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    s.span,
                    format!(
                        "the start base {name} = {:.3} m lies outside the workspace [{:.3}, {:.3}] m",
                        s.value, b.lo, b.hi
                    ),
                )
                .with_span_label("start outside the workspace")
                .with_label(b.span, "the workspace range"),
            );
        }
        let Some(g) = goal[axis] else { continue };
        if g.hi < b.lo || g.lo > b.hi {
            diags.push(
                Diagnostic::error(
                    Code::OutOfRange,
                    g.span,
                    format!(
                        "the goal for base {name} lies outside the workspace [{:.3}, {:.3}] m: no state reaches it",
                        b.lo, b.hi
                    ),
                )
                .with_span_label("unreachable goal interval")
                .with_label(b.span, "the workspace range"),
            );
        } else if g.lo < b.lo || g.hi > b.hi {
            diags.push(
                Diagnostic::warning(
                    Code::OutOfRange,
                    g.span,
                    format!(
                        "the goal for base {name} extends beyond the workspace [{:.3}, {:.3}] m: only the part inside is reachable",
                        b.lo, b.hi
                    ),
                )
                .with_span_label("partly outside the workspace")
                .with_label(b.span, "the workspace range"),
            );
        }
    }
    ir
}

fn lower_rules(
    r: &ast::Rules,
    robot: &ast::Robot,
    robot_ir: &RobotIr,
    objects: &[ObjectIr],
    diags: &mut Vec<Diagnostic>,
) -> Option<RulesIr> {
    let end_effectors = robot_ir
        .end_effectors
        .iter()
        .map(|e| EndEffector {
            name: e.name.clone(),
            category: e.category,
            contact: e.contact,
            reach_radius: e.reach_radius,
        })
        .collect();
    let affordances = objects
        .iter()
        .flat_map(|o| {
            o.affordances.iter().map(|a| Affordance {
                name: a.catalog_name.clone(),
                object: o.name.clone(),
                kind: match a.kind {
                    AffordanceKindIr::PrehensilePoint { .. } => AffordanceKind::PrehensilePoint,
                    AffordanceKindIr::NonprehensilePoint { .. } => {
                        AffordanceKind::NonprehensilePoint
                    }
                    AffordanceKindIr::NonprehensileSurface { .. } => {
                        AffordanceKind::NonprehensileSurface
                    }
                },
            })
        })
        .collect();
    let catalog = match Catalog::new(end_effectors, affordances) {
        Ok(c) => c,
        Err(e) => {
            diags.push(
                Diagnostic::error(
                    Code::Inconsistent,
                    robot.span,
                    format!("the contact catalog is invalid: {e}"),
                )
                .with_help(
                    "see compiler/RULES.md for the limits on end effectors, contacts and names",
                ),
            );
            return None;
        }
    };
    // End effectors the task does not list as manipulators are disabled for manipulation.
    let mut disabled: Vec<String> = r.disabled.iter().map(|d| d.value.clone()).collect();
    for e in &robot_ir.end_effectors {
        if !e.manipulator && !disabled.contains(&e.name) {
            disabled.push(e.name.clone());
        }
    }
    let catalog_name = |object: &str, aff: &str| {
        objects
            .iter()
            .find(|o| o.name == object)
            .and_then(|o| o.affordances.iter().find(|a| a.name == aff))
            .map(|a| a.catalog_name.clone())
    };
    let forbid = r
        .forbid
        .iter()
        .filter_map(|f| {
            Some(ForbidPairing {
                end_effector: f.end_effector.value.clone(),
                affordance: catalog_name(&f.object.value, &f.affordance.value)?,
            })
        })
        .collect();
    let caps = r
        .max_closed_contacts
        .iter()
        .map(|m| ContactCap {
            object: None,
            max: u8::try_from(m.value).unwrap_or(u8::MAX),
        })
        .collect();
    let config = RuleConfig {
        min_locomoting_feet: u8::try_from(r.min_locomoting_feet.value).unwrap_or(u8::MAX),
        disabled,
        no_immediate_undo: r.no_immediate_undo.value,
        forbid,
        caps,
    };
    Some(RulesIr { catalog, config })
}

fn start_contacts(
    task: &ast::Task,
    robot: &RobotIr,
    objects: &[ObjectIr],
    diags: &mut Vec<Diagnostic>,
) -> Option<Vec<u8>> {
    let mut slots = vec![0u8; robot.end_effectors.len()];
    let mut first: Vec<Option<Span>> = vec![None; slots.len()];
    for c in &task.start.contacts {
        let e = robot
            .end_effectors
            .iter()
            .position(|e| e.name == c.end_effector.value)?;
        let mut offset = 0;
        let mut global = None;
        for o in objects {
            if o.name == c.object.value {
                global = o
                    .affordances
                    .iter()
                    .position(|a| a.name == c.affordance.value)
                    .map(|k| offset + k);
            }
            offset += o.affordances.len();
        }
        let g = global?;
        if let Some(s) = first[e] {
            diags.push(
                Diagnostic::error(
                    Code::Duplicate,
                    c.span,
                    format!("`{}` starts in two contacts", c.end_effector.value),
                )
                .with_label(s, "first contact"),
            );
            continue;
        }
        first[e] = Some(c.span);
        slots[e] = u8::try_from(g + 1).ok()?;
    }
    Some(slots)
}

fn start_state_index(
    rules: &RuleSet,
    slots: &[u8],
    task: &ast::Task,
    diags: &mut Vec<Diagnostic>,
) -> Option<u32> {
    let state = ContactState::from_slots(slots.to_vec());
    let index = rules.space().index(&state).ok()?;
    if let Ok(Some(v)) = rules.check_state(&state) {
        let span = task.start.contacts.first().map_or(task.span, |c| c.span);
        diags.push(
            Diagnostic::error(
                Code::Inconsistent,
                span,
                format!(
                    "the start contact state breaks a rule: {}",
                    rules.describe_violation(&v)
                ),
            )
            .with_span_label("start contacts"),
        );
    }
    Some(index.0)
}
