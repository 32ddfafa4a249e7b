//! The stage-wise OCP QP as plain data.
//!
//! Stages `k = 0..=N` carry a state `x_k` (`nx_k`) and, except the terminal stage, an input
//! `u_k` (`nu_k`). With `z_k = [x_k; u_k]`:
//!
//! ```text
//! minimise   Σ_k ½ z_kᵀ [Q Sᵀ; S R] z_k + [q; r]ᵀ z_k
//! subject to x_0 = x0 (given)
//!            x_{k+1} = A_k x_k + B_k u_k + c_k                 (dynamics, k < N)
//!            Cx_k x_k + Cu_k u_k = e_k                          (stage equalities)
//!            lb_k ≤ Gx_k x_k + Gu_k u_k ≤ ub_k                  (linear inequalities)
//!            lb ≤ x_k[i] ≤ ub, lb ≤ u_k[j] ≤ ub                 (box bounds on listed entries)
//!            ‖T_k,j z_k + t_k,j‖ tail ≤ head                    (second-order cones)
//! ```
//!
//! A second-order cone `j` is written as an affine map into the cone:
//! `w = Tx x + Tu u + t`, `w[0] ≥ ‖w[1..]‖₂` — the friction cone `‖(f_x, f_y)‖ ≤ μ f_z` is the
//! map `w = (μ f_z, f_x, f_y)`. Bounds may be infinite (`±f64::INFINITY`) on either side.
//!
//! Invariants: the *structure* (dimensions, row counts, bounded indices, cone sizes) is fixed when
//! the problem is built by [`OcpQp::new`]; values are updated in place. [`OcpQp::validate`] checks
//! every shape and value and names the stage and field of the first problem it finds.

use nalgebra::{DMatrix, DVector};

use super::QpError;

/// The shape of one stage, used to allocate an [`OcpQp`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StageDims {
    /// State dimension `nx_k`.
    pub nx: usize,
    /// Input dimension `nu_k` (must be 0 on the terminal stage).
    pub nu: usize,
    /// Number of equality rows.
    pub n_eq: usize,
    /// Number of (two-sided) linear inequality rows.
    pub n_ineq: usize,
    /// State entries that carry a box bound.
    pub x_bounded: Vec<usize>,
    /// Input entries that carry a box bound.
    pub u_bounded: Vec<usize>,
    /// Dimension of each second-order cone (≥ 1; the first entry is the cone's head).
    pub cones: Vec<usize>,
}

/// `x_{k+1} = a x_k + b u_k + c`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dynamics {
    /// `nx_{k+1} × nx_k`.
    pub a: DMatrix<f64>,
    /// `nx_{k+1} × nu_k`.
    pub b: DMatrix<f64>,
    /// `nx_{k+1}` offset (the defect in an SQP step).
    pub c: DVector<f64>,
}

/// Equality rows `cx x + cu u = rhs`.
#[derive(Clone, Debug, PartialEq)]
pub struct Equalities {
    /// `n_eq × nx`.
    pub cx: DMatrix<f64>,
    /// `n_eq × nu`.
    pub cu: DMatrix<f64>,
    /// `n_eq`.
    pub rhs: DVector<f64>,
}

/// Inequality rows `lb ≤ gx x + gu u ≤ ub`; infinite sides are absent.
#[derive(Clone, Debug, PartialEq)]
pub struct Inequalities {
    /// `n_ineq × nx`.
    pub gx: DMatrix<f64>,
    /// `n_ineq × nu`.
    pub gu: DMatrix<f64>,
    /// `n_ineq`, may hold `-∞`.
    pub lb: DVector<f64>,
    /// `n_ineq`, may hold `+∞`.
    pub ub: DVector<f64>,
}

/// Box bounds `lb[j] ≤ v[idx[j]] ≤ ub[j]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BoxBounds {
    /// Bounded entries (distinct, in range).
    pub idx: Vec<usize>,
    /// Lower bounds, may hold `-∞`.
    pub lb: Vec<f64>,
    /// Upper bounds, may hold `+∞`.
    pub ub: Vec<f64>,
}

/// A second-order cone on an affine map: `w = tx x + tu u + t`, `w[0] ≥ ‖w[1..]‖₂`.
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderCone {
    /// `dim × nx`.
    pub tx: DMatrix<f64>,
    /// `dim × nu`.
    pub tu: DMatrix<f64>,
    /// `dim`.
    pub t: DVector<f64>,
}

impl SecondOrderCone {
    /// Cone dimension (head plus tail).
    pub fn dim(&self) -> usize {
        self.t.len()
    }
}

/// One stage of the QP. See the module documentation for the meaning of each block.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage {
    /// Cost `Q` (`nx × nx`, symmetric).
    pub q: DMatrix<f64>,
    /// Cost cross term `S` (`nu × nx`).
    pub s: DMatrix<f64>,
    /// Cost `R` (`nu × nu`, symmetric).
    pub r: DMatrix<f64>,
    /// Linear cost on `x` (`nx`).
    pub qv: DVector<f64>,
    /// Linear cost on `u` (`nu`).
    pub rv: DVector<f64>,
    /// Dynamics to the next stage; `None` exactly on the terminal stage.
    pub dynamics: Option<Dynamics>,
    /// Equality rows.
    pub eq: Equalities,
    /// Linear inequality rows.
    pub ineq: Inequalities,
    /// Box bounds on state entries.
    pub x_bounds: BoxBounds,
    /// Box bounds on input entries.
    pub u_bounds: BoxBounds,
    /// Second-order cones.
    pub cones: Vec<SecondOrderCone>,
}

impl Stage {
    /// State dimension.
    pub fn nx(&self) -> usize {
        self.q.nrows()
    }
    /// Input dimension.
    pub fn nu(&self) -> usize {
        self.r.nrows()
    }
    /// The structure of this stage.
    pub fn dims(&self) -> StageDims {
        StageDims {
            nx: self.nx(),
            nu: self.nu(),
            n_eq: self.eq.rhs.len(),
            n_ineq: self.ineq.lb.len(),
            x_bounded: self.x_bounds.idx.clone(),
            u_bounded: self.u_bounds.idx.clone(),
            cones: self.cones.iter().map(|c| c.dim()).collect(),
        }
    }
}

/// The whole QP: the fixed initial state and stages `0..=N`.
#[derive(Clone, Debug, PartialEq)]
pub struct OcpQp {
    /// The initial state `x_0` (fixed, not a decision variable).
    pub x0: DVector<f64>,
    /// Stages `0..=N`; the last one is terminal (no input, no dynamics).
    pub stages: Vec<Stage>,
}

fn bounds(idx: &[usize]) -> BoxBounds {
    BoxBounds {
        idx: idx.to_vec(),
        lb: vec![f64::NEG_INFINITY; idx.len()],
        ub: vec![f64::INFINITY; idx.len()],
    }
}

impl OcpQp {
    /// Allocate a QP of the given structure with zero data, unbounded bounds and zero `x0`.
    ///
    /// Fails when the structure is inconsistent (no stage, inputs on the terminal stage, an
    /// index out of range, a zero-dimensional cone).
    pub fn new(dims: &[StageDims]) -> Result<Self, QpError> {
        let n = dims.len();
        if n == 0 {
            return Err(QpError::Structure("a QP needs at least one stage".into()));
        }
        let stages = dims
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let next_nx = dims.get(k + 1).map(|d| d.nx);
                Stage {
                    q: DMatrix::zeros(d.nx, d.nx),
                    s: DMatrix::zeros(d.nu, d.nx),
                    r: DMatrix::zeros(d.nu, d.nu),
                    qv: DVector::zeros(d.nx),
                    rv: DVector::zeros(d.nu),
                    dynamics: next_nx.map(|nx1| Dynamics {
                        a: DMatrix::zeros(nx1, d.nx),
                        b: DMatrix::zeros(nx1, d.nu),
                        c: DVector::zeros(nx1),
                    }),
                    eq: Equalities {
                        cx: DMatrix::zeros(d.n_eq, d.nx),
                        cu: DMatrix::zeros(d.n_eq, d.nu),
                        rhs: DVector::zeros(d.n_eq),
                    },
                    ineq: Inequalities {
                        gx: DMatrix::zeros(d.n_ineq, d.nx),
                        gu: DMatrix::zeros(d.n_ineq, d.nu),
                        lb: DVector::from_element(d.n_ineq, f64::NEG_INFINITY),
                        ub: DVector::from_element(d.n_ineq, f64::INFINITY),
                    },
                    x_bounds: bounds(&d.x_bounded),
                    u_bounds: bounds(&d.u_bounded),
                    cones: d
                        .cones
                        .iter()
                        .map(|&m| SecondOrderCone {
                            tx: DMatrix::zeros(m, d.nx),
                            tu: DMatrix::zeros(m, d.nu),
                            t: DVector::zeros(m),
                        })
                        .collect(),
                }
            })
            .collect();
        let qp = OcpQp {
            x0: DVector::zeros(dims[0].nx),
            stages,
        };
        qp.validate()?;
        Ok(qp)
    }

    /// Number of intervals `N` (stages minus one).
    pub fn horizon(&self) -> usize {
        self.stages.len().saturating_sub(1)
    }

    /// The structure of every stage.
    pub fn dims(&self) -> Vec<StageDims> {
        self.stages.iter().map(Stage::dims).collect()
    }

    /// Check every shape and value; the error names the stage and field.
    ///
    /// Values must be finite except infinite bounds; `lb ≤ ub`; `Q`, `R` symmetric (to a
    /// relative 1e-9). Convexity (PSD cost) is the caller's promise: it is not checked here
    /// (that would cost a factorisation), and a nonconvex QP ends in a non-`Solved` status.
    pub fn validate(&self) -> Result<(), QpError> {
        let n = self.stages.len();
        if n == 0 {
            return Err(QpError::Structure("a QP needs at least one stage".into()));
        }
        check_vec(0, "x0", &self.x0, self.stages[0].nx())?;
        for (k, st) in self.stages.iter().enumerate() {
            validate_stage(k, st, self.stages.get(k + 1).map(Stage::nx))?;
        }
        Ok(())
    }
}

fn shape_err(
    stage: usize,
    field: &'static str,
    want: (usize, usize),
    got: (usize, usize),
) -> QpError {
    QpError::Dimension {
        stage,
        field,
        expected: format!("{}×{}", want.0, want.1),
        found: format!("{}×{}", got.0, got.1),
    }
}

fn check_mat(
    stage: usize,
    field: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), QpError> {
    if m.shape() != (rows, cols) {
        return Err(shape_err(stage, field, (rows, cols), m.shape()));
    }
    if let Some(i) = first_non_finite(m.as_slice()) {
        return Err(QpError::NonFinite {
            stage,
            field,
            index: i,
        });
    }
    Ok(())
}

/// Index of the first NaN or infinite entry. Every solve validates its QP, so the common
/// all-finite case is a branch-free scan (`0·v` is 0 for finite `v`, NaN otherwise).
fn first_non_finite(v: &[f64]) -> Option<usize> {
    let mut acc = [0.0_f64; 4];
    let mut chunks = v.chunks_exact(4);
    for c in &mut chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += x * 0.0;
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|x| x * 0.0).sum();
    if acc.iter().sum::<f64>() + tail == 0.0 {
        return None;
    }
    v.iter().position(|x| !x.is_finite())
}

fn check_vec(
    stage: usize,
    field: &'static str,
    v: &DVector<f64>,
    len: usize,
) -> Result<(), QpError> {
    if v.len() != len {
        return Err(shape_err(stage, field, (len, 1), (v.len(), 1)));
    }
    if let Some(i) = v.iter().position(|v| !v.is_finite()) {
        return Err(QpError::NonFinite {
            stage,
            field,
            index: i,
        });
    }
    Ok(())
}

fn check_symmetric(stage: usize, field: &'static str, m: &DMatrix<f64>) -> Result<(), QpError> {
    let scale = m.amax().max(1.0);
    for j in 0..m.ncols() {
        for i in j + 1..m.nrows() {
            if (m[(i, j)] - m[(j, i)]).abs() > 1e-9 * scale {
                return Err(QpError::NotSymmetric {
                    stage,
                    field,
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

fn check_bound_pair(
    stage: usize,
    field: &'static str,
    lb: f64,
    ub: f64,
    index: usize,
) -> Result<(), QpError> {
    if lb.is_nan() || ub.is_nan() || lb == f64::INFINITY || ub == f64::NEG_INFINITY {
        return Err(QpError::NonFinite {
            stage,
            field,
            index,
        });
    }
    if lb > ub {
        return Err(QpError::BoundOrder {
            stage,
            field,
            index,
            lb,
            ub,
        });
    }
    Ok(())
}

fn check_box(stage: usize, field: &'static str, b: &BoxBounds, n: usize) -> Result<(), QpError> {
    let m = b.idx.len();
    if b.lb.len() != m || b.ub.len() != m {
        return Err(shape_err(
            stage,
            field,
            (m, 1),
            (b.lb.len().min(b.ub.len()), 1),
        ));
    }
    for (j, &i) in b.idx.iter().enumerate() {
        if i >= n {
            return Err(QpError::IndexOutOfRange {
                stage,
                field,
                index: i,
                len: n,
            });
        }
        if b.idx[..j].contains(&i) {
            return Err(QpError::DuplicateIndex {
                stage,
                field,
                index: i,
            });
        }
        check_bound_pair(stage, field, b.lb[j], b.ub[j], j)?;
    }
    Ok(())
}

fn validate_stage(k: usize, st: &Stage, next_nx: Option<usize>) -> Result<(), QpError> {
    let nx = st.q.nrows();
    let nu = st.r.nrows();
    check_mat(k, "q", &st.q, nx, nx)?;
    check_mat(k, "r", &st.r, nu, nu)?;
    check_mat(k, "s", &st.s, nu, nx)?;
    check_symmetric(k, "q", &st.q)?;
    check_symmetric(k, "r", &st.r)?;
    check_vec(k, "qv", &st.qv, nx)?;
    check_vec(k, "rv", &st.rv, nu)?;
    match (&st.dynamics, next_nx) {
        (Some(d), Some(nx1)) => {
            check_mat(k, "dynamics.a", &d.a, nx1, nx)?;
            check_mat(k, "dynamics.b", &d.b, nx1, nu)?;
            check_vec(k, "dynamics.c", &d.c, nx1)?;
        }
        (None, None) => {
            if nu != 0 {
                return Err(QpError::Structure(format!(
                    "stage {k} is terminal but has {nu} inputs"
                )));
            }
        }
        (Some(_), None) => {
            return Err(QpError::Structure(format!(
                "stage {k} is terminal but has dynamics"
            )));
        }
        (None, Some(_)) => {
            return Err(QpError::Structure(format!(
                "stage {k} is not terminal but has no dynamics"
            )));
        }
    }
    let ne = st.eq.rhs.len();
    check_mat(k, "eq.cx", &st.eq.cx, ne, nx)?;
    check_mat(k, "eq.cu", &st.eq.cu, ne, nu)?;
    check_vec(k, "eq.rhs", &st.eq.rhs, ne)?;
    let ni = st.ineq.lb.len();
    check_mat(k, "ineq.gx", &st.ineq.gx, ni, nx)?;
    check_mat(k, "ineq.gu", &st.ineq.gu, ni, nu)?;
    if st.ineq.ub.len() != ni {
        return Err(shape_err(k, "ineq.ub", (ni, 1), (st.ineq.ub.len(), 1)));
    }
    for i in 0..ni {
        check_bound_pair(k, "ineq", st.ineq.lb[i], st.ineq.ub[i], i)?;
    }
    check_box(k, "x_bounds", &st.x_bounds, nx)?;
    check_box(k, "u_bounds", &st.u_bounds, nu)?;
    for c in &st.cones {
        let m = c.t.len();
        if m == 0 {
            return Err(QpError::Structure(format!(
                "stage {k} has a zero-dimensional cone"
            )));
        }
        check_mat(k, "cone.tx", &c.tx, m, nx)?;
        check_mat(k, "cone.tu", &c.tu, m, nu)?;
        check_vec(k, "cone.t", &c.t, m)?;
    }
    Ok(())
}
