//! What a segment solve returns: trajectories on the grid, cost, merit, violation per term
//! kind, iterations, status and the time split.

use std::time::Duration;

use nalgebra::DVector;

use super::terms::TermKind;

/// States `x_0..=x_N` and inputs `u_0..u_{N−1}` on the grid (input `k` held over `[t_k, t_{k+1})`).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Node times.
    pub t: Vec<f64>,
    /// `N + 1` states.
    pub x: Vec<DVector<f64>>,
    /// `N` inputs.
    pub u: Vec<DVector<f64>>,
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SqpStatus {
    /// Feasible to `tol_feasibility` and the step (or the cost change) is below tolerance.
    Converged,
    /// The iteration limit was reached first.
    IterationLimit,
    /// The mode cannot satisfy its constraints from this state: a QP subproblem had no
    /// feasible point, or the projection steps of the restoration stalled before any feasible
    /// iterate was found (a local verdict, as every SQP's).
    Infeasible,
    /// No step length down to `alpha_min` was acceptable to the filter.
    LineSearchFailed,
    /// Non-finite values or a singular model; the trajectory is the last good iterate.
    NumericalFailure,
}

/// Wall time spent in each phase of the solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeSplit {
    /// Model evaluation, derivatives and QP assembly.
    pub model: Duration,
    /// QP solves.
    pub qp: Duration,
    /// Line search (trial rollouts and term values).
    pub line_search: Duration,
    /// The whole solve.
    pub total: Duration,
}

/// One SQP iteration, for diagnosis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationLog {
    /// Accepted step length (0 when none was accepted).
    pub alpha: f64,
    /// Cost after the iteration.
    pub cost: f64,
    /// Violation `g` after the iteration.
    pub violation: f64,
    /// ∞-norm of the full QP step.
    pub step: f64,
    /// Interior-point iterations of the QP.
    pub qp_iterations: usize,
}

/// The result of one segment solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentResult {
    /// How the solve ended.
    pub status: SqpStatus,
    /// The final iterate (the last accepted one).
    pub trajectory: Trajectory,
    /// Cost `Σ dt L + Φ`.
    pub cost: f64,
    /// Merit `J + ρ g` (see [`SqpSettings::merit_penalty`](super::SqpSettings::merit_penalty)).
    pub merit: f64,
    /// `g = sqrt(Σ_k dt ‖violation_k‖²)` over all terms (the filter's measure).
    pub violation_norm: f64,
    /// Largest violation (∞-norm) per term kind.
    pub violation: Vec<(TermKind, f64)>,
    /// SQP iterations (QP solves).
    pub iterations: usize,
    /// Interior-point iterations over all QP solves.
    pub qp_iterations: usize,
    /// Time split.
    pub time: TimeSplit,
    /// Per-iteration log.
    pub history: Vec<IterationLog>,
    /// Why the solve stopped, when not converged.
    pub message: Option<String>,
}

impl SegmentResult {
    /// Largest violation of one kind.
    pub fn violation_of(&self, kind: TermKind) -> f64 {
        self.violation
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(0.0, |(_, v)| *v)
    }

    /// Largest violation over all kinds.
    pub fn max_violation(&self) -> f64 {
        self.violation.iter().map(|(_, v)| *v).fold(0.0, f64::max)
    }
}
