//! Stance: the foot does not move, `v_i(x, u) = J_i(q) T(q) q̇(x, u) = 0` (3 rows, world axes).
//!
//! Velocity level, like OCS2; the position it holds is where the foot touched down, so no
//! ground-height assumption enters (formulation.md §7, pitfall 3).

use super::JacobianRows;
use crate::ocp::centroidal::NodeEval;

/// Rows of the stance term.
pub const ROWS: usize = 3;

/// Value (and Jacobians) of end effector `e`'s stance-velocity rows.
pub fn evaluate(ev: &NodeEval, e: usize, value: &mut [f64], jac: Option<JacobianRows<'_>>) {
    value[..ROWS].copy_from_slice(&ev.ee_vel[e].as_slice()[..ROWS]);
    if let Some((mut jx, mut ju)) = jac {
        jx.copy_from(&ev.ee_vel_x[e].rows(0, ROWS));
        ju.copy_from(&ev.ee_vel_u[e].rows(0, ROWS));
    }
}
