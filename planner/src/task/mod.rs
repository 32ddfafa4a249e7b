//! A compiled task, planned: the bridge from the compiler's [`ProblemIr`] to the bilevel
//! search over the real segment OCP, and from the search's best path to a [`Plan`].
//!
//! Pieces, one concept per module:
//! - [`space`]: the reference space and goal region of a problem (bounds, speed limits,
//!   object drivers, goal intervals);
//! - [`settings`]: the search settings from the task's planner block;
//! - [`avoidance`]: the OCP's collision rows per segment (robot against obstacles and objects);
//! - [`collision`]: the final check that a segment does not pass through obstacles or objects;
//! - [`gait`]: the task's gait as per-foot contact phases on the OCP grid, at any global time;
//! - [`solver`]: [`OcpModeSolver`], the [`ModeSolver`](crate::search::ModeSolver) over the
//!   contact-driven OCP;
//! - [`assemble`]: concatenating a path's segments into a [`Plan`];
//! - [`run`](mod@run): [`plan_task`], the whole pipeline with progress and cancellation;
//! - [`single`]: [`solve_mode`], one segment of a given mode from the start (`locoman solve`).
//!
//! Invariants: everything here is a function of the IR and the options (no IO, no clock
//! except the search's time budget), so a seed fixes the plan; a mode the OCP cannot express
//! yet is a [`SegmentFailure`](crate::search::SegmentFailure) naming its kind, never an
//! approximation of it.
//!
//! [`ProblemIr`]: locoman_compiler::ir::ProblemIr
//! [`Plan`]: crate::plan::Plan

pub mod assemble;
pub mod avoidance;
pub mod collision;
pub mod gait;
pub mod run;
pub mod settings;
pub mod single;
pub mod solver;
pub mod space;

pub use assemble::assemble_plan;
pub use gait::GridGait;
pub use run::{PlanOptions, TaskOutcome, plan_task, replan_task};
pub use settings::search_settings;
pub use single::{SingleOutcome, solve_mode};
pub use solver::{OcpModeSolver, TaskSegment, TaskState};
pub use space::{goal_region, reference_space};

/// Why a task cannot be planned at all (as opposed to a search that finds no plan).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TaskError {
    /// The task's planner settings do not fit the OCP or the search.
    #[error("planner settings: {0}")]
    Settings(String),
    /// The robot cannot be set up for the OCP.
    #[error("robot model: {0}")]
    Robot(String),
    /// The start state does not fit the OCP.
    #[error("start state: {0}")]
    Start(String),
    /// The search rejected the problem or broke down.
    #[error(transparent)]
    Search(#[from] crate::search::SearchError),
}
