//! Settings of the structured interior-point solver, with documented defaults and `validate()`.

use super::QpError;

/// Settings of [`IpmSolver`](super::IpmSolver). Defaults follow Clarabel's where the two
/// methods share a notion, so both solvers stop at comparable accuracy.
#[derive(Clone, Debug, PartialEq)]
pub struct IpmSettings {
    /// Iteration limit. Default 50 (the method typically needs 8–20).
    pub max_iter: usize,
    /// Report [`QpStatus::PrimalInfeasible`](super::QpStatus::PrimalInfeasible) when in this
    /// many iterations none of the primal residual, the dual residual and the gap has halved
    /// its lowest value while the duals' norm grew tenfold. Default 5. Why: a QP without a
    /// feasible point that the certificate test does not catch (its relative residual
    /// shrinks only slowly towards `tol_infeas`) runs to the iteration limit or to a broken
    /// Newton direction with exactly this signature: on the door's search
    /// (`examples/door.loco`, `push_no_recoil`) most modes that end `Infeasible` ran three
    /// such QPs of 50 iterations each, at the start of their solve (docs/benchmarks.md,
    /// "Stalled QPs").
    pub stall_iter: usize,
    /// Primal and dual feasibility tolerance, relative to `max(1, ‖z‖∞, ‖s‖∞)` resp.
    /// `max(1, ‖Hz‖∞, ‖g‖∞)`. Default 1e-8.
    pub tol_feas: f64,
    /// Absolute duality gap `sᵀλ` tolerance. Default 1e-8.
    pub tol_gap_abs: f64,
    /// Duality gap tolerance relative to `|objective|`. Default 1e-8.
    pub tol_gap_rel: f64,
    /// Tolerance of the primal-infeasibility certificate test. Default 1e-8.
    pub tol_infeas: f64,
    /// Fraction of the step to the cone boundary that is taken. Default 0.99.
    pub step_fraction: f64,
    /// Static regularisation added to every stage Hessian diagonal in the factorisation
    /// (refinement works against the unregularised system). Default 1e-8.
    pub static_reg: f64,
    /// Dual regularisation `δ` of the stage equalities: they enter the factorisation as the
    /// penalty `CᵀC/δ`, refinement then solves them exactly. Default 1e-8.
    pub eq_reg: f64,
    /// Dynamic regularisation: a Cholesky pivot below `dyn_reg_eps` (absolute) … Default 1e-13.
    pub dyn_reg_eps: f64,
    /// … is replaced by `dyn_reg_delta`. Default 2e-7.
    pub dyn_reg_delta: f64,
    /// Maximum iterative-refinement steps per linear solve. Default 10.
    pub refine_max_iter: usize,
    /// Refinement stops when the KKT residual is below `abstol + reltol·‖rhs‖∞`.
    /// Default 1e-12.
    pub refine_abstol: f64,
    /// See `refine_abstol`. Default 1e-13.
    pub refine_reltol: f64,
    /// Refinement also stops when a step shrinks the residual by less than this factor.
    /// Default 1.2 (a step costs a tenth of a factorisation, so slow progress is still worth it).
    pub refine_stop_ratio: f64,
    /// Relative tolerance for rows whose value does not depend on the decision variables
    /// (e.g. bounds on the fixed `x_0`): a violation beyond it means infeasible. Default 1e-9.
    pub constant_row_tol: f64,
    /// Print one line per iteration to stderr. Default false.
    pub verbose: bool,
}

impl Default for IpmSettings {
    fn default() -> Self {
        IpmSettings {
            max_iter: 50,
            stall_iter: 5,
            tol_feas: 1e-8,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_infeas: 1e-8,
            step_fraction: 0.99,
            static_reg: 1e-8,
            eq_reg: 1e-8,
            dyn_reg_eps: 1e-13,
            dyn_reg_delta: 2e-7,
            refine_max_iter: 10,
            refine_abstol: 1e-12,
            refine_reltol: 1e-13,
            refine_stop_ratio: 1.2,
            constant_row_tol: 1e-9,
            verbose: false,
        }
    }
}

impl IpmSettings {
    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), QpError> {
        let positive = [
            ("tol_feas", self.tol_feas),
            ("tol_gap_abs", self.tol_gap_abs),
            ("tol_gap_rel", self.tol_gap_rel),
            ("tol_infeas", self.tol_infeas),
            ("eq_reg", self.eq_reg),
            ("dyn_reg_eps", self.dyn_reg_eps),
            ("dyn_reg_delta", self.dyn_reg_delta),
            ("refine_abstol", self.refine_abstol),
            ("refine_reltol", self.refine_reltol),
            ("constant_row_tol", self.constant_row_tol),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(QpError::Settings {
                    field,
                    reason: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        if !(self.refine_stop_ratio.is_finite() && self.refine_stop_ratio >= 1.0) {
            return Err(QpError::Settings {
                field: "refine_stop_ratio",
                reason: format!("must be finite and ≥ 1, got {}", self.refine_stop_ratio),
            });
        }
        if !(self.static_reg.is_finite() && self.static_reg >= 0.0) {
            return Err(QpError::Settings {
                field: "static_reg",
                reason: format!("must be finite and ≥ 0, got {}", self.static_reg),
            });
        }
        if !(self.step_fraction > 0.0 && self.step_fraction < 1.0) {
            return Err(QpError::Settings {
                field: "step_fraction",
                reason: format!("must lie in (0, 1), got {}", self.step_fraction),
            });
        }
        if self.stall_iter == 0 {
            return Err(QpError::Settings {
                field: "stall_iter",
                reason: "must be ≥ 1".into(),
            });
        }
        if self.max_iter == 0 {
            return Err(QpError::Settings {
                field: "max_iter",
                reason: "must be ≥ 1".into(),
            });
        }
        Ok(())
    }
}
