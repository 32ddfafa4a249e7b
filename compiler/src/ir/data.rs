//! The plain data of a [`ProblemIr`](super::ProblemIr): SI units, names resolved to indices,
//! no spans (a pack outlives its sources). Every collection is a `Vec` in a documented order,
//! so serialisation is deterministic.

// Field names carry the meaning; units and frames are documented where they are not obvious.
#![allow(missing_docs)]

use serde::{Deserialize, Serialize};

use crate::contact::{Catalog, ContactType, LimbCategory};
use crate::rules::RuleConfig;

/// One variant's problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IrData {
    /// `None` for the base task.
    pub variant: Option<String>,
    pub robot: RobotIr,
    /// Objects in task-file order; catalog affordances follow this order.
    pub objects: Vec<ObjectIr>,
    pub environment: EnvironmentIr,
    pub start: StartIr,
    pub goal: GoalIr,
    /// Where the base may go.
    pub workspace: WorkspaceIr,
    /// Index into [`RobotIr::gaits`] of the gait the task walks with.
    pub gait: usize,
    pub rules: RulesIr,
    pub planner: PlannerIr,
}

impl IrData {
    /// Number of end effectors (= contact-state slots).
    pub fn n_end_effectors(&self) -> usize {
        self.robot.end_effectors.len()
    }

    /// Number of object contacts over all objects.
    pub fn n_contacts(&self) -> usize {
        self.objects.iter().map(|o| o.affordances.len()).sum()
    }

    /// `(object, affordance)` indices of catalog affordance `c` (0-based).
    pub fn affordance_owner(&self, c: usize) -> Option<(usize, usize)> {
        let mut k = c;
        for (i, o) in self.objects.iter().enumerate() {
            if k < o.affordances.len() {
                return Some((i, k));
            }
            k -= o.affordances.len();
        }
        None
    }
}

// ---------------------------------------------------------------- robot

/// The robot: its URDF (text embedded), end effectors bound to frames, postures, gaits, limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotIr {
    pub name: String,
    /// The URDF path as resolved when compiling (informational).
    pub urdf_path: String,
    pub urdf_text: String,
    /// The SRDF found beside the URDF, if any (its `disable_collisions` pairs apply).
    pub srdf_text: Option<String>,
    /// The floating base: the URDF root link.
    pub base_link: String,
    /// In task-file order; index = contact-state slot = catalog end-effector index.
    pub end_effectors: Vec<EndEffectorIr>,
    pub postures: Vec<PostureIr>,
    pub gaits: Vec<GaitIr>,
    pub joint_limits: JointLimitsIr,
    pub self_collision: SelfCollisionIr,
}

/// An end effector bound to a frame of the robot model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndEffectorIr {
    pub name: String,
    /// URDF frame (link or fixed joint) name.
    pub frame: String,
    /// Index into `RobotModel::frames`.
    pub frame_id: usize,
    /// Frame of the limb's root body (the body below the base on the path to `frame`): its
    /// origin is the hip or shoulder joint, the centre of the reach gate.
    pub limb_root_frame: usize,
    pub category: LimbCategory,
    pub contact: ContactType,
    /// Contact sphere radius, m.
    pub radius: f64,
    /// Largest contact force norm, N.
    pub max_force: f64,
    /// Largest contact torque norm, N·m (`None`: unbounded).
    pub max_torque: Option<f64>,
    /// Listed in the task's `manipulators` (the others are disabled for manipulation).
    pub manipulator: bool,
    /// Reach radius of the reach gate, m (`None`: gate off for this limb).
    pub reach_radius: Option<f64>,
}

/// A named posture: base height and every actuated joint (model order; joints it does not
/// name keep their value in `nominal`, or 0 in `nominal` itself).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PostureIr {
    pub name: String,
    /// Base height above the ground, m.
    pub base_height: f64,
    pub joints: Vec<f64>,
}

/// A gait.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaitIr {
    pub name: String,
    pub kind: GaitKindIr,
}

/// Standing, or periodic with one phase offset per foot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum GaitKindIr {
    Standing,
    Periodic {
        /// s.
        period: f64,
        /// Stance fraction in (0, 1).
        duty_factor: f64,
        /// Per end effector (task order): the phase offset for feet, `None` for arms.
        phases: Vec<Option<f64>>,
    },
}

/// Joint position limits after `scale` and overrides, and the URDF's rate and effort limits,
/// per actuated joint in model order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimitsIr {
    /// `false`: the task turned joint-limit constraints off.
    pub enabled: bool,
    /// `[lower, upper]` (±∞ for continuous joints).
    pub position: Vec<[f64; 2]>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

/// Self-collision settings with link names resolved against the URDF.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SelfCollisionIr {
    pub enabled: bool,
    /// Minimum distance between checked link pairs, m.
    pub min_distance: f64,
    /// Link pairs excluded by the task, each sorted by name, in task order.
    pub excluded: Vec<[String; 2]>,
    /// Link pairs with their own minimum distance.
    pub margins: Vec<([String; 2], f64)>,
}

// ---------------------------------------------------------------- objects

/// A manipulated object, shapes and affordances in its body frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectIr {
    pub name: String,
    pub kind: ObjectKindIr,
    /// kg.
    pub mass: f64,
    /// About the joint axis (articulated) or the vertical axis (planar), kg·m².
    pub inertia: f64,
    pub dynamics: DynamicsIr,
    pub shapes: Vec<ShapeIr>,
    /// Index in this list + the object's offset = catalog affordance index.
    pub affordances: Vec<AffordanceIr>,
    /// Centre of mass in the body frame (volume centroid of the shapes; the body origin when
    /// the object has no shapes with a volume).
    pub com: [f64; 3],
}

impl ObjectIr {
    /// Generalised coordinate names, in order.
    pub fn coordinates(&self) -> Vec<String> {
        match &self.kind {
            ObjectKindIr::Articulated { coordinate, .. } => vec![coordinate.clone()],
            ObjectKindIr::Planar { .. } => vec!["x".into(), "y".into(), "yaw".into()],
        }
    }

    /// Range per coordinate (`None`: unbounded).
    pub fn ranges(&self) -> Vec<Option<[f64; 2]>> {
        match &self.kind {
            ObjectKindIr::Articulated { range, .. } => vec![Some(*range)],
            ObjectKindIr::Planar { .. } => vec![None; 3],
        }
    }
}

/// Articulated (one joint to the world) or planar (sliding on the ground).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ObjectKindIr {
    Articulated {
        /// The coordinate's name.
        coordinate: String,
        prismatic: bool,
        /// A point on the axis, world frame, m (the body-frame origin).
        anchor: [f64; 3],
        /// Unit axis, world frame.
        axis: [f64; 3],
        /// rad or m.
        range: [f64; 2],
    },
    Planar {
        ground_friction: f64,
        /// Ground contact points, body frame `(x, y)`.
        support_points: Vec<[f64; 2]>,
    },
}

/// Passive dynamics (see the dsl's `Dynamics`): units follow the joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DynamicsIr {
    pub damping: f64,
    pub coulomb: f64,
    pub stiction: f64,
    pub stiffness: f64,
    pub rest: f64,
    pub smoothing: f64,
}

/// A shape posed in its frame (object body frame, or world for obstacles).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeIr {
    pub name: String,
    pub geometry: GeometryIr,
    /// m.
    pub position: [f64; 3],
    /// Roll, pitch, yaw (extrinsic X, Y, Z), rad.
    pub rpy: [f64; 3],
}

/// Shape geometry; cylinders and capsules along local z.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum GeometryIr {
    /// Full edge lengths.
    Box {
        size: [f64; 3],
    },
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    /// `length` between the sphere centres.
    Capsule {
        radius: f64,
        length: f64,
    },
    /// A mesh file (not read by the compiler: no collision or on-shape checks for it).
    Mesh {
        file: String,
        scale: [f64; 3],
    },
}

/// An object contact, body frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AffordanceIr {
    pub name: String,
    /// The name in the rule catalog (`object.name` when another object uses the same name).
    pub catalog_name: String,
    pub kind: AffordanceKindIr,
    pub friction: f64,
}

/// Geometry of an affordance, body frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AffordanceKindIr {
    /// The gripper moves along `approach` (unit) when it closes in, if fixed.
    PrehensilePoint {
        position: [f64; 3],
        approach: Option<[f64; 3]>,
    },
    /// Outward unit normal.
    NonprehensilePoint {
        position: [f64; 3],
        normal: [f64; 3],
    },
    /// A rectangle: centre, outward unit normal, first side direction, half extents along
    /// the first and second side, m.
    NonprehensileSurface {
        centre: [f64; 3],
        normal: [f64; 3],
        first_side: [f64; 3],
        half_extents: [f64; 2],
    },
}

// ---------------------------------------------------------------- environment, start, goal

/// Ground and static obstacles (world frame).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvironmentIr {
    /// m.
    pub ground_height: f64,
    pub ground_friction: f64,
    pub obstacles: Vec<ShapeIr>,
}

/// The start state x₀ and contact state s₀.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StartIr {
    /// Base x, y (m) and yaw (rad).
    pub base: [f64; 3],
    /// Index into [`RobotIr::postures`].
    pub posture: usize,
    /// Robot configuration (model conventions: base position, quaternion x y z w, joints).
    pub q: Vec<f64>,
    /// Coordinates per object (object order, coordinate order).
    pub objects: Vec<Vec<f64>>,
    /// Contact-state slots per end effector (0 open, k = catalog affordance k − 1).
    pub contacts: Vec<u8>,
    /// Index of `contacts` in the state space.
    pub state: u32,
}

/// The goal region over the reference space; `None`: free.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GoalIr {
    pub base_x: Option<[f64; 2]>,
    pub base_y: Option<[f64; 2]>,
    pub base_yaw: Option<[f64; 2]>,
    pub objects: Vec<ObjectGoalIr>,
}

/// The box the base position (base frame origin, world x and y, m) stays in; `None`: that
/// axis is unbounded. Invariant (checked on loading): every given interval is finite with
/// `lo < hi`, and the start base lies inside.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WorkspaceIr {
    pub x: Option<[f64; 2]>,
    pub y: Option<[f64; 2]>,
}

impl WorkspaceIr {
    /// Whether the workspace bounds anything.
    pub fn is_bounded(&self) -> bool {
        self.x.is_some() || self.y.is_some()
    }

    /// Whether the base position `(x, y)` lies inside (bounds inclusive).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let inside = |b: Option<[f64; 2]>, v: f64| b.is_none_or(|[lo, hi]| lo <= v && v <= hi);
        inside(self.x, x) && inside(self.y, y)
    }

    /// `[lo, hi]` of `range` intersected with axis `axis` (0: x, 1: y); `None` when they do
    /// not meet.
    pub fn clip(&self, axis: usize, range: [f64; 2]) -> Option<[f64; 2]> {
        let b = if axis == 0 { self.x } else { self.y };
        let [lo, hi] = b.map_or(range, |[lo, hi]| [range[0].max(lo), range[1].min(hi)]);
        (lo <= hi).then_some([lo, hi])
    }
}

/// One object coordinate's goal interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectGoalIr {
    pub object: usize,
    pub coordinate: usize,
    pub range: [f64; 2],
}

// ---------------------------------------------------------------- rules, planner

/// The contact catalog and the rule configuration ([`crate::RuleSet::new`]'s inputs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RulesIr {
    pub catalog: Catalog,
    pub config: RuleConfig,
}

/// Planner settings (see the dsl's `PlannerSettings`), SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerIr {
    pub horizon: f64,
    /// The plan's grid (polishing), s.
    pub time_step: f64,
    /// The tree extensions' segment grid, s (at least `time_step`; both divide the horizon).
    pub search_time_step: f64,
    pub seed: u64,
    pub time_budget: f64,
    pub goal_bias: f64,
    pub heuristic_weight: f64,
    pub switch_cost: f64,
    pub max_extensions: u64,
}
