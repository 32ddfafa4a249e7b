//! Workspace limits (the task's `workspace` block, an always-on term of the compiler's
//! structures) as box bounds on the base position state `x[BASE_POS..BASE_POS + 2]` (world x
//! and y), by the same mechanism as the joint limits ([`super::joint_limits`]): in the SQP's
//! step variables `lower − p ≤ δp ≤ upper − p`, exact in the QP, at every node after the
//! (fixed) first. An axis the task does not bound is `(−∞, ∞)` and gets no bound row.

use locoman_compiler::ir::WorkspaceIr;

/// `(lower, upper)` of the base x and y (`±∞` where the workspace leaves an axis free).
pub fn base_limits(w: &WorkspaceIr) -> [(f64, f64); 2] {
    let axis = |b: Option<[f64; 2]>| b.map_or((f64::NEG_INFINITY, f64::INFINITY), |[l, h]| (l, h));
    [axis(w.x), axis(w.y)]
}

/// The axes (0: x, 1: y) with a finite bound.
pub fn bounded_axes(limits: &[(f64, f64); 2]) -> Vec<usize> {
    (0..2)
        .filter(|&a| limits[a].0.is_finite() || limits[a].1.is_finite())
        .collect()
}
