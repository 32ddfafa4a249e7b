//! Physical consistency of converged pushing segments (issue 5): the gripper turns a valve
//! through one nonprehensile point contact and pushes a no-recoil door ~20° open through a
//! nonprehensile surface contact, the feet standing; and an unreachable affordance.

mod ocp_common;

use locoman_planner::ocp::{Phase, PhaseKind, SegmentSolver, SqpSettings, SqpStatus, TermKind};
use ocp_common::objects::*;
use ocp_common::*;

const T: f64 = 1.4;
const DT: f64 = 0.05;

fn report(name: &str, r: &locoman_planner::ocp::SegmentResult) {
    eprintln!(
        "{name}: {:?} after {} iterations, cost {:.3}, violation {:.2e}, {:?}",
        r.status, r.iterations, r.cost, r.violation_norm, r.message
    );
}

#[test]
fn valve_turns_through_a_point_contact() {
    let (model, x0) = with_object(valve_at(gripper_at_standing()));
    let target = -0.5;
    let s = pushing_structure(&model, &x0, T, DT, pressing(T), target);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    report("valve", &r);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    let p = check_physics(&model, &s, &r);
    eprintln!("{p:?}");
    assert_object_physical(&model, DT, &p);
    let lay = model.layout();
    let q_end = r.trajectory.x.last().unwrap()[lay.object_q()];
    assert!(
        (q_end - target).abs() < 0.05,
        "valve ends at {q_end} rad, target {target}"
    );
    // The valve only turns because the gripper pushes it: it is pressed (not just touched).
    let fz_max = r
        .trajectory
        .u
        .iter()
        .map(|u| u[lay.wrench(GRIPPER) + 2])
        .fold(0.0, f64::max);
    assert!(fz_max > 0.1, "gripper normal force {fz_max} N");
}

#[test]
fn door_opens_twenty_degrees_through_a_surface_contact() {
    let (model, x0) = with_object(door_at(gripper_at_standing()));
    let target = 20f64.to_radians();
    let s = pushing_structure(&model, &x0, T, DT, pressing(T), target);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    report("door", &r);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    let p = check_physics(&model, &s, &r);
    eprintln!("{p:?}");
    assert_object_physical(&model, DT, &p);
    let lay = model.layout();
    let q_end = r.trajectory.x.last().unwrap()[lay.object_q()];
    assert!(
        (q_end - target).abs() < 3f64.to_radians(),
        "door ends at {:.1}°",
        q_end.to_degrees()
    );
    // The contact point stays on the panel rectangle (half extents 0.25 × 0.2 about its centre).
    for x in &r.trajectory.x {
        let rel = relative_position(&model, x, GRIPPER, 0);
        assert!(
            rel.x.abs() <= 0.25 + 1e-6 && rel.y.abs() <= 0.2 + 1e-6 && rel.z.abs() < 1e-3,
            "{rel:?}"
        );
    }
    assert!(r.violation_of(TermKind::ContactSticking) <= 1e-6);
}

/// Establishing a contact with an affordance 1.5 m above the gripper cannot be done: the
/// solve ends `Infeasible` (the projection steps of the restoration stall, or a QP has no
/// feasible point) well before the iteration limit, with finite numbers, and does not panic.
#[test]
fn unreachable_affordance_is_infeasible() {
    let p_g = gripper_at_standing() + nalgebra::Vector3::new(0.0, 0.0, 1.5);
    let (model, x0) = with_object(valve_at(p_g));
    let arm = vec![
        Phase {
            t0: 0.0,
            t1: 0.7,
            kind: PhaseKind::Free,
        },
        Phase {
            t0: 0.7,
            t1: T,
            kind: PhaseKind::Nonprehensile {
                affordance: 0,
                mu: CONTACT_MU,
                establish: true,
            },
        },
    ];
    let s = pushing_structure(&model, &x0, T, DT, arm, 0.0);
    let settings = SqpSettings::default();
    let max_iter = settings.max_iter;
    let mut solver = SegmentSolver::new(&model, s, settings).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    report("unreachable", &r);
    assert_eq!(r.status, SqpStatus::Infeasible, "{:?}", r.message);
    assert!(
        r.iterations <= max_iter / 2,
        "{} iterations to find the mode infeasible",
        r.iterations
    );
    assert!(r.cost.is_finite() && r.violation_norm.is_finite());
    assert!(
        r.trajectory
            .x
            .iter()
            .chain(&r.trajectory.u)
            .all(|v| v.iter().all(|a| a.is_finite()))
    );
    assert!(r.violation_of(TermKind::ContactEstablish) > 0.1);
}

/// Establishing inside the segment: the arm moves freely, then from the switch time (0.7 s)
/// presses the valve spoke 6 cm away from where the gripper starts; the switch-time equality
/// puts the gripper on the spoke, and the contact then holds. The gripper arrives at rest on
/// the spoke (no impact at the switch): over the last interval before it, its velocity
/// relative to the spoke is zero.
#[test]
fn establishing_a_contact_reaches_the_affordance_at_the_switch() {
    let p_g = gripper_at_standing() + nalgebra::Vector3::new(0.04, 0.0, -0.045);
    let (model, x0) = with_object(valve_at(p_g));
    let arm = vec![
        Phase {
            t0: 0.0,
            t1: 0.7,
            kind: PhaseKind::Free,
        },
        Phase {
            t0: 0.7,
            t1: T,
            kind: PhaseKind::Nonprehensile {
                affordance: 0,
                mu: CONTACT_MU,
                establish: true,
            },
        },
    ];
    let s = pushing_structure(&model, &x0, T, DT, arm, -0.2);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    report("establish", &r);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    let p = check_physics(&model, &s, &r);
    eprintln!("{p:?}");
    assert_object_physical(&model, DT, &p);
    let k_s = 14;
    assert!(relative_position(&model, &r.trajectory.x[0], GRIPPER, 0).norm() > 0.05);
    for k in k_s..r.trajectory.x.len() {
        let rel = relative_position(&model, &r.trajectory.x[k], GRIPPER, 0);
        assert!(rel.norm() < 1e-5, "node {k}: gripper {rel:?} off the spoke");
    }
    let before = relative_position(&model, &r.trajectory.x[k_s - 1], GRIPPER, 0);
    let at = relative_position(&model, &r.trajectory.x[k_s], GRIPPER, 0);
    let arrival = (at - before).norm() / DT;
    assert!(arrival <= 1e-3, "gripper arrives at {arrival:.3e} m/s");
    // Before the switch the valve is not touched: it stays at rest.
    let lay = model.layout();
    for k in 0..=k_s {
        assert!(r.trajectory.x[k][lay.object_q()].abs() < 1e-9);
    }
}

/// Breaking: pressing the door panel until 0.7 s, then zero wrench and 3 cm clearance off
/// the panel at the end of the release phase.
#[test]
fn breaking_a_contact_releases_and_clears() {
    let (model, x0) = with_object(door_at(gripper_at_standing()));
    let arm = vec![
        Phase {
            t0: 0.0,
            t1: 0.7,
            kind: PhaseKind::Nonprehensile {
                affordance: 0,
                mu: CONTACT_MU,
                establish: false,
            },
        },
        Phase {
            t0: 0.7,
            t1: T,
            kind: PhaseKind::Release {
                affordance: 0,
                clearance: 0.03,
            },
        },
    ];
    let s = pushing_structure(&model, &x0, T, DT, arm, 0.1);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    report("break", &r);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    let p = check_physics(&model, &s, &r);
    assert_object_physical(&model, DT, &p);
    let n = r.trajectory.u.len();
    let rel = relative_position(&model, &r.trajectory.x[n - 1], GRIPPER, 0);
    assert!(rel.z >= 0.03 - 1e-6, "clearance {:.4} m", rel.z);
}

/// Turning the valve by a grasped handle: the gripper frame stays on the grasp frame (zero
/// relative twist), wrench components within their limits.
#[test]
fn grasped_valve_turns_with_zero_relative_twist() {
    let (model, x0) = with_object(valve_with_handle(gripper_pose_at_standing()));
    let target = 0.4;
    let s = pushing_structure(&model, &x0, T, DT, grasping(T), target);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    report("grasp", &r);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    let p = check_physics(&model, &s, &r);
    eprintln!("{p:?}");
    assert_object_physical(&model, DT, &p);
    let lay = model.layout();
    let q_end = r.trajectory.x.last().unwrap()[lay.object_q()];
    assert!((q_end - target).abs() < 0.05, "valve ends at {q_end} rad");
    // Relative rotation of gripper and grasp frame, from independent kinematics at every node.
    let obj = model.object().unwrap();
    let robot = model.robot();
    let frame = model.end_effectors()[GRIPPER].frame;
    let mut data = locoman_model::KinematicsData::new(robot);
    for x in &r.trajectory.x {
        robot.forward_kinematics(&mut data, &configuration(&model, x));
        let qo = nalgebra::DVector::from_element(1, x[lay.object_q()]);
        let rc = obj.affordance_pose(&qo, 0).rotation.to_rotation_matrix();
        let re = nalgebra::Rotation3::from_matrix_unchecked(*data.frame_rotation(frame));
        // ‖R_rel − I‖_F = 2√2 |sin(θ/2)| ≈ √2 θ (robust where acos is not).
        let rel = rc.inverse() * re;
        let ang = (rel.matrix() - nalgebra::Matrix3::identity()).norm() / 2f64.sqrt();
        assert!(ang < 1e-3, "gripper turned {ang} rad against the handle");
    }
    for u in &r.trajectory.u {
        let w = u.rows(lay.wrench(GRIPPER), 6);
        assert!(w.rows(0, 3).amax() <= 60.0 + 1e-6 && w.rows(3, 3).amax() <= 10.0 + 1e-6);
    }
}

/// Object range limits: the valve's range stops at −0.2 rad, short of the −0.5 rad target;
/// the solution turns it to the limit and no further.
#[test]
fn object_range_limits_are_kept() {
    let mut valve = valve_at(gripper_at_standing());
    let joint = match valve.kind() {
        locoman_model::object::ObjectKind::Articulated(j) => {
            let mut j = j.clone();
            j.range = Some([-0.2, 1.2]);
            j
        }
        _ => unreachable!(),
    };
    valve = locoman_model::object::ObjectModel::new(
        "valve",
        locoman_model::object::ObjectKind::Articulated(joint),
        valve.affordances().to_vec(),
    )
    .unwrap();
    let (model, x0) = with_object(valve);
    let s = pushing_structure(&model, &x0, T, DT, pressing(T), -0.5);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    report("range", &r);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    assert_object_physical(&model, DT, &check_physics(&model, &s, &r));
    let lay = model.layout();
    let q: Vec<f64> = r.trajectory.x.iter().map(|x| x[lay.object_q()]).collect();
    assert!(q.iter().all(|&v| v >= -0.2 - 1e-9), "{q:?}");
    assert!(*q.last().unwrap() < -0.19, "pushed to the limit: {q:?}");
    assert!(r.violation_of(TermKind::ObjectRange) <= 1e-9);
}
