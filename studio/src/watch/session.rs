//! The watch session as a state machine, without IO: file changes are debounced into
//! compilations; a compilation with errors keeps the last good plan; a new problem cancels the
//! planning in progress and is planned once the cancelled run has returned (at most one planner
//! runs, so a replan never competes with a stale one for the cores); an unchanged problem (an
//! edit of a comment or of formatting) is not replanned.
//!
//! Generic over the problem type `P` (the IR in the binary, plain values in unit tests). Time is
//! passed in, never read, so the debounce is deterministic under test.

use std::time::{Duration, Instant};

/// What the IO side must do next.
#[derive(Clone, Debug, PartialEq)]
pub enum Action<P> {
    /// Cancel planning run `id`.
    Cancel(u64),
    /// Start planning run `id` on `problem`.
    Plan { id: u64, problem: P },
    /// The task has errors; `keeping` is the plan that stays shown.
    Errors { keeping: Option<u64> },
    /// The compiled problem equals the one planned last: nothing to replan.
    Unchanged { planned: u64 },
    /// Run `id` finished and is current: its result is the new plan (when it found one).
    Finished { id: u64 },
    /// Run `id` finished after being cancelled: its result is dropped.
    Dropped { id: u64 },
}

/// The session state (see the module docs).
#[derive(Debug)]
pub struct Session<P> {
    debounce: Duration,
    /// Time of the latest change not yet compiled.
    pending: Option<Instant>,
    next_id: u64,
    /// The run in progress.
    running: Option<u64>,
    /// Whether `running` was cancelled.
    cancelled: bool,
    /// A problem waiting for the cancelled run to return.
    queued: Option<(u64, P)>,
    /// The problem of the latest run started or queued.
    latest: Option<(u64, P)>,
    /// The last run that finished as current.
    shown: Option<u64>,
}

impl<P: Clone + PartialEq> Session<P> {
    /// A session that compiles `debounce` after the last change of a burst.
    pub fn new(debounce: Duration) -> Self {
        Session {
            debounce,
            pending: None,
            next_id: 1,
            running: None,
            cancelled: false,
            queued: None,
            latest: None,
            shown: None,
        }
    }

    /// A watched file changed at `now` (restarts the debounce).
    pub fn changed(&mut self, now: Instant) {
        self.pending = Some(now);
    }

    /// When [`Self::due`] will next say yes.
    pub fn deadline(&self) -> Option<Instant> {
        self.pending.map(|t| t + self.debounce)
    }

    /// Whether a compilation is due at `now`; clears the pending change when it is.
    pub fn due(&mut self, now: Instant) -> bool {
        match self.deadline() {
            Some(d) if now >= d => {
                self.pending = None;
                true
            }
            _ => false,
        }
    }

    /// The run in progress, if any (cancelled or not).
    pub fn running(&self) -> Option<u64> {
        self.running
    }

    /// The last plan shown.
    pub fn shown(&self) -> Option<u64> {
        self.shown
    }

    /// Forgets the problem planned last, so the next compilation plans even when it is
    /// unchanged (a replan on request).
    pub fn forget_latest(&mut self) {
        self.latest = None;
    }

    /// A compilation finished: `Some(problem)` when the task compiled, `None` on errors.
    pub fn compiled(&mut self, problem: Option<P>) -> Vec<Action<P>> {
        let Some(problem) = problem else {
            return vec![Action::Errors {
                keeping: self.shown,
            }];
        };
        if let Some((id, p)) = &self.latest
            && *p == problem
        {
            return vec![Action::Unchanged { planned: *id }];
        }
        let id = self.next_id;
        self.next_id += 1;
        self.latest = Some((id, problem.clone()));
        match self.running {
            None => {
                self.running = Some(id);
                self.cancelled = false;
                vec![Action::Plan { id, problem }]
            }
            Some(r) => {
                // Replaces any queued problem: only the newest one matters.
                self.queued = Some((id, problem));
                if self.cancelled {
                    vec![]
                } else {
                    self.cancelled = true;
                    vec![Action::Cancel(r)]
                }
            }
        }
    }

    /// Planning run `id` returned (solved, failed or cancelled).
    pub fn finished(&mut self, id: u64) -> Vec<Action<P>> {
        if self.running != Some(id) {
            return vec![];
        }
        let mut out = Vec::new();
        if self.cancelled {
            out.push(Action::Dropped { id });
        } else {
            self.shown = Some(id);
            out.push(Action::Finished { id });
        }
        self.running = None;
        self.cancelled = false;
        if let Some((next, problem)) = self.queued.take() {
            self.running = Some(next);
            out.push(Action::Plan { id: next, problem });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn a_burst_of_changes_compiles_once_after_the_last() {
        let t0 = Instant::now();
        let mut s: Session<u32> = Session::new(ms(20));
        assert!(!s.due(t0));
        s.changed(t0);
        s.changed(t0 + ms(10));
        assert!(
            !s.due(t0 + ms(25)),
            "the second change restarted the debounce"
        );
        assert_eq!(s.deadline(), Some(t0 + ms(30)));
        assert!(s.due(t0 + ms(30)));
        assert!(!s.due(t0 + ms(31)), "one compilation per burst");
    }

    #[test]
    fn errors_keep_the_last_plan() {
        let mut s: Session<u32> = Session::new(ms(0));
        assert_eq!(s.compiled(None), vec![Action::Errors { keeping: None }]);
        assert_eq!(
            s.compiled(Some(1)),
            vec![Action::Plan { id: 1, problem: 1 }]
        );
        assert_eq!(s.finished(1), vec![Action::Finished { id: 1 }]);
        assert_eq!(s.compiled(None), vec![Action::Errors { keeping: Some(1) }]);
        // Fixing the error back to the planned problem replans nothing.
        assert_eq!(s.compiled(Some(1)), vec![Action::Unchanged { planned: 1 }]);
        assert_eq!(s.shown(), Some(1));
    }

    #[test]
    fn a_new_problem_cancels_the_run_and_plans_after_it_returns() {
        let mut s: Session<u32> = Session::new(ms(0));
        assert_eq!(
            s.compiled(Some(1)),
            vec![Action::Plan { id: 1, problem: 1 }]
        );
        assert_eq!(s.compiled(Some(2)), vec![Action::Cancel(1)]);
        // A third edit while the cancelled run winds down replaces the queued problem.
        assert_eq!(s.compiled(Some(3)), vec![]);
        assert_eq!(
            s.finished(1),
            vec![
                Action::Dropped { id: 1 },
                Action::Plan { id: 3, problem: 3 }
            ]
        );
        assert_eq!(s.running(), Some(3));
        assert_eq!(s.shown(), None, "a cancelled run is never shown");
        assert_eq!(s.finished(3), vec![Action::Finished { id: 3 }]);
        assert_eq!(s.shown(), Some(3));
        // A stale report of an unknown run changes nothing.
        assert_eq!(s.finished(2), vec![]);
    }

    #[test]
    fn reverting_to_the_running_problem_while_cancelled_still_plans_it() {
        let mut s: Session<u32> = Session::new(ms(0));
        s.compiled(Some(1));
        assert_eq!(s.compiled(Some(2)), vec![Action::Cancel(1)]);
        // Back to 1: differs from the latest (2), so it is queued as a new run.
        assert_eq!(s.compiled(Some(1)), vec![]);
        assert_eq!(
            s.finished(1),
            vec![
                Action::Dropped { id: 1 },
                Action::Plan { id: 3, problem: 1 }
            ]
        );
    }
}
