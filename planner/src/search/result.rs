//! What a search returns: why it stopped, the tree, every improved solution (best last) and
//! counters and timings.

use std::time::Duration;

use super::solver::Mode;
use super::tree::{Edge, EdgeId, NodeId, Tree};

/// Why the search stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// [`StopRule::FirstSolution`](super::StopRule::FirstSolution) and a solution was found.
    FirstSolution,
    /// [`StopRule::Bound`](super::StopRule::Bound) was met.
    BoundReached,
    /// [`StopRule::Improvement`](super::StopRule::Improvement) was met.
    ImprovementReached,
    /// The time budget ran out.
    TimeBudget,
    /// The extension limit was reached.
    ExtensionLimit,
    /// The cancellation token was set.
    Cancelled,
    /// No node could be added for `max_stalled_rounds` rounds with the open set empty.
    Exhausted,
}

/// One improved solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The goal node it ends at.
    pub goal: NodeId,
    /// Its cost G = Σ E.
    pub cost: f64,
    /// Its edges, root first.
    pub edges: Vec<EdgeId>,
    /// ANA*'s suboptimality bound ε when it was found (the paper's weight α; a true bound
    /// only for an admissible heuristic, which the paper's H is not).
    pub bound: f64,
    /// Time since the start when it was found.
    pub found_at: Duration,
    /// Extensions done when it was found.
    pub extensions: u64,
    /// Tree nodes when it was found (nodes with larger ids came later, with g < this cost).
    pub tree_nodes: usize,
}

/// Counters and timings.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearchStats {
    /// Tree extensions (GenerateSuccessors calls).
    pub extensions: u64,
    /// Segment solves (one per admitted action of an extended node).
    pub segment_solves: u64,
    /// Solves that returned a [`SegmentFailure`](super::SegmentFailure).
    pub failed_solves: u64,
    /// Failures per reason, in order of first occurrence.
    pub failures: Vec<(String, u64)>,
    /// Solved segments dropped because g ≥ G (Algorithm 2's test).
    pub rejected_by_cost: u64,
    /// New nodes dropped as duplicates.
    pub duplicates: u64,
    /// New nodes dropped as dominated.
    pub dominated: u64,
    /// Existing nodes superseded by a cheaper duplicate.
    pub superseded: u64,
    /// Open nodes removed as dominated by a new node.
    pub dominated_open: u64,
    /// Nodes pruned by ANA*'s g + h ≥ G test (at creation or from the open set).
    pub pruned_by_bound: u64,
    /// Goal-directed samples drawn.
    pub goal_samples: u64,
    /// Uniform samples drawn.
    pub uniform_samples: u64,
    /// Wall time of all extensions.
    pub extension_time: Duration,
    /// Summed wall time of all segment solves (over all threads).
    pub solve_time: Duration,
    /// Wall time of the whole search.
    pub elapsed: Duration,
    /// Steps of an earlier solution replayed before the search
    /// ([`Planner::run_seeded`](super::Planner::run_seeded)).
    pub replayed: u64,
}

impl SearchStats {
    /// Mean wall time per extension.
    pub fn mean_extension_time(&self) -> Duration {
        if self.extensions == 0 {
            Duration::ZERO
        } else {
            self.extension_time / self.extensions as u32
        }
    }

    pub(crate) fn count_failure(&mut self, reason: &str) {
        self.failed_solves += 1;
        match self.failures.iter_mut().find(|(r, _)| r == reason) {
            Some((_, n)) => *n += 1,
            None => self.failures.push((reason.to_owned(), 1)),
        }
    }
}

/// Why no plan came out.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchFailure {
    /// The stop reason.
    pub stop: StopReason,
    /// A sentence for the user.
    pub message: String,
}

/// The search's result.
#[derive(Clone, Debug)]
pub struct SearchResult<S, G> {
    /// Why it stopped.
    pub stop: StopReason,
    /// The tree.
    pub tree: Tree<S, G>,
    /// Improved solutions in the order found (each cheaper than the previous).
    pub solutions: Vec<Solution>,
    /// Counters and timings.
    pub stats: SearchStats,
    /// ANA*'s suboptimality bound ε at the end: the best solution's cost is within ε of the
    /// optimum for an admissible heuristic (∞ while no pop has bounded it).
    pub bound: f64,
}

impl<S, G> SearchResult<S, G> {
    /// The best (last) solution.
    pub fn best(&self) -> Option<&Solution> {
        self.solutions.last()
    }

    /// Whether a solution was found.
    pub fn solved(&self) -> bool {
        !self.solutions.is_empty()
    }

    /// The best solution's edges (modes, references, segments), root first.
    pub fn path(&self) -> Vec<&Edge<G>> {
        self.best()
            .map(|s| s.edges.iter().map(|&e| self.tree.edge(e)).collect())
            .unwrap_or_default()
    }

    /// The best solution's mode sequence.
    pub fn modes(&self) -> Vec<&Mode> {
        self.path().into_iter().map(|e| &e.mode).collect()
    }

    /// Why no solution came out, or `None` when one did.
    pub fn failure(&self) -> Option<SearchFailure> {
        if self.solved() {
            return None;
        }
        let s = &self.stats;
        let why = match self.stop {
            StopReason::TimeBudget => "the time budget ran out",
            StopReason::ExtensionLimit => "the extension limit was reached",
            StopReason::Cancelled => "the search was cancelled",
            StopReason::Exhausted => "no tree node could be extended any further",
            StopReason::FirstSolution
            | StopReason::BoundReached
            | StopReason::ImprovementReached => "the search stopped",
        };
        let mut message = format!(
            "no plan reaches the goal: {why} after {} extensions ({} nodes, {} of {} segment solves failed",
            s.extensions,
            self.tree.nodes().len(),
            s.failed_solves,
            s.segment_solves
        );
        if !s.failures.is_empty() {
            let reasons: Vec<String> = s
                .failures
                .iter()
                .map(|(r, n)| format!("{r} ×{n}"))
                .collect();
            message.push_str(&format!(": {}", reasons.join(", ")));
        }
        message.push(')');
        Some(SearchFailure {
            stop: self.stop,
            message,
        })
    }
}
