//! The terms active in every segment OCP of a task, whatever the mode: joint position and
//! velocity limits, workspace limits on the base position, object coordinate range limits and
//! collision avoidance pairs with margins.
//!
//! Collision (what the planner's collision rows impose): every robot link with a collision
//! shape (mesh shapes are not read) against every obstacle at
//! [`CollisionSpec::environment_margin`] and against every object with shapes — the object the
//! segment carries at [`CollisionSpec::object_margin`], the others as static bodies at the
//! environment margin — except the links of a limb touching the carried object (its chain from
//! the end-effector body up to the limb root, [`CollisionSpec::limb_links`]). Pairs farther
//! apart than [`CollisionSpec::activation_distance`] are inactive rows. Robot self-collision
//! is not imposed in the OCP (the nominal posture keeps the legs apart; the compiler checks
//! the task's postures and start), nor object–environment contact.
//!
//! Workspace limits: the task's `workspace` block ([`WorkspaceIr`]), box bounds on the base
//! position (base frame origin, world x and y) at every node; an axis the task does not bound
//! is free. Each segment structure carries them ([`OcpStructure::workspace`](super::OcpStructure)).

use locoman_model::RobotModel;
use locoman_model::collision::{Margins, robot_collision};
use serde::{Deserialize, Serialize};

use super::OcpBuildError;
use crate::ir::{GeometryIr, IrData, WorkspaceIr};

/// Only pairs closer than this (m) are evaluated in detail.
pub const ACTIVATION_DISTANCE: f64 = 0.3;

/// Joint position and velocity limits (model joint order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// `[lower, upper]` per joint after the task's scale and overrides (±∞: continuous).
    pub position: Vec<[f64; 2]>,
    /// `|v| ≤ limit` per joint (0: not given, unbounded).
    pub velocity: Vec<f64>,
}

/// One object coordinate's range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectRange {
    /// Task object index.
    pub object: usize,
    /// Coordinate name.
    pub coordinate: String,
    /// `[lower, upper]`, `None`: unbounded.
    pub range: Option<[f64; 2]>,
}

/// A collision body the robot is kept away from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CollisionTarget {
    /// A static obstacle (environment index).
    Obstacle {
        /// Obstacle name.
        name: String,
    },
    /// A task object (object index); carried or static depending on the segment.
    Object {
        /// Object name.
        name: String,
        /// Task object index.
        object: usize,
    },
}

/// The collision pairs of the task's OCPs (see the module docs for the rule).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionSpec {
    /// Robot links with collision shapes, in body order.
    pub robot_links: Vec<String>,
    /// Obstacles and objects with shapes.
    pub targets: Vec<CollisionTarget>,
    /// Margin to obstacles and to objects the segment does not carry, m.
    pub environment_margin: f64,
    /// Margin to the carried object, m.
    pub object_margin: f64,
    /// Rows beyond this distance are inactive, m.
    pub activation_distance: f64,
    /// Per end effector, its limb's links (end-effector body up to the limb root).
    pub limb_links: Vec<Vec<String>>,
}

impl CollisionSpec {
    /// The `(robot link, target, margin)` pairs of a segment carrying `object` with end
    /// effectors `touching` in contact with it.
    pub fn pairs<'a>(
        &'a self,
        object: Option<usize>,
        touching: &'a [usize],
    ) -> impl Iterator<Item = (&'a str, &'a CollisionTarget, f64)> + 'a {
        self.robot_links.iter().flat_map(move |link| {
            self.targets.iter().filter_map(move |t| match t {
                CollisionTarget::Obstacle { .. } => {
                    Some((link.as_str(), t, self.environment_margin))
                }
                CollisionTarget::Object { object: i, .. } if Some(*i) == object => {
                    let excluded = touching
                        .iter()
                        .any(|&e| self.limb_links.get(e).is_some_and(|l| l.contains(link)));
                    (!excluded).then_some((link.as_str(), t, self.object_margin))
                }
                CollisionTarget::Object { .. } => Some((link.as_str(), t, self.environment_margin)),
            })
        })
    }
}

/// The always-on terms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AlwaysOn {
    /// `None` when the task turns joint limits off.
    pub joint_limits: Option<JointLimits>,
    /// Box bounds on the base position (unbounded axes `None`).
    pub workspace: WorkspaceIr,
    /// Per object coordinate, task order.
    pub object_ranges: Vec<ObjectRange>,
    /// Collision avoidance.
    pub collision: CollisionSpec,
}

/// Body names from `frame`'s body up to (and including) `root_frame`'s body.
fn chain(robot: &RobotModel, frame: usize, root_frame: usize) -> Vec<String> {
    let root = robot.frames[root_frame].body;
    let mut b = Some(robot.frames[frame].body);
    let mut out = Vec::new();
    while let Some(i) = b {
        out.push(robot.bodies[i].link.clone());
        if i == root {
            break;
        }
        b = robot.bodies[i].parent;
    }
    out
}

fn has_volume(shapes: &[crate::ir::ShapeIr]) -> bool {
    shapes
        .iter()
        .any(|s| !matches!(s.geometry, GeometryIr::Mesh { .. }))
}

impl AlwaysOn {
    /// The always-on terms of a problem.
    pub fn new(data: &IrData, robot: &RobotModel) -> Result<AlwaysOn, OcpBuildError> {
        let limits = &data.robot.joint_limits;
        let joint_limits = limits.enabled.then(|| JointLimits {
            position: limits.position.clone(),
            velocity: limits.velocity.clone(),
        });
        let object_ranges = data
            .objects
            .iter()
            .enumerate()
            .flat_map(|(i, o)| {
                o.coordinates()
                    .into_iter()
                    .zip(o.ranges())
                    .map(move |(coordinate, range)| ObjectRange {
                        object: i,
                        coordinate,
                        range,
                    })
            })
            .collect();
        let rc =
            robot_collision(robot, &|_| None).map_err(|e| OcpBuildError::Robot(e.to_string()))?;
        let robot_links = rc
            .bodies
            .iter()
            .filter(|b| !b.shapes.is_empty())
            .map(|b| b.name.clone())
            .collect();
        let mut targets: Vec<CollisionTarget> = data
            .environment
            .obstacles
            .iter()
            .filter(|s| has_volume(std::slice::from_ref(s)))
            .map(|s| CollisionTarget::Obstacle {
                name: s.name.clone(),
            })
            .collect();
        targets.extend(
            data.objects
                .iter()
                .enumerate()
                .filter(|(_, o)| has_volume(&o.shapes))
                .map(|(i, o)| CollisionTarget::Object {
                    name: o.name.clone(),
                    object: i,
                }),
        );
        let margins = Margins::default();
        let limb_links = data
            .robot
            .end_effectors
            .iter()
            .map(|e| chain(robot, e.frame_id, e.limb_root_frame))
            .collect();
        Ok(AlwaysOn {
            joint_limits,
            workspace: data.workspace.clone(),
            object_ranges,
            collision: CollisionSpec {
                robot_links,
                targets,
                environment_margin: margins.robot_environment,
                object_margin: margins.robot_object,
                activation_distance: ACTIVATION_DISTANCE,
                limb_links,
            },
        })
    }
}
