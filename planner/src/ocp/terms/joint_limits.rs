//! Joint position and velocity limits of the robot model as box bounds.
//!
//! In the SQP's step variables they become `lower − q ≤ δq ≤ upper − q` (and the same for
//! `v_j`); the bounds are exact (linear) in the QP. Continuous joints have infinite position
//! limits; a velocity limit of 0 in a URDF means "not given" and is left unbounded.

use locoman_model::RobotModel;

/// Position limits `(lower, upper)` of every joint (`±∞` where absent).
pub fn position_limits(robot: &RobotModel) -> Vec<(f64, f64)> {
    robot
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower, j.limits.upper);
            if lo.is_finite() && hi.is_finite() && lo < hi {
                (lo, hi)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            }
        })
        .collect()
}

/// Velocity limits `(−v_max, v_max)` of every joint (`±∞` where absent).
pub fn velocity_limits(robot: &RobotModel) -> Vec<(f64, f64)> {
    robot
        .joints
        .iter()
        .map(|j| {
            let v = j.limits.velocity;
            if v.is_finite() && v > 0.0 {
                (-v, v)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            }
        })
        .collect()
}

/// Step bounds `(lb − value, ub − value)` for entries `value` with limits `limits`.
pub fn step_bounds(value: &[f64], limits: &[(f64, f64)], lb: &mut [f64], ub: &mut [f64]) {
    for (i, (v, (lo, hi))) in value.iter().zip(limits).enumerate() {
        lb[i] = lo - v;
        ub[i] = hi - v;
    }
}

/// Largest violation `max(lo − v, v − hi, 0)` over the entries.
pub fn violation(value: &[f64], limits: &[(f64, f64)]) -> f64 {
    value
        .iter()
        .zip(limits)
        .map(|(v, (lo, hi))| (lo - v).max(v - hi).max(0.0))
        .fold(0.0, f64::max)
}
