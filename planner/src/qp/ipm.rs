//! The structured primal-dual interior-point method.
//!
//! A Mehrotra predictor–corrector IPM (the CVXOPT/`coneqp` family, without homogeneous
//! embedding — as in HPIPM) for the QP of [`OcpQp`](super::OcpQp): inequalities and box bounds
//! are nonnegative-orthant rows, cones use Nesterov–Todd scaling. Each Newton system is reduced
//! to an LQ problem — the scaling `Tᵀ(WᵀW)⁻¹T` folded into the stage Hessians, the stage
//! equalities entered as the penalty `CᵀC/δ` — and solved by the backward Riccati recursion of
//! [`riccati`](super::riccati), followed by iterative refinement against the exact
//! (unregularised, equality-exact) reduced KKT system.
//!
//! Starting point (CVXOPT's): the solution of the QP with the slacks penalised quadratically,
//! shifted into the cone interior.
//!
//! Invariants: every buffer is allocated when the solver is built for a structure; a solve of
//! a QP with the same structure allocates only the output trajectory's reuse (nothing inside
//! the iterations). A solve never panics on a validated QP and never returns NaN as `Solved`.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use super::cones;
use super::layout::Layout;
use super::problem::{OcpQp, StageDims};
use super::riccati::{Regularization, Riccati};
use super::{IpmSettings, QpError, QpSolution, QpStatus};

/// Per-stage data and iterate of the IPM.
struct Ws {
    nx: usize,
    nu: usize,
    // Problem data in z = [x; u] form.
    h: DMatrix<f64>,
    g: DVector<f64>,
    gmat: DMatrix<f64>,
    ceq: DMatrix<f64>,
    erhs: DVector<f64>,
    tc: DMatrix<f64>,
    tct: DVector<f64>,
    // Iterate.
    z: DVector<f64>,
    pi: DVector<f64>,
    y: DVector<f64>,
    so: DVector<f64>,
    lo: DVector<f64>,
    sc: DVector<f64>,
    lc: DVector<f64>,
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
    corr_o: DVector<f64>,
    corr_c: DVector<f64>,
    // Temporaries.
    gz: DVector<f64>,
    coef: DVector<f64>,
    gsc: DMatrix<f64>,
    tsc: DMatrix<f64>,
    tmp1: DVector<f64>,
    tmp2: DVector<f64>,
    psi_c: DVector<f64>,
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
        Sys { z: mk(z), p: mk(p), y: mk(y) }
    }
    fn amax(&self) -> f64 {
        self.z.iter().chain(&self.p).chain(&self.y).map(|v| v.amax()).fold(0.0, f64::max)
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
    hw: Vec<DMatrix<f64>>,
    peq: Vec<DMatrix<f64>>,
    rho: Vec<DVector<f64>>,
    dvec: Vec<DVector<f64>>,
    rhs: Sys,
    dir: Sys,
    err: Sys,
    cor: Sys,
    solution: QpSolution,
    refine_steps: usize,
    reg_pivots: usize,
}

impl IpmSolver {
    /// Build the solver (and all its workspace) for the structure of `qp`.
    pub fn new(qp: &OcpQp, settings: IpmSettings) -> Result<Self, QpError> {
        settings.validate()?;
        qp.validate()?;
        // The layout depends on which constant rows exist; a violated constant row is reported
        // by `solve`, here any layout of the same structure sizes the workspace.
        let layout = Layout::build(qp, f64::INFINITY).expect("infinite tolerance accepts every constant");
        let mut s = IpmSolver {
            settings,
            dims: qp.dims(),
            layout: Layout::default(),
            ws: Vec::new(),
            riccati: Riccati::new(qp),
            hw: Vec::new(),
            peq: Vec::new(),
            rho: Vec::new(),
            dvec: Vec::new(),
            rhs: Sys::new(&[], &[], &[]),
            dir: Sys::new(&[], &[], &[]),
            err: Sys::new(&[], &[], &[]),
            cor: Sys::new(&[], &[], &[]),
            solution: QpSolution::default(),
            refine_steps: 0,
            reg_pivots: 0,
        };
        s.allocate(qp, layout);
        Ok(s)
    }

    /// The settings in use.
    pub fn settings(&self) -> &IpmSettings {
        &self.settings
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
                g: v(nz),
                gmat: DMatrix::zeros(ni, nz),
                ceq: DMatrix::zeros(ne, nz),
                erhs: v(ne),
                tc: DMatrix::zeros(nc, nz),
                tct: v(nc),
                z: v(nz),
                pi: v(nx),
                y: v(ne),
                so: v(no),
                lo: v(no),
                sc: v(nc),
                lc: v(nc),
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
                corr_o: v(no),
                corr_c: v(nc),
                gz: v(ni),
                coef: v(ni),
                gsc: DMatrix::zeros(ni, nz),
                tsc: DMatrix::zeros(nc, nz),
                tmp1: v(nc),
                tmp2: v(nc),
                psi_c: v(nc),
            });
        }
        let nzs: Vec<usize> = ws.iter().map(|w| w.nx + w.nu).collect();
        let nxs: Vec<usize> = ws.iter().map(|w| w.nx).collect();
        let nx1s: Vec<usize> = (0..n).map(|k| nxs.get(k + 1).copied().unwrap_or(0)).collect();
        let nes: Vec<usize> = layout.stages.iter().map(|l| l.eq_rows.len()).collect();
        self.hw = nzs.iter().map(|&m| DMatrix::zeros(m, m)).collect();
        self.peq = nzs.iter().map(|&m| DMatrix::zeros(m, m)).collect();
        self.rho = nzs.iter().map(|&m| DVector::zeros(m)).collect();
        self.dvec = nx1s.iter().map(|&m| DVector::zeros(m)).collect();
        self.rhs = Sys::new(&nzs, &nx1s, &nes);
        self.err = Sys::new(&nzs, &nx1s, &nes);
        self.dir = Sys::new(&nzs, &nxs, &nes);
        self.cor = Sys::new(&nzs, &nxs, &nes);
        self.solution = QpSolution {
            x: nxs.iter().map(|&m| DVector::zeros(m)).collect(),
            u: ws.iter().map(|w| DVector::zeros(w.nu)).collect(),
            costates: nx1s.iter().take(n.saturating_sub(1)).map(|&m| DVector::zeros(m)).collect(),
            eq_multipliers: qp.stages.iter().map(|s| DVector::zeros(s.eq.rhs.len())).collect(),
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
        for (k, (w, lay)) in self.ws.iter_mut().zip(&self.layout.stages).enumerate() {
            let st = &qp.stages[k];
            let (nx, nu) = (w.nx, w.nu);
            w.h.view_mut((0, 0), (nx, nx)).copy_from(&st.q);
            w.h.view_mut((nx, 0), (nu, nx)).copy_from(&st.s);
            w.h.view_mut((0, nx), (nx, nu)).copy_from(&st.s.transpose());
            w.h.view_mut((nx, nx), (nu, nu)).copy_from(&st.r);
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
            let pe = &mut self.peq[k];
            super::dense::gemm(1.0 / delta, &w.ceq, super::dense::Op::T, &w.ceq, super::dense::Op::N, 0.0, pe);
        }
    }

    fn n_stages(&self) -> usize {
        self.ws.len()
    }

    /// `out_o = T_o z` (orthant rows, without offsets) and `out_c = T_c z` for stage `k`,
    /// for a vector `zv` of the stage's z-shape.
    fn apply_t(w: &mut Ws, lay: &super::layout::StageLayout, zv: &DVector<f64>, out_o: &mut DVector<f64>, out_c: &mut DVector<f64>) {
        let nb = lay.box_rows.len();
        for (i, b) in lay.box_rows.iter().enumerate() {
            out_o[i] = b.sign * zv[b.col];
        }
        if !lay.lin_rows.is_empty() {
            w.gz.gemv(1.0, &w.gmat, zv, 0.0);
            for (i, l) in lay.lin_rows.iter().enumerate() {
                out_o[nb + i] = l.sign * w.gz[l.row];
            }
        }
        if out_c.len() > 0 {
            out_c.gemv(1.0, &w.tc, zv, 0.0);
        }
    }

    /// `out += alpha · Tᵀ [vo; vc]`.
    fn add_t_transpose(w: &mut Ws, lay: &super::layout::StageLayout, alpha: f64, vo: &DVector<f64>, vc: &DVector<f64>, out: &mut DVector<f64>) {
        let nb = lay.box_rows.len();
        for (i, b) in lay.box_rows.iter().enumerate() {
            out[b.col] += alpha * b.sign * vo[i];
        }
        if !lay.lin_rows.is_empty() {
            w.coef.fill(0.0);
            for (i, l) in lay.lin_rows.iter().enumerate() {
                w.coef[l.row] += l.sign * vo[nb + i];
            }
            out.gemv_tr(alpha, &w.gmat, &w.coef, 1.0);
        }
        if vc.len() > 0 {
            out.gemv_tr(alpha, &w.tc, vc, 1.0);
        }
    }

    fn residuals(&mut self, qp: &OcpQp) -> Residuals {
        let n = self.n_stages();
        let mut r = Residuals::default();
        let mut znorm = 0.0_f64;
        let mut snorm = 0.0_f64;
        let mut cert_inner = 0.0;
        for k in 0..n {
            let (head, tail) = self.ws.split_at_mut(k + 1);
            let w = &mut head[k];
            let lay = &self.layout.stages[k];
            let (nx, nu) = (w.nx, w.nu);
            // Cost gradient and objective.
            w.grad.copy_from(&w.g);
            w.grad.gemv(1.0, &w.h, &w.z, 1.0);
            r.objective += 0.5 * (w.grad.dot(&w.z) + w.g.dot(&w.z));
            let hz_norm = (&w.grad - &w.g).amax();
            r.scale_d = r.scale_d.max(hz_norm).max(w.g.amax());
            // T z + t − s.
            let (mut ro, mut rc) = (std::mem::take(&mut w.rio), std::mem::take(&mut w.ric));
            let z = w.z.clone_owned_if_needed_placeholder();
            let _ = z;
            Self::apply_t(w, lay, &w.z.clone(), &mut ro, &mut rc);
            w.rio = ro;
            w.ric = rc;
        }
        let _ = (&mut znorm, &mut snorm, &mut cert_inner, qp);
        r
    }
}
