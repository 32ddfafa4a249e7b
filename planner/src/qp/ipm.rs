//! The structured primal-dual interior-point method.
//!
//! A Mehrotra predictor–corrector IPM (the CVXOPT/`coneqp` family, without homogeneous
//! embedding — as in HPIPM) for the QP of [`OcpQp`](super::OcpQp): inequalities and box bounds
//! are nonnegative-orthant rows, cones use Nesterov–Todd scaling. Each Newton system is reduced
//! to an LQ problem — the scaling `Tᵀ(WᵀW)⁻¹T` folded into the stage Hessians, the stage
//! equalities entered as the penalty `CᵀC/δ` — and solved by the backward Riccati recursion of
//! [`riccati`](super::riccati). Iterative refinement then works on the *full* Newton system
//! (stationarity, dynamics, equalities, slack and complementarity rows), which makes the
//! equalities exact and keeps the dual residual accurate when the barrier weights `λ/s` are
//! huge. Predictor steps and early iterations skip refinement (inexact Newton).
//!
//! Performance: products with the constraint maps run over their nonzero columns only, those
//! with the dynamics over the nonzeros of `[B A]` ([`riccati`](super::riccati)'s pattern) and
//! those with a diagonal cost Hessian (the segment OCP's) over its diagonal; each stage matrix
//! is assembled in the Riccati factor's own storage just before the factorisation reaches it
//! (so it is still in cache), and the per-stage vector passes are compiled for AVX2 when the
//! CPU has it ([`simd`](super::simd)).
//!
//! Starting point (CVXOPT's): the solution of the QP with the slacks penalised quadratically,
//! shifted into the cone interior. Termination: relative primal/dual residuals and gap
//! (`Solved`), a Farkas certificate or the stall of a QP without a feasible point
//! (`PrimalInfeasible`, [`IpmSettings::stall_iter`](super::IpmSettings::stall_iter)), a
//! recession direction (`DualInfeasible`); otherwise the best iterate is returned
//! (`AlmostSolved` within 100× of the tolerances, else `MaxIterations`/`NumericalError`).
//!
//! Invariants: every buffer is allocated when the solver is built for a structure (and again
//! only if a solve sees different sizes; the stall test's history at the first solve); inside
//! the iterations nothing allocates except the packing buffer matrixmultiply takes in each
//! GEMM call. A solve never panics on a validated QP and never reports NaN as a result.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use super::cones;
use super::dense::{self, Op};
use super::layout::Layout;
use super::problem::{OcpQp, StageDims};
use super::riccati::{Regularization, Riccati, StageHessian};
use super::{IpmSettings, QpError, QpSolution, QpStatus};

/// Factorisations retried with a larger static regularisation after a breakdown.
const FACTOR_RETRIES: usize = 3;

/// Growth of the static regularisation per retry (1e-8 → 1e-5 → 1e-2 → 10 by default).
const FACTOR_REG_GROWTH: f64 = 1e3;

/// A solve stalls when none of its primal residual, dual residual and gap has come below
/// this fraction of its lowest value [`IpmSettings::stall_iter`] iterations before …
const STALL_DECREASE: f64 = 0.5;
/// … and a stall with the duals' norm grown by this factor over those iterations is the
/// signature of a QP without a feasible point ([`IpmSettings::stall_iter`]).
const STALL_DUAL_GROWTH: f64 = 10.0;

/// Relative residual of a refined Newton solve above which the direction is garbage and the
/// iterations stop ([`IpmSolver`]'s `iterate`). Healthy solves end near 1e-10, stalling ones
/// near 1e-4; broken ones at 1e20 and above.
const BROKEN_NEWTON_RESIDUAL: f64 = 1.0;

/// Per-stage data and iterate of the IPM.
struct Ws {
    nx: usize,
    nu: usize,
    // Problem data in z = [x; u] form.
    h: DMatrix<f64>,
    /// The diagonal of `h`, and whether `h` is diagonal (the Gauss–Newton cost Hessians of
    /// the segment OCP are): products with `h` then read `nz` numbers instead of `nz²`.
    h_diag: DVector<f64>,
    h_is_diag: bool,
    g: DVector<f64>,
    gmat: DMatrix<f64>,
    ceq: DMatrix<f64>,
    erhs: DVector<f64>,
    tc: DMatrix<f64>,
    tct: DVector<f64>,
    /// Columns where `gmat` resp. `tc` have a nonzero (recomputed per solve; the scaled
    /// Gram updates of the stage Hessian run over these only).
    g_cols: Vec<usize>,
    tc_cols: Vec<usize>,
    // Iterate.
    z: DVector<f64>,
    pi: DVector<f64>,
    y: DVector<f64>,
    so: DVector<f64>,
    lo: DVector<f64>,
    sc: DVector<f64>,
    lc: DVector<f64>,
    // Best iterate so far (restored when the method stops short of the tolerances).
    best: [DVector<f64>; 7],
    // Residuals.
    grad: DVector<f64>,
    rd: DVector<f64>,
    rdyn: DVector<f64>,
    req: DVector<f64>,
    rio: DVector<f64>,
    ric: DVector<f64>,
    // Scaling.
    beta: Vec<f64>,
    v: DVector<f64>,
    nuc: DVector<f64>,
    // Direction pieces.
    dso: DVector<f64>,
    dlo: DVector<f64>,
    dsc: DVector<f64>,
    dlc: DVector<f64>,
    rco: DVector<f64>,
    dc: DVector<f64>,
    // Full-system refinement: residual rows (3) and (4), and the step corrections.
    e3o: DVector<f64>,
    e3c: DVector<f64>,
    e4o: DVector<f64>,
    e4c: DVector<f64>,
    cso: DVector<f64>,
    clo: DVector<f64>,
    csc: DVector<f64>,
    clc: DVector<f64>,
    corr_c: DVector<f64>,
    // Temporaries.
    gz: DVector<f64>,
    coef: DVector<f64>,
    gsc: DMatrix<f64>,
    tsc: DMatrix<f64>,
    tmp1: DVector<f64>,
    tmp2: DVector<f64>,
    psi_c: DVector<f64>,
    psi_o: DVector<f64>,
    tmp_z: DVector<f64>,
    tmp_x1: DVector<f64>,
    req_tmp: DVector<f64>,
}

impl Ws {
    /// `ψ_o[i] = (q4 + λ q3)/s` for orthant row `i`.
    fn corr_tmp_o(&mut self, i: usize) {
        self.psi_o[i] = (self.e4o[i] + self.lo[i] * self.e3o[i]) / self.so[i];
    }
}

/// Right-hand side / solution of the reduced KKT system, per stage.
struct Sys {
    z: Vec<DVector<f64>>,
    /// In a right-hand side: the dynamics rows of stage k (length `nx_{k+1}`); in a
    /// solution: the costate into stage k (length `nx_k`).
    p: Vec<DVector<f64>>,
    y: Vec<DVector<f64>>,
}

impl Sys {
    fn new(z: &[usize], p: &[usize], y: &[usize]) -> Sys {
        let mk = |d: &[usize]| d.iter().map(|&n| DVector::zeros(n)).collect();
        Sys {
            z: mk(z),
            p: mk(p),
            y: mk(y),
        }
    }
    fn is_finite(&self) -> bool {
        self.z
            .iter()
            .chain(&self.p)
            .chain(&self.y)
            .all(|v| v.iter().all(|x| x.is_finite()))
    }
    fn amax(&self) -> f64 {
        self.z
            .iter()
            .chain(&self.p)
            .chain(&self.y)
            .map(|v| v.amax())
            .fold(0.0, f64::max)
    }
    fn add(&mut self, other: &Sys) {
        for (a, b) in self.z.iter_mut().zip(&other.z) {
            *a += b;
        }
        for (a, b) in self.p.iter_mut().zip(&other.p) {
            *a += b;
        }
        for (a, b) in self.y.iter_mut().zip(&other.y) {
            *a += b;
        }
    }
}

/// Residual summary of the current iterate.
#[derive(Clone, Copy, Debug, Default)]
struct Residuals {
    primal: f64,
    dual: f64,
    gap: f64,
    objective: f64,
    scale_p: f64,
    scale_d: f64,
    farkas_residual: f64,
    farkas_value: f64,
    dual_norm: f64,
}

/// The structured IPM with its preallocated workspace for one QP structure.
pub struct IpmSolver {
    settings: IpmSettings,
    dims: Vec<StageDims>,
    layout: Layout,
    ws: Vec<Ws>,
    riccati: Riccati,
    /// Cost Hessian plus the equality penalty, `H + CᵀC/δ` (fixed during a solve).
    hpen: Vec<DMatrix<f64>>,
    rho: Vec<DVector<f64>>,
    dvec: Vec<DVector<f64>>,
    rhs: Sys,
    dir: Sys,
    err: Sys,
    cor: Sys,
    solution: QpSolution,
    refine_steps: usize,
    reg_pivots: usize,
    best_merit: f64,
    /// Per iteration of the current solve: the lowest primal residual, dual residual and gap
    /// so far, and the duals' norm (the stall test of [`IpmSettings::stall_iter`]).
    lows: Vec<[f64; 4]>,
}

impl IpmSolver {
    /// Build the solver (and all its workspace) for the structure of `qp`.
    pub fn new(qp: &OcpQp, settings: IpmSettings) -> Result<Self, QpError> {
        settings.validate()?;
        qp.validate()?;
        // The layout depends on which constant rows exist; a violated constant row is reported
        // by `solve`, here any layout of the same structure sizes the workspace.
        let layout =
            Layout::build(qp, f64::INFINITY).expect("infinite tolerance accepts every constant");
        let mut s = IpmSolver {
            settings,
            dims: qp.dims(),
            layout: Layout::default(),
            ws: Vec::new(),
            riccati: Riccati::new(qp),
            hpen: Vec::new(),
            rho: Vec::new(),
            dvec: Vec::new(),
            rhs: Sys::new(&[], &[], &[]),
            dir: Sys::new(&[], &[], &[]),
            err: Sys::new(&[], &[], &[]),
            cor: Sys::new(&[], &[], &[]),
            solution: QpSolution::default(),
            refine_steps: 0,
            reg_pivots: 0,
            best_merit: f64::INFINITY,
            lows: Vec::new(),
        };
        s.allocate(qp, layout);
        Ok(s)
    }

    /// The settings in use.
    pub fn settings(&self) -> &IpmSettings {
        &self.settings
    }

    /// Change the tolerances of later solves (`tol_feas`, `tol_gap_abs`, `tol_gap_rel`), e.g.
    /// an SQP that solves its early subproblems loosely; the structure and workspace stay.
    pub fn set_tolerances(&mut self, tol_feas: f64, tol_gap_abs: f64, tol_gap_rel: f64) {
        self.settings.tol_feas = tol_feas;
        self.settings.tol_gap_abs = tol_gap_abs;
        self.settings.tol_gap_rel = tol_gap_rel;
    }

    fn allocate(&mut self, qp: &OcpQp, layout: Layout) {
        let n = qp.stages.len();
        let mut ws = Vec::with_capacity(n);
        for (k, (st, lay)) in qp.stages.iter().zip(&layout.stages).enumerate() {
            let (nx, nu) = (st.nx(), st.nu());
            let nz = nx + nu;
            let nx1 = qp.stages.get(k + 1).map_or(0, |s| s.nx());
            let ni = st.ineq.lb.len();
            let ne = lay.eq_rows.len();
            let no = lay.n_orth();
            let nc = lay.n_cone_rows();
            let v = DVector::zeros;
            ws.push(Ws {
                nx,
                nu,
                h: DMatrix::zeros(nz, nz),
                h_diag: v(nz),
                h_is_diag: false,
                g: v(nz),
                gmat: DMatrix::zeros(ni, nz),
                ceq: DMatrix::zeros(ne, nz),
                erhs: v(ne),
                tc: DMatrix::zeros(nc, nz),
                tct: v(nc),
                g_cols: Vec::with_capacity(nz),
                tc_cols: Vec::with_capacity(nz),
                z: v(nz),
                pi: v(nx),
                y: v(ne),
                so: v(no),
                lo: v(no),
                sc: v(nc),
                lc: v(nc),
                best: [v(nz), v(nx), v(ne), v(no), v(no), v(nc), v(nc)],
                grad: v(nz),
                rd: v(nz),
                rdyn: v(nx1),
                req: v(ne),
                rio: v(no),
                ric: v(nc),
                beta: vec![1.0; lay.cones.len()],
                v: v(nc),
                nuc: v(nc),
                dso: v(no),
                dlo: v(no),
                dsc: v(nc),
                dlc: v(nc),
                rco: v(no),
                dc: v(nc),
                e3o: v(no),
                e3c: v(nc),
                e4o: v(no),
                e4c: v(nc),
                cso: v(no),
                clo: v(no),
                csc: v(nc),
                clc: v(nc),
                corr_c: v(nc),
                gz: v(ni),
                coef: v(ni),
                gsc: DMatrix::zeros(ni, nz),
                tsc: DMatrix::zeros(nc, nz),
                tmp1: v(nc),
                tmp2: v(nc),
                psi_c: v(nc),
                psi_o: v(no),
                tmp_z: v(nz),
                tmp_x1: v(nx1),
                req_tmp: v(ne),
            });
        }
        let nzs: Vec<usize> = ws.iter().map(|w| w.nx + w.nu).collect();
        let nxs: Vec<usize> = ws.iter().map(|w| w.nx).collect();
        let nx1s: Vec<usize> = (0..n)
            .map(|k| nxs.get(k + 1).copied().unwrap_or(0))
            .collect();
        let nes: Vec<usize> = layout.stages.iter().map(|l| l.eq_rows.len()).collect();
        self.hpen = nzs.iter().map(|&m| DMatrix::zeros(m, m)).collect();
        self.rho = nzs.iter().map(|&m| DVector::zeros(m)).collect();
        self.dvec = nx1s.iter().map(|&m| DVector::zeros(m)).collect();
        self.rhs = Sys::new(&nzs, &nx1s, &nes);
        self.err = Sys::new(&nzs, &nx1s, &nes);
        self.dir = Sys::new(&nzs, &nxs, &nes);
        self.cor = Sys::new(&nzs, &nxs, &nes);
        self.solution = QpSolution {
            x: nxs.iter().map(|&m| DVector::zeros(m)).collect(),
            u: ws.iter().map(|w| DVector::zeros(w.nu)).collect(),
            costates: nx1s
                .iter()
                .take(n.saturating_sub(1))
                .map(|&m| DVector::zeros(m))
                .collect(),
            eq_multipliers: qp
                .stages
                .iter()
                .map(|s| DVector::zeros(s.eq.rhs.len()))
                .collect(),
            ..Default::default()
        };
        self.ws = ws;
        self.layout = layout;
    }

    /// Solve `qp`, which must have the structure the solver was built for. The returned
    /// solution lives in the solver and is overwritten by the next solve.
    pub fn solve(&mut self, qp: &OcpQp) -> Result<&QpSolution, QpError> {
        let start = Instant::now();
        qp.validate()?;
        if qp.dims() != self.dims {
            return Err(QpError::Structure(
                "the QP's structure differs from the one the solver was built for".into(),
            ));
        }
        self.refine_steps = 0;
        self.reg_pivots = 0;
        self.best_merit = f64::INFINITY;
        let status = match Layout::build(qp, self.settings.constant_row_tol) {
            Err(_) => {
                self.solution.info = Default::default();
                QpStatus::PrimalInfeasible
            }
            Ok(layout) => {
                if !layout.same_sizes(&self.layout) {
                    self.allocate(qp, layout);
                } else {
                    self.layout = layout;
                }
                self.load(qp);
                self.run(qp)
            }
        };
        self.extract(qp, status);
        self.solution.info.solve_time = start.elapsed();
        self.solution.info.refinement_steps = self.refine_steps;
        self.solution.info.regularized_pivots = self.reg_pivots;
        Ok(&self.solution)
    }

    /// Copy the problem data into z-form matrices.
    fn load(&mut self, qp: &OcpQp) {
        let delta = self.settings.eq_reg;
        self.riccati.load(qp);
        for (k, (w, lay)) in self.ws.iter_mut().zip(&self.layout.stages).enumerate() {
            let st = &qp.stages[k];
            let (nx, nu) = (w.nx, w.nu);
            w.h.view_mut((0, 0), (nx, nx)).copy_from(&st.q);
            w.h.view_mut((nx, 0), (nu, nx)).copy_from(&st.s);
            w.h.view_mut((0, nx), (nx, nu)).copy_from(&st.s.transpose());
            w.h.view_mut((nx, nx), (nu, nu)).copy_from(&st.r);
            w.h_diag.copy_from(&w.h.diagonal());
            w.h_is_diag =
                w.h.column_iter()
                    .enumerate()
                    .all(|(j, c)| c.iter().enumerate().all(|(i, v)| i == j || *v == 0.0));
            w.g.rows_mut(0, nx).copy_from(&st.qv);
            w.g.rows_mut(nx, nu).copy_from(&st.rv);
            w.gmat.columns_mut(0, nx).copy_from(&st.ineq.gx);
            w.gmat.columns_mut(nx, nu).copy_from(&st.ineq.gu);
            for (j, &i) in lay.eq_rows.iter().enumerate() {
                w.ceq.view_mut((j, 0), (1, nx)).copy_from(&st.eq.cx.row(i));
                w.ceq.view_mut((j, nx), (1, nu)).copy_from(&st.eq.cu.row(i));
                w.erhs[j] = st.eq.rhs[i];
            }
            for (j, &c) in lay.cones.iter().enumerate() {
                let cone = &st.cones[c];
                let (o, m) = (lay.cone_offsets[j], cone.dim());
                w.tc.view_mut((o, 0), (m, nx)).copy_from(&cone.tx);
                w.tc.view_mut((o, nx), (m, nu)).copy_from(&cone.tu);
                w.tct.rows_mut(o, m).copy_from(&cone.t);
            }
            support(&w.gmat, &mut w.g_cols);
            support(&w.tc, &mut w.tc_cols);
            w.gsc.fill(0.0);
            w.tsc.fill(0.0);
            let hp = &mut self.hpen[k];
            hp.copy_from(&w.h);
            dense::gemm(
                1.0 / delta,
                dense::whole(&w.ceq),
                Op::T,
                dense::whole(&w.ceq),
                Op::N,
                1.0,
                dense::whole_mut(hp),
            );
        }
    }

    fn n_stages(&self) -> usize {
        self.ws.len()
    }

    /// Compute the residuals of the current iterate (and the pieces of the infeasibility test).
    fn residuals(&mut self, qp: &OcpQp) -> Residuals {
        super::simd::wide(|| self.residuals_body(qp))
    }

    /// Body of [`Self::residuals`], inlined into its AVX2 copy.
    #[inline(always)]
    fn residuals_body(&mut self, qp: &OcpQp) -> Residuals {
        let n = self.n_stages();
        let mut r = Residuals::default();
        let mut znorm = 0.0_f64;
        let mut snorm = 0.0_f64;
        let mut dual_norm = 0.0_f64;
        let mut farkas_value = 0.0;
        let mut farkas_res = 0.0_f64;
        for k in 0..n {
            let (head, tail) = self.ws.split_at_mut(k + 1);
            let w = &mut head[k];
            let lay = &self.layout.stages[k];
            let (nx, nu) = (w.nx, w.nu);
            // Cost gradient and objective.
            w.grad.copy_from(&w.g);
            hess_gemv(&w.h, &w.h_diag, w.h_is_diag, 1.0, &w.z, 1.0, &mut w.grad);
            r.objective += 0.5 * (w.grad.dot(&w.z) + w.g.dot(&w.z));
            let mut hz_norm = 0.0_f64;
            for i in 0..nx + nu {
                hz_norm = hz_norm.max((w.grad[i] - w.g[i]).abs());
            }
            r.scale_d = r.scale_d.max(hz_norm).max(w.g.amax());
            // T z + t − s.
            apply_t(&tmaps!(w), &mut w.gz, lay, &w.z, &mut w.rio, &mut w.ric);
            for (i, b) in lay.box_rows.iter().enumerate() {
                w.rio[i] += b.t;
            }
            let nb = lay.box_rows.len();
            for (i, l) in lay.lin_rows.iter().enumerate() {
                w.rio[nb + i] += l.t;
            }
            w.ric += &w.tct;
            // Farkas: −λᵀ(Tz + t) with Tz + t still in rio/ric.
            farkas_value -= w.lo.dot(&w.rio) + w.lc.dot(&w.ric);
            w.rio -= &w.so;
            w.ric -= &w.sc;
            // Lagrangian gradient: grad + Jᵀ(π, y) − Tᵀλ.
            w.rd.fill(0.0);
            add_t_transpose(&tmaps!(w), &mut w.coef, lay, -1.0, &w.lo, &w.lc, &mut w.rd);
            let zs = if k == 0 { nx } else { 0 };
            r.scale_d = r.scale_d.max(w.rd.rows(zs, nx + nu - zs).amax());
            if !w.y.is_empty() {
                w.rd.gemv_tr(1.0, &w.ceq, &w.y, 1.0);
            }
            if k > 0 {
                let mut rx = w.rd.rows_mut(0, nx);
                rx -= &w.pi;
            }
            if let Some(next) = tail.first() {
                let d = qp.stages[k].dynamics.as_ref().expect("validated");
                let ab = self.riccati.pattern(k);
                let (rx, ru) = w.rd.as_mut_slice().split_at_mut(nx);
                ab.gemv_tr(nu, 1.0, next.pi.as_slice(), rx);
                ab.gemv_tr(0, 1.0, next.pi.as_slice(), ru);
                let nx1 = next.nx;
                w.rdyn.copy_from(&d.c);
                let (zx, zu) = w.z.as_slice().split_at(nx);
                ab.gemv(nu, 1.0, zx, w.rdyn.as_mut_slice());
                ab.gemv(0, 1.0, zu, w.rdyn.as_mut_slice());
                w.rdyn -= &next.z.rows(0, nx1);
                farkas_value += next.pi.dot(&w.rdyn);
                dual_norm = dual_norm.max(next.pi.amax());
            }
            if k == 0 {
                w.rd.rows_mut(0, nx).fill(0.0);
            }
            // rd now holds Jᵀ(π,y) − Tᵀλ (the Farkas residual); −zᵀ(that) enters the value.
            let zstart = if k == 0 { nx } else { 0 };
            for i in zstart..nx + nu {
                farkas_value -= w.z[i] * w.rd[i];
                farkas_res = farkas_res.max(w.rd[i].abs());
            }
            for i in zstart..nx + nu {
                w.rd[i] += w.grad[i];
            }
            // Equalities.
            if !w.y.is_empty() {
                w.req.copy_from(&w.erhs);
                w.req.gemv(1.0, &w.ceq, &w.z, -1.0);
                farkas_value += w.y.dot(&w.req);
            }
            dual_norm = dual_norm.max(w.y.amax()).max(w.lo.amax()).max(w.lc.amax());
            r.primal = r
                .primal
                .max(w.rdyn.amax())
                .max(w.req.amax())
                .max(w.rio.amax())
                .max(w.ric.amax());
            r.dual = r.dual.max(w.rd.amax());
            r.gap += w.so.dot(&w.lo) + w.sc.dot(&w.lc);
            for i in zstart..nx + nu {
                znorm = znorm.max(w.z[i].abs());
            }
            snorm = snorm.max(w.so.amax()).max(w.sc.amax());
        }
        r.scale_p = 1.0_f64.max(znorm).max(snorm);
        r.scale_d = r.scale_d.max(1.0);
        r.dual_norm = dual_norm;
        if dual_norm > 0.0 {
            r.farkas_residual = farkas_res / dual_norm;
            r.farkas_value = farkas_value / dual_norm;
        }
        r
    }

    /// NT scaling of the current iterate; false if a cone point left the interior.
    fn scaling(&mut self) -> bool {
        for (k, w) in self.ws.iter_mut().enumerate() {
            let lay = &self.layout.stages[k];
            if w.so
                .iter()
                .chain(w.lo.iter())
                .any(|v| v.is_nan() || *v <= 0.0)
            {
                return false;
            }
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                let (s, l) = (&w.sc.as_slice()[o..o + m], &w.lc.as_slice()[o..o + m]);
                let v = &mut w.v.as_mut_slice()[o..o + m];
                match cones::nt_scaling(s, l, v) {
                    Some(beta) => w.beta[j] = beta,
                    None => return false,
                }
                let v = &w.v.as_slice()[o..o + m];
                cones::apply_w(w.beta[j], v, l, &mut w.nuc.as_mut_slice()[o..o + m]);
            }
        }
        true
    }

    /// One solve with the regularised factorisation: `out = K_reg⁻¹ rhs`, `out` being `dir`
    /// or (`to_cor`) `cor`.
    fn solve_reg(&mut self, to_cor: bool) {
        super::simd::wide(|| self.solve_reg_body(to_cor))
    }

    /// Body of [`Self::solve_reg`], inlined into its AVX2 copy.
    #[inline(always)]
    fn solve_reg_body(&mut self, to_cor: bool) {
        let delta = self.settings.eq_reg;
        let n = self.n_stages();
        let b = &self.rhs;
        for k in 0..n {
            let w = &self.ws[k];
            let rho = &mut self.rho[k];
            rho.copy_from(&b.z[k]);
            if !b.y[k].is_empty() {
                rho.gemv_tr(1.0 / delta, &w.ceq, &b.y[k], 1.0);
            }
            rho.neg_mut();
            self.dvec[k].copy_from(&b.p[k]);
            self.dvec[k].neg_mut();
        }
        let out = if to_cor { &mut self.cor } else { &mut self.dir };
        self.riccati
            .solve(&mut self.rho, &self.dvec, &mut out.z, &mut out.p);
        for k in 0..n {
            if !out.y[k].is_empty() {
                out.y[k].copy_from(&b.y[k]);
                out.y[k].gemv(1.0 / delta, &self.ws[k].ceq, &out.z[k], -1.0 / delta);
            }
        }
    }

    /// `err = rhs − K dir` for the exact reduced system of the starting point (`W = I`, so
    /// the stage matrix is `H + TᵀT`, applied factor by factor: the factored matrix
    /// also holds the penalty); returns `‖err‖∞`.
    fn kkt_residual(&mut self) -> f64 {
        let n = self.n_stages();
        let (d, b, e) = (&self.dir, &self.rhs, &mut self.err);
        for k in 0..n {
            let (head, tail) = self.ws.split_at_mut(k + 1);
            let w = &mut head[k];
            let lay = &self.layout.stages[k];
            let (nx, nu) = (w.nx, w.nu);
            let e1 = &mut e.z[k];
            e1.copy_from(&b.z[k]);
            hess_gemv(&w.h, &w.h_diag, w.h_is_diag, -1.0, &d.z[k], 1.0, e1);
            // TᵀT Δz, with the correction buffers (unused outside the Newton refinement) as
            // scratch.
            apply_t(&tmaps!(w), &mut w.gz, lay, &d.z[k], &mut w.cso, &mut w.csc);
            add_t_transpose(&tmaps!(w), &mut w.coef, lay, -1.0, &w.cso, &w.csc, e1);
            if !d.y[k].is_empty() {
                e1.gemv_tr(-1.0, &w.ceq, &d.y[k], 1.0);
            }
            if k > 0 {
                let mut ex = e1.rows_mut(0, nx);
                ex += &d.p[k];
            }
            if k + 1 < n {
                let ab = self.riccati.pattern(k);
                let (ex, eu) = e1.as_mut_slice().split_at_mut(nx);
                ab.gemv_tr(nu, -1.0, d.p[k + 1].as_slice(), ex);
                ab.gemv_tr(0, -1.0, d.p[k + 1].as_slice(), eu);
                let e2 = &mut e.p[k];
                e2.copy_from(&b.p[k]);
                let (zx, zu) = d.z[k].as_slice().split_at(nx);
                ab.gemv(nu, -1.0, zx, e2.as_mut_slice());
                ab.gemv(0, -1.0, zu, e2.as_mut_slice());
                let nx1 = tail[0].nx;
                *e2 += &d.z[k + 1].rows(0, nx1);
            }
            if k == 0 {
                e1.rows_mut(0, nx).fill(0.0);
            }
            if !d.y[k].is_empty() {
                e.y[k].copy_from(&b.y[k]);
                e.y[k].gemv(-1.0, &w.ceq, &d.z[k], 1.0);
            }
        }
        e.amax()
    }

    /// Solve the reduced KKT system for `rhs` into `dir`, with iterative refinement down to
    /// `max(abstol + reltol‖b‖, inexact)`: `inexact` lets early iterations, whose own
    /// residuals are large, skip refinement (an inexact Newton step; the error only feeds
    /// into the next iteration's residuals, which refinement then drives down).
    fn solve_kkt(&mut self, inexact: f64) {
        self.solve_reg(false);
        let bnorm = self.rhs.amax();
        let tol = (self.settings.refine_abstol + self.settings.refine_reltol * bnorm).max(inexact);
        let mut enorm = self.kkt_residual();
        let e0 = enorm;
        for _ in 0..self.settings.refine_max_iter {
            if enorm.is_nan() || enorm <= tol {
                break;
            }
            std::mem::swap(&mut self.rhs, &mut self.err);
            self.solve_reg(true);
            std::mem::swap(&mut self.rhs, &mut self.err);
            if !self.cor.is_finite() {
                // An overflowing correction cannot be undone once added (∞ − ∞).
                break;
            }
            // Tentatively apply the correction; keep it only if it reduces the residual.
            self.dir.add(&self.cor);
            let new = self.kkt_residual();
            self.refine_steps += 1;
            if new.is_nan() || new >= enorm {
                // Undo.
                for (a, c) in self.dir.z.iter_mut().zip(&self.cor.z) {
                    *a -= c;
                }
                for (a, c) in self.dir.p.iter_mut().zip(&self.cor.p) {
                    *a -= c;
                }
                for (a, c) in self.dir.y.iter_mut().zip(&self.cor.y) {
                    *a -= c;
                }
                break;
            }
            let ratio = enorm / new;
            enorm = new;
            if ratio < self.settings.refine_stop_ratio {
                break;
            }
        }
        if self.settings.verbose {
            eprintln!("    kkt |b| {bnorm:.2e} residual {e0:.2e} -> {enorm:.2e}");
        }
    }

    /// Fill the full-system right-hand side `q` into the `err` buffers from the iterate:
    /// `q1 = −r_d`, `q2 = −(r_dyn, r_eq)`, `q3 = −r_i`, `q4 = (rco, dc)`.
    fn primary_q(&mut self) {
        for (k, w) in self.ws.iter_mut().enumerate() {
            self.err.z[k].copy_from(&w.rd);
            self.err.z[k].neg_mut();
            self.err.p[k].copy_from(&w.rdyn);
            self.err.p[k].neg_mut();
            self.err.y[k].copy_from(&w.req);
            self.err.y[k].neg_mut();
            w.e3o.copy_from(&w.rio);
            w.e3o.neg_mut();
            w.e3c.copy_from(&w.ric);
            w.e3c.neg_mut();
            w.e4o.copy_from(&w.rco);
            w.e4c.copy_from(&w.dc);
        }
    }

    /// Reduce the full system with right-hand side `q` (in `err`, `e3*`, `e4*`) to the
    /// Riccati form in `rhs`: `b1 = q1 + Tᵀψ`, `ψ_o = (q4 + λ q3)/s`, `ψ_c = W⁻¹(q4 + W⁻¹q3)`.
    fn reduce(&mut self) {
        super::simd::wide(|| self.reduce_body())
    }

    /// Body of [`Self::reduce`], inlined into its AVX2 copy.
    #[inline(always)]
    fn reduce_body(&mut self) {
        for (k, w) in self.ws.iter_mut().enumerate() {
            let lay = &self.layout.stages[k];
            for i in 0..w.so.len() {
                w.corr_tmp_o(i);
            }
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                let vj = &w.v.as_slice()[o..o + m];
                let t1 = &mut w.tmp1.as_mut_slice()[o..o + m];
                cones::apply_winv(w.beta[j], vj, &w.e3c.as_slice()[o..o + m], t1);
                for (a, d) in t1.iter_mut().zip(&w.e4c.as_slice()[o..o + m]) {
                    *a += d;
                }
                cones::apply_winv(w.beta[j], vj, t1, &mut w.psi_c.as_mut_slice()[o..o + m]);
            }
            let b1 = &mut self.rhs.z[k];
            b1.copy_from(&self.err.z[k]);
            add_t_transpose(&tmaps!(w), &mut w.coef, lay, 1.0, &w.psi_o, &w.psi_c, b1);
            if k == 0 {
                b1.rows_mut(0, w.nx).fill(0.0);
            }
            self.rhs.p[k].copy_from(&self.err.p[k]);
            self.rhs.y[k].copy_from(&self.err.y[k]);
        }
    }

    /// From `Δz` (of `dir`, or `cor` with `to_cor`) and `q3`, `q4`: `Δs = TΔz − q3`,
    /// `Δλ_o = (q4 − λΔs)/s`, `Δλ_c = W⁻¹(q4 − W⁻¹Δs)`.
    fn expand(&mut self, to_cor: bool) {
        super::simd::wide(|| self.expand_body(to_cor))
    }

    /// Body of [`Self::expand`], inlined into its AVX2 copy.
    #[inline(always)]
    fn expand_body(&mut self, to_cor: bool) {
        for (k, w) in self.ws.iter_mut().enumerate() {
            let lay = &self.layout.stages[k];
            let dz = if to_cor {
                &self.cor.z[k]
            } else {
                &self.dir.z[k]
            };
            let (ds, dl, dsc, dlc) = if to_cor {
                (&mut w.cso, &mut w.clo, &mut w.csc, &mut w.clc)
            } else {
                (&mut w.dso, &mut w.dlo, &mut w.dsc, &mut w.dlc)
            };
            apply_t(&tmaps!(w), &mut w.gz, lay, dz, ds, dsc);
            *ds -= &w.e3o;
            *dsc -= &w.e3c;
            for i in 0..w.so.len() {
                dl[i] = (w.e4o[i] - w.lo[i] * ds[i]) / w.so[i];
            }
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                let vj = &w.v.as_slice()[o..o + m];
                let t1 = &mut w.tmp1.as_mut_slice()[o..o + m];
                cones::apply_winv(w.beta[j], vj, &dsc.as_slice()[o..o + m], t1);
                for (a, d) in t1.iter_mut().zip(&w.e4c.as_slice()[o..o + m]) {
                    *a = d - *a;
                }
                cones::apply_winv(w.beta[j], vj, t1, &mut dlc.as_mut_slice()[o..o + m]);
            }
        }
    }

    /// Residual of the full (unreduced) Newton system at the current direction, written as
    /// the new right-hand side `q` into `err`, `e3*`, `e4*`; returns its ∞-norm.
    fn full_residual(&mut self) -> f64 {
        super::simd::wide(|| self.full_residual_body())
    }

    /// Body of [`Self::full_residual`], inlined into its AVX2 copy.
    #[inline(always)]
    fn full_residual_body(&mut self) -> f64 {
        let n = self.n_stages();
        let mut norm = 0.0_f64;
        for k in 0..n {
            let (head, tail) = self.ws.split_at_mut(k + 1);
            let w = &mut head[k];
            let lay = &self.layout.stages[k];
            let (nx, nu) = (w.nx, w.nu);
            let d = &self.dir;
            // (1) −r_d − (HΔz + JᵀΔ(π,y) − TᵀΔλ)
            let e1 = &mut self.err.z[k];
            e1.copy_from(&w.rd);
            e1.neg_mut();
            hess_gemv(&w.h, &w.h_diag, w.h_is_diag, -1.0, &d.z[k], 1.0, e1);
            if !d.y[k].is_empty() {
                e1.gemv_tr(-1.0, &w.ceq, &d.y[k], 1.0);
            }
            add_t_transpose(&tmaps!(w), &mut w.coef, lay, 1.0, &w.dlo, &w.dlc, e1);
            if k > 0 {
                let mut ex = e1.rows_mut(0, nx);
                ex += &d.p[k];
            }
            if let Some(next) = tail.first() {
                let ab = self.riccati.pattern(k);
                let (ex, eu) = e1.as_mut_slice().split_at_mut(nx);
                ab.gemv_tr(nu, -1.0, d.p[k + 1].as_slice(), ex);
                ab.gemv_tr(0, -1.0, d.p[k + 1].as_slice(), eu);
                // (2) dynamics rows.
                let e2 = &mut self.err.p[k];
                e2.copy_from(&w.rdyn);
                e2.neg_mut();
                let (zx, zu) = d.z[k].as_slice().split_at(nx);
                ab.gemv(nu, -1.0, zx, e2.as_mut_slice());
                ab.gemv(0, -1.0, zu, e2.as_mut_slice());
                *e2 += &d.z[k + 1].rows(0, next.nx);
                norm = norm.max(e2.amax());
            }
            if k == 0 {
                e1.rows_mut(0, nx).fill(0.0);
            }
            norm = norm.max(e1.amax());
            // (2) equality rows.
            if !d.y[k].is_empty() {
                let e = &mut self.err.y[k];
                e.copy_from(&w.req);
                e.neg_mut();
                e.gemv(-1.0, &w.ceq, &d.z[k], 1.0);
                norm = norm.max(e.amax());
            }
            // (3) −r_i − (TΔz − Δs)
            apply_t(&tmaps!(w), &mut w.gz, lay, &d.z[k], &mut w.e3o, &mut w.e3c);
            for i in 0..w.so.len() {
                w.e3o[i] = -w.rio[i] - w.e3o[i] + w.dso[i];
                // (4) orthant: rco − (λΔs + sΔλ)
                w.e4o[i] = w.rco[i] - (w.lo[i] * w.dso[i] + w.so[i] * w.dlo[i]);
            }
            for i in 0..w.sc.len() {
                w.e3c[i] = -w.ric[i] - w.e3c[i] + w.dsc[i];
            }
            // (4) cones: dc − (W⁻¹Δs + WΔλ)
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                let rg = o..o + m;
                let vj = &w.v.as_slice()[rg.clone()];
                cones::apply_winv(
                    w.beta[j],
                    vj,
                    &w.dsc.as_slice()[rg.clone()],
                    &mut w.tmp1.as_mut_slice()[rg.clone()],
                );
                cones::apply_w(
                    w.beta[j],
                    vj,
                    &w.dlc.as_slice()[rg.clone()],
                    &mut w.tmp2.as_mut_slice()[rg.clone()],
                );
                for i in rg {
                    w.e4c[i] = w.dc[i] - w.tmp1[i] - w.tmp2[i];
                }
            }
            norm = norm
                .max(w.e3o.amax())
                .max(w.e3c.amax())
                .max(w.e4o.amax())
                .max(w.e4c.amax());
        }
        norm
    }

    fn add_correction(&mut self, sign: f64) {
        for (a, c) in self.dir.z.iter_mut().zip(&self.cor.z) {
            a.axpy(sign, c, 1.0);
        }
        for (a, c) in self.dir.p.iter_mut().zip(&self.cor.p) {
            a.axpy(sign, c, 1.0);
        }
        for (a, c) in self.dir.y.iter_mut().zip(&self.cor.y) {
            a.axpy(sign, c, 1.0);
        }
        for w in self.ws.iter_mut() {
            w.dso.axpy(sign, &w.cso, 1.0);
            w.dlo.axpy(sign, &w.clo, 1.0);
            w.dsc.axpy(sign, &w.csc, 1.0);
            w.dlc.axpy(sign, &w.clc, 1.0);
        }
    }

    /// Solve the full Newton system (right-hand side from the iterate and `rco`/`dc`) into
    /// `dir` and the slack/multiplier steps, with iterative refinement on the *full* system:
    /// refining the reduced system alone leaves an error `(λ/s)·ε·|TΔz|` in `Δλ`, which
    /// dominates the dual residual once `λ/s` is large.
    /// Solves the Newton system; returns its relative residual after refinement,
    /// `‖residual‖∞ / max(1, ‖rhs‖∞)`, or 0 when the residual was not evaluated (an inexact
    /// step).
    fn solve_newton(&mut self, inexact: f64) -> f64 {
        self.primary_q();
        let qnorm = self.err.amax().max(
            self.ws
                .iter()
                .map(|w| {
                    w.e3o
                        .amax()
                        .max(w.e3c.amax())
                        .max(w.e4o.amax())
                        .max(w.e4c.amax())
                })
                .fold(0.0, f64::max),
        );
        self.reduce();
        self.solve_reg(false);
        self.expand(false);
        let tol = (self.settings.refine_abstol + self.settings.refine_reltol * qnorm).max(inexact);
        // The regularised solve is accurate to roughly 1e-8 relative on well-posed steps;
        // when the iterate's own residuals are far above that, do not spend a residual
        // evaluation on checking it (an inexact Newton step, corrected by later iterations).
        if inexact >= 1e-6 * qnorm {
            return 0.0;
        }
        let mut enorm = self.full_residual();
        for _ in 0..self.settings.refine_max_iter {
            if enorm.is_nan() || enorm <= tol {
                break;
            }
            self.reduce();
            self.solve_reg(true);
            self.expand(true);
            self.add_correction(1.0);
            self.refine_steps += 1;
            let new = self.full_residual();
            if new.is_nan() || new >= enorm {
                self.add_correction(-1.0);
                break;
            }
            let ratio = enorm / new;
            enorm = new;
            if ratio < self.settings.refine_stop_ratio {
                break;
            }
        }
        if self.settings.verbose {
            eprintln!("    newton |q| {qnorm:.2e} residual -> {enorm:.2e}");
        }
        enorm / qnorm.max(1.0)
    }

    /// Largest step in `[0, cap]` keeping `s + αΔs` and `λ + αΔλ` in their cones.
    fn max_step(&self, cap: f64) -> f64 {
        let mut alpha = cap;
        for (k, w) in self.ws.iter().enumerate() {
            let lay = &self.layout.stages[k];
            for i in 0..w.so.len() {
                if w.dso[i] < 0.0 {
                    alpha = alpha.min(-w.so[i] / w.dso[i]);
                }
                if w.dlo[i] < 0.0 {
                    alpha = alpha.min(-w.lo[i] / w.dlo[i]);
                }
            }
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                let r = o..o + m;
                alpha = cones::max_step(
                    &w.sc.as_slice()[r.clone()],
                    &w.dsc.as_slice()[r.clone()],
                    alpha,
                );
                alpha = cones::max_step(&w.lc.as_slice()[r.clone()], &w.dlc.as_slice()[r], alpha);
            }
        }
        alpha
    }

    /// Whether the current step `Δz` is (to `√tol_infeas`, after normalisation) a certificate
    /// of dual infeasibility: `HΔz = 0`, `JΔz = 0`, `TΔz ∈ K`, `gᵀΔz < 0`. Only steps far
    /// longer than the gradient scale are tested: on an unbounded QP the regularised Newton
    /// step along the recession direction has length ~‖g‖/static_reg.
    fn unbounded_direction(&mut self, qp: &OcpQp, scale_d: f64) -> bool {
        let n = self.n_stages();
        let nd = self.dir.z.iter().map(|v| v.amax()).fold(0.0, f64::max);
        if nd.is_nan() || nd <= 1e3 * scale_d {
            return false;
        }
        let eps = self.settings.tol_infeas.sqrt();
        let (mut gd, mut hd, mut jd, mut td) = (0.0, 0.0_f64, 0.0_f64, 0.0_f64);
        for k in 0..n {
            let (head, tail) = self.ws.split_at_mut(k + 1);
            let w = &mut head[k];
            let lay = &self.layout.stages[k];
            let dz = &self.dir.z[k];
            let (nx, nu) = (w.nx, w.nu);
            let zs = if k == 0 { nx } else { 0 };
            gd += w.g.rows(zs, nx + nu - zs).dot(&dz.rows(zs, nx + nu - zs));
            hess_gemv(&w.h, &w.h_diag, w.h_is_diag, 1.0, dz, 0.0, &mut w.tmp_z);
            hd = hd.max(w.tmp_z.rows(zs, nx + nu - zs).amax());
            if let Some(next) = tail.first() {
                let d = qp.stages[k].dynamics.as_ref().expect("validated");
                let e = &mut w.tmp_x1;
                e.gemv(1.0, &d.a, &dz.rows(0, nx), 0.0);
                e.gemv(1.0, &d.b, &dz.rows(nx, nu), 1.0);
                *e -= &self.dir.z[k + 1].rows(0, next.nx);
                jd = jd.max(e.amax());
            }
            if !w.y.is_empty() {
                w.req_tmp.gemv(1.0, &w.ceq, dz, 0.0);
                jd = jd.max(w.req_tmp.amax());
            }
            apply_t(&tmaps!(w), &mut w.gz, lay, dz, &mut w.e3o, &mut w.e3c);
            td = td.max(-w.e3o.min());
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                td = td.max(-cones::min_eig(&w.e3c.as_slice()[o..o + m]));
            }
        }
        let g = -gd / nd;
        g > 0.0 && hd / nd <= eps * g && jd / nd <= eps * g && td / nd <= eps * g
    }

    fn degree(&self) -> usize {
        self.layout
            .stages
            .iter()
            .map(|l| l.n_orth() + l.cones.len())
            .sum()
    }

    /// CVXOPT's starting point.
    fn initialize(&mut self, qp: &OcpQp) -> bool {
        for (k, w) in self.ws.iter_mut().enumerate() {
            w.z.fill(0.0);
            if k == 0 {
                w.z.rows_mut(0, w.nx).copy_from(&qp.x0);
            }
            w.pi.fill(0.0);
            w.y.fill(0.0);
            w.so.fill(0.0);
            w.sc.fill(0.0);
            w.lo.fill(0.0);
            w.lc.fill(0.0);
        }
        // With s = 0, rio/ric = Tz + t; then λ = −(Tz + t) makes r_d the gradient of
        // ½zᵀHz + gᵀz + ½‖Tz + t‖², whose minimiser over the equalities is the starting point.
        self.residuals(qp);
        for w in self.ws.iter_mut() {
            w.lo.copy_from(&w.rio);
            w.lo.neg_mut();
            w.lc.copy_from(&w.ric);
            w.lc.neg_mut();
        }
        self.residuals(qp);
        if !self.assemble_and_factor(true) {
            return false;
        }
        // b1 = −r_d exactly (no ψ terms): build it directly.
        for (k, w) in self.ws.iter().enumerate() {
            self.rhs.z[k].copy_from(&w.rd);
            self.rhs.z[k].neg_mut();
            if k == 0 {
                self.rhs.z[k].rows_mut(0, w.nx).fill(0.0);
            }
            self.rhs.p[k].copy_from(&w.rdyn);
            self.rhs.p[k].neg_mut();
            self.rhs.y[k].copy_from(&w.req);
            self.rhs.y[k].neg_mut();
        }
        self.solve_kkt(0.0);
        for (k, w) in self.ws.iter_mut().enumerate() {
            w.z += &self.dir.z[k];
            w.pi.copy_from(&self.dir.p[k]);
            w.y.copy_from(&self.dir.y[k]);
            w.so.fill(0.0);
            w.sc.fill(0.0);
            w.lo.fill(0.0);
            w.lc.fill(0.0);
        }
        // ŝ = Tz + t (residuals with s = 0 put it in rio/ric).
        self.residuals(qp);
        let mut min_s = f64::INFINITY;
        let mut min_l = f64::INFINITY;
        for (k, w) in self.ws.iter().enumerate() {
            let lay = &self.layout.stages[k];
            for v in w.rio.iter() {
                min_s = min_s.min(*v);
                min_l = min_l.min(-*v);
            }
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                let sl = &w.ric.as_slice()[o..o + m];
                min_s = min_s.min(cones::min_eig(sl));
                let tail = sl[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
                min_l = min_l.min(-sl[0] - tail);
            }
        }
        let shift_s = (1.0 - min_s).max(0.0);
        let shift_l = (1.0 - min_l).max(0.0);
        for (k, w) in self.ws.iter_mut().enumerate() {
            let lay = &self.layout.stages[k];
            for i in 0..w.so.len() {
                w.so[i] = w.rio[i] + shift_s;
                w.lo[i] = -w.rio[i] + shift_l;
            }
            w.sc.copy_from(&w.ric);
            w.lc.copy_from(&w.ric);
            w.lc.neg_mut();
            for &o in &lay.cone_offsets[..lay.cones.len()] {
                w.sc[o] += shift_s;
                w.lc[o] += shift_l;
            }
        }
        true
    }

    /// Assemble the stage matrices and factor them. When rounding makes a factorisation break
    /// down (stage matrices mixing barrier and penalty weights near 1e10 with input curvatures
    /// near 1e-5 lose every digit of a small pivot; a negative pivot regularised to `δ` then
    /// amplifies the rest of its column until it overflows), the matrices are assembled again
    /// with a static regularisation [`FACTOR_REG_GROWTH`] times larger, up to
    /// [`FACTOR_RETRIES`] times. Iterative refinement works against the unregularised system,
    /// so the larger shift costs refinement steps, not accuracy.
    fn assemble_and_factor(&mut self, identity: bool) -> bool {
        self.factor_from(identity, 1.0).is_some()
    }

    /// [`Self::assemble_and_factor`] starting from regularisation `boost` (× the static
    /// regularisation); the boost that worked.
    fn factor_from(&mut self, identity: bool, mut boost: f64) -> Option<f64> {
        while boost <= FACTOR_REG_GROWTH.powi(FACTOR_RETRIES as i32) {
            if self.factor(identity, boost) {
                return Some(boost);
            }
            boost *= FACTOR_REG_GROWTH;
        }
        None
    }

    /// Whether the search direction (and its slack and multiplier parts) is finite.
    fn direction_finite(&self) -> bool {
        self.dir.is_finite()
            && self.ws.iter().all(|w| {
                [&w.dso, &w.dlo, &w.dsc, &w.dlc]
                    .iter()
                    .all(|v| v.iter().all(|x| x.is_finite()))
            })
    }

    /// Assemble (see [`assemble_stage`]) and factor the stage matrices.
    fn factor(&mut self, identity: bool, boost: f64) -> bool {
        let reg = Regularization {
            static_reg: self.settings.static_reg * boost,
            dyn_eps: self.settings.dyn_reg_eps,
            dyn_delta: self.settings.dyn_reg_delta,
        };
        let (ws, layout, hpen) = (&mut self.ws, &self.layout, &self.hpen);
        let ric = &mut self.riccati;
        let rep = super::simd::wide(|| {
            ric.factor(reg, |k, hw| {
                assemble_stage(&mut ws[k], &layout.stages[k], &hpen[k], identity, hw)
            })
        });
        self.reg_pivots += rep.regularized_pivots + rep.regularized_value_pivots;
        !rep.non_finite
    }

    fn finite(&self) -> bool {
        self.ws.iter().all(|w| {
            [&w.z, &w.pi, &w.y, &w.so, &w.lo, &w.sc, &w.lc]
                .iter()
                .all(|v| v.iter().all(|x| x.is_finite()))
        })
    }

    fn save_best(&mut self) {
        for w in self.ws.iter_mut() {
            let [bz, bpi, by, bso, blo, bsc, blc] = &mut w.best;
            bz.copy_from(&w.z);
            bpi.copy_from(&w.pi);
            by.copy_from(&w.y);
            bso.copy_from(&w.so);
            blo.copy_from(&w.lo);
            bsc.copy_from(&w.sc);
            blc.copy_from(&w.lc);
        }
    }

    fn restore_best(&mut self) {
        for w in self.ws.iter_mut() {
            let [bz, bpi, by, bso, blo, bsc, blc] = &w.best;
            w.z.copy_from(bz);
            w.pi.copy_from(bpi);
            w.y.copy_from(by);
            w.so.copy_from(bso);
            w.lo.copy_from(blo);
            w.sc.copy_from(bsc);
            w.lc.copy_from(blc);
        }
    }

    fn run(&mut self, qp: &OcpQp) -> QpStatus {
        let status = self.iterate(qp);
        if matches!(status, QpStatus::MaxIterations | QpStatus::NumericalError)
            && self.best_merit.is_finite()
        {
            // Return the best iterate seen, flagged as reduced accuracy if it is close.
            self.restore_best();
            let r = self.residuals(qp);
            self.record(&r);
            if self.best_merit <= 100.0 {
                return QpStatus::AlmostSolved;
            }
        }
        status
    }

    fn record(&mut self, r: &Residuals) {
        self.solution.info.primal_residual = r.primal;
        self.solution.info.dual_residual = r.dual;
        self.solution.info.gap = r.gap;
        self.solution.objective = r.objective;
    }

    fn iterate(&mut self, qp: &OcpQp) -> QpStatus {
        let set = self.settings.clone();
        if !self.initialize(qp) || !self.finite() {
            return QpStatus::NumericalError;
        }
        let degree = self.degree() as f64;
        let mut status = QpStatus::MaxIterations;
        let mut iter = 0;
        let mut lows = std::mem::take(&mut self.lows);
        lows.clear();
        lows.reserve(set.max_iter + 1);
        loop {
            let r = self.residuals(qp);
            self.record(&r);
            self.solution.info.iterations = iter;
            if set.verbose {
                eprintln!(
                    "ipm {iter:3} obj {:+.10e} pres {:.2e} dres {:.2e} gap {:.2e} farkas {:.2e}/{:.2e} |dual| {:.1e} piv {} ref {}",
                    r.objective,
                    r.primal,
                    r.dual,
                    r.gap,
                    r.farkas_value,
                    r.farkas_residual,
                    r.dual_norm,
                    self.reg_pivots,
                    self.refine_steps
                );
            }
            if !(r.primal.is_finite() && r.dual.is_finite() && r.gap.is_finite()) {
                status = QpStatus::NumericalError;
                break;
            }
            let gap_tol = set.tol_gap_abs.max(set.tol_gap_rel * r.objective.abs());
            let merit = (r.primal / (set.tol_feas * r.scale_p))
                .max(r.dual / (set.tol_feas * r.scale_d))
                .max(r.gap / gap_tol);
            if merit <= 1.0 {
                status = QpStatus::Solved;
                break;
            }
            if merit < self.best_merit {
                self.best_merit = merit;
                self.save_best();
            }
            let low = match lows.last() {
                Some(l) => [
                    l[0].min(r.primal),
                    l[1].min(r.dual),
                    l[2].min(r.gap),
                    r.dual_norm,
                ],
                None => [r.primal, r.dual, r.gap, r.dual_norm],
            };
            lows.push(low);
            if lows.len() > set.stall_iter && {
                let before = lows[lows.len() - 1 - set.stall_iter];
                (0..3).all(|i| low[i] > STALL_DECREASE * before[i])
                    && before[3] > 0.0
                    && low[3] >= STALL_DUAL_GROWTH * before[3]
            } {
                if set.verbose {
                    eprintln!(
                        "ipm: residuals and gap not halved in {} iterations, duals growing",
                        set.stall_iter
                    );
                }
                status = QpStatus::PrimalInfeasible;
                break;
            }
            if r.farkas_value > 0.0
                && r.farkas_residual <= set.tol_infeas * r.farkas_value
                && r.dual_norm > 1.0 / set.tol_infeas.sqrt()
            {
                status = QpStatus::PrimalInfeasible;
                break;
            }
            if iter >= set.max_iter {
                break;
            }
            iter += 1;
            if !self.scaling() {
                if set.verbose {
                    eprintln!("ipm: iterate left the cone interior");
                }
                status = QpStatus::NumericalError;
                break;
            }
            // A direction that overflows (a factor that is finite but amplifies through the
            // recursion or refinement) is recomputed with a larger regularisation, as a
            // factorisation breakdown is (see `assemble_and_factor`).
            let mut boost = 1.0;
            let mut ok = false;
            let mut newton_residual = 0.0;
            while let Some(used) = self.factor_from(false, boost) {
                // Predictor.
                for w in self.ws.iter_mut() {
                    for i in 0..w.so.len() {
                        w.rco[i] = -w.so[i] * w.lo[i];
                    }
                    w.dc.copy_from(&w.nuc);
                    w.dc.neg_mut();
                }
                // Newton-system accuracy needed: well below the current residuals.
                let inexact = 1e-3 * r.primal.min(r.dual).min(r.gap);
                // The predictor only sets the centring and the second-order term: no refinement.
                let _ = self.solve_newton(f64::INFINITY);
                let alpha_aff = self.max_step(1.0);
                let mu = if degree > 0.0 { r.gap / degree } else { 0.0 };
                let sigma = (1.0 - alpha_aff).clamp(0.0, 1.0).powi(3);
                // Corrector: r_c = −ν∘ν + σμe − (W⁻¹Δs_a)∘(WΔλ_a).
                for (k, w) in self.ws.iter_mut().enumerate() {
                    let lay = &self.layout.stages[k];
                    for i in 0..w.so.len() {
                        w.rco[i] = -w.so[i] * w.lo[i] + sigma * mu - w.dso[i] * w.dlo[i];
                    }
                    for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                        let m = lay.cone_offsets[j + 1] - o;
                        let rg = o..o + m;
                        let vj = &w.v.as_slice()[rg.clone()];
                        cones::apply_winv(
                            w.beta[j],
                            vj,
                            &w.dsc.as_slice()[rg.clone()],
                            &mut w.tmp1.as_mut_slice()[rg.clone()],
                        );
                        cones::apply_w(
                            w.beta[j],
                            vj,
                            &w.dlc.as_slice()[rg.clone()],
                            &mut w.tmp2.as_mut_slice()[rg.clone()],
                        );
                        let nuj = &w.nuc.as_slice()[rg.clone()];
                        let corr = &mut w.corr_c.as_mut_slice()[rg.clone()];
                        cones::jordan_prod(
                            &w.tmp1.as_slice()[rg.clone()],
                            &w.tmp2.as_slice()[rg.clone()],
                            corr,
                        );
                        let nn = &mut w.tmp1.as_mut_slice()[rg.clone()];
                        cones::jordan_prod(nuj, nuj, nn);
                        for (a, c) in nn.iter_mut().zip(corr.iter()) {
                            *a = -*a - c;
                        }
                        nn[0] += sigma * mu;
                        cones::jordan_div(
                            nuj,
                            &w.tmp1.as_slice()[rg.clone()],
                            &mut w.dc.as_mut_slice()[rg],
                        );
                    }
                }
                newton_residual = self.solve_newton(inexact);
                if self.direction_finite() {
                    ok = true;
                    break;
                }
                boost = used * FACTOR_REG_GROWTH;
            }
            if !ok {
                status = QpStatus::NumericalError;
                break;
            }
            if newton_residual > BROKEN_NEWTON_RESIDUAL {
                // The direction does not solve its Newton system at all (the scaling has
                // blown up: seen with duals of 1e9 on nearly infeasible QPs, the residual
                // then 1e30 times the right-hand side). Every later iteration repeats it
                // with a larger scaling and leaves the iterate where it is, so stop: the
                // best iterate is returned, as after the iteration limit.
                if set.verbose {
                    eprintln!(
                        "ipm: Newton direction broke down (relative residual {newton_residual:.1e})"
                    );
                }
                break;
            }
            if self.unbounded_direction(qp, r.scale_d) {
                status = QpStatus::DualInfeasible;
                break;
            }
            let alpha = (set.step_fraction * self.max_step(1e6)).min(1.0);
            for (k, w) in self.ws.iter_mut().enumerate() {
                w.z.axpy(alpha, &self.dir.z[k], 1.0);
                w.pi.axpy(alpha, &self.dir.p[k], 1.0);
                w.y.axpy(alpha, &self.dir.y[k], 1.0);
                w.so.axpy(alpha, &w.dso, 1.0);
                w.lo.axpy(alpha, &w.dlo, 1.0);
                w.sc.axpy(alpha, &w.dsc, 1.0);
                w.lc.axpy(alpha, &w.dlc, 1.0);
            }
            if !self.finite() {
                status = QpStatus::NumericalError;
                break;
            }
        }
        self.lows = lows;
        status
    }

    fn extract(&mut self, qp: &OcpQp, status: QpStatus) {
        let sol = &mut self.solution;
        sol.status = status;
        let n = qp.stages.len();
        if status == QpStatus::PrimalInfeasible && self.ws.is_empty() {
            return;
        }
        for k in 0..n {
            let w = &self.ws[k];
            sol.x[k].copy_from(&w.z.rows(0, w.nx));
            sol.u[k].copy_from(&w.z.rows(w.nx, w.nu));
            if k + 1 < n {
                sol.costates[k].copy_from(&self.ws[k + 1].pi);
            }
            sol.eq_multipliers[k].fill(0.0);
            if self.layout.stages[k].eq_rows.len() == w.y.len() {
                for (j, &i) in self.layout.stages[k].eq_rows.iter().enumerate() {
                    sol.eq_multipliers[k][i] = w.y[j];
                }
            }
        }
        if status == QpStatus::PrimalInfeasible && sol.info.iterations == 0 {
            // A violated constant row: report x0 and zeros rather than stale values.
            for v in sol
                .x
                .iter_mut()
                .chain(sol.u.iter_mut())
                .chain(sol.costates.iter_mut())
            {
                v.fill(0.0);
            }
            for v in sol.eq_multipliers.iter_mut() {
                v.fill(0.0);
            }
            sol.x[0].copy_from(&qp.x0);
        }
        match status {
            QpStatus::PrimalInfeasible => sol.objective = f64::INFINITY,
            QpStatus::DualInfeasible => sol.objective = f64::NEG_INFINITY,
            _ => {}
        }
    }
}

/// Stage matrix `k`: `H + CᵀC/δ + Tᵀ(WᵀW)⁻¹T` (with `identity`, W = I), written straight
/// into the Riccati factor's storage. Called by the factorisation just before it factors the
/// stage ([`IpmSolver`]'s `factor`), so the stage's storage is still in cache when the factor
/// reads it.
#[inline(always)]
fn assemble_stage(
    w: &mut Ws,
    lay: &super::layout::StageLayout,
    hpen: &DMatrix<f64>,
    identity: bool,
    hw: &mut StageHessian,
) {
    hw.set(hpen);
    let nb = lay.box_rows.len();
    for (i, b) in lay.box_rows.iter().enumerate() {
        let wt = if identity { 1.0 } else { w.lo[i] / w.so[i] };
        hw.add_sym(b.col, b.col, wt);
    }
    if !lay.lin_rows.is_empty() {
        w.coef.fill(0.0);
        for (i, l) in lay.lin_rows.iter().enumerate() {
            let j = nb + i;
            w.coef[l.row] += if identity { 1.0 } else { w.lo[j] / w.so[j] };
        }
        for r in 0..w.gmat.nrows() {
            let sq = w.coef[r].sqrt();
            for &c in &w.g_cols {
                w.gsc[(r, c)] = sq * w.gmat[(r, c)];
            }
        }
        add_gram(hw, &w.gsc, &w.g_cols);
    }
    if w.tc.nrows() > 0 {
        if identity {
            w.tsc.copy_from(&w.tc);
        } else {
            for (j, &o) in lay.cone_offsets[..lay.cones.len()].iter().enumerate() {
                let m = lay.cone_offsets[j + 1] - o;
                let beta = w.beta[j];
                let vj = &w.v.as_slice()[o..o + m];
                let nr = w.tc.nrows();
                let (tcs, tss) = (w.tc.as_slice(), w.tsc.as_mut_slice());
                for &c in &w.tc_cols {
                    let r = c * nr + o..c * nr + o + m;
                    cones::apply_winv(beta, vj, &tcs[r.clone()], &mut tss[r]);
                }
            }
        }
        add_gram(hw, &w.tsc, &w.tc_cols);
    }
}

/// The sparse-by-columns constraint maps of one stage: `gmat` (inequality rows) and `tc`
/// (stacked cone maps) with the columns where each has a nonzero. Products with `T` and `Tᵀ`
/// run over those columns only (a friction cone touches 3 of the ~70 stage entries).
struct TMaps<'a> {
    gmat: &'a DMatrix<f64>,
    g_cols: &'a [usize],
    tc: &'a DMatrix<f64>,
    tc_cols: &'a [usize],
}

/// The [`TMaps`] of a stage workspace, borrowing only its four fields (so that other fields
/// of the workspace can be borrowed mutably alongside).
macro_rules! tmaps {
    ($w:expr) => {
        TMaps {
            gmat: &$w.gmat,
            g_cols: &$w.g_cols,
            tc: &$w.tc,
            tc_cols: &$w.tc_cols,
        }
    };
}
use tmaps;

/// `y ← alpha · h x + beta · y`, over the diagonal only when `h` is diagonal (`is_diag`,
/// with `diag` its diagonal): the segment OCP's Gauss–Newton cost Hessians are, and the dense
/// product would read `nz²` entries for `nz` nonzeros.
#[inline(always)]
fn hess_gemv(
    h: &DMatrix<f64>,
    diag: &DVector<f64>,
    is_diag: bool,
    alpha: f64,
    x: &DVector<f64>,
    beta: f64,
    y: &mut DVector<f64>,
) {
    if !is_diag {
        y.gemv(alpha, h, x, beta);
    } else if beta == 0.0 {
        for ((yi, d), xi) in y.iter_mut().zip(diag.iter()).zip(x.iter()) {
            *yi = alpha * d * xi;
        }
    } else {
        for ((yi, d), xi) in y.iter_mut().zip(diag.iter()).zip(x.iter()) {
            *yi = alpha * d * xi + beta * *yi;
        }
    }
}

/// `out = m z` for `m` zero outside the columns `cols`.
fn gemv_cols(m: &DMatrix<f64>, cols: &[usize], z: &DVector<f64>, out: &mut DVector<f64>) {
    out.fill(0.0);
    let nr = m.nrows();
    let (ms, os) = (m.as_slice(), out.as_mut_slice());
    for &c in cols {
        let zc = z[c];
        if zc != 0.0 {
            for (o, a) in os.iter_mut().zip(&ms[c * nr..(c + 1) * nr]) {
                *o += a * zc;
            }
        }
    }
}

/// `out += alpha · mᵀ v` for `m` zero outside the columns `cols`.
fn gemv_tr_cols(
    alpha: f64,
    m: &DMatrix<f64>,
    cols: &[usize],
    v: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let nr = m.nrows();
    let (ms, vs) = (m.as_slice(), v.as_slice());
    for &c in cols {
        let d: f64 = ms[c * nr..(c + 1) * nr]
            .iter()
            .zip(vs)
            .map(|(a, b)| a * b)
            .sum();
        out[c] += alpha * d;
    }
}

/// `out_o = T_o z` (orthant rows, without offsets), `out_c = T_c z`.
fn apply_t(
    t: &TMaps,
    gz: &mut DVector<f64>,
    lay: &super::layout::StageLayout,
    zv: &DVector<f64>,
    out_o: &mut DVector<f64>,
    out_c: &mut DVector<f64>,
) {
    let nb = lay.box_rows.len();
    for (i, b) in lay.box_rows.iter().enumerate() {
        out_o[i] = b.sign * zv[b.col];
    }
    if !lay.lin_rows.is_empty() {
        gemv_cols(t.gmat, t.g_cols, zv, gz);
        for (i, l) in lay.lin_rows.iter().enumerate() {
            out_o[nb + i] = l.sign * gz[l.row];
        }
    }
    if !out_c.is_empty() {
        gemv_cols(t.tc, t.tc_cols, zv, out_c);
    }
}

/// `out += alpha · Tᵀ [vo; vc]`.
fn add_t_transpose(
    t: &TMaps,
    coef: &mut DVector<f64>,
    lay: &super::layout::StageLayout,
    alpha: f64,
    vo: &DVector<f64>,
    vc: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    let nb = lay.box_rows.len();
    for (i, b) in lay.box_rows.iter().enumerate() {
        out[b.col] += alpha * b.sign * vo[i];
    }
    if !lay.lin_rows.is_empty() {
        coef.fill(0.0);
        for (i, l) in lay.lin_rows.iter().enumerate() {
            coef[l.row] += l.sign * vo[nb + i];
        }
        gemv_tr_cols(alpha, t.gmat, t.g_cols, coef, out);
    }
    if !vc.is_empty() {
        gemv_tr_cols(alpha, t.tc, t.tc_cols, vc, out);
    }
}

/// The columns of `m` with a nonzero entry, into `out` (its capacity is kept).
fn support(m: &DMatrix<f64>, out: &mut Vec<usize>) {
    out.clear();
    let nr = m.nrows();
    let ms = m.as_slice();
    for c in 0..m.ncols() {
        if ms[c * nr..(c + 1) * nr].iter().any(|v| *v != 0.0) {
            out.push(c);
        }
    }
}

/// `hw += mᵀ m`, where `m` is zero outside the columns `cols`: column dots on the support
/// (a friction cone's map touches 3 columns, a collision row the ~24 joint and pose entries).
#[inline(always)]
fn add_gram(hw: &mut StageHessian, m: &DMatrix<f64>, cols: &[usize]) {
    let nr = m.nrows();
    let ms = m.as_slice();
    for (a, &ca) in cols.iter().enumerate() {
        let col_a = &ms[ca * nr..(ca + 1) * nr];
        for &cb in &cols[..=a] {
            let colb = &ms[cb * nr..(cb + 1) * nr];
            let v: f64 = col_a.iter().zip(colb).map(|(x, y)| x * y).sum();
            hw.add_sym(ca, cb, v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_hessian_products_match_the_dense_product() {
        for n in [11, 0, 1] {
            let d = DVector::from_fn(n, |i, _| {
                (i as f64 * 1.7).sin() * 10f64.powi(i as i32 % 7 - 3)
            });
            let h = DMatrix::from_diagonal(&d);
            let x = DVector::from_fn(n, |i, _| (i as f64 * 0.3).cos() * 1e3 - 2.0);
            for (alpha, beta) in [(1.0, 1.0), (-1.0, 1.0), (1.0, 0.0), (0.5, -1.0)] {
                let y0 = DVector::from_fn(n, |i, _| i as f64 / 3.0 - 1.0);
                let mut want = y0.clone();
                want.gemv(alpha, &h, &x, beta);
                let mut got = y0.clone();
                hess_gemv(&h, &d, true, alpha, &x, beta, &mut got);
                for i in 0..n {
                    let scale = (alpha * d[i] * x[i]).abs() + (beta * y0[i]).abs();
                    assert!(
                        (got[i] - want[i]).abs() <= 1e-15 * scale,
                        "alpha {alpha}, beta {beta}, entry {i}: {} vs {}",
                        got[i],
                        want[i]
                    );
                }
                // Not diagonal: the dense product.
                let mut full = h.clone();
                if n > 1 {
                    full[(0, n - 1)] = 2.5;
                    full[(n - 1, 0)] = 2.5;
                }
                let mut want = y0.clone();
                want.gemv(alpha, &full, &x, beta);
                let mut got = y0.clone();
                hess_gemv(&full, &full.diagonal(), false, alpha, &x, beta, &mut got);
                assert_eq!(got, want);
            }
        }
    }
}
