//! A plan that moves an object, executed in the plant against that object: the push door
//! without recoil (`examples/door.loco`, variant `push_no_recoil`) is compiled through the real
//! dsl and compiler, and two consecutive segments are planned by the planner's mode solver at
//! test time, the second warm-started from the first's terminal state as the search chains
//! them: walk up to the door (keep the contacts), then establish the gripper on the door's
//! front surface and push it open. The door in the plant is built from the compiled task
//! (`task_objects`), so its hinge, inertia, damping and friction are the task's. Checks task
//! success (the door reaches the plan's final angle, the robot does not fall), base RMS ≤ 3 cm
//! and end-effector RMS ≤ 2 cm, with and without a 50 N, 0.2 s push on the base; a door with
//! twice the modelled damping is run and its outcome reported (docs/tracker.md).

mod common;
mod door_plan;

use locoman_compiler::ir::ProblemIr;
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_tracker::log::TrackingLog;
use locoman_tracker::objects::ObjectMismatch;
use locoman_tracker::plant::Push;
use locoman_tracker::playback::{TrackError, TrackOptions, track};
use locoman_tracker::task_objects::task_objects;
use std::sync::OnceLock;

/// The door push plan and its IR, planned once per test binary.
fn door_plan() -> &'static (ProblemIr, Plan) {
    static PLAN: OnceLock<(ProblemIr, Plan)> = OnceLock::new();
    PLAN.get_or_init(door_plan::plan_door_push)
}

fn options(ir: &ProblemIr) -> TrackOptions {
    TrackOptions {
        objects: task_objects(ir.data()).expect("the door is simulable"),
        ..TrackOptions::default()
    }
}

fn final_door_angle(plan: &Plan) -> f64 {
    plan.samples.last().expect("samples").object_positions[0]
}

fn report(name: &str, log: &TrackingLog) {
    let e = &log.errors;
    let last = log.samples.last().expect("samples");
    eprintln!(
        "{name}: {}, door error at the plan's end {:?} rad, after the hold {:.4} rad (plan \
         {:.4}), door RMS {:?}, final base error {:.4} m, {:.2} s",
        common::figures(log),
        e.plan_end_object_errors,
        last.object_positions[0],
        last.object_positions_ref[0],
        e.object_rms,
        e.final_base_error,
        log.duration
    );
}

/// The door log's invariants: simulated, one coordinate logged per sample with its reference.
fn check_log(log: &TrackingLog, plan: &Plan) {
    assert!(log.object_simulated);
    assert_eq!(log.object_coordinates, plan.object_coordinates);
    for s in &log.samples {
        assert_eq!(s.object_positions.len(), 1);
        assert_eq!(s.object_positions_ref.len(), 1);
    }
    assert_eq!(log.errors.final_object_errors.len(), 1);
}

#[test]
fn the_planned_door_push_is_executed_against_the_task_door() {
    let (ir, plan) = door_plan();
    let target = final_door_angle(plan);
    assert!(target > 0.1, "the plan opens the door: {target} rad");
    // Without the task's objects the plan is refused, not run robot-only.
    assert!(matches!(
        track(plan, ir.robot_model(), &TrackOptions::default()),
        Err(TrackError::Objects(_))
    ));
    // Objects that do not match the plan's coordinates are refused with a clear error.
    let mut two_doors = options(ir);
    two_doors.objects.extend(options(ir).objects);
    assert!(matches!(
        track(plan, ir.robot_model(), &two_doors),
        Err(TrackError::Option(m)) if m.contains("door.hinge")
    ));
    let log = track(plan, ir.robot_model(), &options(ir)).expect("the plan runs");
    report("door push", &log);
    check_log(&log, plan);
    assert!(log.success, "{:?}", log.failure);
    assert!(log.errors.base_position_rms <= 0.03);
    assert!(log.errors.ee_position_rms_all <= 0.02);
    // At the plan's end the door is at the plan's final angle (it then swings on in the
    // hold: the plan leaves it moving).
    let at_end = log.errors.plan_end_object_errors[0];
    assert!(
        at_end <= 0.05,
        "door {at_end} rad off the plan's {target} rad"
    );
    // The door was pushed open by the robot: it was closed at the start.
    assert!(log.samples[0].object_positions[0].abs() < 1e-6);
}

#[test]
fn the_door_push_survives_a_50_n_push_on_the_base() {
    let (ir, plan) = door_plan();
    let options = TrackOptions {
        pushes: vec![Push {
            // While the gripper pushes the door.
            start: 2.2,
            duration: 0.2,
            force: Vector3::new(50.0, 0.0, 0.0),
        }],
        ..options(ir)
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report("door push, 50 N forward", &log);
    check_log(&log, plan);
    assert!(log.success, "{:?}", log.failure);
    assert!(log.errors.base_position_rms <= 0.03);
    assert!(log.errors.ee_position_rms_all <= 0.02);
}

/// Two and ten times the modelled hinge damping: the controller still exerts the planned
/// force, so the door lags the nominal run, more with more damping. The outcomes are
/// reported (docs/tracker.md); the test checks that the mismatch reaches the plant (the door
/// ends behind the nominal run, monotonically in the damping) and that the robot does not
/// fall.
#[test]
fn a_more_damped_door_lags_the_plan() {
    let (ir, plan) = door_plan();
    let nominal = track(plan, ir.robot_model(), &options(ir)).expect("the plan runs");
    let end = |l: &TrackingLog| l.samples.last().unwrap().object_positions[0];
    let mut previous = end(&nominal);
    for factor in [2.0, 10.0] {
        let options = TrackOptions {
            mismatch: Some(ObjectMismatch {
                damping: factor,
                ..ObjectMismatch::default()
            }),
            ..options(ir)
        };
        let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
        report(&format!("door push, damping ×{factor}"), &log);
        check_log(&log, plan);
        assert!(
            end(&log) < previous,
            "damping ×{factor}: {} rad, less damped {previous} rad",
            end(&log),
        );
        previous = end(&log);
        assert!(
            log.failure
                .as_deref()
                .is_none_or(|f| !f.starts_with("fell")),
            "{:?}",
            log.failure
        );
    }
}

/// The planned contact force fed forward, against leaving the door to the gripper's position
/// PD alone: reported (docs/tracker.md); both runs must succeed.
#[test]
fn object_force_feedforward_against_position_control_alone() {
    let (ir, plan) = door_plan();
    let gripper = plan
        .robot
        .end_effectors
        .iter()
        .position(|e| e == "gripper")
        .expect("a gripper");
    for feedforward in [true, false] {
        let options = TrackOptions {
            object_force_feedforward: feedforward,
            ..options(ir)
        };
        let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
        report(
            &format!("door push, force feed-forward {feedforward}"),
            &log,
        );
        eprintln!("  gripper RMS {:.4} m", log.errors.ee_position_rms[gripper]);
        assert!(log.success, "{:?}", log.failure);
    }
}
