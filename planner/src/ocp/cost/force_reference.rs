//! The weight-compensating input reference, also the default initial guess of the inputs.
//!
//! OCS2 puts `m g / n_stance` on every stance foot. With an arm the CoM is not over the centre
//! of the feet, so that reference is not an equilibrium: the optimum then sways the base to
//! trade posture cost against force cost, and a robot told to stand does not stand still. Here
//! the vertical reference forces are the ones closest to `m g / n_stance` that also balance the
//! moment of gravity about the CoM, `Σ f_i = m g`, `Σ f_i (p_i − c)_{x,y} = 0` (least squares
//! when the stance feet cannot balance it, e.g. a diagonal pair), from the foot and CoM
//! positions of the segment's initial state. All other wrenches and joint velocities are zero.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::ocp::layout::Layout;

/// Write the reference into `u_ref` given which end effectors are in stance, the CoM and the
/// end-effector positions.
pub fn write(
    layout: &Layout,
    mass: f64,
    gravity: f64,
    stance: &[bool],
    com: &Vector3<f64>,
    ee_pos: &[Vector3<f64>],
    u_ref: &mut [f64],
) {
    u_ref.fill(0.0);
    let feet: Vec<usize> = (0..stance.len()).filter(|&e| stance[e]).collect();
    let n = feet.len();
    if n == 0 {
        return;
    }
    let mg = mass * gravity;
    let f0 = DVector::from_element(n, mg / n as f64);
    let mut m = DMatrix::zeros(3, n);
    for (i, &e) in feet.iter().enumerate() {
        m[(0, i)] = 1.0;
        m[(1, i)] = ee_pos[e].x - com.x;
        m[(2, i)] = ee_pos[e].y - com.y;
    }
    let b = DVector::from_vec(vec![mg, 0.0, 0.0]);
    // f = f0 + M⁺ (b − M f0): the least-norm correction of the uniform split.
    let f = match m.clone().pseudo_inverse(1e-9) {
        Ok(pinv) => &f0 + pinv * (&b - &m * &f0),
        Err(_) => f0,
    };
    for (i, &e) in feet.iter().enumerate() {
        u_ref[layout.wrench(e) + 2] = if f[i].is_finite() {
            f[i]
        } else {
            mg / n as f64
        };
    }
}
