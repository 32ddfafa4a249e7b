//! The kinematic tree of a floating-base robot after fixed joints are merged.
//!
//! Invariants: body 0 is the floating base (the URDF root link); every other body is the child of
//! exactly one actuated joint, and `bodies[i].parent < i` (bodies are in depth-first order, children
//! in document order), so forward sweeps run in index order and backward sweeps in reverse. Joint
//! `k` (in `joints`) moves body `k + 1`, has velocity index `6 + k` and configuration index `7 + k`.
//! Each body's inertia is the lumped inertia of its link and of every link fixed to it.
//! Frames (every URDF link and every fixed joint) are rigidly attached to one body.

use crate::error::Warning;
use crate::geometry::LinkGeometry;
use nalgebra::{Isometry3, Matrix3, Vector3};
use std::collections::HashMap;

/// The kind of an actuated joint. Each has one configuration and one velocity coordinate: the
/// continuous joint's coordinate is its angle (Pinocchio uses (cos, sin) instead).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
}

/// Limits as written in the URDF; continuous joints have infinite position limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

/// An actuated joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Unit axis in the joint frame (= the child body frame).
    pub axis: Vector3<f64>,
    pub limits: JointLimits,
    /// The body this joint moves.
    pub body: usize,
}

/// A rigid body of the merged tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name of the URDF link that defines this body's frame.
    pub link: String,
    /// Parent body; `None` for the floating base.
    pub parent: Option<usize>,
    /// Index into [`RobotModel::joints`] of the joint moving this body; `None` for the base.
    pub joint: Option<usize>,
    /// Pose of the joint frame in the parent body frame at zero joint position.
    pub placement: Isometry3<f64>,
    /// Lumped mass.
    pub mass: f64,
    /// Lumped centre of mass in the body frame.
    pub com: Vector3<f64>,
    /// Lumped rotational inertia about `com`, body axes.
    pub inertia: Matrix3<f64>,
}

/// Where a named frame comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    Link,
    FixedJoint,
}

/// A named frame rigidly attached to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub name: String,
    pub kind: FrameKind,
    pub body: usize,
    /// Pose of the frame in its body's frame.
    pub placement: Isometry3<f64>,
}

/// Everything the URDF says about one link besides its inertia.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub name: String,
    /// Index of the link's frame in [`RobotModel::frames`].
    pub frame: usize,
    pub collisions: Vec<LinkGeometry>,
    pub visuals: Vec<LinkGeometry>,
}

/// A loaded robot: floating base plus actuated joints.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub name: String,
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub frames: Vec<Frame>,
    pub links: Vec<Link>,
    /// Link pairs whose collisions are disabled (SRDF `disable_collisions`), each sorted by name.
    pub disabled_collisions: Vec<(String, String)>,
    pub warnings: Vec<Warning>,
    pub(crate) frame_index: HashMap<String, usize>,
    pub(crate) joint_index: HashMap<String, usize>,
    pub(crate) total_mass: f64,
}

impl RobotModel {
    /// Configuration dimension: base position (3) + unit quaternion x, y, z, w (4) + joints.
    pub fn nq(&self) -> usize {
        7 + self.joints.len()
    }

    /// Velocity dimension: base twist in the base frame (linear, angular) + joints.
    pub fn nv(&self) -> usize {
        6 + self.joints.len()
    }

    /// Total mass of the robot.
    pub fn mass(&self) -> f64 {
        self.total_mass
    }

    /// Index of a frame (link or fixed joint) by name.
    pub fn frame_id(&self, name: &str) -> Option<usize> {
        self.frame_index.get(name).copied()
    }

    /// Index of an actuated joint by name (its velocity index is `6 + index`).
    pub fn joint_id(&self, name: &str) -> Option<usize> {
        self.joint_index.get(name).copied()
    }

    /// Actuated joint names in model order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// The neutral configuration: base at the origin, identity rotation, all joints 0.
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq()];
        q[6] = 1.0;
        q
    }

    /// Whether collision checking between two links is disabled by the SRDF.
    pub fn collision_disabled(&self, a: &str, b: &str) -> bool {
        let key = if a <= b { (a, b) } else { (b, a) };
        self.disabled_collisions
            .iter()
            .any(|(x, y)| x == key.0 && y == key.1)
    }
}
