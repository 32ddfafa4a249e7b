//! Cost terms, one module per kind. All are diagonal quadratics in `x` or `u`,
//! `½ Σ w_i (z_i − r_i)²`, so the Gauss–Newton Hessian is exact: each term adds its value,
//! gradient and (diagonal) Hessian into a [`Quadratic`] accumulator of one stage.

pub mod base_tracking;
pub mod force_reference;
pub mod input_penalty;
pub mod object_tracking;
pub mod posture;

use nalgebra::{DMatrix, DVector};

/// A stage's quadratic model `½ δxᵀQδx + ½ δuᵀRδu + qᵀδx + rᵀδu` plus its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Quadratic {
    /// Cost value at the expansion point.
    pub value: f64,
    /// `Q` (diagonal entries are what terms add).
    pub q: DMatrix<f64>,
    /// `R`.
    pub r: DMatrix<f64>,
    /// Gradient in `x`.
    pub qv: DVector<f64>,
    /// Gradient in `u`.
    pub rv: DVector<f64>,
    /// Whether to accumulate derivatives (value only when false).
    pub derivatives: bool,
}

impl Quadratic {
    /// Zero accumulator for `nx`, `nu`.
    pub fn new(nx: usize, nu: usize) -> Self {
        Quadratic {
            value: 0.0,
            q: DMatrix::zeros(nx, nx),
            r: DMatrix::zeros(nu, nu),
            qv: DVector::zeros(nx),
            rv: DVector::zeros(nu),
            derivatives: true,
        }
    }

    /// Reset to zero; `derivatives` selects whether terms fill the derivative blocks.
    pub fn clear(&mut self, derivatives: bool) {
        self.value = 0.0;
        self.derivatives = derivatives;
        if derivatives {
            self.q.fill(0.0);
            self.r.fill(0.0);
            self.qv.fill(0.0);
            self.rv.fill(0.0);
        }
    }

    /// Add `½ w e²` where `e` is the residual of state entry `i`.
    pub fn add_x(&mut self, i: usize, w: f64, e: f64) {
        self.value += 0.5 * w * e * e;
        if self.derivatives {
            self.q[(i, i)] += w;
            self.qv[i] += w * e;
        }
    }

    /// Add `½ w e²` where `e` is the residual of input entry `j`.
    pub fn add_u(&mut self, j: usize, w: f64, e: f64) {
        self.value += 0.5 * w * e * e;
        if self.derivatives {
            self.r[(j, j)] += w;
            self.rv[j] += w * e;
        }
    }
}
