//! What the search needs from the inner level: one segment solve for a fixed mode (s, a),
//! plus a few reads of a continuous state. The contact-driven OCP plugs in by implementing
//! [`ModeSolver`]; tests use a kinematic test model.
//!
//! Contract (checked by the search, which stops with [`SearchError::Solver`] when broken):
//! a solved segment's merit is finite and ≥ 0, its violation finite and ≥ 0, and its terminal
//! state's reference point has the reference space's dimension and finite components. A solve
//! must depend only on its request (no hidden state, no randomness of its own), so that the
//! same seed gives the same tree on any number of threads.
//!
//! [`SearchError::Solver`]: super::SearchError::Solver

pub use locoman_compiler::rules::GatePositions;
use locoman_compiler::{Action, ContactState, StateIndex};

use super::space::{GoalRegion, RefPoint};

/// A contact mode ⟨s, a⟩ of one segment, with both contact states decoded.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Mode {
    /// s_k.
    pub state: StateIndex,
    /// a_k.
    pub action: Action,
    /// s_{k+1} = Γ(s_k, a_k).
    pub next: StateIndex,
    /// Slots of s_k.
    pub from_contacts: ContactState,
    /// Slots of s_{k+1}.
    pub to_contacts: ContactState,
}

/// One segment solve's inputs.
#[derive(Debug)]
pub struct SegmentRequest<'a, S, G> {
    /// x_{T_k}: the node's terminal state, the segment's initial state.
    pub from: &'a S,
    /// The mode ⟨s_k, a_k⟩.
    pub mode: &'a Mode,
    /// The reference r̃ (base pose and object coordinates to track).
    pub reference: &'a RefPoint,
    /// Horizon T in seconds.
    pub horizon: f64,
    /// The segment that ended at `from` (the node's incoming edge), for a warm start; `None`
    /// at the root.
    pub warm_start: Option<&'a G>,
}

/// A solved segment.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentOutcome<S, G> {
    /// x_{T_{k+1}}: the state at the end of the segment.
    pub terminal: S,
    /// The segment's merit (cost plus weighted constraint violation); the continuous part of
    /// the edge cost E. Finite and ≥ 0.
    pub merit: f64,
    /// Remaining constraint violation (for reports; the solver decided it is acceptable).
    pub violation: f64,
    /// The trajectory, stored on the tree edge (polishing concatenates these).
    pub segment: G,
}

/// Why a segment solve produced no usable segment (infeasible mode, no convergence, …).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SegmentFailure {
    /// A short reason; the search counts failures per reason.
    pub reason: String,
}

impl SegmentFailure {
    /// A failure with a reason.
    pub fn new(reason: impl Into<String>) -> Self {
        SegmentFailure {
            reason: reason.into(),
        }
    }
}

/// The inner level as the search sees it. `Sync`: the successors of a node are solved in
/// parallel through a shared reference.
pub trait ModeSolver: Sync {
    /// The continuous state x stored at a node (robot and object state).
    type State: Clone + Send + Sync;
    /// What a solved segment keeps (its trajectory).
    type Segment: Send + Sync;

    /// The reference-space coordinates of a state: base x, y, yaw and object coordinates.
    fn reference_point(&self, x: &Self::State) -> RefPoint;

    /// Positions for the reach gate at `x`; `None` skips the gate (correct only when no limb
    /// has a reach radius).
    fn gate(&self, x: &Self::State) -> Option<GatePositions>;

    /// Whether `x` satisfies the goal. The default reads the reference point; a solver may
    /// add conditions (e.g. the robot at rest).
    fn in_goal(&self, x: &Self::State, goal: &GoalRegion) -> bool {
        goal.contains(&self.reference_point(x))
    }

    /// Solves the segment OCP of `request.mode` from `request.from` toward
    /// `request.reference` over `request.horizon`.
    fn solve(
        &self,
        request: SegmentRequest<'_, Self::State, Self::Segment>,
    ) -> Result<SegmentOutcome<Self::State, Self::Segment>, SegmentFailure>;
}
