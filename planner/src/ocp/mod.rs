//! The contact-driven optimal control problem of the planner's inner level (Eq. 2 of the paper)
//! and its multiple-shooting SQP solver.
//!
//! Pieces, one concept per module:
//! - [`layout`]: where each quantity sits in `x = (h̄, q_b, q_j, q_o, v_o)` and `u = (w_e, v_j)`;
//! - [`euler`]: the ZYX Euler base parametrisation (`q̇_b = v_b` exactly);
//! - [`centroidal`]: full centroidal dynamics with `A_G` from the multibody model, the object's
//!   forward dynamics driven by the mode's active object contacts ([`ObjectLoad`]; the object
//!   gets the reaction `−w_e`), and all Jacobians;
//! - [`stop`]: the object's range limits as rigid stops (a door shut on its stop stays there);
//! - [`integrator`]: one shooting interval (RK2/RK4) with sensitivities; a stiff object
//!   (smoothed stiction with `dt·∂v̇_o/∂v_o > 2`) is substepped inside the interval;
//! - [`structure`]: the OCP structure of a mode as plain data (phases, weights, reference, grid);
//!   object contacts are phases too: [`PhaseKind::Nonprehensile`] (point or surface),
//!   [`PhaseKind::Prehensile`] (grasp), each with an `establish` flag for a switch inside the
//!   segment, and [`PhaseKind::Release`] after breaking one;
//! - [`gait`]: periodic gait schedules and the swing-height profile;
//! - [`guess`]: the default initial guess's approach of limbs that establish a contact;
//! - [`terms`]: constraint terms, one module per kind (stance, swing, friction cone, joint
//!   limits, object contacts, grasps, collision avoidance); [`cost`]: cost terms, one per kind;
//! - [`progress`]: when the SQP switches to projection steps and when it declares a mode
//!   locally infeasible;
//! - [`sqp`]: multiple-shooting transcription and the Gauss–Newton SQP with a filter line search;
//! - [`settings`], [`result`]: what the solver takes and returns.
//!
//! Choices that differ from OCS2 (formulation.md), each found necessary by a test:
//! - stance feet are held by their displacement over each shooting interval, not by the node
//!   velocity ([`terms::stance`]): the node form lets feet slip between nodes;
//! - the weight-compensating force reference balances the CoM moment
//!   ([`cost::force_reference`]): the even split makes a robot with an arm sway when told to
//!   stand;
//! - wrenches a mode holds at zero (swing feet, a free arm) are removed from the QP's inputs
//!   instead of being constrained there; their zero value is still reported as a term kind;
//! - once the cost settles (or the violation stalls), projection steps restore feasibility at
//!   Newton's rate, and a stalled restoration ends the mode as infeasible ([`progress`]);
//! - object contacts hold position (and, for grasps, rotation) over each shooting interval in
//!   the affordance frame rather than the relative twist at the node
//!   ([`terms::object_contact`], [`terms::grasp`]): the node form let a grasped valve handle
//!   turn 5 mrad against the gripper over one segment.
//!
//! Collision rows are given to the solver as [`terms::collision::CollisionTerms`]
//! ([`SegmentSolver::with_collision`]): the shapes are not plain data, so they are not in the
//! serialisable structure.

pub mod centroidal;
pub mod cost;
pub mod euler;
pub mod gait;
pub mod guess;
pub mod integrator;
pub mod layout;
pub mod progress;
pub mod result;
pub mod settings;
pub mod sqp;
pub mod stop;
pub mod structure;
pub mod terms;

pub use centroidal::{
    CentroidalModel, Derivatives, EndEffector, GRAVITY, ModelWorkspace, NodeEval, ObjectLoad,
};
pub use gait::{PeriodicGait, SwingProfile};
pub use integrator::{Scheme, Shooting};
pub use layout::{ContactKind, Layout};
pub use result::{IterationLog, SegmentResult, SqpStatus, TimeSplit, Trajectory};
pub use settings::SqpSettings;
pub use sqp::{Iterate, SegmentSolver};
pub use structure::{OcpStructure, Phase, PhaseKind, Se2, Weights};
pub use terms::TermKind;
pub use terms::collision::CollisionTerms;

/// What can go wrong when building or solving an OCP.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OcpError {
    /// An end effector names a frame the robot model does not have.
    #[error("unknown frame `{name}` in the robot model")]
    UnknownFrame {
        /// The frame name.
        name: String,
    },
    /// A vector has the wrong length.
    #[error("{what}: expected length {expected}, found {found}")]
    Dimension {
        /// What the vector is.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// The OCP structure is inconsistent (the message names the item).
    #[error("invalid OCP structure: {0}")]
    Structure(String),
    /// A numerical breakdown (non-finite values, singular matrices).
    #[error("numerical failure: {0}")]
    Numerical(String),
}
