//! The contact-driven optimal control problem of the planner's inner level (Eq. 2 of the paper)
//! and its multiple-shooting SQP solver.
//!
//! Pieces, one concept per module:
//! - [`layout`]: where each quantity sits in `x = (h̄, q_b, q_j)` and `u = (w_e, v_j)`;
//! - [`euler`]: the ZYX Euler base parametrisation (`q̇_b = v_b` exactly);
//! - [`centroidal`]: full centroidal dynamics with `A_G` from the multibody model, and Jacobians;

pub mod centroidal;
pub mod euler;
pub mod layout;

pub use centroidal::{CentroidalModel, Derivatives, EndEffector, ModelWorkspace, NodeEval};
pub use layout::{ContactKind, Layout};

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
