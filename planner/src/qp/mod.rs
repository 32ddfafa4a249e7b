//! The QP layer of the OCP solver: a stage-wise OCP QP ([`OcpQp`]), a structured
//! interior-point solver built on a Riccati recursion ([`IpmSolver`]), and Clarabel on the same
//! QP as the reference ([`clarabel_ref`]).
//!
//! Why a structured solver: Clarabel on the sparse QP of one SQP step costs ≈ 120 ms at N = 28
//! on the target machine (`shared/notes/clarabel-sizing.md`); the Riccati factorisation of the
//! same KKT system is `O(N (nx+nu)³)` with dense blocks. `docs/benchmarks.md` ("QP solver")
//! has the side-by-side numbers and the command that produces them.

pub mod clarabel_ref;
mod cones;
mod dense;
mod ipm;
mod layout;
pub mod problem;
mod riccati;
mod settings;
mod simd;
mod solution;

pub use ipm::IpmSolver;
pub use problem::{
    BoxBounds, Dynamics, Equalities, Inequalities, OcpQp, SecondOrderCone, Stage, StageDims,
};
pub use settings::IpmSettings;
pub use solution::{QpInfo, QpSolution, QpStatus};

/// Errors from building or solving a QP (bad input, never a numerical failure: those are a
/// [`QpStatus`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QpError {
    /// A block has the wrong shape.
    #[error("stage {stage}, {field}: expected shape {expected}, found {found}")]
    Dimension {
        /// Stage index.
        stage: usize,
        /// Field name.
        field: &'static str,
        /// Expected shape.
        expected: String,
        /// Found shape.
        found: String,
    },
    /// A value is NaN or infinite where it must be finite.
    #[error("stage {stage}, {field}: entry {index} is not finite")]
    NonFinite {
        /// Stage index.
        stage: usize,
        /// Field name.
        field: &'static str,
        /// Entry index (column-major for matrices).
        index: usize,
    },
    /// `Q` or `R` is not symmetric.
    #[error("stage {stage}, {field}: not symmetric at ({row}, {col})")]
    NotSymmetric {
        /// Stage index.
        stage: usize,
        /// Field name.
        field: &'static str,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// A lower bound exceeds its upper bound.
    #[error("stage {stage}, {field}: bound {index} has lb {lb} > ub {ub}")]
    BoundOrder {
        /// Stage index.
        stage: usize,
        /// Field name.
        field: &'static str,
        /// Row of the bound.
        index: usize,
        /// Lower bound.
        lb: f64,
        /// Upper bound.
        ub: f64,
    },
    /// A bounded index is out of range.
    #[error("stage {stage}, {field}: index {index} out of range (length {len})")]
    IndexOutOfRange {
        /// Stage index.
        stage: usize,
        /// Field name.
        field: &'static str,
        /// The index.
        index: usize,
        /// Vector length.
        len: usize,
    },
    /// An index is bounded twice.
    #[error("stage {stage}, {field}: index {index} listed twice")]
    DuplicateIndex {
        /// Stage index.
        stage: usize,
        /// Field name.
        field: &'static str,
        /// The index.
        index: usize,
    },
    /// The stage structure is inconsistent, or differs from the solver's.
    #[error("QP structure: {0}")]
    Structure(String),
    /// A setting is out of range.
    #[error("setting {field}: {reason}")]
    Settings {
        /// Field name.
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// The reference solver rejected the problem.
    #[error("clarabel: {0}")]
    Clarabel(String),
}
