//! The friction cone of a point contact as an exact second-order cone on its force:
//! `μ nᵀf ≥ ‖(t₁ᵀf, t₂ᵀf)‖` — which also makes the normal force unilateral (`nᵀf ≥ 0`).
//!
//! The cone is linear in `u`, so the QP receives it exactly (no linearisation error):
//! `w = T_u u` with rows `(μ nᵀ, t₁ᵀ, t₂ᵀ)` on the force block. Flat ground: `n = e_z`.

use nalgebra::{DMatrix, DVector};

/// Cone dimension (head + 2-D tangential tail).
pub const DIM: usize = 3;

/// Write the cone map of the force at `u[offset..offset + 3]` with friction `mu`: `tu` (3 × nu)
/// and the value `w(u)` (so the QP's cone is on `w(u) + tu δu`).
pub fn evaluate(u: &[f64], offset: usize, mu: f64, tu: &mut DMatrix<f64>, w: &mut DVector<f64>) {
    tu.fill(0.0);
    tu[(0, offset + 2)] = mu;
    tu[(1, offset)] = 1.0;
    tu[(2, offset + 1)] = 1.0;
    w[0] = mu * u[offset + 2];
    w[1] = u[offset];
    w[2] = u[offset + 1];
}

/// How far the force is outside the cone, `max(0, ‖f_t‖ − μ f_n)` (0 inside).
pub fn violation(u: &[f64], offset: usize, mu: f64) -> f64 {
    let ft = u[offset].hypot(u[offset + 1]);
    (ft - mu * u[offset + 2]).max(0.0)
}
