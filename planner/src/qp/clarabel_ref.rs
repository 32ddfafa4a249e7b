//! Clarabel as the reference solver: the same [`OcpQp`] converted to Clarabel's sparse conic
//! form and solved by its general-purpose IPM. The only module that imports clarabel.
//!
//! Conversion (decision vector `[u_0, x_1, u_1, …, x_N]`; `x_0` is data):
//! - `P`: upper triangle of the block-diagonal stage Hessians (stage 0: `R_0` only, its `S_0 x_0`
//!   goes into `q`, and `½x_0ᵀQ_0x_0 + q_0ᵀx_0` is added to the reported objective);
//! - `ZeroCone`: dynamics `x_{k+1} − A_k x_k − B_k u_k = c_k` and the carried equalities;
//! - `NonnegativeCone`: every finite side of the bounds and inequalities;
//! - `SecondOrderCone(m)`: each carried cone, `s = T z + t`.
//!
//! Rows are those of the shared [`layout`](super::layout), so both solvers see one problem.
//! Exact zeros are left out of the sparse matrices (Clarabel's fill then matches the data).

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::layout::Layout;
use super::{OcpQp, QpError, QpInfo, QpSolution, QpStatus};

/// Settings passed on to Clarabel (the rest stay at Clarabel's defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Clarabel `tol_feas`. Default 1e-8.
    pub tol_feas: f64,
    /// Clarabel `tol_gap_abs`. Default 1e-8.
    pub tol_gap_abs: f64,
    /// Clarabel `tol_gap_rel`. Default 1e-8.
    pub tol_gap_rel: f64,
    /// Clarabel `max_iter`. Default 200.
    pub max_iter: u32,
    /// Relative tolerance for constant rows (see [`IpmSettings`](super::IpmSettings)). Default 1e-9.
    pub constant_row_tol: f64,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        ReferenceSettings {
            tol_feas: 1e-8,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            max_iter: 200,
            constant_row_tol: 1e-9,
        }
    }
}

/// The QP in Clarabel's form: `min ½xᵀPx + qᵀx + constant  s.t.  Ax + s = b, s ∈ K`.
pub struct ClarabelForm {
    /// Upper triangle of the cost Hessian.
    pub p: CscMatrix<f64>,
    /// Linear cost.
    pub q: Vec<f64>,
    /// Constraint matrix.
    pub a: CscMatrix<f64>,
    /// Constraint offsets.
    pub b: Vec<f64>,
    /// Cone list.
    pub cones: Vec<SupportedConeT<f64>>,
    /// Objective constant from the fixed `x_0`.
    pub constant: f64,
    /// Offset of each stage's variables (`[x_k; u_k]`, stage 0 only `u_0`).
    offsets: Vec<usize>,
    /// Row of each stage's dynamics block and of its equality block.
    dyn_rows: Vec<usize>,
    eq_rows: Vec<usize>,
    layout: Layout,
}

struct Triplets {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
}

impl Triplets {
    fn push(&mut self, i: usize, j: usize, v: f64) {
        if v != 0.0 {
            self.i.push(i);
            self.j.push(j);
            self.v.push(v);
        }
    }
}

/// Convert `qp`. `Ok(None)`: a constant row is violated, the QP is infeasible as given.
pub fn convert(qp: &OcpQp, constant_row_tol: f64) -> Result<Option<ClarabelForm>, QpError> {
    qp.validate()?;
    let layout = match Layout::build(qp, constant_row_tol) {
        Ok(l) => l,
        Err(_) => return Ok(None),
    };
    let n = qp.stages.len();
    let x0 = &qp.x0;
    let mut offsets = Vec::with_capacity(n);
    let mut nvar = 0;
    for (k, st) in qp.stages.iter().enumerate() {
        offsets.push(nvar);
        nvar += if k == 0 { st.nu() } else { st.nx() + st.nu() };
    }
    // Column of entry c of z_k, None for x_0.
    let col = |k: usize, c: usize| -> Option<usize> {
        let nx = qp.stages[k].nx();
        if k == 0 {
            (c >= nx).then(|| offsets[0] + c - nx)
        } else {
            Some(offsets[k] + c)
        }
    };
    // Cost.
    let mut p = Triplets {
        i: vec![],
        j: vec![],
        v: vec![],
    };
    let mut q = vec![0.0; nvar];
    let mut constant = 0.0;
    for (k, st) in qp.stages.iter().enumerate() {
        let (nx, nu) = (st.nx(), st.nu());
        let h = |a: usize, b: usize| -> f64 {
            match (a < nx, b < nx) {
                (true, true) => st.q[(a, b)],
                (false, true) => st.s[(a - nx, b)],
                (true, false) => st.s[(b - nx, a)],
                (false, false) => st.r[(a - nx, b - nx)],
            }
        };
        for jj in 0..nx + nu {
            for ii in 0..=jj {
                if let (Some(ci), Some(cj)) = (col(k, ii), col(k, jj)) {
                    p.push(ci, cj, h(ii, jj));
                }
            }
            let gj = if jj < nx { st.qv[jj] } else { st.rv[jj - nx] };
            match col(k, jj) {
                Some(cj) => {
                    q[cj] += gj;
                    if k == 0 {
                        // S_0 x_0 term of u_0.
                        for (a, xa) in x0.iter().enumerate() {
                            q[cj] += h(jj, a) * xa;
                        }
                    }
                }
                None => {
                    constant += gj * x0[jj];
                    for (a, xa) in x0.iter().enumerate() {
                        constant += 0.5 * x0[jj] * h(jj, a) * xa;
                    }
                }
            }
        }
    }
    // Constraints: zero cone rows first, then orthant rows, then cones.
    let mut a = Triplets {
        i: vec![],
        j: vec![],
        v: vec![],
    };
    let mut b = Vec::new();
    let mut row = 0;
    let mut dyn_rows = vec![0; n];
    let mut eq_rows = vec![0; n];
    // Adds −coef·z_k to row `row`, returns the constant coef·z_k part from x_0.
    let add_row = |a: &mut Triplets,
                   row: usize,
                   k: usize,
                   coef: &mut dyn FnMut(usize) -> f64,
                   nz: usize|
     -> f64 {
        let mut c0 = 0.0;
        for c in 0..nz {
            let v = coef(c);
            match col(k, c) {
                Some(j) => a.push(row, j, -v),
                None => c0 += v * x0[c],
            }
        }
        c0
    };
    for (k, st) in qp.stages.iter().enumerate() {
        let (nx, nu) = (st.nx(), st.nu());
        dyn_rows[k] = row;
        if let Some(d) = &st.dynamics {
            for i in 0..d.c.len() {
                let mut coef = |c: usize| {
                    if c < nx {
                        d.a[(i, c)]
                    } else {
                        d.b[(i, c - nx)]
                    }
                };
                let c0 = add_row(&mut a, row, k, &mut coef, nx + nu);
                a.push(row, col(k + 1, i).expect("x_{k+1} is a variable"), 1.0);
                b.push(d.c[i] + c0);
                row += 1;
            }
        }
        eq_rows[k] = row;
        for &i in &layout.stages[k].eq_rows {
            let mut coef = |c: usize| {
                if c < nx {
                    -st.eq.cx[(i, c)]
                } else {
                    -st.eq.cu[(i, c - nx)]
                }
            };
            let c0 = add_row(&mut a, row, k, &mut coef, nx + nu);
            b.push(st.eq.rhs[i] + c0);
            row += 1;
        }
    }
    let n_zero = row;
    for (k, st) in qp.stages.iter().enumerate() {
        let (nx, nu) = (st.nx(), st.nu());
        let lay = &layout.stages[k];
        for br in &lay.box_rows {
            let mut coef = |c: usize| if c == br.col { br.sign } else { 0.0 };
            let c0 = add_row(&mut a, row, k, &mut coef, nx + nu);
            b.push(br.t + c0);
            row += 1;
        }
        for lr in &lay.lin_rows {
            let mut coef = |c: usize| {
                lr.sign
                    * if c < nx {
                        st.ineq.gx[(lr.row, c)]
                    } else {
                        st.ineq.gu[(lr.row, c - nx)]
                    }
            };
            let c0 = add_row(&mut a, row, k, &mut coef, nx + nu);
            b.push(lr.t + c0);
            row += 1;
        }
    }
    let n_orth = row - n_zero;
    let mut cones = Vec::new();
    if n_zero > 0 {
        cones.push(SupportedConeT::ZeroConeT(n_zero));
    }
    if n_orth > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(n_orth));
    }
    for (k, st) in qp.stages.iter().enumerate() {
        let (nx, nu) = (st.nx(), st.nu());
        for &j in &layout.stages[k].cones {
            let cone = &st.cones[j];
            for r in 0..cone.dim() {
                let mut coef = |c: usize| {
                    if c < nx {
                        cone.tx[(r, c)]
                    } else {
                        cone.tu[(r, c - nx)]
                    }
                };
                let c0 = add_row(&mut a, row, k, &mut coef, nx + nu);
                b.push(cone.t[r] + c0);
                row += 1;
            }
            cones.push(SupportedConeT::SecondOrderConeT(cone.dim()));
        }
    }
    let p = CscMatrix::new_from_triplets(nvar, nvar, p.i, p.j, p.v);
    let a = CscMatrix::new_from_triplets(row, nvar, a.i, a.j, a.v);
    Ok(Some(ClarabelForm {
        p,
        q,
        a,
        b,
        cones,
        constant,
        offsets,
        dyn_rows,
        eq_rows,
        layout,
    }))
}

/// Solve `qp` with Clarabel.
pub fn solve(qp: &OcpQp, settings: &ReferenceSettings) -> Result<QpSolution, QpError> {
    let start = Instant::now();
    let n = qp.stages.len();
    let mut sol = QpSolution {
        x: qp
            .stages
            .iter()
            .map(|s| nalgebra::DVector::zeros(s.nx()))
            .collect(),
        u: qp
            .stages
            .iter()
            .map(|s| nalgebra::DVector::zeros(s.nu()))
            .collect(),
        costates: qp
            .stages
            .iter()
            .skip(1)
            .map(|s| nalgebra::DVector::zeros(s.nx()))
            .collect(),
        eq_multipliers: qp
            .stages
            .iter()
            .map(|s| nalgebra::DVector::zeros(s.eq.rhs.len()))
            .collect(),
        ..Default::default()
    };
    sol.x[0].copy_from(&qp.x0);
    let Some(form) = convert(qp, settings.constant_row_tol)? else {
        sol.status = QpStatus::PrimalInfeasible;
        sol.objective = f64::INFINITY;
        sol.info.solve_time = start.elapsed();
        return Ok(sol);
    };
    if form.q.is_empty() {
        // No decision variable (N = 0): Clarabel cannot take an empty problem; every row was a
        // constant and has been checked by the layout.
        sol.status = QpStatus::Solved;
        sol.objective = form.constant;
        sol.info.solve_time = start.elapsed();
        return Ok(sol);
    }
    let cs = DefaultSettings {
        verbose: false,
        tol_feas: settings.tol_feas,
        tol_gap_abs: settings.tol_gap_abs,
        tol_gap_rel: settings.tol_gap_rel,
        max_iter: settings.max_iter,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&form.p, &form.q, &form.a, &form.b, &form.cones, cs)
        .map_err(|e| QpError::Clarabel(format!("{e:?}")))?;
    solver.solve();
    let cl = &solver.solution;
    sol.status = match cl.status {
        SolverStatus::Solved => QpStatus::Solved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            QpStatus::PrimalInfeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            QpStatus::DualInfeasible
        }
        SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
        SolverStatus::MaxIterations | SolverStatus::MaxTime => QpStatus::MaxIterations,
        _ => QpStatus::NumericalError,
    };
    for (k, st) in qp.stages.iter().enumerate() {
        let (nx, nu) = (st.nx(), st.nu());
        let o = form.offsets[k];
        if k == 0 {
            sol.u[0].copy_from_slice(&cl.x[o..o + nu]);
        } else {
            sol.x[k].copy_from_slice(&cl.x[o..o + nx]);
            sol.u[k].copy_from_slice(&cl.x[o + nx..o + nx + nu]);
        }
        if k + 1 < n {
            let r = form.dyn_rows[k];
            for i in 0..sol.costates[k].len() {
                sol.costates[k][i] = -cl.z[r + i];
            }
        }
        for (j, &i) in form.layout.stages[k].eq_rows.iter().enumerate() {
            sol.eq_multipliers[k][i] = cl.z[form.eq_rows[k] + j];
        }
    }
    sol.objective = match sol.status {
        QpStatus::PrimalInfeasible => f64::INFINITY,
        QpStatus::DualInfeasible => f64::NEG_INFINITY,
        _ => cl.obj_val + form.constant,
    };
    sol.info = QpInfo {
        iterations: cl.iterations as usize,
        primal_residual: cl.r_prim,
        dual_residual: cl.r_dual,
        gap: {
            let g = (cl.obj_val - cl.obj_val_dual).abs();
            if g.is_finite() { g } else { f64::INFINITY }
        },
        solve_time: start.elapsed(),
        regularized_pivots: 0,
        refinement_steps: 0,
    };
    Ok(sol)
}
