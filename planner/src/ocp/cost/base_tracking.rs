//! Tracking of the base SE(2) reference `r̃ = (x, y, yaw)`: a stage term towards the linearly
//! interpolated path from the initial pose to the target, and a terminal term (`Φ`) towards
//! the target. Yaw errors are wrapped to `(−π, π]`, so the residual stays smooth near the
//! reference (the Gauss–Newton model is exact wherever the error is below π).

use super::Quadratic;
use crate::ocp::euler::wrap_angle;
use crate::ocp::layout::Layout;
use crate::ocp::structure::Se2;

/// The interpolated reference at fraction `s ∈ [0, 1]` of the horizon.
pub fn interpolate(start: &Se2, target: &Se2, s: f64) -> Se2 {
    let dyaw = wrap_angle(target.yaw - start.yaw);
    Se2 {
        x: start.x + s * (target.x - start.x),
        y: start.y + s * (target.y - start.y),
        yaw: start.yaw + s * dyaw,
    }
}

/// Add `½ w_xy ‖p_xy − r_xy‖² + ½ w_yaw wrap(ψ − r_yaw)²` for state `x`.
pub fn add(x: &[f64], r: &Se2, w_xy: f64, w_yaw: f64, out: &mut Quadratic) {
    out.add_x(Layout::BASE_POS, w_xy, x[Layout::BASE_POS] - r.x);
    out.add_x(Layout::BASE_POS + 1, w_xy, x[Layout::BASE_POS + 1] - r.y);
    out.add_x(
        Layout::BASE_EULER,
        w_yaw,
        wrap_angle(x[Layout::BASE_EULER] - r.yaw),
    );
}
