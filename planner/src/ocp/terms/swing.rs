//! Swing and free end effectors.
//!
//! - Zero wrench: `w_e = 0` (3 rows for a foot, 6 for a wrench contact), linear in `u`.
//! - Swing height: `g = v_z − ż_ref(t) − k (z_ref(t) − p_z) = 0` (1 row), the normal velocity
//!   tracking of formulation.md §2 with the profile of [`SwingProfile`]; `x`, `y` stay free.
//! - Touchdown: `g = p_z(F(x_k, u_k)) − h_touchdown = 0` (1 row) at the last node of a swing,
//!   in place of its swing-height row. Velocity-level tracking only drifts towards the profile
//!   (and its node velocity is not the interval's motion), so without this row a foot could
//!   start carrying force centimetres above or below the ground; the stance rows then hold it
//!   there. On the successor state, the row stays a function of `(x_k, u_k)` (stage-wise, like
//!   the stance rows), lands feet also at the horizon's end, and is not dependent on the
//!   following stance rows (which constrain the displacement after touchdown).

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

/// Value (and Jacobians through the interval sensitivities `A = ∂F/∂x`, `B = ∂F/∂u`) of the
/// touchdown row: the height of the foot at the successor state `F(x_k, u_k)` above
/// `touchdown_height`. `jac_next` is `∂p/∂x` at the successor (3 × nx).
pub fn touchdown(
    p_next_z: f64,
    touchdown_height: f64,
    jac_next: &nalgebra::DMatrix<f64>,
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    value: &mut [f64],
    jac: Option<JacobianRows<'_>>,
) {
    value[0] = p_next_z - touchdown_height;
    if let Some((mut jx, mut ju)) = jac {
        let row = jac_next.row(2);
        jx.row_mut(0).copy_from(&(row * a));
        ju.row_mut(0).copy_from(&(row * b));
    }
}
