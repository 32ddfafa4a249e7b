//! Backward Riccati factorisation of the stage-wise KKT system and its solve.
//!
//! The system is the equality-constrained LQ problem
//! `min Σ ½ Δz_kᵀ Ĥ_k Δz_k + ρ_kᵀ Δz_k  s.t.  Δx_{k+1} = A_k Δx_k + B_k Δu_k + d_k, Δx_0 = 0`,
//! with `Ĥ_k` the stage Hessian with the inequality/cone scaling and the equality penalty
//! already folded in (built by the IPM). The factorisation computes, from `k = N` down,
//! `P_k` (value-function Hessian), `L_k` (Cholesky factor of `R̂_k = R + BᵀPB`) and
//! `Y_kᵀ = Ŝ_kᵀ L_k⁻ᵀ`; the solve runs the vector recursion and the forward rollout, and
//! returns the costates `Δπ_{k+1} = P_{k+1} Δx_{k+1} + p_{k+1}`.
//!
//! Layout, chosen so that each step is three GEMMs and one fused panel Cholesky: the
//! dynamics are stored as `[B A]` (`ba`, copied by [`Riccati::load`]), so `P[B A]` is one
//! product and `[B A]ᵀ (P B)` updates `R̂` and `Ŝᵀ` together; `R̂` and `Ŝᵀ` are stacked into
//! the panel `hu = [R̂; Ŝᵀ]` (`(nu+nx) × nu`), whose in-place panel Cholesky yields
//! `[L; Yᵀ]`.
//!
//! Cost: `O(Σ_k (nx+nu)³)`; storage per stage is fixed at construction.
//! Invariant: between [`Riccati::hessian`] and `factor`, `hq`/`hu` hold `Q̂_k` and
//! `[R̂_k; Ŝ_kᵀ]` of the stage matrix; after `factor`, `P_k` (k ≥ 1) and `[L_k; Y_kᵀ]`.

use nalgebra::{DMatrix, DVector};

use super::dense::{self, Op};
use super::problem::OcpQp;
use super::simd::multiversion;

pub(crate) struct RiccatiStage {
    nx: usize,
    nu: usize,
    hq: DMatrix<f64>,
    /// `[R̂; Ŝᵀ]`, after `factor` `[L; Yᵀ]`.
    hu: DMatrix<f64>,
    /// `[B A]` of the dynamics out of this stage.
    ba: DMatrix<f64>,
    /// `P_{k+1} [B A]`.
    pba: DMatrix<f64>,
    p: DVector<f64>,
    yr: DVector<f64>,
    w: DVector<f64>,
}

/// Write access to the stage matrix `Ĥ_k` before [`Riccati::factor`], in the factor's own
/// storage (`Q̂` in `hq`, `[R̂; Ŝᵀ]` in `hu`), so the IPM assembles it in place instead of in
/// a separate `nz × nz` matrix that the factorisation would copy again. Indices are
/// `z = [x; u]` indices.
pub(crate) struct StageHessian<'a> {
    nx: usize,
    nu: usize,
    hq: &'a mut DMatrix<f64>,
    hu: &'a mut DMatrix<f64>,
}

impl StageHessian<'_> {
    /// Overwrite with the symmetric `nz × nz` matrix `h`.
    pub fn set(&mut self, h: &DMatrix<f64>) {
        let (nx, nu) = (self.nx, self.nu);
        let nz = nx + nu;
        let hs = h.as_slice();
        // Column by column: every piece is a contiguous slice of a column of `h`.
        for (j, col) in self
            .hq
            .as_mut_slice()
            .chunks_exact_mut(nx.max(1))
            .enumerate()
        {
            col.copy_from_slice(&hs[j * nz..j * nz + nx]);
        }
        for (j, col) in self
            .hu
            .as_mut_slice()
            .chunks_exact_mut(nz.max(1))
            .enumerate()
        {
            let src = &hs[(nx + j) * nz..(nx + j + 1) * nz];
            col[..nu].copy_from_slice(&src[nx..]);
            col[nu..].copy_from_slice(&src[..nx]);
        }
    }

    /// Add `v` at `(i, j)` and `(j, i)` (once if `i == j`).
    pub fn add_sym(&mut self, i: usize, j: usize, v: f64) {
        let (nx, nu) = (self.nx, self.nu);
        match (i < nx, j < nx) {
            (true, true) => {
                self.hq[(i, j)] += v;
                if i != j {
                    self.hq[(j, i)] += v;
                }
            }
            (false, false) => {
                let (a, b) = (i - nx, j - nx);
                self.hu[(a, b)] += v;
                if a != b {
                    self.hu[(b, a)] += v;
                }
            }
            (true, false) => self.hu[(nu + i, j - nx)] += v,
            (false, true) => self.hu[(nu + j, i - nx)] += v,
        }
    }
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
                    hu: DMatrix::zeros(nu + nx, nu),
                    ba: DMatrix::zeros(nx1, nu + nx),
                    pba: DMatrix::zeros(nx1, nu + nx),
                    p: DVector::zeros(nx),
                    yr: DVector::zeros(nu),
                    w: DVector::zeros(nx1),
                }
            })
            .collect();
        Riccati { stages }
    }

    /// Copy the dynamics of `qp` (same structure as at construction) into `[B A]` form.
    pub fn load(&mut self, qp: &OcpQp) {
        for (st, stage) in self.stages.iter_mut().zip(&qp.stages) {
            if let Some(d) = &stage.dynamics {
                st.ba.columns_mut(0, st.nu).copy_from(&d.b);
                st.ba.columns_mut(st.nu, st.nx).copy_from(&d.a);
            }
        }
    }

    /// The stage matrix of stage `k`, to be filled before [`Riccati::factor`].
    pub fn hessian(&mut self, k: usize) -> StageHessian<'_> {
        let st = &mut self.stages[k];
        StageHessian {
            nx: st.nx,
            nu: st.nu,
            hq: &mut st.hq,
            hu: &mut st.hu,
        }
    }

    /// Factor with stage matrices `Ĥ_k + static_reg·I`, `Ĥ_k` as filled through
    /// [`Riccati::hessian`] (every term folded into the stage: cost, scaling, equality
    /// penalty). Overwrites them with the factor.
    pub fn factor(&mut self, reg: Regularization) -> FactorReport {
        let n = self.stages.len();
        let mut report = FactorReport::default();
        for k in (0..n).rev() {
            let (head, tail) = self.stages.split_at_mut(k + 1);
            let st = &mut head[k];
            let (nx, nu) = (st.nx, st.nu);
            for j in 0..nx {
                st.hq[(j, j)] += reg.static_reg;
            }
            for j in 0..nu {
                st.hu[(j, j)] += reg.static_reg;
            }
            if let Some(next) = tail.first() {
                let ba = dense::whole(&st.ba);
                dense::gemm(
                    1.0,
                    dense::whole(&next.hq),
                    Op::N,
                    ba,
                    Op::N,
                    0.0,
                    dense::whole_mut(&mut st.pba),
                );
                // Q̂ += Aᵀ P A; [R̂; Ŝᵀ] += [B A]ᵀ P B.
                let a = st.ba.columns(nu, nx);
                dense::gemm(
                    1.0,
                    a,
                    Op::T,
                    st.pba.columns(nu, nx),
                    Op::N,
                    1.0,
                    dense::whole_mut(&mut st.hq),
                );
                dense::gemm(
                    1.0,
                    ba,
                    Op::T,
                    st.pba.columns(0, nu),
                    Op::N,
                    1.0,
                    dense::whole_mut(&mut st.hu),
                );
            }
            if nu > 0 {
                let rep = dense::cholesky_panel_in_place(&mut st.hu, reg.dyn_eps, reg.dyn_delta);
                report.regularized_pivots += rep.regularized_pivots;
                report.non_finite |= rep.non_finite;
                if rep.non_finite {
                    return report;
                }
                if k > 0 {
                    let y = st.hu.rows(nu, nx);
                    dense::gemm(-1.0, y, Op::N, y, Op::T, 1.0, dense::whole_mut(&mut st.hq));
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
        rho: &mut [DVector<f64>],
        d: &[DVector<f64>],
        dz: &mut [DVector<f64>],
        dpi: &mut [DVector<f64>],
    ) {
        solve_stages(&mut self.stages, rho, d, dz, dpi);
    }
}

multiversion! {
/// The vector recursion and rollout of [`Riccati::solve`] (a free function so that it can be
/// compiled for wider vectors; see [`multiversion!`]).
fn solve_stages(
    stages: &mut [RiccatiStage],
    rho: &mut [DVector<f64>],
    d: &[DVector<f64>],
    dz: &mut [DVector<f64>],
    dpi: &mut [DVector<f64>],
) {
    let n = stages.len();
    for k in (0..n).rev() {
        let (head, tail) = stages.split_at_mut(k + 1);
        let st = &mut head[k];
        let (nx, nu) = (st.nx, st.nu);
        let r = &mut rho[k];
        if let Some(next) = tail.first() {
            st.w.copy_from(&next.p);
            st.w.gemv(1.0, &next.hq, &d[k], 1.0);
            r.rows_mut(0, nx)
                .gemv_tr(1.0, &st.ba.columns(nu, nx), &st.w, 1.0);
            r.rows_mut(nx, nu)
                .gemv_tr(1.0, &st.ba.columns(0, nu), &st.w, 1.0);
        }
        if nu > 0 {
            st.yr.copy_from(&r.rows(nx, nu));
            dense::forward_subst(st.hu.as_slice(), nu + nx, nu, st.yr.as_mut_slice());
        }
        if k > 0 {
            st.p.copy_from(&r.rows(0, nx));
            if nu > 0 {
                st.p.gemv(-1.0, &st.hu.rows(nu, nx), &st.yr, 1.0);
            }
        }
    }
    // Forward rollout.
    dz[0].rows_mut(0, stages[0].nx).fill(0.0);
    dpi[0].fill(0.0);
    for k in 0..n {
        let st = &mut stages[k];
        let (nx, nu) = (st.nx, st.nu);
        if nu > 0 {
            // Δu = −L⁻ᵀ (Y Δx + y_r); reuse yr as the workspace (it is recomputed per solve).
            st.yr
                .gemv_tr(1.0, &st.hu.rows(nu, nx), &dz[k].rows(0, nx), 1.0);
            dense::backward_subst_t(st.hu.as_slice(), nu + nx, nu, st.yr.as_mut_slice());
            dz[k].rows_mut(nx, nu).copy_from(&st.yr);
            dz[k].rows_mut(nx, nu).neg_mut();
        }
        if k + 1 < n {
            let (lo, hi) = dz.split_at_mut(k + 1);
            let cur = &lo[k];
            let nxt = &mut hi[0];
            let nx1 = nxt.len() - stages[k + 1].nu;
            let st = &stages[k];
            let mut xn = nxt.rows_mut(0, nx1);
            xn.copy_from(&d[k]);
            xn.gemv(1.0, &st.ba.columns(nu, nx), &cur.rows(0, nx), 1.0);
            xn.gemv(1.0, &st.ba.columns(0, nu), &cur.rows(nx, nu), 1.0);
            let next = &stages[k + 1];
            dpi[k + 1].copy_from(&next.p);
            dpi[k + 1].gemv(1.0, &next.hq, &nxt.rows(0, nx1), 1.0);
        }
    }
}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qp::{OcpQp, StageDims};

    #[test]
    fn stage_hessian_places_every_block_of_z_in_the_factor_storage() {
        let (nx, nu) = (3, 2);
        let dims = StageDims {
            nx,
            nu,
            ..Default::default()
        };
        let qp = OcpQp::new(&[
            dims,
            StageDims {
                nx,
                ..Default::default()
            },
        ])
        .expect("valid");
        let mut ric = Riccati::new(&qp);
        let nz = nx + nu;
        let base = DMatrix::from_fn(nz, nz, |i, j| (i + j) as f64 + 0.5 * (i * j) as f64);
        let mut want = base.clone();
        let mut h = ric.hessian(0);
        h.set(&base);
        for (i, j, v) in [
            (0, 0, 1.0),
            (2, 1, 2.0),
            (4, 3, 3.0),
            (3, 3, 4.0),
            (1, 4, 5.0),
            (3, 0, 6.0),
        ] {
            h.add_sym(i, j, v);
            want[(i, j)] += v;
            if i != j {
                want[(j, i)] += v;
            }
        }
        let st = &ric.stages[0];
        assert_eq!(st.hq, want.view((0, 0), (nx, nx)));
        assert_eq!(st.hu.rows(0, nu), want.view((nx, nx), (nu, nu)));
        assert_eq!(st.hu.rows(nu, nx), want.view((0, nx), (nx, nu)));
    }
}
