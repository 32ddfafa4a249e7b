//! Settings of the SQP segment solver, with documented defaults and `validate()`.

use super::OcpError;
use crate::qp::IpmSettings;

/// Settings of [`SegmentSolver`](super::SegmentSolver).
#[derive(Clone, Debug, PartialEq)]
pub struct SqpSettings {
    /// SQP iteration limit. Default 30.
    pub max_iter: usize,
    /// Largest constraint violation (∞-norm over every kind) of a converged point. Default 1e-6
    /// (the physical-consistency bound on dynamics defects).
    pub tol_feasibility: f64,
    /// Converged when the accepted step is below `tol_step · (1 + ‖z‖∞)`. Default 1e-4.
    pub tol_step: f64,
    /// … or when a full step changes the cost by less than `tol_cost · (1 + |J|)`. Default 1e-4
    /// (OCS2's cost tolerance, here relative).
    pub tol_cost: f64,
    /// While infeasible, a full step that changes the cost by less than
    /// `tol_settle · (1 + |J|)` counts as a settled cost, and projection steps onto the
    /// constraints take over ([`progress`](super::progress)). Default 1e-3: at 1e-4 the trot
    /// of the segment bench crept on for three more Gauss–Newton iterations of linear
    /// convergence (the violation halving per iteration, the cost moving by 0.04 % in all)
    /// before the projection that then converged in one step.
    pub tol_settle: f64,
    /// Smallest line-search step. Default 1e-4.
    pub alpha_min: f64,
    /// Filter: above this violation `g` only a decrease of `g` is accepted. Default 1 (1e-2
    /// stalled the stiff valve of `examples/valve.loco` at `g ≈ 1e-2` with steps of 1e-4:
    /// its first Gauss–Newton step overshoots the tanh stiction and needs `g ≈ 0.5` for a while).
    pub g_max: f64,
    /// Filter: below this violation the Armijo condition on the cost decides. Default 1e-6.
    pub g_min: f64,
    /// Filter margin `γ` (sufficient decrease of `g` or of the cost by `γ g`). Default 1e-6.
    pub gamma: f64,
    /// Armijo factor. Default 1e-4.
    pub armijo: f64,
    /// Regularisation added to every Hessian diagonal entry. Default 1e-8.
    pub hessian_reg: f64,
    /// Penalty `ρ` of the reported merit `J + ρ g` (reporting only; the filter decides steps).
    /// Default 100.
    pub merit_penalty: f64,
    /// Whether the default guess moves limbs that establish an object contact onto it over
    /// their approach phase ([`guess`](super::guess)). Default true.
    pub reach_guess: bool,
    /// Tolerance (feasibility and gap) of the QPs solved while the iterate is infeasible
    /// (violation above `tol_feasibility`); the QPs at feasible iterates, whose steps decide
    /// the converged point's optimality, use `qp`'s own tolerances. Default 1e-6: a step far
    /// from the solution needs no 1e-8 QP (its acceptance is judged on the nonlinear
    /// problem); on the examples' first extensions this saved a fifth to a half of the
    /// interior-point iterations (docs/benchmarks.md, "Segment solve").
    pub qp_tol_infeasible: f64,
    /// Whether the solve starts with projection steps (the QP without the cost gradient,
    /// [`progress`](super::progress)) instead of Gauss–Newton steps: for a warm start that is
    /// already optimised and only infeasible — polishing's second stage, the polished
    /// trajectory refined onto the plan's grid. Default false.
    pub restore_first: bool,
    /// Settings of the structured QP solver. Default [`IpmSettings::default`] (tolerances
    /// 1e-8, 50 iterations: capping them at 25 left the projection QPs of the door's grasp
    /// unsolved and that segment unconverged).
    pub qp: IpmSettings,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            max_iter: 30,
            tol_feasibility: 1e-6,
            tol_step: 1e-4,
            tol_cost: 1e-4,
            tol_settle: 1e-3,
            alpha_min: 1e-4,
            g_max: 1.0,
            g_min: 1e-6,
            gamma: 1e-6,
            armijo: 1e-4,
            hessian_reg: 1e-8,
            merit_penalty: 100.0,
            reach_guess: true,
            qp_tol_infeasible: 1e-6,
            restore_first: false,
            qp: IpmSettings::default(),
        }
    }
}

impl SqpSettings {
    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), OcpError> {
        let positive = [
            ("tol_feasibility", self.tol_feasibility),
            ("tol_step", self.tol_step),
            ("tol_cost", self.tol_cost),
            ("tol_settle", self.tol_settle),
            ("qp_tol_infeasible", self.qp_tol_infeasible),
            ("alpha_min", self.alpha_min),
            ("g_max", self.g_max),
            ("g_min", self.g_min),
            ("gamma", self.gamma),
            ("armijo", self.armijo),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(OcpError::Structure(format!(
                    "setting {name} must be finite and > 0, got {v}"
                )));
            }
        }
        if !(self.alpha_min < 1.0 && self.g_min <= self.g_max) {
            return Err(OcpError::Structure(
                "settings need alpha_min < 1 and g_min ≤ g_max".into(),
            ));
        }
        if !(self.hessian_reg.is_finite() && self.hessian_reg >= 0.0 && self.merit_penalty >= 0.0) {
            return Err(OcpError::Structure(
                "hessian_reg and merit_penalty must be ≥ 0".into(),
            ));
        }
        if self.max_iter == 0 {
            return Err(OcpError::Structure("setting max_iter must be ≥ 1".into()));
        }
        self.qp
            .validate()
            .map_err(|e| OcpError::Structure(e.to_string()))
    }
}
