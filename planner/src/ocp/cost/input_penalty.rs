//! Quadratic input penalty `½ Σ_e w_f ‖f_e − f_ref,e‖² + ½ w_τ ‖τ_e‖² + ½ w_v ‖v_j‖²`,
//! around a force reference (see [`force_reference`](super::force_reference)).

use super::Quadratic;
use crate::ocp::layout::{ContactKind, Layout};

/// Add the penalty of input `u` around `u_ref` with weights `(w_force, w_torque, w_vel)`,
/// each scaled by `scale` (the stage's `dt`).
pub fn add(
    layout: &Layout,
    u: &[f64],
    u_ref: &[f64],
    w: (f64, f64, f64),
    scale: f64,
    out: &mut Quadratic,
) {
    for (e, kind) in layout.contacts.iter().enumerate() {
        let o = layout.wrench(e);
        for a in 0..3 {
            out.add_u(o + a, scale * w.0, u[o + a] - u_ref[o + a]);
        }
        if *kind == ContactKind::Wrench {
            for a in 3..6 {
                out.add_u(o + a, scale * w.1, u[o + a] - u_ref[o + a]);
            }
        }
    }
    let o = layout.joint_velocities();
    for j in 0..layout.nj {
        out.add_u(o + j, scale * w.2, u[o + j] - u_ref[o + j]);
    }
}
