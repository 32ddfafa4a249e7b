//! The SQP's progress monitor: when to stop optimising the cost and restore feasibility by
//! projection steps, and when a stalled restoration shows the mode locally infeasible.
//!
//! Why: Gauss–Newton steps on the whole problem can stall with the violation stuck at some
//! `g > 0` while the cost barely moves — seen as two-iterate cycles against an active
//! collision row next to the door (violation alternating between 8e-4 and 1.2e-3 for 20
//! iterations at step 0.5) — or stop when the filter accepts no step. A projection step (the
//! QP without the cost gradient: the smallest step in the Hessian's metric onto the
//! linearised constraints) converges at Newton's rate when the constraints can be met near
//! the current point. When even those steps do not reduce the violation, no feasible point
//! is near: the mode ends as [`SqpStatus::Infeasible`](super::SqpStatus::Infeasible) (as an
//! interior-point method's restoration phase does) instead of running into the iteration
//! limit.

/// Iterations without a [`PROGRESS`] decrease of the best violation (and without a
/// [`COST_PROGRESS`] decrease of the cost) that count as a stall. 2: on the examples' first
/// extensions 183 → 164 SQP and 3163 → 2636 QP iterations against 3, every status the same
/// and the converged costs within 2 %; 1 lost two converged modes (docs/benchmarks.md,
/// "Earlier projection, unsolved starts"). 3 with halving: the door's first extensions took
/// 7–10 SQP iterations; 5 with a 10 % decrease, 16–23 ("Segment solve").
pub const STALL_ITERATIONS: usize = 2;
/// A Gauss–Newton step that lowers the cost by more than this fraction is progress even when
/// the violation does not halve: the step is doing what the optimisation is for, and a
/// projection from that point would settle for a feasible point far above the optimum. Seen
/// on a valve keep segment (`examples/valve.loco`): a step that raised the violation from 0.2
/// to 0.8 took the cost from 35 to 5; counting it as a stall ended the solve, by projection,
/// at cost 35.1 instead of 4.9, and the search needed longer plans.
pub const COST_PROGRESS: f64 = 0.1;
/// A decrease of the violation to this fraction of the best so far is progress.
pub const PROGRESS: f64 = 0.5;
/// Projection steps must reduce the violation to this fraction within
/// [`RESTORATION_ITERATIONS`] …
pub const RESTORATION_DECREASE: f64 = 0.5;
/// … iterations, or the mode is declared locally infeasible.
pub const RESTORATION_ITERATIONS: usize = 4;
/// Accepted projection steps longer than the one before (and lowering the violation) do not
/// count towards [`RESTORATION_ITERATIONS`], at most this many times per restoration: the
/// line search finding longer steps means the iterate is nearing the region where the
/// linearisation holds, not a stall. Seen on the heavy dishwasher door's grasp
/// (`examples/dishwasher.loco`, smoothed stiction of 12 N·m): steps of 0.02, 0.03, 0.12, 0.25
/// lowered the violation by only 12 % in four iterations, were declared infeasible, and
/// converged in 17 iterations when allowed to go on.
pub const RESTORATION_GROWTH: usize = 8;
/// Restorations abandoned because their projection QP stopped unsolved (at its iteration
/// limit, or with a broken-down Newton direction) after which, with the violation not
/// halved since the first of them, the mode counts as locally infeasible. Seen on the
/// dishwasher's front-foot modes (`examples/dishwasher.loco`, the first extensions of
/// `planner/tests/task_common/extensions.rs`): every projection QP is nearly infeasible and
/// unsolved, the solve alternated Gauss–Newton steps of 0.03–0.25 and abandoned
/// restorations until the 30-iteration limit, with the violation going from 0.1 to 0.05.
pub const UNTRUSTED_RESTORATIONS: usize = 3;

/// QPs stopped unsolved (at their iteration limit or with a broken-down Newton direction)
/// at the start of a solve, before any QP was solved, after which the mode counts as
/// locally infeasible: the linearisations around the guess have no point the QP solver can
/// find. Seen in the door's search (`examples/door.loco`, `push_no_recoil`): modes whose
/// every QP ran into the 50-iteration limit went on for 5–26 SQP iterations (at ≈ 0.25 s
/// each) before failing; no mode that converged had its first three QPs unsolved.
pub const UNSOLVED_START: usize = 3;

/// What the next SQP iteration does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// A Gauss–Newton step on cost and constraints.
    Optimise,
    /// A projection step onto the constraints.
    Project,
    /// Stop: the restoration stalled.
    Infeasible,
}

/// The monitor's memory over the iterations of one solve.
#[derive(Clone, Debug)]
pub struct Progress {
    best_g: f64,
    since_best: usize,
    restoring: bool,
    restore_g: f64,
    restore_its: usize,
    /// Length of the last accepted projection step, and the growing steps not counted.
    restore_alpha: f64,
    restore_grown: usize,
    /// A feasible iterate was seen: the mode is not infeasible, whatever a later
    /// restoration does.
    feasible_seen: bool,
    /// Restorations abandoned for an unsolved QP, and the violation at the first of them.
    untrusted: usize,
    untrusted_g: f64,
    /// Whether a QP was solved in this solve, and how many stopped unsolved before it.
    qp_solved: bool,
    unsolved_start: usize,
}

impl Progress {
    /// A monitor starting at violation `g`.
    pub fn new(g: f64) -> Self {
        Progress {
            best_g: g,
            since_best: 0,
            restoring: false,
            restore_g: g,
            restore_its: 0,
            restore_alpha: f64::INFINITY,
            restore_grown: 0,
            feasible_seen: false,
            untrusted: 0,
            untrusted_g: g,
            qp_solved: false,
            unsolved_start: 0,
        }
    }

    /// A monitor that starts with projection steps, at violation `g`: for a warm start whose
    /// cost is already where it should be and which only needs to be made feasible.
    pub fn restoring_from(g: f64) -> Self {
        let mut p = Progress::new(g);
        p.start_restoration(g);
        p
    }

    /// Record how an iteration's QP ended (`solved`: to its tolerances); [`Next::Infeasible`]
    /// once [`UNSOLVED_START`] QPs stopped unsolved before any was solved.
    pub fn qp(&mut self, solved: bool) -> Next {
        if solved {
            self.qp_solved = true;
        } else if !self.qp_solved {
            self.unsolved_start += 1;
            if self.unsolved_start >= UNSOLVED_START {
                return Next::Infeasible;
            }
        }
        Next::Optimise
    }

    /// Whether projection steps are being taken.
    pub fn restoring(&self) -> bool {
        self.restoring
    }

    /// Record an accepted, still infeasible iterate with violation `g`, reached by a step of
    /// length `alpha`; `settled` says the
    /// cost has settled (a full step changed it by less than `tol_settle`),
    /// `restorable` that `g` is small enough for projection steps (below the filter's `g_max`)
    /// and `trusted` that the step's QP was solved (a QP stopped at its iteration limit is no
    /// evidence that the constraints cannot be met: an unsolved projection QP without progress
    /// returns to Gauss–Newton steps instead of counting towards a stalled restoration);
    /// `cost_fell` that the step lowered the cost by more than [`COST_PROGRESS`].
    pub fn accepted(
        &mut self,
        g: f64,
        alpha: f64,
        settled: bool,
        restorable: bool,
        trusted: bool,
        cost_fell: bool,
    ) -> Next {
        if self.restoring {
            if !trusted && g > RESTORATION_DECREASE * self.restore_g {
                // The projection QP is not being solved: back to Gauss–Newton steps, which
                // may still make progress; a later stall restores again — a few times.
                if self.untrusted == 0 {
                    self.untrusted_g = self.restore_g;
                }
                self.untrusted += 1;
                if self.untrusted >= UNTRUSTED_RESTORATIONS
                    && g > RESTORATION_DECREASE * self.untrusted_g
                    && !self.feasible_seen
                {
                    return Next::Infeasible;
                }
                self.restoring = false;
                self.best_g = g;
                self.since_best = 0;
                return Next::Optimise;
            }
            let grew = alpha > self.restore_alpha
                && g < self.restore_g
                && self.restore_grown < RESTORATION_GROWTH;
            self.restore_alpha = alpha;
            if grew {
                self.restore_grown += 1;
            } else {
                self.restore_its += 1;
            }
            if g <= RESTORATION_DECREASE * self.restore_g {
                self.restore_g = g;
                self.restore_its = 0;
            } else if self.restore_its >= RESTORATION_ITERATIONS && !self.feasible_seen {
                return Next::Infeasible;
            }
            return Next::Project;
        }
        if g <= PROGRESS * self.best_g {
            self.best_g = g;
            self.since_best = 0;
        } else {
            if !cost_fell {
                self.since_best += 1;
            }
        }
        if restorable && (settled || self.since_best >= STALL_ITERATIONS) {
            self.start_restoration(g);
            return Next::Project;
        }
        Next::Optimise
    }

    /// A feasible iterate was accepted (the Gauss–Newton steps go on from it).
    pub fn feasible(&mut self) {
        self.feasible_seen = true;
    }

    /// No step was accepted at violation `g`: restore (or, if already restoring, give up).
    pub fn rejected(&mut self, g: f64) -> Next {
        if self.restoring && !self.feasible_seen {
            return Next::Infeasible;
        }
        self.start_restoration(g);
        Next::Project
    }

    fn start_restoration(&mut self, g: f64) {
        self.restoring = true;
        self.restore_g = g;
        self.restore_its = 0;
        // The first projection step has none before it to be longer than.
        self.restore_alpha = f64::INFINITY;
        self.restore_grown = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stalled_violation_starts_projection_and_a_stalled_projection_is_infeasible() {
        let mut p = Progress::new(1.0);
        for _ in 0..STALL_ITERATIONS - 1 {
            assert_eq!(
                p.accepted(0.95, 1.0, false, true, true, false),
                Next::Optimise
            );
        }
        assert_eq!(
            p.accepted(0.95, 1.0, false, true, true, false),
            Next::Project
        );
        for _ in 0..RESTORATION_ITERATIONS - 1 {
            assert_eq!(
                p.accepted(0.9, 1.0, false, true, true, false),
                Next::Project
            );
        }
        assert_eq!(
            p.accepted(0.9, 1.0, false, true, true, false),
            Next::Infeasible
        );
    }

    #[test]
    fn restorations_abandoned_for_unsolved_qps_end_infeasible_after_a_few() {
        let mut p = Progress::new(1.0);
        assert_eq!(p.rejected(1.0), Next::Project);
        for round in 1..=UNTRUSTED_RESTORATIONS {
            // The projection QP stopped unsolved and the violation barely moved.
            let next = p.accepted(0.9, 0.1, false, true, false, false);
            if round == UNTRUSTED_RESTORATIONS {
                assert_eq!(next, Next::Infeasible);
                break;
            }
            assert_eq!(next, Next::Optimise);
            // Gauss–Newton steps stall again and projection restarts.
            for _ in 0..STALL_ITERATIONS - 1 {
                assert_eq!(
                    p.accepted(0.9, 0.1, false, true, true, false),
                    Next::Optimise
                );
            }
            assert_eq!(
                p.accepted(0.9, 0.1, false, true, true, false),
                Next::Project
            );
        }
        // With the violation going down overall, unsolved projection QPs are no stall.
        let mut p = Progress::new(1.0);
        assert_eq!(p.rejected(1.0), Next::Project);
        let mut g = 1.0;
        for _ in 0..2 * UNTRUSTED_RESTORATIONS {
            g *= 0.6;
            assert_eq!(
                p.accepted(g, 0.1, false, true, false, false),
                Next::Optimise
            );
            assert_eq!(p.rejected(g), Next::Project);
        }
    }

    #[test]
    fn steps_that_lower_the_cost_much_are_no_stall() {
        let mut p = Progress::new(1.0);
        for _ in 0..3 * STALL_ITERATIONS {
            assert_eq!(
                p.accepted(0.95, 1.0, false, true, true, true),
                Next::Optimise
            );
        }
        for _ in 0..STALL_ITERATIONS - 1 {
            assert_eq!(
                p.accepted(0.95, 1.0, false, true, true, false),
                Next::Optimise
            );
        }
        assert_eq!(
            p.accepted(0.95, 1.0, false, true, true, false),
            Next::Project
        );
    }

    #[test]
    fn unsolved_qps_end_a_solve_only_before_any_qp_was_solved() {
        let mut p = Progress::new(1.0);
        for _ in 0..UNSOLVED_START - 1 {
            assert_eq!(p.qp(false), Next::Optimise);
        }
        assert_eq!(p.qp(false), Next::Infeasible);
        let mut q = Progress::new(1.0);
        assert_eq!(q.qp(false), Next::Optimise);
        assert_eq!(q.qp(true), Next::Optimise);
        for _ in 0..2 * UNSOLVED_START {
            assert_eq!(q.qp(false), Next::Optimise, "a QP was solved before");
        }
    }

    #[test]
    fn growing_projection_steps_are_not_a_stall_but_growth_is_bounded() {
        let mut p = Progress::new(1.0);
        assert_eq!(p.rejected(1.0), Next::Project);
        let mut g = 1.0;
        for i in 0..RESTORATION_GROWTH {
            g *= 0.99;
            let alpha = 0.5f64.powi((RESTORATION_GROWTH - i) as i32);
            assert_eq!(
                p.accepted(g, alpha, false, true, true, false),
                Next::Project
            );
        }
        for _ in 0..RESTORATION_ITERATIONS - 1 {
            g *= 0.99;
            assert_eq!(p.accepted(g, 1.0, false, true, true, false), Next::Project);
        }
        assert_eq!(
            p.accepted(g * 0.99, 1.0, false, true, true, false),
            Next::Infeasible
        );
    }

    #[test]
    fn progress_keeps_optimising_and_a_converging_projection_continues() {
        let mut p = Progress::new(1.0);
        for i in 1..20 {
            assert_eq!(
                p.accepted(0.5f64.powi(i), 1.0, false, true, true, false),
                Next::Optimise
            );
        }
        assert_eq!(
            p.accepted(1e-6, 1.0, true, true, true, false),
            Next::Project
        );
        for i in 1..10 {
            assert_eq!(
                p.accepted(1e-6 * 0.1f64.powi(i), 1.0, false, true, true, false),
                Next::Project
            );
        }
        let mut r = Progress::new(1.0);
        assert_eq!(r.rejected(1.0), Next::Project);
        assert_eq!(
            r.accepted(0.9, 1.0, false, true, false, false),
            Next::Optimise
        );
        assert!(!r.restoring());
        let mut s = Progress::new(1.0);
        s.feasible();
        for _ in 0..STALL_ITERATIONS + RESTORATION_ITERATIONS + 1 {
            assert_ne!(
                s.accepted(0.99, 1.0, false, true, true, false),
                Next::Infeasible
            );
        }
        assert_eq!(s.rejected(0.99), Next::Project, "a feasible point was seen");
        let mut q = Progress::new(10.0);
        assert_eq!(
            q.accepted(10.0, 1.0, true, false, true, false),
            Next::Optimise
        );
        assert_eq!(q.rejected(10.0), Next::Project);
        assert_eq!(q.rejected(10.0), Next::Infeasible);
    }
}
