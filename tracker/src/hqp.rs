//! A hierarchy of prioritised tasks solved as cascaded QPs (lexicographic least squares).
//!
//! Level k minimises ‖A_k x − b_k‖² + ‖w_k‖² over its slacks w_k of C_k x ≤ d_k + w_k, subject to
//! everything above it staying optimal: the equality tasks of higher levels are kept by searching
//! only their null space (x = x̄ + Z z, Z updated after each level with equality tasks), and their
//! inequalities are kept as hard constraints relaxed by the optimal slacks found at their level.
//! This is the cascade of Kanoun et al. / de Lasa et al. that the paper's reactive controller uses
//! (refs. 93, 94), in null-space form so each QP is only as large as the freedom that is left.
//!
//! Fast path: when a level's unconstrained minimiser satisfies every inequality in force it is the
//! constrained optimum (the problem is convex), so no QP is solved; otherwise the level's QP goes
//! to the dense dual active-set solver ([`crate::dense_qp`], the default) or to clarabel
//! ([`QpSolver::Clarabel`], the reference). This module is the only one that imports clarabel.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

/// One priority level: equality tasks `A x ≈ b` and inequality tasks `C x ≤ d`. Either may have
/// zero rows.
#[derive(Debug, Clone)]
pub struct Level {
    pub name: &'static str,
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub c: DMatrix<f64>,
    pub d: DVector<f64>,
}

impl Level {
    /// An empty level over `n` variables.
    pub fn new(name: &'static str, n: usize) -> Self {
        Level {
            name,
            a: DMatrix::zeros(0, n),
            b: DVector::zeros(0),
            c: DMatrix::zeros(0, n),
            d: DVector::zeros(0),
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub struct HqpSettings {
    /// Tikhonov damping of a level's QP Hessian, relative to its largest diagonal entry (default
    /// 1e-9): keeps rank-deficient levels strictly convex for the interior-point solver. The
    /// fast path uses the exact minimum-norm least-squares solution instead.
    pub damping: f64,
    /// Eigenvalue threshold, relative to the largest, below which a direction is in a task's
    /// null space (default 1e-9).
    pub rank_tol: f64,
    /// Violation below which an inequality counts as satisfied (default 1e-9).
    pub feas_tol: f64,
    /// clarabel's gap and feasibility tolerances (default 1e-7).
    pub qp_tol: f64,
    /// Which solver a level's QP goes to (default [`QpSolver::Dense`]).
    pub solver: QpSolver,
}

/// The QP solver of the levels that bind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpSolver {
    /// The dense dual active-set solver ([`crate::dense_qp`]): a few rank-one updates per
    /// binding constraint, no fixed per-iteration cost.
    Dense,
    /// Clarabel's interior-point method, on the constraints near activity first (constraint
    /// generation); the reference the dense solver is tested against.
    Clarabel,
}

impl Default for HqpSettings {
    fn default() -> Self {
        HqpSettings {
            damping: 1e-9,
            rank_tol: 1e-9,
            feas_tol: 1e-9,
            qp_tol: 1e-7,
            solver: QpSolver::Dense,
        }
    }
}

/// Why the hierarchy could not be solved.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum HqpError {
    #[error("level \"{level}\": matrix sizes do not match ({detail})")]
    Dimension { level: &'static str, detail: String },
    #[error("level \"{level}\": the QP solver stopped with status {status}")]
    Solver { level: &'static str, status: String },
}

/// The result: the variables, and per level the optimal residual norm and slack norm.
#[derive(Debug, Clone)]
pub struct HqpSolution {
    pub x: DVector<f64>,
    pub residuals: Vec<f64>,
    pub slacks: Vec<f64>,
    /// How many levels needed a QP solve (the rest took the fast path).
    pub qp_solves: usize,
    /// Levels whose QP stalled and were left at the solution of the levels above.
    pub fallbacks: usize,
}

/// Solves the hierarchy over `n` variables.
pub fn solve(levels: &[Level], n: usize, settings: &HqpSettings) -> Result<HqpSolution, HqpError> {
    let mut x = DVector::zeros(n);
    let mut z_basis = DMatrix::identity(n, n);
    let mut hard_c = DMatrix::zeros(0, n);
    let mut hard_d = DVector::zeros(0);
    let mut residuals = Vec::with_capacity(levels.len());
    let mut slacks = Vec::with_capacity(levels.len());
    let mut qp_solves = 0;
    let mut fallbacks = 0;
    for level in levels {
        check(level, n)?;
        let r = z_basis.ncols();
        let az = &level.a * &z_basis;
        let rhs = &level.b - &level.a * &x;
        // The least-squares minimiser (minimum norm) and the task's null space, from one
        // eigendecomposition of the reduced Gram matrix.
        let gram = az.transpose() * &az;
        let grad = az.transpose() * &rhs;
        let (z0, null) = if r == 0 || level.a.nrows() == 0 {
            (DVector::zeros(r), None)
        } else {
            let (z0, null) = pseudo_solve(&gram, &grad, settings.rank_tol);
            (z0, Some(null))
        };
        let (z, w) = if r == 0 {
            (z0, DVector::zeros(level.c.nrows()))
        } else {
            let x0 = &x + &z_basis * &z0;
            let hard_ok = max_violation(&hard_c, &hard_d, &x0) <= settings.feas_tol;
            let soft_ok = max_violation(&level.c, &level.d, &x0) <= settings.feas_tol;
            if hard_ok && soft_ok {
                (z0, DVector::zeros(level.c.nrows()))
            } else {
                qp_solves += 1;
                let mut hess = gram;
                let scale = hess.diagonal().amax().max(1.0);
                for i in 0..r {
                    hess[(i, i)] += settings.damping * scale;
                }
                let solved = match settings.solver {
                    QpSolver::Dense => {
                        solve_dense(level, &hess, &grad, &x, &z_basis, &hard_c, &hard_d)
                    }
                    QpSolver::Clarabel => solve_with_working_set(
                        level, &hess, &grad, &x, &z_basis, &hard_c, &hard_d, &x0, settings,
                    ),
                };
                match solved {
                    Ok(sol) => sol,
                    // The interior-point solver stalled (MaxIterations, InsufficientProgress on
                    // a nearly degenerate level): keep the levels above (z = 0 is feasible, see
                    // below) and give this level its slacks there, rather than failing the
                    // whole control step.
                    Err(HqpError::Solver { .. }) => {
                        fallbacks += 1;
                        let w = if level.c.nrows() > 0 {
                            (&level.c * &x - &level.d).map(|v| v.max(0.0))
                        } else {
                            DVector::zeros(0)
                        };
                        (DVector::zeros(r), w)
                    }
                    Err(e) => return Err(e),
                }
            }
        };
        if r > 0 {
            x += &z_basis * &z;
        }
        residuals.push((&level.a * &x - &level.b).norm());
        slacks.push(w.norm());
        if level.c.nrows() > 0 {
            let relaxed = &level.d + w.map(|v| v.max(0.0) + settings.feas_tol);
            hard_c = stack(&hard_c, &level.c);
            hard_d = concat(&hard_d, &relaxed);
        }
        // The interior-point solution meets the constraints only to the QP tolerance; keep the
        // current x feasible for the levels below (z = 0 must stay admissible), or a lower
        // level can face an empty feasible set and stall.
        if hard_c.nrows() > 0 {
            let at_x = &hard_c * &x;
            for i in 0..hard_d.len() {
                hard_d[i] = hard_d[i].max(at_x[i] + settings.feas_tol);
            }
        }
        if let Some(null) = null {
            z_basis = &z_basis * null;
        }
    }
    Ok(HqpSolution {
        x,
        residuals,
        slacks,
        qp_solves,
        fallbacks,
    })
}

fn check(level: &Level, n: usize) -> Result<(), HqpError> {
    let bad = |detail: String| {
        Err(HqpError::Dimension {
            level: level.name,
            detail,
        })
    };
    if level.a.ncols() != n || level.c.ncols() != n {
        return bad(format!(
            "A has {} and C {} columns, expected {n}",
            level.a.ncols(),
            level.c.ncols()
        ));
    }
    if level.a.nrows() != level.b.len() || level.c.nrows() != level.d.len() {
        return bad(format!(
            "A {}×{} with b of {}, C {}×{} with d of {}",
            level.a.nrows(),
            n,
            level.b.len(),
            level.c.nrows(),
            n,
            level.d.len()
        ));
    }
    Ok(())
}

fn max_violation(c: &DMatrix<f64>, d: &DVector<f64>, x: &DVector<f64>) -> f64 {
    if c.nrows() == 0 {
        return 0.0;
    }
    (c * x - d).max().max(0.0)
}

fn stack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols());
    out.rows_mut(0, a.nrows()).copy_from(a);
    out.rows_mut(a.nrows(), b.nrows()).copy_from(b);
    out
}

fn concat(a: &DVector<f64>, b: &DVector<f64>) -> DVector<f64> {
    let mut out = DVector::zeros(a.len() + b.len());
    out.rows_mut(0, a.len()).copy_from(a);
    out.rows_mut(a.len(), b.len()).copy_from(b);
    out
}

/// Solves the level's QP with only the hard inequalities that are violated or nearly active at
/// the unconstrained minimiser `x0`, then adds any the solution violates and re-solves
/// (constraint generation: the result satisfies them all, so it is the full problem's optimum).
/// Typically one small QP instead of one over every torque limit and cone face.
#[allow(clippy::too_many_arguments)]
fn solve_with_working_set(
    level: &Level,
    hess: &DMatrix<f64>,
    grad: &DVector<f64>,
    x: &DVector<f64>,
    z_basis: &DMatrix<f64>,
    hard_c: &DMatrix<f64>,
    hard_d: &DVector<f64>,
    x0: &DVector<f64>,
    settings: &HqpSettings,
) -> Result<(DVector<f64>, DVector<f64>), HqpError> {
    let nh = hard_c.nrows();
    let at_x0 = if nh > 0 {
        hard_c * x0 - hard_d
    } else {
        DVector::zeros(0)
    };
    // "Nearly active": within a tenth of the row's scale of its bound.
    let mut working: Vec<usize> = (0..nh)
        .filter(|&i| {
            let scale = hard_d[i].abs() + hard_c.row(i).amax() * x0.amax();
            at_x0[i] > -0.1 * scale.max(1e-9)
        })
        .collect();
    let add_tol = 10.0 * settings.qp_tol.max(settings.feas_tol);
    loop {
        let sub_c = DMatrix::from_fn(working.len(), hard_c.ncols(), |i, j| {
            hard_c[(working[i], j)]
        });
        let sub_d = DVector::from_fn(working.len(), |i, _| hard_d[working[i]]);
        let (z, w) = solve_qp(
            level,
            hess,
            grad,
            x,
            z_basis,
            &sub_c,
            &sub_d,
            settings.qp_tol,
        )?;
        if working.len() == nh {
            return Ok((z, w));
        }
        let viol = hard_c * (x + z_basis * &z) - hard_d;
        let added: Vec<usize> = (0..nh)
            .filter(|i| viol[*i] > add_tol && !working.contains(i))
            .collect();
        if added.is_empty() {
            return Ok((z, w));
        }
        working.extend(added);
        working.sort_unstable();
    }
}

/// The minimum-norm solution of `gram z = grad` and an orthonormal basis of `gram`'s null space
/// (eigenvalues at most `rank_tol` × the largest).
fn pseudo_solve(
    gram: &DMatrix<f64>,
    grad: &DVector<f64>,
    rank_tol: f64,
) -> (DVector<f64>, DMatrix<f64>) {
    let eig = gram.clone().symmetric_eigen();
    let top = eig.eigenvalues.amax().max(1e-300);
    let mut z = DVector::zeros(gram.nrows());
    let mut keep = Vec::new();
    for i in 0..eig.eigenvalues.len() {
        let lambda = eig.eigenvalues[i];
        let vi = eig.eigenvectors.column(i);
        if lambda > rank_tol * top {
            z += vi * (vi.dot(grad) / lambda);
        } else {
            keep.push(i);
        }
    }
    let mut null = DMatrix::zeros(gram.nrows(), keep.len());
    for (j, &i) in keep.iter().enumerate() {
        null.set_column(j, &eig.eigenvectors.column(i));
    }
    (z, null)
}

/// The level's QP in (z, w) (see [`level_qp`]) by the dense dual active-set solver, over every
/// hard inequality: the solver only ever touches the ones that bind.
fn solve_dense(
    level: &Level,
    hess: &DMatrix<f64>,
    grad: &DVector<f64>,
    x: &DVector<f64>,
    z_basis: &DMatrix<f64>,
    hard_c: &DMatrix<f64>,
    hard_d: &DVector<f64>,
) -> Result<(DVector<f64>, DVector<f64>), HqpError> {
    let (p, q, a, b) = level_qp(level, hess, grad, x, z_basis, hard_c, hard_d);
    let r = z_basis.ncols();
    let sol = crate::dense_qp::solve(&p, &q, &a, &b, &crate::dense_qp::DenseQpSettings::default())
        .map_err(|e| HqpError::Solver {
            level: level.name,
            status: e.to_string(),
        })?;
    Ok((
        sol.x.rows(0, r).into_owned(),
        sol.x.rows(r, level.c.nrows()).into_owned(),
    ))
}

/// The level's QP in (z, w) as dense data: min ½ vᵀ P v + qᵀ v s.t. A v ≤ b, with
/// P = diag(2H, 2I), q = (−2g, 0), the hard inequalities over z and the level's own with
/// slack w.
fn level_qp(
    level: &Level,
    hess: &DMatrix<f64>,
    grad: &DVector<f64>,
    x: &DVector<f64>,
    z_basis: &DMatrix<f64>,
    hard_c: &DMatrix<f64>,
    hard_d: &DVector<f64>,
) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
    let r = z_basis.ncols();
    let ns = level.c.nrows();
    let nvar = r + ns;
    let mut p = DMatrix::zeros(nvar, nvar);
    p.view_mut((0, 0), (r, r)).copy_from(&(hess * 2.0));
    for i in 0..ns {
        p[(r + i, r + i)] = 2.0;
    }
    let mut q = DVector::zeros(nvar);
    for i in 0..r {
        q[i] = -2.0 * grad[i];
    }
    let nh = hard_c.nrows();
    let mut a = DMatrix::zeros(nh + ns, nvar);
    let mut b = DVector::zeros(nh + ns);
    if nh > 0 {
        a.view_mut((0, 0), (nh, r)).copy_from(&(hard_c * z_basis));
        b.rows_mut(0, nh).copy_from(&(hard_d - hard_c * x));
    }
    if ns > 0 {
        a.view_mut((nh, 0), (ns, r))
            .copy_from(&(&level.c * z_basis));
        for i in 0..ns {
            a[(nh + i, r + i)] = -1.0;
        }
        b.rows_mut(nh, ns).copy_from(&(&level.d - &level.c * x));
    }
    (p, q, a, b)
}

/// Dense upper triangle (or whole matrix) to CSC.
fn csc(m: &DMatrix<f64>, upper_only: bool) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..cols {
        let last = if upper_only { (j + 1).min(rows) } else { rows };
        for i in 0..last {
            let v = m[(i, j)];
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// The level's QP in (z, w): min ½ zᵀ(2H)z − 2gᵀz + ‖w‖², s.t. hard inequalities and the
/// level's own inequalities with slack w.
#[allow(clippy::too_many_arguments)]
fn solve_qp(
    level: &Level,
    hess: &DMatrix<f64>,
    grad: &DVector<f64>,
    x: &DVector<f64>,
    z_basis: &DMatrix<f64>,
    hard_c: &DMatrix<f64>,
    hard_d: &DVector<f64>,
    tol: f64,
) -> Result<(DVector<f64>, DVector<f64>), HqpError> {
    let r = z_basis.ncols();
    let ns = level.c.nrows();
    let nvar = r + ns;
    let mut p = DMatrix::zeros(nvar, nvar);
    p.view_mut((0, 0), (r, r)).copy_from(&(hess * 2.0));
    for i in 0..ns {
        p[(r + i, r + i)] = 2.0;
    }
    let mut q = vec![0.0; nvar];
    for i in 0..r {
        q[i] = -2.0 * grad[i];
    }
    let nh = hard_c.nrows();
    let mut a = DMatrix::zeros(nh + ns, nvar);
    let mut b = vec![0.0; nh + ns];
    if nh > 0 {
        a.view_mut((0, 0), (nh, r)).copy_from(&(hard_c * z_basis));
        let rhs = hard_d - hard_c * x;
        b[..nh].copy_from_slice(rhs.as_slice());
    }
    if ns > 0 {
        a.view_mut((nh, 0), (ns, r))
            .copy_from(&(&level.c * z_basis));
        for i in 0..ns {
            a[(nh + i, r + i)] = -1.0;
        }
        let rhs = &level.d - &level.c * x;
        b[nh..].copy_from_slice(rhs.as_slice());
    }
    let cones = [SupportedConeT::NonnegativeConeT(nh + ns)];
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        tol_feas: tol,
        presolve_enable: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&csc(&p, true), &q, &csc(&a, false), &b, &cones, settings)
        .map_err(|e| HqpError::Solver {
            level: level.name,
            status: format!("{e:?}"),
        })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        s => {
            return Err(HqpError::Solver {
                level: level.name,
                status: format!("{s:?}"),
            });
        }
    }
    let sol = &solver.solution.x;
    Ok((
        DVector::from_column_slice(&sol[..r]),
        DVector::from_column_slice(&sol[r..]),
    ))
}
