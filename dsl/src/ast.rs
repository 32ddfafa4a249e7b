//! The typed AST: one [`Problem`] per task variant, in SI units, every node with its
//! [`Span`]. This is the API the compiler consumes. Invariants when the lowering reported no
//! errors: required fields hold the written values; optional fields hold documented defaults
//! (their span is then the enclosing block's); names referenced across blocks (end effectors,
//! affordances, shapes, gaits, postures, objects) exist; physical ranges hold (masses
//! positive, frictions non-negative, ranges ordered, axes non-zero and normalised). When
//! errors were reported the problem is still built, with placeholder values where input was
//! wrong or missing, so tools can show partial results; do not plan from it.
//!
//! Frames: positions are in metres in the world frame at the object's zero configuration
//! (articulated objects) or in the body frame (planar objects, origin at its `(x, y)`);
//! angles are radians; `rpy` is roll-pitch-yaw (extrinsic X, Y, Z).

use crate::span::{Span, Spanned};
use serde::Serialize;

/// A number in SI units; `tunable` is the range the browser panel may move it in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Param {
    pub value: f64,
    pub span: Span,
    pub tunable: Option<(f64, f64)>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Vec3 {
    pub value: [f64; 3],
    pub span: Span,
}

/// A closed interval `lo..hi` (`lo <= hi`), SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
    pub span: Span,
}

impl Interval {
    pub fn center(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

/// One concrete planning problem: the base task or one of its variants.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Problem {
    /// `None` for the base task.
    pub variant: Option<Spanned<String>>,
    pub robot: Option<Robot>,
    pub objects: Vec<Object>,
    pub environment: Environment,
    pub task: Option<Task>,
    pub rules: Rules,
}

impl Problem {
    pub fn object(&self, name: &str) -> Option<&Object> {
        self.objects.iter().find(|o| o.name.value == name)
    }
}

// ---------------------------------------------------------------- robot

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robot {
    pub name: Spanned<String>,
    /// URDF path as written, resolved against the file it was written in.
    pub urdf: Spanned<String>,
    pub base_link: Spanned<String>,
    pub end_effectors: Vec<EndEffector>,
    /// Named postures; the one called `nominal` is required.
    pub postures: Vec<Posture>,
    pub gaits: Vec<Gait>,
    pub joint_limits: JointLimits,
    pub self_collision: SelfCollision,
    pub span: Span,
}

impl Robot {
    pub fn end_effector(&self, name: &str) -> Option<&EndEffector> {
        self.end_effectors.iter().find(|e| e.name.value == name)
    }
    pub fn posture(&self, name: &str) -> Option<&Posture> {
        self.postures.iter().find(|p| p.name.value == name)
    }
    pub fn gait(&self, name: &str) -> Option<&Gait> {
        self.gaits.iter().find(|g| g.name.value == name)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Category {
    /// Locomotes and may manipulate.
    Foot,
    /// Manipulates only.
    Arm,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactType {
    Prehensile,
    Nonprehensile,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EndEffector {
    pub name: Spanned<String>,
    /// URDF frame (link) name.
    pub frame: Spanned<String>,
    pub category: Spanned<Category>,
    pub contact: Spanned<ContactType>,
    /// Contact sphere radius, m (default 0).
    pub radius: Param,
    /// Largest contact force norm, N.
    pub max_force: Param,
    /// Largest contact torque norm, N·m (prehensile only; `None` = unbounded).
    pub max_torque: Option<Param>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Posture {
    pub name: Spanned<String>,
    /// Base height above the ground, m.
    pub base_height: Param,
    /// Joint positions by URDF joint name (rad for revolute, m for prismatic).
    pub joints: Vec<(Spanned<String>, Param)>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Gait {
    pub name: Spanned<String>,
    pub kind: GaitKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum GaitKind {
    /// All feet on the ground.
    Standing,
    /// Each foot lifts once per `period`: it is in stance for `duty_factor · period` starting at
    /// `phase · period` (phases in [0, 1), one per foot end effector).
    Periodic {
        period: Param,
        duty_factor: Param,
        phases: Vec<(Spanned<String>, Param)>,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointLimits {
    /// `false` turns all joint-limit constraints off.
    pub enabled: Spanned<bool>,
    /// Factor (0, 1] applied to every URDF limit range about its centre (default 1).
    pub scale: Param,
    pub overrides: Vec<JointLimitOverride>,
}

/// A replacement range for one joint's limits (either side optional).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointLimitOverride {
    pub joint: Spanned<String>,
    pub lower: Option<Param>,
    pub upper: Option<Param>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SelfCollision {
    pub enabled: Spanned<bool>,
    /// Minimum distance between checked link pairs, m (default 0.05).
    pub min_distance: Param,
    pub pairs: Vec<CollisionPair>,
}

/// A link pair added (`enabled`) or excluded from self-collision checking.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollisionPair {
    pub links: [Spanned<String>; 2],
    pub enabled: bool,
    pub min_distance: Option<Param>,
    pub span: Span,
}

// ---------------------------------------------------------------- objects

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Object {
    pub name: Spanned<String>,
    pub kind: ObjectKind,
    /// kg, > 0.
    pub mass: Param,
    /// Moment of inertia about the joint axis (articulated) or the vertical axis (planar), kg·m².
    pub inertia: Param,
    pub dynamics: Dynamics,
    pub shapes: Vec<Shape>,
    pub affordances: Vec<Affordance>,
    pub span: Span,
}

impl Object {
    pub fn affordance(&self, name: &str) -> Option<&Affordance> {
        self.affordances.iter().find(|a| a.name.value == name)
    }
    /// Names of the generalized coordinates, in order.
    pub fn coordinates(&self) -> Vec<&str> {
        match &self.kind {
            ObjectKind::Articulated(j) => vec![j.name.value.as_str()],
            ObjectKind::Planar(_) => vec!["x", "y", "yaw"],
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ObjectKind {
    /// One joint to the world.
    Articulated(ObjectJoint),
    /// A body sliding on the ground: coordinates (x, y, yaw).
    Planar(PlanarBody),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    Revolute,
    Prismatic,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectJoint {
    /// The coordinate's name (used in `start` and `goal`).
    pub name: Spanned<String>,
    pub kind: JointKind,
    /// A point on the axis, world frame, m.
    pub anchor: Vec3,
    /// Unit axis, world frame.
    pub axis: Vec3,
    /// Joint range, rad or m.
    pub range: Interval,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanarBody {
    /// Coulomb friction coefficient between body and ground.
    pub ground_friction: Param,
    /// Ground contact points in the body frame (e.g. the four bottom corners of a box).
    pub contact_points: Vec<Vec3>,
    pub span: Span,
}

/// Passive joint dynamics, τ = −k(q − q₀) − b q̇ − τ_c·s − τ_s·2s(1 − s²), s = tanh(q̇/ε)
/// (Drake's door hinge). Units follow the joint: rotational (N·m, rad) or linear (N, m);
/// for planar bodies only `damping` (N·s/m, on x and y) applies. All default to 0 except
/// `smoothing` (0.05 rad/s or m/s).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Dynamics {
    pub damping: Param,
    pub coulomb: Param,
    pub stiction: Param,
    pub stiffness: Param,
    pub rest: Param,
    pub smoothing: Param,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vec3,
    pub rpy: Vec3,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Shape {
    pub name: Spanned<String>,
    pub geometry: Geometry,
    pub pose: Pose,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Geometry {
    /// Full edge lengths (x, y, z), m.
    Box {
        size: Vec3,
    },
    /// Along the local z axis.
    Cylinder {
        radius: Param,
        length: Param,
    },
    Sphere {
        radius: Param,
    },
    /// Along the local z axis; `length` between the two sphere centres.
    Capsule {
        radius: Param,
        length: Param,
    },
    /// A mesh file (path resolved against the task file), scaled per axis.
    Mesh {
        file: Spanned<String>,
        scale: Vec3,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Affordance {
    pub name: Spanned<String>,
    pub kind: AffordanceKind,
    /// Friction coefficient of the contact, ≥ 0.
    pub friction: Param,
    pub span: Span,
}

impl Affordance {
    pub fn is_prehensile(&self) -> bool {
        matches!(self.kind, AffordanceKind::PrehensilePoint { .. })
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum AffordanceKind {
    /// A graspable point; `approach` (unit) is the direction the gripper comes from, if fixed.
    PrehensilePoint {
        position: Vec3,
        approach: Option<Vec3>,
    },
    /// A pushable point with its outward unit normal.
    NonprehensilePoint { position: Vec3, normal: Vec3 },
    /// A pushable surface.
    NonprehensileSurface(Surface),
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Surface {
    /// A face of one of the object's box shapes: `face` is one of `+x -x +y -y +z -z`.
    Face {
        shape: Spanned<String>,
        face: Spanned<Face>,
    },
    /// A rectangle: centre, outward unit normal, unit width direction (⊥ normal), and size
    /// (width, height), m.
    Rectangle {
        center: Vec3,
        normal: Vec3,
        width_axis: Vec3,
        size: [Param; 2],
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Face {
    PosX,
    NegX,
    PosY,
    NegY,
    PosZ,
    NegZ,
}

// ---------------------------------------------------------------- environment

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Environment {
    /// Ground height, m (default 0).
    pub ground_height: Param,
    /// Ground friction coefficient (default 0.7).
    pub ground_friction: Param,
    /// Static obstacles, poses in the world frame.
    pub obstacles: Vec<Shape>,
}

// ---------------------------------------------------------------- task

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Task {
    pub start: Start,
    pub goal: Goal,
    /// End effectors that may manipulate (default: all).
    pub manipulators: Vec<Spanned<String>>,
    /// Gait name from the robot (default: `stand` if defined, else the first gait).
    pub gait: Option<Spanned<String>>,
    pub planner: PlannerSettings,
    /// Where the robot's base may go (`None`: anywhere).
    pub workspace: Option<Workspace>,
    pub span: Span,
}

/// The planar box the base position (the base frame's origin, world x and y) must stay in,
/// in every state of the plan. An axis not mentioned is unbounded; a written range has
/// positive width.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Workspace {
    pub x: Option<Interval>,
    pub y: Option<Interval>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BasePose {
    pub x: Param,
    pub y: Param,
    pub yaw: Param,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Start {
    pub base: BasePose,
    /// Robot posture name (default `nominal`).
    pub posture: Spanned<String>,
    /// Object coordinates by object and coordinate name (missing ones are 0).
    pub objects: Vec<ObjectState>,
    /// End effectors already in contact with an affordance.
    pub contacts: Vec<ContactRef>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectState {
    pub object: Spanned<String>,
    pub coordinates: Vec<(Spanned<String>, Param)>,
    pub span: Span,
}

/// `end_effector` in contact with `object.affordance`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactRef {
    pub end_effector: Spanned<String>,
    pub object: Spanned<String>,
    pub affordance: Spanned<String>,
    pub span: Span,
}

/// The goal region over the reference space (base x, y, yaw and object coordinates). A
/// coordinate not mentioned is free.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Goal {
    pub base_x: Option<Interval>,
    pub base_y: Option<Interval>,
    pub base_yaw: Option<Interval>,
    pub objects: Vec<ObjectGoal>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectGoal {
    pub object: Spanned<String>,
    pub coordinate: Spanned<String>,
    pub range: Interval,
}

/// Planner settings with their defaults.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannerSettings {
    /// Tree-extension OCP horizon T, s (default 1.4).
    pub horizon: Param,
    /// OCP time step, s (default 0.05): the grid of the polished plan.
    pub time_step: Param,
    /// Grid of the tree extensions' segment OCPs, s: at least `time_step`, dividing the
    /// horizon. `None` when not written: the compiler picks it (the coarsest up to 0.1 s that
    /// divides the horizon and puts the gait's events, rounded onto `time_step`, where
    /// `time_step` puts them).
    pub search_time_step: Option<Param>,
    /// Random seed (default 0).
    pub seed: Spanned<u64>,
    /// Wall-clock budget for the search, s (default 60).
    pub time_budget: Param,
    /// Probability of a goal-directed (normal) sample instead of a uniform one (default 0.5).
    pub goal_bias: Param,
    /// Initial ANA*-style heuristic weight α ≥ 1 (default 3).
    pub heuristic_weight: Param,
    /// Discrete cost per contact switch (default 1).
    pub switch_cost: Param,
    /// Largest number of tree extensions (default 2000).
    pub max_extensions: Spanned<u64>,
}

// ---------------------------------------------------------------- rules

/// Contact-switching rules the compiler turns into its admissible-action table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rules {
    /// Feet that must keep locomoting (open contact state) while others manipulate (default 3).
    pub min_locomoting_feet: Spanned<u64>,
    /// End effectors that may not manipulate at all.
    pub disabled: Vec<Spanned<String>>,
    /// Forbid undoing the previous action right away (default true).
    pub no_immediate_undo: Spanned<bool>,
    pub reach: ReachGate,
    /// Forbidden end effector / affordance pairings.
    pub forbid: Vec<ContactRef>,
    /// Cap on simultaneously closed object contacts (`None`: no cap).
    pub max_closed_contacts: Option<Spanned<u64>>,
    pub span: Span,
}

/// Only consider establishing a contact whose affordance is within the end effector's reach
/// radius (from its base-frame origin) at the node's terminal state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReachGate {
    pub enabled: Spanned<bool>,
    /// Reach radius per end effector, m. End effectors not listed use `default_radius`.
    pub radii: Vec<(Spanned<String>, Param)>,
    /// m (default 1.5).
    pub default_radius: Param,
}
