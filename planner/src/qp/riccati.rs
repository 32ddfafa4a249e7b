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
//! Square-root form: each step factors `P_{k+1} = L Lᵀ` and adds `Gᵀ G` with `G = Lᵀ [B A]`
//! instead of `[B A]ᵀ P [B A]` ([`square_root_products`] says why: products through `P`
//! itself broke every long recursion down). The dynamics are stored as `[B A]` (`ba`,
//! copied by [`Riccati::load`]), so `G` is one product and `Gᵀ G_B` updates `R̂` and `Ŝᵀ`
//! together; `R̂` and `Ŝᵀ` are stacked into the panel `hu = [R̂; Ŝᵀ]` (`(nu+nx) × nu`), whose
//! in-place panel Cholesky yields `[L; Yᵀ]`.
//!
//! Sparsity: the segment OCP's `[B A]` is about a quarter nonzeros (identity rows of the
//! integrators, a few dense rows of the centroidal dynamics), so `load` also records its
//! nonzeros by column ([`BaPattern`]). `G` runs over those when it is mostly zeros, and the
//! solve's and the IPM's products with `A` and `B` always do (sparse matrix–vector
//! products). `Gᵀ G`, `Y Yᵀ` and the Cholesky updates are dense GEMMs.
//!
//! Cost: `O(Σ_k (nx+nu)³)`; storage per stage is fixed at construction, the products' scratch
//! is shared by all stages.
//! Invariant: the stage matrix is written by [`Riccati::factor`]'s `fill` just before the
//! stage is factored (`hq`/`hu` then hold `Q̂_k` and `[R̂_k; Ŝ_kᵀ]`); after `factor`, `P_k`
//! (k ≥ 1) and `[L_k; Y_kᵀ]`.

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, DVector};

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
    /// The nonzeros of `ba` (recomputed by [`Riccati::load`]), for the sparse products of
    /// [`square_root_products`].
    pattern: BaPattern,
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
    /// Buffers of one factor step, shared by all stages (a per-stage copy would only add to
    /// the solver's footprint, which is far beyond the L2 cache).
    scratch: Scratch,
}

/// The transient products of one factor step ([`square_root_products`]).
struct Scratch {
    /// `G = Lᵀ [B A]` (`nx_{k+1} × (nu + nx)`, column-major).
    pba: Vec<f64>,
    /// The Cholesky factor `L` of `P_{k+1}` ([`factor_value`]) …
    lp: DMatrix<f64>,
    /// … and `Lᵀ`.
    lt: DMatrix<f64>,
}

/// What the factorisation had to do.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FactorReport {
    pub regularized_pivots: usize,
    /// Pivots of the value functions' factors `P = L Lᵀ` that were regularised.
    pub regularized_value_pivots: usize,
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
                    pattern: BaPattern::with_capacity(nx1, nu + nx),
                    p: DVector::zeros(nx),
                    yr: DVector::zeros(nu),
                    w: DVector::zeros(nx1),
                }
            })
            .collect::<Vec<RiccatiStage>>();
        let size = stages.iter().map(|s| s.ba.len()).max().unwrap_or(0);
        let mut ric = Riccati {
            stages,
            scratch: Scratch {
                pba: vec![0.0; size],
                lp: DMatrix::zeros(0, 0),
                lt: DMatrix::zeros(0, 0),
            },
        };
        for st in &mut ric.stages {
            st.pattern.build(&st.ba);
        }
        ric
    }

    /// Copy the dynamics of `qp` (same structure as at construction) into `[B A]` form.
    pub fn load(&mut self, qp: &OcpQp) {
        for (st, stage) in self.stages.iter_mut().zip(&qp.stages) {
            if let Some(d) = &stage.dynamics {
                st.ba.columns_mut(0, st.nu).copy_from(&d.b);
                st.ba.columns_mut(st.nu, st.nx).copy_from(&d.a);
                st.pattern.build(&st.ba);
            }
        }
    }

    /// The stage matrix of stage `k` (what [`Riccati::factor`] hands to its `fill`).
    #[cfg(test)]
    pub fn hessian(&mut self, k: usize) -> StageHessian<'_> {
        let st = &mut self.stages[k];
        StageHessian {
            nx: st.nx,
            nu: st.nu,
            hq: &mut st.hq,
            hu: &mut st.hu,
        }
    }

    /// Factor with stage matrices `Ĥ_k + static_reg·I`, `Ĥ_k` written by `fill(k, ·)` (every
    /// term folded into the stage: cost, scaling, equality penalty), which is called for
    /// each stage just before it is factored (k = N first), so that the stage's storage is
    /// still in cache; the factor overwrites it.
    pub fn factor(
        &mut self,
        reg: Regularization,
        mut fill: impl FnMut(usize, &mut StageHessian),
    ) -> FactorReport {
        let n = self.stages.len();
        let mut report = FactorReport::default();
        for k in (0..n).rev() {
            let (head, tail) = self.stages.split_at_mut(k + 1);
            let st = &mut head[k];
            let (nx, nu) = (st.nx, st.nu);
            fill(
                k,
                &mut StageHessian {
                    nx,
                    nu,
                    hq: &mut st.hq,
                    hu: &mut st.hu,
                },
            );
            for j in 0..nx {
                st.hq[(j, j)] += reg.static_reg;
            }
            for j in 0..nu {
                st.hu[(j, j)] += reg.static_reg;
            }
            if let Some(next) = tail.first() {
                report.regularized_value_pivots += factor_value(&next.hq, &mut self.scratch, reg);
                square_root_products(st, &mut self.scratch);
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

    /// The nonzeros of stage `k`'s `[B A]` (as loaded by [`Riccati::load`]).
    pub fn pattern(&self, k: usize) -> &BaPattern {
        &self.stages[k].pattern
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

/// `L Lᵀ = P_{k+1}` into the scratch (`lt` holds `Lᵀ`, column-major, zero below the
/// diagonal); the pivots that had to be regularised (the dynamic regularisation of `R̂`'s
/// factor). `P` may be singular (directions the cost-to-go does not weigh, such as an object
/// no contact touches); measured on the first extensions, dropping such pivots instead
/// (a semidefinite factor) or flooring them at `1e-14` of the largest diagonal entry lost
/// two to three converged modes each, this regularisation one (docs/benchmarks.md).
fn factor_value(p: &DMatrix<f64>, scratch: &mut Scratch, reg: Regularization) -> usize {
    let n = p.nrows();
    if scratch.lp.shape() != (n, n) {
        scratch.lp = DMatrix::zeros(n, n);
        scratch.lt = DMatrix::zeros(n, n);
    }
    let l = &mut scratch.lp;
    l.copy_from(p);
    let rep = dense::cholesky_panel_in_place(l, reg.dyn_eps, reg.dyn_delta);
    let lt = &mut scratch.lt;
    for j in 0..n {
        for i in 0..n {
            lt[(i, j)] = if i <= j { l[(j, i)] } else { 0.0 };
        }
    }
    rep.regularized_pivots + usize::from(rep.non_finite)
}

/// `Q̂ += Aᵀ P A` and `[R̂; Ŝᵀ] += [B A]ᵀ P B` of one factor step in square-root form, with
/// the factor `P_{k+1} = L Lᵀ` of [`factor_value`]: `G = Lᵀ [B A]`, then `Q̂ += G_Aᵀ G_A`
/// and `[R̂; Ŝᵀ] += Gᵀ G_B`.
///
/// Why not `P [B A]` and `[B A]ᵀ (P [B A])` directly (half the flops): `P` spans eleven
/// orders of magnitude (O(1) costs against equality penalties `1/δ` and barrier weights near
/// 1e10), and products through `P` itself lose its small directions to rounding. Over a long
/// recursion the error accumulates until some `R̂` comes out indefinite and the factor
/// breaks down: every long-horizon OCP did, 60–120 stages from the end (a standing robot at
/// 4.2 s; every polishing QP, which then fell back to Clarabel), and some segment QPs needed
/// regularisation retries. `Gᵀ G` is positive semidefinite by construction, whatever rounding
/// does (the square-root Riccati form); `G` runs over the nonzeros of `[B A]` ([`BaPattern`]).
fn square_root_products(st: &mut RiccatiStage, scratch: &mut Scratch) {
    let (nx, nu) = (st.nx, st.nu);
    let (nx1, nz) = st.ba.shape();
    let g = &mut scratch.pba[..nx1 * nz];
    let lt = scratch.lt.as_slice();
    if st.pattern.is_sparse() {
        // G[:, j] = Σ_k BA[k, j] · Lᵀ[:, k] over the nonzeros k of column j; column k of Lᵀ
        // is zero below row k.
        for j in 0..nz {
            let out = &mut g[j * nx1..(j + 1) * nx1];
            out.fill(0.0);
            let (rows, vals) = st.pattern.column(j);
            for (&k, &v) in rows.iter().zip(vals) {
                for (o, &l) in out[..=k].iter_mut().zip(&lt[k * nx1..k * nx1 + k + 1]) {
                    *o += l * v;
                }
            }
        }
    } else {
        let gv = DMatrixViewMut::from_slice(g, nx1, nz);
        dense::gemm(
            1.0,
            dense::whole(&scratch.lt),
            Op::N,
            dense::whole(&st.ba),
            Op::N,
            0.0,
            gv,
        );
    }
    let g = DMatrixView::from_slice(&scratch.pba[..nx1 * nz], nx1, nz);
    dense::gemm(
        1.0,
        g.columns(nu, nx),
        Op::T,
        g.columns(nu, nx),
        Op::N,
        1.0,
        dense::whole_mut(&mut st.hq),
    );
    dense::gemm(
        1.0,
        g,
        Op::T,
        g.columns(0, nu),
        Op::N,
        1.0,
        dense::whole_mut(&mut st.hu),
    );
}

/// The nonzeros of a stage's `[B A]` (`nx_{k+1} × (nu + nx)`) by column, for the sparse
/// products of the factor and for matrix–vector products with `A` and `B` (the IPM's
/// residuals use these too, instead of reading the dense dynamics again). Storage is reserved
/// for a dense matrix when the stage is built, so rebuilding it never allocates.
pub(crate) struct BaPattern {
    rows: usize,
    col_ptr: Vec<usize>,
    col_row: Vec<usize>,
    col_val: Vec<f64>,
}

impl BaPattern {
    fn with_capacity(rows: usize, cols: usize) -> Self {
        BaPattern {
            rows,
            col_ptr: Vec::with_capacity(cols + 1),
            col_row: Vec::with_capacity(rows * cols),
            col_val: Vec::with_capacity(rows * cols),
        }
    }

    fn build(&mut self, ba: &DMatrix<f64>) {
        self.rows = ba.nrows();
        self.col_ptr.clear();
        self.col_row.clear();
        self.col_val.clear();
        self.col_ptr.push(0);
        for col in ba.column_iter() {
            for (i, &v) in col.iter().enumerate() {
                if v != 0.0 {
                    self.col_row.push(i);
                    self.col_val.push(v);
                }
            }
            self.col_ptr.push(self.col_row.len());
        }
    }

    /// Whether at most half of the entries are nonzero: the sparse products then skip at
    /// least half of the dense GEMMs' terms (a threshold of judgement, not tuned; the segment
    /// OCP sits at ≈ 25 %).
    fn is_sparse(&self) -> bool {
        let cols = self.col_ptr.len().saturating_sub(1);
        2 * self.col_row.len() <= self.rows * cols
    }

    /// Row indices and values of the nonzeros of column `j`.
    #[inline(always)]
    fn column(&self, j: usize) -> (&[usize], &[f64]) {
        let (a, b) = (self.col_ptr[j], self.col_ptr[j + 1]);
        (&self.col_row[a..b], &self.col_val[a..b])
    }

    /// `y ← y + alpha · M x` with `M` the columns `c0..c0 + x.len()` of `[B A]`.
    #[inline(always)]
    pub fn gemv(&self, c0: usize, alpha: f64, x: &[f64], y: &mut [f64]) {
        for (j, &xj) in x.iter().enumerate() {
            let (rows, vals) = self.column(c0 + j);
            let axj = alpha * xj;
            for (&i, &m) in rows.iter().zip(vals) {
                y[i] += m * axj;
            }
        }
    }

    /// `y ← y + alpha · Mᵀ x`, `M` as in [`Self::gemv`] (`y.len()` columns, `x.len()` the
    /// row count): one sparse dot product per column.
    #[inline(always)]
    pub fn gemv_tr(&self, c0: usize, alpha: f64, x: &[f64], y: &mut [f64]) {
        for (j, yj) in y.iter_mut().enumerate() {
            let (rows, vals) = self.column(c0 + j);
            let dot: f64 = rows.iter().zip(vals).map(|(&i, &m)| m * x[i]).sum();
            *yj += alpha * dot;
        }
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
            let (rx, ru) = r.as_mut_slice().split_at_mut(nx);
            st.pattern.gemv_tr(nu, 1.0, st.w.as_slice(), rx);
            st.pattern.gemv_tr(0, 1.0, st.w.as_slice(), ru);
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
            nxt.rows_mut(0, nx1).copy_from(&d[k]);
            let (cx, cu) = cur.as_slice().split_at(nx);
            let xn = &mut nxt.as_mut_slice()[..nx1];
            st.pattern.gemv(nu, 1.0, cx, xn);
            st.pattern.gemv(0, 1.0, cu, xn);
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

    /// A stage with a sparse `[B A]` (identity rows, a few dense rows, zero rows and zero
    /// columns), shaped like the segment OCP's; `abs` takes the absolute value of every entry
    /// (for the magnitudes that the rounding errors are measured against).
    fn sparse_stage(
        nx: usize,
        nu: usize,
        nx1: usize,
        abs: bool,
    ) -> (RiccatiStage, DMatrix<f64>, Scratch) {
        let nz = nx + nu;
        let f = |v: f64| if abs { v.abs() } else { v };
        let val = |i: usize, j: usize| f(((i * 31 + j * 17) % 23) as f64 / 7.0 - 1.3);
        let ba = DMatrix::from_fn(nx1, nz, |i, j| {
            let kept = i % 4 == 1 || (j >= nu && j - nu == i) || (j < nu && j == i + 2);
            if kept && j % 5 != 3 { val(i, j) } else { 0.0 }
        });
        let mut pattern = BaPattern::with_capacity(nx1, nz);
        pattern.build(&ba);
        let st = RiccatiStage {
            nx,
            nu,
            hq: DMatrix::from_fn(nx, nx, |i, j| val(i + 3, j) * 1e3),
            hu: DMatrix::from_fn(nz, nu, |i, j| val(i, j + 5) * 1e-3),
            ba,
            pattern,
            p: DVector::zeros(nx),
            yr: DVector::zeros(nu),
            w: DVector::zeros(nx1),
        };
        // A positive definite P with entries over four orders of magnitude.
        let m = DMatrix::from_fn(nx1, nx1, |i, j| val(i, j) * 10f64.powi((i % 5) as i32 - 2));
        let p = &m * m.transpose() + DMatrix::identity(nx1, nx1);
        let p = if abs { p.abs() } else { p };
        let scratch = Scratch {
            pba: vec![0.0; nx1 * nz],
            lp: DMatrix::zeros(0, 0),
            lt: DMatrix::zeros(0, 0),
        };
        (st, p, scratch)
    }

    /// `|got − want| ≤ 1e-12 · mag` entry by entry, `mag` the same sums over absolute values.
    fn assert_close(got: &[f64], want: &[f64], mag: &[f64], what: &str) {
        assert_eq!(
            (got.len(), want.len()),
            (mag.len(), mag.len()),
            "{what}: lengths"
        );
        for (n, ((g, w), m)) in got.iter().zip(want).zip(mag).enumerate() {
            assert!(g.is_finite(), "{what}: entry {n} is {g}");
            assert!(
                (g - w).abs() <= 1e-12 * m,
                "{what}: entry {n}: {g} vs {w} (scale {m})"
            );
        }
    }

    #[test]
    fn square_root_products_match_the_products_through_p() {
        // Sizes with a sparse and a dense [B A], no inputs, no next state.
        for (nx, nu, nx1, dense_ba) in [
            (7, 5, 7, false),
            (32, 30, 32, false),
            (19, 37, 21, false),
            (16, 0, 17, false),
            (3, 14, 33, false),
            (5, 4, 0, false),
            (9, 6, 9, true),
        ] {
            let (mut st, p, mut scratch) = sparse_stage(nx, nu, nx1, false);
            let (mag, pabs, _) = sparse_stage(nx, nu, nx1, true);
            if dense_ba {
                st.ba = DMatrix::from_fn(nx1, nx + nu, |i, j| ((i * 7 + j * 3) % 11) as f64 - 4.5);
                st.pattern.build(&st.ba);
                assert!(!st.pattern.is_sparse());
            } else {
                assert!(nx1 == 0 || st.pattern.is_sparse(), "test pattern is dense");
            }
            let (b, a) = (st.ba.columns(0, nu), st.ba.columns(nu, nx));
            let want_q = &st.hq + a.transpose() * &p * a;
            let want_u = &st.hu + st.ba.transpose() * &p * b;
            let bam = st.ba.abs();
            let (bm, am) = (bam.columns(0, nu), bam.columns(nu, nx));
            let mag_q = mag.hq.abs() + am.transpose() * &pabs * am;
            let mag_u = mag.hu.abs() + bam.transpose() * &pabs * bm;
            let reg = Regularization {
                static_reg: 0.0,
                dyn_eps: 1e-13,
                dyn_delta: 2e-7,
            };
            assert_eq!(factor_value(&p, &mut scratch, reg), 0);
            square_root_products(&mut st, &mut scratch);
            let case = format!("({nx}, {nu}, {nx1}, dense {dense_ba})");
            assert_close(
                st.hq.as_slice(),
                want_q.as_slice(),
                mag_q.as_slice(),
                &format!("Q̂ {case}"),
            );
            assert_close(
                st.hu.as_slice(),
                want_u.as_slice(),
                mag_u.as_slice(),
                &format!("[R̂; Ŝᵀ] {case}"),
            );
        }
    }

    #[test]
    fn pattern_products_match_nalgebra() {
        for (nx, nu, nx1) in [(13, 11, 12), (20, 0, 19), (4, 6, 0)] {
            let (st, _, _) = sparse_stage(nx, nu, nx1, false);
            let (sa, _, _) = sparse_stage(nx, nu, nx1, true);
            let x = DVector::from_fn(nx + nu, |i, _| (i as f64 * 0.37).sin() * 1e2);
            let w = DVector::from_fn(nx1, |i, _| (i as f64 * 0.91).cos() / 3.0);
            let (xa, wa) = (x.abs(), w.abs());
            for alpha in [1.0, -1.0] {
                // y += alpha · [B A] [u; x] as two gemvs.
                let y0 = DVector::from_fn(nx1, |i, _| i as f64 * 0.25 - 1.0);
                let mut want = y0.clone();
                want.gemv(alpha, &st.ba.columns(nu, nx), &x.rows(0, nx), 1.0);
                want.gemv(alpha, &st.ba.columns(0, nu), &x.rows(nx, nu), 1.0);
                let mut mag = y0.abs();
                mag.gemv(1.0, &sa.ba.columns(nu, nx), &xa.rows(0, nx), 1.0);
                mag.gemv(1.0, &sa.ba.columns(0, nu), &xa.rows(nx, nu), 1.0);
                let mut got = y0.clone();
                let (gx, gu) = x.as_slice().split_at(nx);
                st.pattern.gemv(nu, alpha, gx, got.as_mut_slice());
                st.pattern.gemv(0, alpha, gu, got.as_mut_slice());
                assert_close(got.as_slice(), want.as_slice(), mag.as_slice(), "gemv");
                // r += alpha · [B A]ᵀ w as two gemv_trs.
                let r0 = DVector::from_fn(nx + nu, |i, _| i as f64 - 4.5);
                let mut want = r0.clone();
                want.rows_mut(0, nx)
                    .gemv_tr(alpha, &st.ba.columns(nu, nx), &w, 1.0);
                want.rows_mut(nx, nu)
                    .gemv_tr(alpha, &st.ba.columns(0, nu), &w, 1.0);
                let mut mag = r0.abs();
                mag.rows_mut(0, nx)
                    .gemv_tr(1.0, &sa.ba.columns(nu, nx), &wa, 1.0);
                mag.rows_mut(nx, nu)
                    .gemv_tr(1.0, &sa.ba.columns(0, nu), &wa, 1.0);
                let mut got = r0.clone();
                let (gx, gu) = got.as_mut_slice().split_at_mut(nx);
                st.pattern.gemv_tr(nu, alpha, w.as_slice(), gx);
                st.pattern.gemv_tr(0, alpha, w.as_slice(), gu);
                assert_close(got.as_slice(), want.as_slice(), mag.as_slice(), "gemv_tr");
            }
        }
    }

    #[test]
    fn dense_dynamics_take_the_dense_gemms() {
        let mut pattern = BaPattern::with_capacity(4, 6);
        pattern.build(&DMatrix::from_fn(
            4,
            6,
            |i, j| if i == j { 0.0 } else { 1.0 },
        ));
        assert!(!pattern.is_sparse());
        pattern.build(&DMatrix::from_fn(
            4,
            6,
            |i, j| if i == j { 1.0 } else { 0.0 },
        ));
        assert!(pattern.is_sparse());
    }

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
