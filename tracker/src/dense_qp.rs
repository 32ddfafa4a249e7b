//! A dense dual active-set QP solver (Goldfarb–Idnani) for the whole-body controller's cascade
//! levels: min ½ xᵀ P x + qᵀ x subject to A x ≤ b, with P symmetric positive definite.
//!
//! Why a dedicated solver: the levels are small (tens of variables) and dense, and most control
//! steps change only a few active constraints. An interior-point solver pays a fixed cost per
//! iteration and a dozen iterations whatever the active set; the dual method starts at the
//! unconstrained minimiser (which the cascade has already computed) and adds one violated
//! constraint at a time, so a level with three binding constraints costs about three rank-one
//! updates of a factorisation. Clarabel stays the reference (`hqp` can use either; the tests
//! compare them on the same QPs).
//!
//! Method (Goldfarb & Idnani, Math. Programming 27, 1983): with P = L Lᵀ, the solver keeps
//! J = L⁻ᵀ Q and the upper-triangular R of the QR factorisation L⁻¹ N = Q [R; 0] of the active
//! constraint normals N. Each iteration picks the most violated constraint, moves primal and
//! dual variables along the directions these factors give (z = J₂ J₂ᵀ n in the null space of
//! the active set, r = R⁻¹ J₁ᵀ n for the duals), and either adds the constraint (full step) or
//! drops the active constraint whose multiplier reaches zero first (partial step). Adding and
//! dropping are Givens-rotation updates of J and R, O(n²) each. The iterates are dual feasible
//! throughout, so the first primal-feasible one is optimal.

use nalgebra::{DMatrix, DVector};

/// Stopping rules.
#[derive(Debug, Clone, Copy)]
pub struct DenseQpSettings {
    /// A constraint counts as satisfied when violated by at most this, relative to
    /// 1 + ‖a_i‖·‖x‖ + |b_i| (default 1e-10).
    pub feas_tol: f64,
    /// Iteration cap (each adds or drops one constraint), as a multiple of the constraint count
    /// plus the variable count (default 10).
    pub max_iter_factor: usize,
}

impl Default for DenseQpSettings {
    fn default() -> Self {
        DenseQpSettings {
            feas_tol: 1e-10,
            max_iter_factor: 10,
        }
    }
}

/// Why a QP was not solved.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DenseQpError {
    #[error("QP sizes do not match: {0}")]
    Dimension(String),
    #[error("the QP Hessian is not positive definite")]
    NotPositiveDefinite,
    #[error("the QP constraints are infeasible (constraint {0} cannot be met)")]
    Infeasible(usize),
    #[error("the QP did not converge within {0} active-set changes")]
    MaxIterations(usize),
}

/// The optimum: primal x, the active constraints and their multipliers (≥ 0).
#[derive(Debug, Clone)]
pub struct DenseQpSolution {
    pub x: DVector<f64>,
    pub active: Vec<usize>,
    pub multipliers: Vec<f64>,
    /// Active-set changes made.
    pub iterations: usize,
}

/// The working factorisation: J (n × n) and R (top-left q × q of an n × n buffer).
struct Factors {
    j: DMatrix<f64>,
    r: DMatrix<f64>,
    q: usize,
}

/// Givens rotation (c, s) taking (a, b) to (h, 0).
fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    let h = a.hypot(b);
    if h == 0.0 {
        (1.0, 0.0, 0.0)
    } else {
        (a / h, b / h, h)
    }
}

impl Factors {
    /// J = L⁻ᵀ from the Cholesky factor of P; no active constraints. A trailing diagonal block
    /// of P (the cascade's slack variables) is factored as the square roots of its diagonal, so
    /// only the leading block costs a dense Cholesky factorisation and inversion.
    fn new(p: &DMatrix<f64>) -> Result<Self, DenseQpError> {
        let n = p.nrows();
        let diagonal_row = |i: usize| (0..n).all(|j| j == i || p[(i, j)] == 0.0);
        let mut k = n;
        while k > 0 && diagonal_row(k - 1) {
            k -= 1;
        }
        let mut j = DMatrix::zeros(n, n);
        if k > 0 {
            let lead = p.view((0, 0), (k, k)).into_owned();
            let chol = lead.cholesky().ok_or(DenseQpError::NotPositiveDefinite)?;
            let mut linv = DMatrix::identity(k, k);
            if !chol.l().solve_lower_triangular_mut(&mut linv) {
                return Err(DenseQpError::NotPositiveDefinite);
            }
            j.view_mut((0, 0), (k, k)).copy_from(&linv.transpose());
        }
        for i in k..n {
            let d = p[(i, i)];
            if !(d > 0.0 && d.is_finite()) {
                return Err(DenseQpError::NotPositiveDefinite);
            }
            j[(i, i)] = 1.0 / d.sqrt();
        }
        Ok(Factors {
            j,
            r: DMatrix::zeros(n, n),
            q: 0,
        })
    }

    /// Rotates columns c and c+1 of J by (c, s).
    fn rotate_j(&mut self, col: usize, c: f64, s: f64) {
        let n = self.j.nrows();
        for i in 0..n {
            let (a, b) = (self.j[(i, col)], self.j[(i, col + 1)]);
            self.j[(i, col)] = c * a + s * b;
            self.j[(i, col + 1)] = -s * a + c * b;
        }
    }

    /// Primal direction z = J₂ J₂ᵀ n and dual direction r = R⁻¹ J₁ᵀ n, with d = Jᵀ n.
    fn directions(&self, d: &DVector<f64>, z: &mut DVector<f64>, r: &mut [f64]) {
        let (n, q) = (self.j.nrows(), self.q);
        z.fill(0.0);
        for k in q..n {
            if d[k] != 0.0 {
                z.axpy(d[k], &self.j.column(k), 1.0);
            }
        }
        for i in (0..q).rev() {
            let mut s = d[i];
            for (k, rk) in r.iter().enumerate().take(q).skip(i + 1) {
                s -= self.r[(i, k)] * rk;
            }
            r[i] = s / self.r[(i, i)];
        }
    }

    /// Adds the constraint with d = Jᵀ n to the active set. Returns false when it is linearly
    /// dependent on the active ones (nothing changed then).
    fn add(&mut self, d: &mut DVector<f64>) -> bool {
        let n = self.j.nrows();
        for k in (self.q + 1..n).rev() {
            if d[k] == 0.0 {
                continue;
            }
            let (c, s, h) = givens(d[k - 1], d[k]);
            d[k - 1] = h;
            d[k] = 0.0;
            self.rotate_j(k - 1, c, s);
        }
        let scale = d.rows(0, self.q + 1).amax().max(f64::MIN_POSITIVE);
        if d[self.q].abs() <= 1e-14 * scale {
            return false;
        }
        for i in 0..=self.q {
            self.r[(i, self.q)] = d[i];
        }
        self.q += 1;
        true
    }

    /// Removes active constraint k (position in the active set).
    fn drop(&mut self, k: usize) {
        let q = self.q;
        for col in k..q - 1 {
            for i in 0..q {
                self.r[(i, col)] = self.r[(i, col + 1)];
            }
        }
        for i in 0..q {
            self.r[(i, q - 1)] = 0.0;
        }
        for col in k..q - 1 {
            let (c, s, h) = givens(self.r[(col, col)], self.r[(col + 1, col)]);
            self.r[(col, col)] = h;
            self.r[(col + 1, col)] = 0.0;
            for cc in col + 1..q - 1 {
                let (a, b) = (self.r[(col, cc)], self.r[(col + 1, cc)]);
                self.r[(col, cc)] = c * a + s * b;
                self.r[(col + 1, cc)] = -s * a + c * b;
            }
            self.rotate_j(col, c, s);
        }
        self.q -= 1;
    }
}

fn check(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Result<(), DenseQpError> {
    let n = p.nrows();
    if p.ncols() != n || q.len() != n || a.ncols() != n || a.nrows() != b.len() {
        return Err(DenseQpError::Dimension(format!(
            "P {}×{}, q {}, A {}×{}, b {}",
            p.nrows(),
            p.ncols(),
            q.len(),
            a.nrows(),
            a.ncols(),
            b.len()
        )));
    }
    Ok(())
}

/// Solves min ½ xᵀ P x + qᵀ x s.t. A x ≤ b.
pub fn solve(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    settings: &DenseQpSettings,
) -> Result<DenseQpSolution, DenseQpError> {
    check(p, q, a, b)?;
    let (n, m) = (p.nrows(), a.nrows());
    let mut f = Factors::new(p)?;
    // Unconstrained minimiser x = −P⁻¹ q = −J Jᵀ q.
    let mut x = -(&f.j * (f.j.transpose() * q));
    // A's rows as columns, so that a row is a contiguous slice.
    let at = a.transpose();
    let row_norm: Vec<f64> = (0..m).map(|i| at.column(i).norm()).collect();
    let mut active: Vec<usize> = Vec::new();
    let mut u: Vec<f64> = Vec::new();
    let mut is_active = vec![false; m];
    let mut d = DVector::zeros(n);
    let mut z = DVector::zeros(n);
    let mut r = vec![0.0; n];
    let max_iter = settings.max_iter_factor * (m + n).max(1);
    let mut iterations = 0;
    // Violation of constraint i at x (positive: violated), and its tolerance.
    let violation = |x: &DVector<f64>, i: usize| at.column(i).dot(x) - b[i];
    let mut ax = DVector::zeros(m);
    loop {
        // Step 1: the most violated constraint (scaled by its normal's length), all rows at
        // once (A x in one product).
        ax.gemv(1.0, a, &x, 0.0);
        let x_scale = x.amax();
        let mut pick = None;
        let mut worst = 0.0;
        for i in 0..m {
            if is_active[i] {
                continue;
            }
            let v = ax[i] - b[i];
            let tol = settings.feas_tol * (1.0 + row_norm[i] * x_scale + b[i].abs());
            if v <= tol {
                continue;
            }
            if row_norm[i] == 0.0 {
                return Err(DenseQpError::Infeasible(i));
            }
            if v / row_norm[i] > worst {
                worst = v / row_norm[i];
                pick = Some(i);
            }
        }
        let Some(pc) = pick else {
            return Ok(DenseQpSolution {
                x,
                active,
                multipliers: u,
                iterations,
            });
        };
        let mut u_p = 0.0;
        // Step 2: move until the constraint is active (full step), dropping active constraints
        // whose multipliers reach zero on the way (partial steps). Normal n = −a_pc (the
        // constraint as n x ≥ −b).
        loop {
            iterations += 1;
            if iterations > max_iter {
                return Err(DenseQpError::MaxIterations(max_iter));
            }
            let normal = -at.column(pc);
            d.gemv_tr(1.0, &f.j, &normal, 0.0);
            f.directions(&d, &mut z, &mut r);
            let qa = f.q;
            // Partial step: the first active multiplier to reach zero.
            let mut t1 = f64::INFINITY;
            let mut drop_k = None;
            for k in 0..qa {
                if r[k] > 0.0 {
                    let t = u[k] / r[k];
                    if t < t1 {
                        t1 = t;
                        drop_k = Some(k);
                    }
                }
            }
            // Full step: the primal step that makes the constraint active.
            let zn = z.dot(&normal);
            let viol = violation(&x, pc);
            let t2 = if zn > 1e-14 * normal.norm_squared().max(1.0) * x.amax().max(1.0) {
                (viol / zn).max(0.0)
            } else {
                f64::INFINITY
            };
            let t = t1.min(t2);
            if !t.is_finite() {
                return Err(DenseQpError::Infeasible(pc));
            }
            if t2.is_finite() {
                x.axpy(t, &z, 1.0);
            }
            for k in 0..qa {
                u[k] -= t * r[k];
            }
            u_p += t;
            if t2 <= t1 {
                if f.add(&mut d) {
                    active.push(pc);
                    u.push(u_p);
                    is_active[pc] = true;
                }
                break;
            }
            let k = drop_k.expect("a finite partial step has a constraint to drop");
            f.drop(k);
            is_active[active[k]] = false;
            active.remove(k);
            u.remove(k);
        }
    }
}
