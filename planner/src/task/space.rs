//! The reference space and the goal region of a compiled problem.
//!
//! Choices (the paper gives no numbers for them), each a named constant below:
//! - base bounds: the box around every place the task mentions — the start base, the goal
//!   intervals, obstacles, objects and their affordances — grown by [`BASE_MARGIN`] on each
//!   side, then intersected with the task's workspace where it gives one (the start lies in
//!   both, so the intersection is never empty); yaw spans [−π, π];
//! - the largest base speed comes from the gait: a stride of [`STRIDE_PER_LEG_LENGTH`] leg
//!   lengths per gait cycle (leg length = limb root to foot at the start posture, plus the foot
//!   radius), capped at [`MAX_BASE_SPEED`]; the yaw rate is that speed over the largest planar
//!   distance of a foot's limb root from the base. A standing gait only sways the base within
//!   its support (as does a gait whose swing rounds to no grid step): [`STANDING_SPEED`] and
//!   [`STANDING_YAW_RATE`];
//! - object coordinates: an articulated joint's range; a planar body's x and y range over the
//!   task's box (before the workspace: the body may be pushed beyond where the base may go)
//!   and its yaw over [−π, π]. Rates: [`REVOLUTE_RATE`], [`PRISMATIC_RATE`],
//!   [`PLANAR_RATE`], [`PLANAR_YAW_RATE`]. Every contact on an object drives each of its
//!   coordinates.

use std::f64::consts::PI;

use locoman_compiler::AffordanceId;
use locoman_compiler::LimbCategory;
use locoman_compiler::ir::{GaitKindIr, IrData, ObjectKindIr, ProblemIr};
use locoman_model::KinematicsData;
use locoman_model::nalgebra::DVector;

use super::gait::GridGait;
use crate::search::{GoalRegion, ReferenceSpace};

/// Margin around the task's places for the base bounds, m.
pub const BASE_MARGIN: f64 = 1.5;
/// Stride per gait cycle as a multiple of the leg length.
pub const STRIDE_PER_LEG_LENGTH: f64 = 0.5;
/// Cap on the base speed, m/s.
pub const MAX_BASE_SPEED: f64 = 1.0;
/// Base speed of a standing gait (sway within the support polygon), m/s.
pub const STANDING_SPEED: f64 = 0.05;
/// Yaw rate of a standing gait, rad/s.
pub const STANDING_YAW_RATE: f64 = 0.05;
/// Rate of a revolute object joint, rad/s.
pub const REVOLUTE_RATE: f64 = 0.5;
/// Rate of a prismatic object joint, m/s.
pub const PRISMATIC_RATE: f64 = 0.25;
/// Rate of a planar body's x and y, m/s.
pub const PLANAR_RATE: f64 = 0.25;
/// Rate of a planar body's yaw, rad/s.
pub const PLANAR_YAW_RATE: f64 = 0.5;

/// The base speed and yaw rate the task's gait allows.
pub fn base_speed_limits(ir: &ProblemIr) -> (f64, f64) {
    let data = ir.data();
    let kind = &data.robot.gaits[data.gait].kind;
    let grid = GridGait::new(kind, data.planner.search_time_step, data.n_end_effectors());
    let (GaitKindIr::Periodic { period, .. }, true) = (kind, grid.period > 0) else {
        return (STANDING_SPEED, STANDING_YAW_RATE);
    };
    let period = *period;
    let model = ir.robot_model();
    let mut kin = KinematicsData::new(model);
    model.forward_kinematics(&mut kin, &data.start.q);
    let base = [data.start.q[0], data.start.q[1]];
    let mut legs = Vec::new();
    let mut radius: f64 = 0.0;
    for e in &data.robot.end_effectors {
        if e.category != LimbCategory::Foot {
            continue;
        }
        let root = kin.frame_position(e.limb_root_frame);
        let foot = kin.frame_position(e.frame_id);
        legs.push((root - foot).norm() + e.radius);
        radius = radius.max((root.x - base[0]).hypot(root.y - base[1]));
    }
    if legs.is_empty() {
        return (STANDING_SPEED, STANDING_YAW_RATE);
    }
    let leg = legs.iter().sum::<f64>() / legs.len() as f64;
    let speed = (STRIDE_PER_LEG_LENGTH * leg / period).min(MAX_BASE_SPEED);
    let yaw_rate = if radius > 1e-3 {
        speed / radius
    } else {
        STANDING_YAW_RATE
    };
    (speed, yaw_rate)
}

/// Every world (x, y) the task mentions: start base, goal interval ends, obstacles, objects.
fn task_points(ir: &ProblemIr) -> Vec<[f64; 2]> {
    let data = ir.data();
    let mut pts = vec![[data.start.base[0], data.start.base[1]]];
    let (gx, gy) = (data.goal.base_x, data.goal.base_y);
    for x in gx.iter().flatten() {
        for y in gy.iter().flatten() {
            pts.push([*x, *y]);
        }
        pts.push([*x, data.start.base[1]]);
    }
    for y in gy.iter().flatten() {
        pts.push([data.start.base[0], *y]);
    }
    for o in &data.environment.obstacles {
        pts.push([o.position[0], o.position[1]]);
    }
    for (om, q) in ir.object_models().iter().zip(&data.start.objects) {
        let q = DVector::from_vec(q.clone());
        let body = om.body_pose(&q).translation.vector;
        pts.push([body.x, body.y]);
        for k in 0..om.affordances().len() {
            let p = om.affordance_pose(&q, k).translation.vector;
            pts.push([p.x, p.y]);
        }
    }
    pts.retain(|p| p.iter().all(|v| v.is_finite()));
    pts
}

/// Rate per coordinate of an object, in [`ObjectIr::coordinates`] order.
///
/// [`ObjectIr::coordinates`]: locoman_compiler::ir::ObjectIr::coordinates
fn object_rates(kind: &ObjectKindIr) -> Vec<f64> {
    match kind {
        ObjectKindIr::Articulated { prismatic, .. } => {
            vec![if *prismatic {
                PRISMATIC_RATE
            } else {
                REVOLUTE_RATE
            }]
        }
        ObjectKindIr::Planar { .. } => vec![PLANAR_RATE, PLANAR_RATE, PLANAR_YAW_RATE],
    }
}

/// The reference space of a problem (see the module docs for each choice).
pub fn reference_space(ir: &ProblemIr) -> ReferenceSpace {
    let data = ir.data();
    let pts = task_points(ir);
    let bound = |i: usize| {
        let lo = pts.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max);
        [lo - BASE_MARGIN, hi + BASE_MARGIN]
    };
    let task_box = [bound(0), bound(1)];
    let ws = &data.workspace;
    let base_bounds = [
        ws.clip(0, task_box[0]).unwrap_or(task_box[0]),
        ws.clip(1, task_box[1]).unwrap_or(task_box[1]),
        [-PI, PI],
    ];
    let (max_base_speed, max_yaw_rate) = base_speed_limits(ir);
    let mut object_bounds = Vec::new();
    let mut max_object_rates = Vec::new();
    let mut object_drivers = Vec::new();
    let mut first_contact = 0usize;
    for o in &data.objects {
        let drivers: Vec<AffordanceId> = (0..o.affordances.len())
            .map(|k| AffordanceId((first_contact + k) as u16))
            .collect();
        first_contact += o.affordances.len();
        for (j, (range, rate)) in o
            .ranges()
            .into_iter()
            .zip(object_rates(&o.kind))
            .enumerate()
        {
            let b = range.unwrap_or(match j {
                0 => task_box[0],
                1 => task_box[1],
                _ => [-PI, PI],
            });
            object_bounds.push(b);
            max_object_rates.push(rate);
            object_drivers.push(drivers.clone());
        }
    }
    ReferenceSpace {
        base_bounds,
        object_bounds,
        max_base_speed,
        max_yaw_rate,
        max_object_rates,
        object_drivers,
    }
}

/// Flat index of `(object, coordinate)` among all object coordinates.
pub fn object_coordinate_index(data: &IrData, object: usize, coordinate: usize) -> usize {
    data.objects[..object]
        .iter()
        .map(|o| o.coordinates().len())
        .sum::<usize>()
        + coordinate
}

/// The goal region of a problem: the IR's intervals (base ones clipped to the workspace),
/// free where the task says nothing.
pub fn goal_region(ir: &ProblemIr) -> GoalRegion {
    let data = ir.data();
    let n: usize = data.objects.iter().map(|o| o.coordinates().len()).sum();
    let mut objects = vec![None; n];
    for g in &data.goal.objects {
        objects[object_coordinate_index(data, g.object, g.coordinate)] = Some(g.range);
    }
    // Only the part of a base goal inside the workspace is reachable (the compiler refuses a
    // goal wholly outside it).
    let ws = &data.workspace;
    let clip = |axis: usize, g: Option<[f64; 2]>| g.map(|g| ws.clip(axis, g).unwrap_or(g));
    GoalRegion {
        base: [
            clip(0, data.goal.base_x),
            clip(1, data.goal.base_y),
            data.goal.base_yaw,
        ],
        objects,
    }
}

/// Object coordinate names, qualified by the object (`door.hinge`), in flat order.
pub fn object_coordinate_names(data: &IrData) -> Vec<String> {
    data.objects
        .iter()
        .flat_map(|o| {
            o.coordinates()
                .into_iter()
                .map(move |c| format!("{}.{c}", o.name))
        })
        .collect()
}
