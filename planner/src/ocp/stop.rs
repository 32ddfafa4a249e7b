//! An object's range limits as rigid stops in its dynamics.
//!
//! The object model's passive dynamics (`locoman_model::object`) leave the range to the
//! planner, which bounds the object coordinate in every QP. A bound without a reaction is not
//! the physics of a stop: a dishwasher door closed at its upper limit has gravity and its
//! spring pushing it further shut, so its unconstrained acceleration at rest is `+0.56 rad/s²`
//! and the first shooting interval already carries it past the bound — with no contact yet to
//! hold it, every linearisation was primal infeasible at the first QP, whatever the mode.
//!
//! The stop's reaction is unilateral: while the coordinate rests on a limit (within
//! [`AT_STOP`], not leaving it faster than [`AT_REST`]) it cancels exactly the acceleration
//! into the limit and nothing else. Only the value is clamped; the derivatives stay those of
//! the free object, so a linearisation at the stop still sees that a pull moves the object out
//! of it, and the QP's bound on the coordinate carries the unilateral side (pushing further
//! in is what the bound forbids; its multiplier is the stop's reaction).

use locoman_model::object::{ObjectKind, ObjectModel};
use nalgebra::DVector;

/// Distance (rad or m) from a range limit within which the object rests on its stop: the
/// QP's bound lands iterates on the limit only to its own tolerance.
pub const AT_STOP: f64 = 1e-6;

/// Speed (rad/s or m/s) away from a limit below which the object still rests on it.
pub const AT_REST: f64 = 1e-4;

/// Cancel the components of `acc` that push the object at `(q, v)` into a range limit it
/// rests on (see the module documentation).
pub fn hold(obj: &ObjectModel, q: &DVector<f64>, v: &DVector<f64>, acc: &mut DVector<f64>) {
    let ObjectKind::Articulated(joint) = obj.kind() else {
        return;
    };
    let Some([lo, hi]) = joint.range else {
        return;
    };
    let (q, v, a) = (q[0], v[0], &mut acc[0]);
    let on_upper = q >= hi - AT_STOP && v > -AT_REST && *a > 0.0;
    let on_lower = q <= lo + AT_STOP && v < AT_REST && *a < 0.0;
    if on_upper || on_lower {
        *a = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use locoman_model::object::{ArticulatedJoint, JointType};
    use nalgebra::{Isometry3, Vector3};

    fn door(range: Option<[f64; 2]>) -> ObjectModel {
        let mut j = ArticulatedJoint::revolute(Isometry3::identity(), Vector3::y_axis(), 1.0);
        assert_eq!(j.joint_type, JointType::Revolute);
        j.range = range;
        ObjectModel::new("door", ObjectKind::Articulated(j), Vec::new()).expect("valid door")
    }

    fn held(obj: &ObjectModel, q: f64, v: f64, a: f64) -> f64 {
        let mut acc = DVector::from_element(1, a);
        hold(
            obj,
            &DVector::from_element(1, q),
            &DVector::from_element(1, v),
            &mut acc,
        );
        acc[0]
    }

    #[test]
    fn a_stop_takes_only_the_push_into_it() {
        let obj = door(Some([-1.0, 0.0]));
        assert_eq!(
            held(&obj, 0.0, 0.0, 0.5),
            0.0,
            "pushed shut at the upper stop"
        );
        assert_eq!(
            held(&obj, 0.0, 0.0, -0.5),
            -0.5,
            "pulled open at the upper stop"
        );
        assert_eq!(held(&obj, -1.0, 0.0, -0.5), 0.0, "pushed at the lower stop");
        assert_eq!(held(&obj, -1.0, 0.0, 0.5), 0.5, "pulled off the lower stop");
        assert_eq!(held(&obj, -0.5, 0.0, 0.5), 0.5, "inside the range");
        assert_eq!(held(&obj, 0.0, -0.1, 0.5), 0.5, "leaving the stop");
    }

    #[test]
    fn an_unlimited_object_has_no_stop() {
        let obj = door(None);
        assert_eq!(held(&obj, 0.0, 0.0, 0.5), 0.5);
    }
}
