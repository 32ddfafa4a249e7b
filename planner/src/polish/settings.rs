//! How much long-horizon polishing may cost: its budget and its stopping rules.
//!
//! Polishing is an anytime refinement of a plan that is already feasible (every searched
//! segment converged), so it may stop at any iteration: the best feasible iterate found so far
//! replaces the searched trajectory, and without one the searched trajectory is kept. What it
//! costs is bounded by an SQP iteration budget (deterministic: the same plan on every
//! machine), optionally by a wall-time budget relative to the search's time, and it stops
//! early once a feasible iterate no longer lowers the cost noticeably.

use std::time::Duration;

/// Budget and stopping rules of [`polish_path`](super::polish_path).
#[derive(Clone, Debug, PartialEq)]
pub struct PolishSettings {
    /// SQP iterations of the long OCP at most (it replaces the segments'
    /// [`SqpSettings::max_iter`](crate::ocp::SqpSettings::max_iter) there). Default 12: on the
    /// valve (docs/planner.md, "Long-horizon polishing") the long solve converges in 9
    /// iterations and its first feasible iterate appears at iteration 8, so a smaller budget
    /// would keep the searched plan; 12 leaves a margin without letting a solve that creeps
    /// run on for the segments' 30.
    pub max_iterations: usize,
    /// Wall-time budget relative to the search's time: no SQP iteration starts after
    /// `time_ratio × search time` (the iteration in progress finishes, an iteration of the
    /// long OCP cannot be cut). `None` (the default) has no time budget, because a time
    /// budget makes the plan depend on the machine's speed and load; the paper's split
    /// (82 % search, 18 % polishing) is `Some(0.22)`.
    pub time_ratio: Option<f64>,
    /// Stop once a feasible iterate lowered the cost by less than `min_decrease · (1 + |J|)`
    /// since the previous feasible iterate (the remaining iterations would polish digits).
    /// Default 1e-3.
    pub min_decrease: f64,
    /// Tolerance (feasibility and gap) of every QP of the long OCP, at least the QP solver's
    /// own (it replaces [`SqpSettings::qp_tol_infeasible`](crate::ocp::SqpSettings::qp_tol_infeasible)
    /// and raises the strict QP tolerances there). Default 1e-6: on the valve it saved 13 % of
    /// the interior-point iterations (186 → 161) against the segments' 1e-8 at feasible
    /// iterates, for the same SQP iterations and a cost 3e-6 relative away; the converged
    /// point is still feasible to `tol_feasibility`, which the nonlinear problem decides.
    pub qp_tolerance: f64,
}

impl Default for PolishSettings {
    fn default() -> Self {
        PolishSettings {
            max_iterations: 12,
            time_ratio: None,
            min_decrease: 1e-3,
            qp_tolerance: 1e-6,
        }
    }
}

impl PolishSettings {
    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), String> {
        if self.max_iterations == 0 {
            return Err(
                "polish max_iterations must be at least 1 (use skip_polish to skip polishing)"
                    .into(),
            );
        }
        if let Some(r) = self.time_ratio
            && !(r.is_finite() && r > 0.0)
        {
            return Err(format!(
                "polish time_ratio must be positive and finite, got {r}"
            ));
        }
        if !(self.min_decrease.is_finite() && self.min_decrease >= 0.0) {
            return Err(format!(
                "polish min_decrease must be finite and not negative, got {}",
                self.min_decrease
            ));
        }
        if !(self.qp_tolerance.is_finite() && self.qp_tolerance > 0.0) {
            return Err(format!(
                "polish qp_tolerance must be positive and finite, got {}",
                self.qp_tolerance
            ));
        }
        Ok(())
    }

    /// The wall-time budget of polishing after a search that took `search`.
    pub fn time_budget(&self, search: Duration) -> Option<Duration> {
        self.time_ratio.map(|r| search.mul_f64(r))
    }
}
