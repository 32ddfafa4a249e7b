//! Status, solution and statistics of a QP solve (shared by the structured IPM and the
//! Clarabel reference, so results compare field by field).

use std::time::Duration;

use nalgebra::DVector;

/// How a solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QpStatus {
    /// Not solved yet.
    #[default]
    Unsolved,
    /// Converged to the requested tolerances.
    Solved,
    /// Converged only to a reduced accuracy (within 100× the tolerances) before the iteration
    /// limit or a numerical breakdown; the best iterate is returned.
    AlmostSolved,
    /// Iteration limit reached; the best iterate is returned (not optimal).
    MaxIterations,
    /// A certificate of primal infeasibility was found (or a constant row is violated).
    PrimalInfeasible,
    /// The problem is unbounded below (a certificate of dual infeasibility was found).
    DualInfeasible,
    /// The linear algebra broke down (non-finite values); the iterate is not usable.
    NumericalError,
}

/// Statistics of one solve.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QpInfo {
    /// Interior-point iterations.
    pub iterations: usize,
    /// Final primal residual (∞-norm over dynamics, equalities, inequalities and cones).
    pub primal_residual: f64,
    /// Final dual residual (∞-norm of the Lagrangian gradient).
    pub dual_residual: f64,
    /// Final complementarity `sᵀλ`.
    pub gap: f64,
    /// Wall time of the solve (setup included).
    pub solve_time: Duration,
    /// Cholesky pivots regularised over the whole solve (0 on well-posed problems).
    pub regularized_pivots: usize,
    /// Iterative-refinement steps over the whole solve.
    pub refinement_steps: usize,
}

/// Primal solution (and dynamics/equality multipliers) of an [`OcpQp`](super::OcpQp).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QpSolution {
    /// How the solve ended; the other fields are meaningful for `Solved` (and the last
    /// iterate otherwise).
    pub status: QpStatus,
    /// States `x_0..=x_N` (`x_0` is the given initial state).
    pub x: Vec<DVector<f64>>,
    /// Inputs `u_0..=u_N` (the terminal one is empty).
    pub u: Vec<DVector<f64>>,
    /// Objective value, including the constant terms in `x_0`; `+∞` when primal infeasible,
    /// `−∞` when dual infeasible (never NaN).
    pub objective: f64,
    /// `costates[k]` multiplies the dynamics defect `A_k x_k + B_k u_k + c_k − x_{k+1}` in the
    /// Lagrangian (`k < N`).
    pub costates: Vec<DVector<f64>>,
    /// Multipliers of the stage equalities `Cx x + Cu u − e` (0 for rows dropped as constant).
    pub eq_multipliers: Vec<DVector<f64>>,
    /// Statistics.
    pub info: QpInfo,
}

impl QpSolution {
    /// The largest absolute difference between two primal trajectories (∞-norm over all
    /// states and inputs), `∞` when the shapes differ.
    pub fn primal_distance(&self, other: &QpSolution) -> f64 {
        if self.x.len() != other.x.len() || self.u.len() != other.u.len() {
            return f64::INFINITY;
        }
        let mut d = 0.0_f64;
        for (a, b) in self
            .x
            .iter()
            .zip(&other.x)
            .chain(self.u.iter().zip(&other.u))
        {
            if a.len() != b.len() {
                return f64::INFINITY;
            }
            d = d.max((a - b).amax());
        }
        d
    }

    /// `max ‖x_k‖∞, ‖u_k‖∞`.
    pub fn primal_norm(&self) -> f64 {
        self.x
            .iter()
            .chain(&self.u)
            .map(|v| v.amax())
            .fold(0.0, f64::max)
    }
}
