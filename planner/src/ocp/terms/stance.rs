//! Stance: the foot does not move over the shooting interval,
//! `g = (p_i(F(x_k, u_k)) − p_i(x_k)) / dt = 0` (3 rows, world axes) — the interval-mean world
//! velocity of the foot as the transcription integrates it.
//!
//! Why not the node velocity `J_i v(x_k, u_k) = 0` (OCS2's form): the Runge–Kutta inner stages
//! are not constrained by it, so a stance foot slips by millimetres per interval whenever the
//! momentum changes (found by the standing test: 3 mm in one 50 ms interval). The displacement
//! form is still a function of `(x_k, u_k)` only, so the QP stays stage-wise, and a converged
//! solution keeps its stance feet still to the dynamics-defect tolerance. Its Jacobian chains
//! the successor's position Jacobian through the interval sensitivities `A`, `B`.
//! The position held is where the foot touched down, so no ground-height assumption enters.

use nalgebra::{DMatrix, Vector3};

use super::JacobianRows;

/// Rows of the stance term.
pub const ROWS: usize = 3;

/// The inputs of the stance term of one foot at node `k`.
pub struct Displacement<'a> {
    /// Foot position at `x_k`.
    pub p: &'a Vector3<f64>,
    /// Foot position at `F(x_k, u_k)`.
    pub p_next: &'a Vector3<f64>,
    /// `∂p/∂x` at `x_k` (3 × nx).
    pub jac: &'a DMatrix<f64>,
    /// `∂p/∂x` at `F(x_k, u_k)` (3 × nx).
    pub jac_next: &'a DMatrix<f64>,
    /// Interval sensitivities `A = ∂F/∂x`, `B = ∂F/∂u`.
    pub a: &'a DMatrix<f64>,
    /// See `a`.
    pub b: &'a DMatrix<f64>,
    /// Interval length.
    pub dt: f64,
}

/// Value (and Jacobians) of the stance rows.
pub fn evaluate(d: &Displacement<'_>, value: &mut [f64], jac: Option<JacobianRows<'_>>) {
    let v = (d.p_next - d.p) / d.dt;
    value[..ROWS].copy_from_slice(v.as_slice());
    if let Some((mut jx, mut ju)) = jac {
        jx.gemm(1.0 / d.dt, d.jac_next, d.a, 0.0);
        jx.zip_apply(d.jac, |a, j| *a -= j / d.dt);
        ju.gemm(1.0 / d.dt, d.jac_next, d.b, 0.0);
    }
}

/// Value only (for the line search), from the two positions.
pub fn value(p: &Vector3<f64>, p_next: &Vector3<f64>, dt: f64, value: &mut [f64]) {
    let v = (p_next - p) / dt;
    value[..ROWS].copy_from_slice(v.as_slice());
}
