//! The outer level of the bilevel planner (paper: "Offline planner: Sampling-based bilevel
//! optimization", Algorithms 1 and 2): a tree search over contact modes ⟨s, a⟩ whose edges
//! are segment OCPs, steered by samples in the reference space and ordered by ANA*.
//!
//! Pieces, one concept per module:
//! - [`settings`]: [`SearchSettings`] (seed, horizon, budget, stop rule, weights, radii);
//! - [`space`]: the reference space SE(2) × Rⁿ, its bounds, the goal region and the metric;
//! - [`sampling`]: ŷ ~ N around the goal and ŷ ~ U over the bounds (seeded ChaCha8);
//! - [`reference`](mod@reference): r̃(s, a, x_T, ŷ), the OCP target of one successor;
//! - [`solver`]: [`ModeSolver`], what the search needs from the inner level;
//! - [`anastar`]: ANA*'s open set and selection rule (and a reference ANA* on explicit graphs);
//! - [`tree`]: nodes ⟨s, x_T⟩ and edges holding solved segments;
//! - [`planner`]: the loop, pruning, parallel (optionally batched) successor solves, and
//!   seeding a run with an earlier solution ([`Planner::run_seeded`], watch-mode replanning);
//! - [`control`]: cancellation token and progress reports; [`result`]: what a run returns.
//!
//! Invariants: the search never proposes an action the rule table does not admit for the
//! node's contact state, previous step and (through [`ModeSolver::gate`]) continuous state;
//! the same problem, solver and seed give the same tree on any thread count.

pub mod anastar;
pub mod control;
pub mod planner;
pub mod reference;
pub mod result;
pub mod sampling;
pub mod settings;
pub mod solver;
pub mod space;
pub mod tree;

pub use control::{CancelToken, Progress, ProgressEvent, ProgressNode, SearchControl};
pub use planner::{Planner, SearchProblem, SeedStep};
pub use result::{SearchFailure, SearchResult, SearchStats, Solution, StopReason};
pub use sampling::{SampleKind, Sampler, Target};
pub use settings::{FreeComponents, MetricWeights, SearchSettings, StopRule};
pub use solver::{GatePositions, Mode, ModeSolver, SegmentFailure, SegmentOutcome, SegmentRequest};
pub use space::{GoalRegion, Metric, RefPoint, ReferenceSpace};
pub use tree::{Edge, EdgeId, Node, NodeId, NodeStatus, Tree};

use locoman_compiler::QueryError;

/// Why a search could not be set up, or stopped on a broken contract.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    /// A settings field is out of range.
    #[error("search setting `{field}` {why}")]
    Settings {
        /// The field.
        field: &'static str,
        /// What is wrong.
        why: String,
    },
    /// The reference space is malformed.
    #[error("reference space: {0}")]
    ReferenceSpace(String),
    /// The goal region is malformed.
    #[error("goal region: {0}")]
    Goal(String),
    /// The start state is invalid.
    #[error("start state: {0}")]
    Start(String),
    /// The rule table rejected a query (a state or action outside its spaces).
    #[error("rule table: {0}")]
    Rules(QueryError),
    /// The segment solver broke its contract (see [`solver`]).
    #[error("segment solver: {0}")]
    Solver(String),
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    ThreadPool(String),
}
