//! The start state: configuration, object coordinates and contact state, with the checks the
//! planner relies on — joints within their (scaled, overridden) limits, object coordinates
//! within their ranges, the start contact state allowed by the configurational rules, and no
//! penetration between robot, objects and obstacles at x₀ (model crate collision).

use locoman_dsl::ast;
use locoman_dsl::{Code, Diagnostic, Span};
use locoman_model::collision::{BodyKind, CollisionModel, PairFilter, robot_collision};
use locoman_model::nalgebra::{
    DVector, Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use locoman_model::{KinematicsData, RobotModel};

use super::ProblemIr;
use super::data::*;
use super::models::collision_body;
use crate::rules::GatePositions;

/// Overlaps deeper than this (m) at the start are errors; shapes that touch (a door in its
/// frame, a foot on a step) come out within GJK's tolerance of zero.
pub const PENETRATION_TOLERANCE: f64 = 1e-3;

/// Robot configuration for a base pose and posture on the ground.
pub(crate) fn configuration(
    model: &RobotModel,
    base: [f64; 3],
    ground: f64,
    posture: &PostureIr,
) -> Vec<f64> {
    let mut q = model.neutral();
    let (s, c) = (0.5 * base[2]).sin_cos();
    q[..7].copy_from_slice(&[
        base[0],
        base[1],
        ground + posture.base_height,
        0.0,
        0.0,
        s,
        c,
    ]);
    q[7..].copy_from_slice(&posture.joints);
    q
}

/// Checks the start posture's joints against the limits.
pub(crate) fn check_joints(
    p: &ast::Posture,
    ir: &PostureIr,
    limits: &JointLimitsIr,
    model: &RobotModel,
    start_span: Span,
    diags: &mut Vec<Diagnostic>,
) {
    if !limits.enabled {
        return;
    }
    for (j, (&v, [lo, hi])) in ir.joints.iter().zip(&limits.position).enumerate() {
        if v >= *lo && v <= *hi {
            continue;
        }
        let name = &model.joints[j].name;
        let at = p.joints.iter().find(|(n, _)| &n.value == name);
        let span = at.map_or(p.name.span, |(_, v)| v.span);
        let written = if at.is_some() {
            ""
        } else {
            " (not set here: the `nominal` value, or 0)"
        };
        diags.push(
            Diagnostic::error(Code::OutOfRange, span, format!("joint `{name}` starts at {v:.4}{written}, outside its limits [{lo:.4}, {hi:.4}]"))
                .with_span_label("outside the joint range")
                .with_label(start_span, "the task starts in this posture")
                .with_help("joint values are in rad (m for prismatic joints); limits come from the URDF, scaled by `joint_limits.scale`"),
        );
    }
}

/// Object coordinates at the start (missing ones are 0), checked against their ranges.
pub(crate) fn object_coordinates(
    task: &ast::Task,
    problem: &ast::Problem,
    objects: &[ObjectIr],
    diags: &mut Vec<Diagnostic>,
) -> Vec<Vec<f64>> {
    objects
        .iter()
        .zip(&problem.objects)
        .map(|(o, ao)| {
            let names = o.coordinates();
            let state = task.start.objects.iter().find(|s| s.object.value == o.name);
            let mut q = vec![0.0; names.len()];
            for (k, (name, range)) in names.iter().zip(o.ranges()).enumerate() {
                let given = state.and_then(|s| s.coordinates.iter().find(|(n, _)| &n.value == name));
                if let Some((_, p)) = given {
                    q[k] = p.value;
                }
                let Some([lo, hi]) = range else { continue };
                if q[k] < lo || q[k] > hi {
                    let range_span = match &ao.kind {
                        ast::ObjectKind::Articulated(j) => j.range.span,
                        ast::ObjectKind::Planar(p) => p.span,
                    };
                    let (span, note) = match given {
                        Some((_, p)) => (p.span, String::new()),
                        None => (state.map_or(task.span, |s| s.span), " (not set, so 0)".to_string()),
                    };
                    diags.push(
                        Diagnostic::error(Code::OutOfRange, span, format!("`{}.{name}` starts at {:.4}{note}, outside its range [{lo:.4}, {hi:.4}]", o.name, q[k]))
                            .with_span_label("outside the range")
                            .with_label(range_span, "the range"),
                    );
                }
            }
            q
        })
        .collect()
}

/// World poses of every collision body: robot bodies, objects, obstacles.
struct Scene {
    model: CollisionModel,
    names: Vec<String>,
    poses: Vec<Isometry3<f64>>,
}

fn iso(rot: &locoman_model::nalgebra::Matrix3<f64>, pos: &Vector3<f64>) -> Isometry3<f64> {
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*rot));
    Isometry3::from_parts(Translation3::from(*pos), r)
}

fn scene(ir: &ProblemIr) -> Result<Scene, String> {
    let data = ir.data();
    let model = ir.robot_model();
    let rc = robot_collision(model, &|_| None).map_err(|e| e.to_string())?;
    let mut kin = KinematicsData::new(model);
    model.forward_kinematics(&mut kin, &data.start.q);
    let mut poses: Vec<Isometry3<f64>> = rc
        .frames
        .iter()
        .map(|&f| iso(kin.frame_rotation(f), kin.frame_position(f)))
        .collect();
    let mut bodies = rc.bodies;
    let mut names: Vec<String> = bodies
        .iter()
        .map(|b| format!("link `{}`", b.name))
        .collect();
    for ((o, om), q) in data
        .objects
        .iter()
        .zip(ir.object_models())
        .zip(&data.start.objects)
    {
        bodies.push(collision_body(
            &format!("object:{}", o.name),
            BodyKind::Object,
            &o.shapes,
        )?);
        poses.push(om.body_pose(&DVector::from_vec(q.clone())));
        names.push(format!("object `{}`", o.name));
    }
    for s in &data.environment.obstacles {
        bodies.push(collision_body(
            &format!("obstacle:{}", s.name),
            BodyKind::Environment,
            std::slice::from_ref(s),
        )?);
        // The shape carries its world pose; the body frame is the world.
        poses.push(Isometry3::identity());
        names.push(format!("obstacle `{}`", s.name));
    }
    let sc = &data.robot.self_collision;
    let mut disabled = rc.disabled;
    let body_of = |link: &str| {
        model
            .frame_id(link)
            .map(|f| model.bodies[model.frames[f].body].link.clone())
    };
    for [a, b] in &sc.excluded {
        if let (Some(x), Some(y)) = (body_of(a), body_of(b))
            && x != y
        {
            disabled.push((x, y));
        }
    }
    // Only overlaps matter here: pairs certainly apart are skipped before GJK.
    let filter = PairFilter {
        robot_self: sc.enabled,
        disabled,
        activation_distance: 0.0,
        ..PairFilter::default()
    };
    let model = CollisionModel::new(bodies, &filter).map_err(|e| e.to_string())?;
    Ok(Scene {
        model,
        names,
        poses,
    })
}

/// Reports penetrations at the start configuration. `start_span` is where the start is written.
pub(crate) fn check_collisions(
    ir: &ProblemIr,
    start_span: Span,
    obstacle_spans: &[Span],
    diags: &mut Vec<Diagnostic>,
) {
    let scene = match scene(ir) {
        Ok(s) => s,
        Err(e) => {
            diags.push(Diagnostic::warning(
                Code::Inconsistent,
                start_span,
                format!("the start state was not checked for collisions: {e}"),
            ));
            return;
        }
    };
    let results = match scene.model.evaluate(&scene.poses) {
        Ok(r) => r,
        Err(e) => {
            diags.push(Diagnostic::warning(
                Code::Inconsistent,
                start_span,
                format!("the start state was not checked for collisions: {e}"),
            ));
            return;
        }
    };
    let n_robot = ir.robot_model().bodies.len();
    let n_objects = ir.data().objects.len();
    let mut seen: Vec<(usize, usize)> = Vec::new();
    for r in results {
        if r.distance.distance >= -PENETRATION_TOLERANCE {
            continue;
        }
        let p = scene.model.pairs()[r.pair];
        if seen.contains(&(p.body_a, p.body_b)) {
            continue;
        }
        seen.push((p.body_a, p.body_b));
        let mut d = Diagnostic::error(
            Code::Inconsistent,
            start_span,
            format!("{}at the start, {} and {} overlap by {:.3} m", variant_prefix(ir), scene.names[p.body_a], scene.names[p.body_b], -r.distance.distance),
        )
        .with_span_label("the start state is in collision")
        .with_help("move the robot's start base pose, change the start posture, or move the object or obstacle");
        for b in [p.body_a, p.body_b] {
            if let Some(&s) = b
                .checked_sub(n_robot + n_objects)
                .and_then(|k| obstacle_spans.get(k))
            {
                d = d.with_label(s, "this obstacle");
            }
        }
        diags.push(d);
    }
}

/// `in variant `v`, ` (diagnostics of several variants share the span of the base task).
fn variant_prefix(ir: &ProblemIr) -> String {
    ir.data()
        .variant
        .as_ref()
        .map_or(String::new(), |v| format!("in variant `{v}`, "))
}

/// Limb roots and affordance positions at the start.
pub(crate) fn gate_at_start(ir: &ProblemIr) -> GatePositions {
    let data = ir.data();
    let model = ir.robot_model();
    let mut kin = KinematicsData::new(model);
    model.forward_kinematics(&mut kin, &data.start.q);
    let limb_roots = data
        .robot
        .end_effectors
        .iter()
        .map(|e| (*kin.frame_position(e.limb_root_frame)).into())
        .collect();
    let mut affordances = Vec::new();
    for (om, q) in ir.object_models().iter().zip(&data.start.objects) {
        let q = DVector::from_vec(q.clone());
        for k in 0..om.affordances().len() {
            affordances.push(om.affordance_pose(&q, k).translation.vector.into());
        }
    }
    GatePositions {
        limb_roots,
        affordances,
    }
}
