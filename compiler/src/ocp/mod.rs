//! OCP problem structures as compiler data (paper: Contact-driven trajectory optimization):
//! for every mode `(s, a)` of a task variant, the terms active in each time phase of the
//! segment, the always-on terms, the object dynamics the mode's contacts drive, cost weights and
//! references, the variable layout and the time grid. Everything is serialisable; the planner
//! evaluates it (its segment solver takes an [`OcpStructure`]).
//!
//! Pieces, one concept per module:
//! - [`phase`]: what an end effector does in a phase ([`PhaseKind`]) and [`ObjectLoad`];
//! - [`mode`]: the mapping (s, a) → per-end-effector phases ([`ModeMap`], [`ModeStructure`]);
//! - [`gait`]: the task's gait on the grid; [`swing`]: the swing-height profile;
//! - [`grid`]: the time grid and switch time; [`layout`]: the variable layout;
//! - [`always_on`]: joint limits, object ranges, collision pairs with margins;
//! - [`weights`]: cost weights; [`structure`]: one segment's [`OcpStructure`];
//! - [`problem`]: [`OcpProblem`], a variant's shared data and the assembly of a structure;
//! - [`table`]: [`StructureTable`], every admitted pair's structure, compactly, for packs;
//! - [`dump`]: the readable text of `locoman compile --dump-ocp`.
//!
//! Invariant: every structure is a pure function of the problem IR, the mode and the segment's
//! global start step (the gait phase); only the reference `r̃` is added at run time.

pub mod always_on;
pub mod dump;
pub mod gait;
pub mod grid;
pub mod layout;
pub mod mode;
pub mod phase;
pub mod problem;
pub mod structure;
pub mod swing;
pub mod table;
pub mod weights;

pub use always_on::{AlwaysOn, CollisionSpec, CollisionTarget, JointLimits, ObjectRange};
pub use dump::{ModeDump, OcpDump};
pub use gait::GridGait;
pub use grid::{MAX_DEFAULT_SEARCH_TIME_STEP, SWITCH_FRACTION, TimeGrid, default_search_step};
pub use layout::{LayoutShape, Range, VariableLayout};
/// Whether one time (a horizon, a step) is a whole multiple of another.
pub use locoman_dsl::units::is_whole_multiple;
pub use mode::{
    ContactSite, Limb, ModeError, ModeMap, ModeStructure, RELEASE_CLEARANCE, UNBOUNDED_TORQUE,
};
pub use phase::{ObjectLoad, Phase, PhaseKind};
pub use problem::{OcpProblem, References, SWING_GAIN};
pub use structure::{OcpStructure, Scheme, Se2, StructureError};
pub use swing::SwingProfile;
pub use table::{INEXPRESSIBLE, StructureTable, admitted_pairs};
pub use weights::Weights;

/// Why a variant's OCP data cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OcpBuildError {
    /// The planner settings give no whole grid.
    #[error("planner settings: {0}")]
    Grid(String),
    /// The robot's collision geometry does not build.
    #[error("robot model: {0}")]
    Robot(String),
}
