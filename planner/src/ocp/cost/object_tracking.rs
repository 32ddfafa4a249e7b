//! Tracking of the object part of the reference `r̃`: object coordinates towards the path
//! interpolated linearly from their initial values to the target over the horizon, object
//! velocities towards that path's rate (stage), and the coordinates towards the target
//! (terminal, `Φ`). Diagonal, so the Gauss–Newton model is exact.

use super::Quadratic;
use crate::ocp::layout::Layout;

/// Add the stage term at fraction `s ∈ [0, 1]` of the horizon `horizon` (weights already
/// scaled by `dt` by the caller).
#[allow(clippy::too_many_arguments)]
pub fn add_stage(
    lay: &Layout,
    x: &[f64],
    start: &[f64],
    target: &[f64],
    s: f64,
    horizon: f64,
    (w_q, w_v): (f64, f64),
    out: &mut Quadratic,
) {
    for i in 0..lay.no {
        let r = start[i] + s * (target[i] - start[i]);
        let rate = (target[i] - start[i]) / horizon;
        out.add_x(lay.object_q() + i, w_q, x[lay.object_q() + i] - r);
        out.add_x(lay.object_v() + i, w_v, x[lay.object_v() + i] - rate);
    }
}

/// Add the terminal term `½ w ‖q_o − target‖²`.
pub fn add_terminal(lay: &Layout, x: &[f64], target: &[f64], w: f64, out: &mut Quadratic) {
    for i in 0..lay.no {
        out.add_x(lay.object_q() + i, w, x[lay.object_q() + i] - target[i]);
    }
}
