//! Collision geometry: convex shapes, signed distances with gradients, and the
//! filtered set of robot–self, robot–object, robot–environment and
//! object–environment pairs the planner constrains (`d − margin ≥ 0`).
//!
//! Library choice: parry3d-f64 **0.25** on purpose. parry 0.26 and later moved
//! their public math types from nalgebra to glam; 0.25 is the last release on
//! nalgebra 0.34, the linear-algebra crate the whole workspace (kinematics,
//! planner, clarabel glue) uses, and rapier3d-f64 0.30 (the tracker's plant) is
//! built on the same pair. Staying on 0.25 avoids converting every pose and point
//! at the crate boundary.
//!
//! Layout: [`shape`] (geometries posed in a body frame), [`mesh_file`] (vertex
//! clouds read from STL, COLLADA and OBJ collision meshes), [`distance`] (signed
//! distance, witness points, normal, gradient), [`pairs`] (bodies, pair
//! filtering, batch evaluation from a slice of body poses), [`robot`] (the bodies
//! of a loaded URDF robot).
//!
//! Conventions: poses are `nalgebra::Isometry3<f64>` (body → world); gradients are
//! with respect to body twists `(v, ω)`, linear first, world-aligned at the body
//! frame's origin, so they multiply the robot's LOCAL_WORLD_ALIGNED frame
//! Jacobians (and the object's frame Jacobians) directly.

pub mod distance;
pub mod mesh_file;
pub mod pairs;
pub mod robot;
pub mod shape;

pub use distance::{DistanceGradient, SignedDistance, signed_distance};
pub use mesh_file::{mesh_vertices_from_bytes, read_mesh_vertices};
pub use pairs::{
    BodyKind, CollisionBody, CollisionModel, CollisionPair, Margins, PairDistance, PairFilter,
    PairKind,
};
pub use robot::{RobotCollision, robot_collision};
pub use shape::{CollisionShape, Geometry};

/// Errors building or evaluating a collision model. Each names what is wrong so the
/// caller can point at the element of the robot or task file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CollisionError {
    /// A shape's dimensions are invalid; fix the named geometry.
    #[error("invalid {shape}: {reason}")]
    InvalidShape {
        /// The geometry kind.
        shape: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Two bodies share a name.
    #[error("two collision bodies are named `{name}`")]
    DuplicateBody {
        /// The repeated name.
        name: String,
    },
    /// A robot link's parent index is not another robot link.
    #[error("robot link `{body}` has parent index {parent}, which is not another robot link")]
    InvalidParent {
        /// The link.
        body: String,
        /// The bad index.
        parent: usize,
    },
    /// Following parents from a link never reaches a root.
    #[error("robot link `{body}` is on a kinematic loop")]
    KinematicLoop {
        /// A link on or above the loop.
        body: String,
    },
    /// A filter entry names a body that does not exist (e.g. an SRDF
    /// `disable_collisions` link missing from the URDF).
    #[error("{context} names unknown body `{name}`")]
    UnknownBody {
        /// The unknown name.
        name: String,
        /// Where it appeared.
        context: &'static str,
    },
    /// A margin or activation distance is not a finite number.
    #[error("margin for {pair} must be finite, got {value}")]
    InvalidMargin {
        /// The pair or field.
        pair: String,
        /// The value.
        value: f64,
    },
    /// The pose slice does not have one pose per body.
    #[error("expected {expected} body poses, got {got}")]
    PoseCount {
        /// Number of bodies.
        expected: usize,
        /// Number of poses given.
        got: usize,
    },
    /// A body pose has a NaN or infinite component (e.g. a diverged solver iterate).
    #[error("the pose of body `{body}` is not finite")]
    NonFinitePose {
        /// The body.
        body: String,
    },
    /// A pair index out of range.
    #[error("pair index {index} out of range ({count} pairs)")]
    PairIndex {
        /// The index.
        index: usize,
        /// Number of pairs.
        count: usize,
    },
}
