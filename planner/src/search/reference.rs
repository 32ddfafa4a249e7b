//! Reference generation r̃(s, a, x_T, ŷ): the target handed to a segment OCP.
//!
//! Choice (the paper's supplementary "Reference generation" is not available): r̃ is a step
//! from the node's reference point toward the sample ŷ, no longer than what one segment of
//! T seconds covers at maximum velocity, taken separately in three groups:
//! - base position: along the straight line to ŷ, at most `v_max·T` (the base always moves,
//!   by locomotion, in every mode);
//! - base yaw: along the shorter way round, at most `ω_max·T`;
//! - object coordinate j: toward ŷ_j by at most `rate_j·T`, but only when the mode drives it
//!   ([`ReferenceSpace::driven`]: a limb holds one of its contacts throughout the segment);
//!   otherwise r̃_j stays at the node's value, since no contact can move the object.
//!
//! Free components of ŷ (left free by a goal-directed sample) keep the node's value. The
//! result is clamped into the reference-space bounds.

use super::sampling::Target;
use super::space::{BASE_X, BASE_Y, BASE_YAW, FIRST_OBJECT, Metric, RefPoint, ReferenceSpace};

/// r̃ for one mode: `driven[j]` says whether object coordinate j moves in it, `reach` is
/// [`ReferenceSpace::reach`] for the horizon.
pub fn reference(
    space: &ReferenceSpace,
    reach: &[f64],
    from: &RefPoint,
    target: &Target,
    driven: &[bool],
) -> RefPoint {
    let mut r = from.clone();
    // Base position: a shared planar step (a free x or y stays put).
    let dx = if target.free[BASE_X] {
        0.0
    } else {
        target.point.base[0] - from.base[0]
    };
    let dy = if target.free[BASE_Y] {
        0.0
    } else {
        target.point.base[1] - from.base[1]
    };
    let dist = dx.hypot(dy);
    if dist > 0.0 {
        let step = dist.min(reach[BASE_X]) / dist;
        r.base[0] += dx * step;
        r.base[1] += dy * step;
    }
    if !target.free[BASE_YAW] {
        let d = Metric::difference(from, &target.point, BASE_YAW);
        r.base[2] += d.clamp(-reach[BASE_YAW], reach[BASE_YAW]);
    }
    for (j, &moves) in driven.iter().enumerate() {
        let i = FIRST_OBJECT + j;
        if moves && !target.free[i] {
            let d = target.point.objects[j] - from.objects[j];
            r.objects[j] += d.clamp(-reach[i], reach[i]);
        }
    }
    space.clamp(&mut r);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use locoman_compiler::AffordanceId;
    use std::f64::consts::PI;

    fn space() -> ReferenceSpace {
        ReferenceSpace {
            base_bounds: [[-5.0, 5.0], [-5.0, 5.0], [-PI, PI]],
            object_bounds: vec![[0.0, 2.0]],
            max_base_speed: 0.5,
            max_yaw_rate: 0.5,
            max_object_rates: vec![0.25],
            object_drivers: vec![vec![AffordanceId(0)]],
        }
    }

    #[test]
    fn steps_are_limited_per_group() {
        let s = space();
        let reach = s.reach(2.0); // 1 m, 1 rad, 0.5 units
        let from = RefPoint::new([0.0, 0.0, 3.0], vec![1.0]);
        let target = Target {
            point: RefPoint::new([3.0, 4.0, -3.0], vec![0.0]),
            free: vec![false; 4],
        };
        let r = reference(&s, &reach, &from, &target, &[false]);
        assert!((r.base[0] - 0.6).abs() < 1e-12 && (r.base[1] - 0.8).abs() < 1e-12);
        // 3 → −3 is 2π − 6 ≈ 0.283 rad counter-clockwise across ±π: reached in one step.
        assert!((r.base[2] + 3.0).abs() < 1e-12, "{}", r.base[2]);
        assert_eq!(r.objects[0], 1.0, "not driven: the object stays");
        let r = reference(&s, &reach, &from, &target, &[true]);
        assert!((r.objects[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn close_targets_are_reached_and_free_components_stay() {
        let s = space();
        let reach = s.reach(2.0);
        let from = RefPoint::new([1.0, 1.0, 0.0], vec![1.0]);
        let target = Target {
            point: RefPoint::new([1.2, 9.0, 0.0], vec![1.1]),
            free: vec![false, true, true, false],
        };
        let r = reference(&s, &reach, &from, &target, &[true]);
        assert_eq!(r, RefPoint::new([1.2, 1.0, 0.0], vec![1.1]));
    }
}
