//! Swing and free end effectors.
//!
//! - Zero wrench: `w_e = 0` (3 rows for a foot, 6 for a wrench contact), linear in `u`.
//! - Swing height: `g = v_z − ż_ref(t) − k (z_ref(t) − p_z) = 0` (1 row), the normal velocity
//!   tracking of formulation.md §2 with the profile of [`SwingProfile`]; `x`, `y` stay free.

use super::JacobianRows;
use crate::ocp::centroidal::NodeEval;
use crate::ocp::gait::SwingProfile;

/// Value (and `∂/∂u`, the identity on the wrench; `∂/∂x = 0`) of the zero-wrench rows of the
/// wrench at `u[offset..offset + dim]`.
pub fn zero_wrench(
    u: &[f64],
    offset: usize,
    dim: usize,
    value: &mut [f64],
    jac: Option<JacobianRows<'_>>,
) {
    value[..dim].copy_from_slice(&u[offset..offset + dim]);
    if let Some((mut jx, mut ju)) = jac {
        jx.fill(0.0);
        ju.fill(0.0);
        for i in 0..dim {
            ju[(i, offset + i)] = 1.0;
        }
    }
}

/// The swing of one foot, for [`swing_height`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Swing {
    /// Liftoff time.
    pub start: f64,
    /// Touchdown time.
    pub end: f64,
    /// Ground height at liftoff.
    pub liftoff_height: f64,
    /// Ground height at touchdown.
    pub touchdown_height: f64,
}

/// Value (and Jacobians) of the swing-height row of end effector `e` at time `t`.
#[allow(clippy::too_many_arguments)]
pub fn swing_height(
    ev: &NodeEval,
    e: usize,
    t: f64,
    swing: &Swing,
    profile: &SwingProfile,
    gain: f64,
    value: &mut [f64],
    jac: Option<JacobianRows<'_>>,
) {
    let (z, dz) = profile.height(
        t,
        swing.start,
        swing.end,
        swing.liftoff_height,
        swing.touchdown_height,
    );
    value[0] = ev.ee_vel[e][2] - dz - gain * (z - ev.ee_pos[e][2]);
    if let Some((mut jx, mut ju)) = jac {
        let row = ev.ee_vel_x[e].row(2) + ev.ee_pos_x[e].row(2) * gain;
        jx.row_mut(0).copy_from(&row);
        ju.row_mut(0).copy_from(&ev.ee_vel_u[e].row(2));
    }
}
