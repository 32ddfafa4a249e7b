//! Regularisation of the robot's state around a nominal configuration: momentum towards the
//! reference momentum `h̄_ref` (the mean velocity of the base reference, so regularisation and
//! tracking do not pull against each other),
//! base height towards the nominal height above the ground, roll and pitch towards zero, joints
//! towards the nominal posture.

use super::Quadratic;
use crate::ocp::layout::Layout;
use crate::ocp::structure::Weights;

/// Add the posture cost of `x` (scaled by `scale`) with base height target `target_z` and
/// momentum reference `h_ref`.
pub fn add(
    x: &[f64],
    w: &Weights,
    nominal_joints: &[f64],
    target_z: f64,
    h_ref: &[f64; 6],
    scale: f64,
    out: &mut Quadratic,
) {
    for i in 0..6 {
        out.add_x(
            Layout::H_LIN + i,
            scale * w.momentum[i],
            x[Layout::H_LIN + i] - h_ref[i],
        );
    }
    out.add_x(
        Layout::BASE_POS + 2,
        scale * w.base_height,
        x[Layout::BASE_POS + 2] - target_z,
    );
    out.add_x(
        Layout::BASE_EULER + 1,
        scale * w.base_tilt,
        x[Layout::BASE_EULER + 1],
    );
    out.add_x(
        Layout::BASE_EULER + 2,
        scale * w.base_tilt,
        x[Layout::BASE_EULER + 2],
    );
    for (j, q) in nominal_joints.iter().enumerate() {
        out.add_x(
            Layout::JOINTS + j,
            scale * w.joints,
            x[Layout::JOINTS + j] - q,
        );
    }
}
