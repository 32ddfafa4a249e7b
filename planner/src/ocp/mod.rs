//! The contact-driven optimal control problem of the planner's inner level (Eq. 2 of the paper)
//! and its multiple-shooting SQP solver.
//!
//! Pieces, one concept per module:
//! - [`layout`]: where each quantity sits in `x = (h̄, q_b, q_j)` and `u = (w_e, v_j)`;
//! - [`euler`]: the ZYX Euler base parametrisation (`q̇_b = v_b` exactly);
//! - [`centroidal`]: full centroidal dynamics with `A_G` from the multibody model, and Jacobians;
//! - [`integrator`]: one shooting interval (RK2/RK4) with sensitivities;
//! - [`structure`]: the OCP structure of a mode as plain data (phases, weights, reference, grid);
//! - [`gait`]: periodic gait schedules and the swing-height profile;
//! - [`terms`]: constraint terms, one module per kind; [`cost`]: cost terms, one per kind;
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
//! - once the cost settles, a projection step restores feasibility at Newton's rate ([`sqp`]).
//!
//! Not yet here: the object state `(q_o, v_o)` and its contact-driven dynamics, prehensile and
//! nonprehensile arm contacts, collision avoidance.

pub mod centroidal;
pub mod cost;
pub mod euler;
pub mod gait;
pub mod integrator;
pub mod layout;
pub mod result;
pub mod settings;
pub mod sqp;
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
pub use sqp::SegmentSolver;
pub use structure::{OcpStructure, Phase, PhaseKind, Se2, Weights};
pub use terms::TermKind;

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
