//! Control of a running search from outside: a cancellation token the search checks between
//! extensions, and progress reports (tree size, best cost, timings, and the tree nodes added
//! since the previous report) for the studio.
//!
//! Invariant: concatenating [`Progress::new_nodes`] over a run's reports, in order, gives every
//! tree node exactly once, in id order, each after its parent — so a consumer rebuilds the
//! tree incrementally. The nodes are copied from the tree after it changed, on the searching
//! thread, so they are as deterministic as the tree itself.
//!
//! Progress goes to a callback; [`SearchControl::with_channel`] wraps a `std::sync::mpsc`
//! sender for a consumer on another thread (a dropped receiver is ignored, not an error).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::time::Duration;

use locoman_compiler::StateIndex;

use super::space::RefPoint;

/// A shared flag that asks a search to stop. Clones share the flag.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// A token not yet cancelled.
    pub fn new() -> Self {
        CancelToken::default()
    }

    /// Asks every search holding a clone to stop at its next check.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`CancelToken::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// What a report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressEvent {
    /// One tree extension (GenerateSuccessors) finished.
    Extension,
    /// A new best solution was found.
    Solution,
    /// The search stopped; this is the last report.
    Finished,
}

/// A tree node as a viewer needs it (see [`Progress::new_nodes`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ProgressNode {
    /// Node id ([`NodeId`](super::NodeId)'s index; the root is 0).
    pub id: usize,
    /// The parent's id (`None` at the root).
    pub parent: Option<usize>,
    /// The node's position in the reference space (base x, y, yaw and object coordinates).
    pub point: RefPoint,
    /// Contact state s.
    pub contacts: StateIndex,
    /// Cost-to-come g.
    pub g: f64,
    /// Whether the node lies in the goal region (a solution ends at such a node).
    pub in_goal: bool,
}

/// A snapshot of the search.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// What happened.
    pub event: ProgressEvent,
    /// Tree extensions so far.
    pub extensions: u64,
    /// Segment solves so far (successful or not).
    pub segment_solves: u64,
    /// Tree nodes.
    pub nodes: usize,
    /// Tree edges.
    pub edges: usize,
    /// Open nodes.
    pub open: usize,
    /// Solutions found.
    pub solutions: usize,
    /// Best solution cost (∞ without one).
    pub best_cost: f64,
    /// ANA*'s suboptimality bound ε (∞ until it is finite).
    pub bound: f64,
    /// Time since the search started.
    pub elapsed: Duration,
    /// Wall time of the last extension.
    pub last_extension: Duration,
    /// Mean wall time per extension.
    pub mean_extension: Duration,
    /// The nodes added since the previous report (the root comes with the first), in id order.
    pub new_nodes: Vec<ProgressNode>,
}

/// A progress consumer.
type ProgressFn<'a> = Box<dyn FnMut(&Progress) + Send + 'a>;

/// Cancellation and progress for one [`run`](super::Planner::run).
#[derive(Default)]
pub struct SearchControl<'a> {
    /// Checked between extensions.
    pub cancel: CancelToken,
    progress: Option<ProgressFn<'a>>,
}

impl<'a> SearchControl<'a> {
    /// No cancellation source and no progress consumer.
    pub fn new() -> Self {
        SearchControl::default()
    }

    /// Uses `token` (keep a clone to cancel).
    pub fn with_cancel(mut self, token: CancelToken) -> Self {
        self.cancel = token;
        self
    }

    /// Calls `f` with every report.
    pub fn with_progress(mut self, f: impl FnMut(&Progress) + Send + 'a) -> Self {
        self.progress = Some(Box::new(f));
        self
    }

    /// Sends every report on `tx`.
    pub fn with_channel(self, tx: Sender<Progress>) -> Self {
        self.with_progress(move |p| {
            // A gone receiver only means nobody is watching.
            let _ = tx.send(p.clone());
        })
    }

    pub(crate) fn report(&mut self, p: &Progress) {
        if let Some(f) = self.progress.as_mut() {
            f(p);
        }
    }
}
