//! Backward Riccati factorisation of the stage-wise KKT system and its solve.
//!
//! The system is the equality-constrained LQ problem
//! `min Σ ½ Δz_kᵀ Ĥ_k Δz_k + ρ_kᵀ Δz_k  s.t.  Δx_{k+1} = A_k Δx_k + B_k Δu_k + d_k, Δx_0 = 0`,
//! with `Ĥ_k` the stage Hessian with the inequality/cone scaling and the equality penalty
//! already folded in (built by the IPM). The factorisation computes, from `k = N` down,
//! `P_k` (value-function Hessian), `L_k` (Cholesky factor of `R̂_k = R + BᵀPB`) and
//! `Y_kᵀ = Ŝ_kᵀ L_k⁻ᵀ` (stored transposed, `nx × nu`, so that every kernel runs down columns); the solve runs the vector recursion and the forward rollout, and returns
//! the costates `Δπ_{k+1} = P_{k+1} Δx_{k+1} + p_{k+1}`.
//!
//! Cost: `O(Σ_k (nx+nu)³)`; storage per stage is fixed at construction.
//! Invariant: after `factor`, `hq` holds `P_k` (k ≥ 1), `hs` holds `Y_kᵀ` and `hr` holds `L_k`.

use nalgebra::{DMatrix, DVector};

use super::dense::{self, Op};
use super::problem::OcpQp;

pub(crate) struct RiccatiStage {
    nx: usize,
    nu: usize,
    hq: DMatrix<f64>,
    hs: DMatrix<f64>,
    hr: DMatrix<f64>,
    ma: DMatrix<f64>,
    mb: DMatrix<f64>,
    p: DVector<f64>,
    yr: DVector<f64>,
    w: DVector<f64>,
}

/// Per-stage factor storage.
pub(crate) struct Riccati {
    stages: Vec<RiccatiStage>,
}

/// What the factorisation had to do.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FactorReport {
    pub regularized_pivots: usize,
    pub non_finite: bool,
}

/// Regularisation used by [`Riccati::factor`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Regularization {
    /// Static primal regularisation added to every diagonal entry.
    pub static_reg: f64,
    /// Dynamic regularisation threshold (relative).
    pub dyn_eps: f64,
    /// Dynamic regularisation value (relative).
    pub dyn_delta: f64,
}

impl Riccati {
    pub fn new(qp: &OcpQp) -> Self {
        let n = qp.stages.len();
        let stages = (0..n)
            .map(|k| {
                let st = &qp.stages[k];
                let (nx, nu) = (st.nx(), st.nu());
                let nx1 = qp.stages.get(k + 1).map_or(0, |s| s.nx());
                RiccatiStage {
                    nx,
                    nu,
                    hq: DMatrix::zeros(nx, nx),
                    hs: DMatrix::zeros(nx, nu),
                    hr: DMatrix::zeros(nu, nu),
                    ma: DMatrix::zeros(nx1, nx),
                    mb: DMatrix::zeros(nx1, nu),
                    p: DVector::zeros(nx),
                    yr: DVector::zeros(nu),
                    w: DVector::zeros(nx1),
                }
            })
            .collect();
        Riccati { stages }
    }

    /// Factor with stage Hessians `hw[k] + static_reg·I` (`hw[k]` already holds every term
    /// folded into the stage: cost, scaling, equality penalty).
    pub fn factor(&mut self, qp: &OcpQp, hw: &[DMatrix<f64>], reg: Regularization) -> FactorReport {
        let n = self.stages.len();
        let mut report = FactorReport::default();
        for k in (0..n).rev() {
            let (head, tail) = self.stages.split_at_mut(k + 1);
            let st = &mut head[k];
            let (nx, nu) = (st.nx, st.nu);
            let h = &hw[k];
            st.hq.copy_from(&h.view((0, 0), (nx, nx)));
            st.hs.copy_from(&h.view((0, nx), (nx, nu)));
            st.hr.copy_from(&h.view((nx, nx), (nu, nu)));
            for j in 0..nx {
                st.hq[(j, j)] += reg.static_reg;
            }
            for j in 0..nu {
                st.hr[(j, j)] += reg.static_reg;
            }
            if let Some(next) = tail.first() {
                let dynamics = qp.stages[k]
                    .dynamics
                    .as_ref()
                    .expect("validated: non-terminal stage has dynamics");
                let pn = &next.hq;
                dense::gemm(1.0, pn, Op::N, &dynamics.a, Op::N, 0.0, &mut st.ma);
                dense::gemm(1.0, pn, Op::N, &dynamics.b, Op::N, 0.0, &mut st.mb);
                dense::gemm(1.0, &dynamics.a, Op::T, &st.ma, Op::N, 1.0, &mut st.hq);
                dense::gemm(1.0, &dynamics.a, Op::T, &st.mb, Op::N, 1.0, &mut st.hs);
                dense::gemm(1.0, &dynamics.b, Op::T, &st.mb, Op::N, 1.0, &mut st.hr);
            }
            if nu > 0 {
                let rep = dense::cholesky_in_place(&mut st.hr, reg.dyn_eps, reg.dyn_delta);
                report.regularized_pivots += rep.regularized_pivots;
                report.non_finite |= rep.non_finite;
                if rep.non_finite {
                    return report;
                }
                dense::solve_lower_t_right_in_place(&st.hr, &mut st.hs);
                if k > 0 {
                    dense::gemm(-1.0, &st.hs, Op::N, &st.hs, Op::T, 1.0, &mut st.hq);
                }
            }
        }
        report
    }

    /// Solve with linear terms `rho[k]` (length `nz_k`, overwritten) and defects `d[k]`
    /// (length `nx_{k+1}`); writes `dz[k]` and `dpi[k]` (costate of the dynamics into stage k;
    /// `dpi[0]` is set to zero).
    pub fn solve(
        &mut self,
        qp: &OcpQp,
        rho: &mut [DVector<f64>],
        d: &[DVector<f64>],
        dz: &mut [DVector<f64>],
        dpi: &mut [DVector<f64>],
    ) {
        let n = self.stages.len();
        for k in (0..n).rev() {
            let (head, tail) = self.stages.split_at_mut(k + 1);
            let st = &mut head[k];
            let (nx, nu) = (st.nx, st.nu);
            let r = &mut rho[k];
            if let Some(next) = tail.first() {
                let dynamics = qp.stages[k].dynamics.as_ref().expect("validated");
                st.w.copy_from(&next.p);
                st.w.gemv(1.0, &next.hq, &d[k], 1.0);
                r.rows_mut(0, nx).gemv_tr(1.0, &dynamics.a, &st.w, 1.0);
                r.rows_mut(nx, nu).gemv_tr(1.0, &dynamics.b, &st.w, 1.0);
            }
            if nu > 0 {
                st.yr.copy_from(&r.rows(nx, nu));
                dense::solve_lower_vec(&st.hr, &mut st.yr);
            }
            if k > 0 {
                st.p.copy_from(&r.rows(0, nx));
                if nu > 0 {
                    st.p.gemv(-1.0, &st.hs, &st.yr, 1.0);
                }
            }
        }
        // Forward rollout.
        dz[0].rows_mut(0, self.stages[0].nx).fill(0.0);
        dpi[0].fill(0.0);
        for k in 0..n {
            let st = &mut self.stages[k];
            let (nx, nu) = (st.nx, st.nu);
            if nu > 0 {
                // Δu = −L⁻ᵀ (Y Δx + y_r); reuse yr as the workspace (it is recomputed per solve).
                st.yr.gemv_tr(1.0, &st.hs, &dz[k].rows(0, nx), 1.0);
                dense::solve_lower_t_vec(&st.hr, &mut st.yr);
                dz[k].rows_mut(nx, nu).copy_from(&st.yr);
                dz[k].rows_mut(nx, nu).neg_mut();
            }
            if k + 1 < n {
                let dynamics = qp.stages[k].dynamics.as_ref().expect("validated");
                let (lo, hi) = dz.split_at_mut(k + 1);
                let cur = &lo[k];
                let nxt = &mut hi[0];
                let nx1 = nxt.len() - self.stages[k + 1].nu;
                let mut xn = nxt.rows_mut(0, nx1);
                xn.copy_from(&d[k]);
                xn.gemv(1.0, &dynamics.a, &cur.rows(0, nx), 1.0);
                xn.gemv(1.0, &dynamics.b, &cur.rows(nx, nu), 1.0);
                let next = &self.stages[k + 1];
                dpi[k + 1].copy_from(&next.p);
                dpi[k + 1].gemv(1.0, &next.hq, &nxt.rows(0, nx1), 1.0);
            }
        }
    }
}
