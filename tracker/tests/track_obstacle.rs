//! The movable obstacle pushed aside by the arm (`examples/obstacle.loco`, variant `arm`: a
//! 2 kg box across a corridor), planned end to end at test time by the planner's bilevel
//! search (seed 1, without polishing, as `track_valve.rs`) and executed in the plant against
//! the task's box, built from the compiled task (`task_objects`): a planar body sliding and
//! yawing on the ground under the task's smooth Coulomb law, its four sides as one-sided pads.
//!
//! What holds and what does not (docs/tracker.md, "The searched obstacle and door plans"):
//! the plan's first push — the gripper reaches the box's near side at 1.6 m/s, stops on it and
//! shoves it 7 cm, and the box comes to rest — is executed within the figures, the box
//! within 5 cm of the plan, with and without a 50 N, 0.2 s lateral push on the base while the
//! gripper pushes the box. The rest of the 9.8 s plan is not: its later pushes are single-knot
//! kicks (23–50 N for 0.05 s) that set the box sliding and rely on the task's friction law to
//! stop it where the plan wants it; in the plant the box departs from the plan from the second
//! kick on (6 cm and 0.2 rad off at 2.5 s), ends up in the robot's path and the robot falls
//! (4.8 s on the plan of 2026-12-18). The whole plan's outcome is run and printed, not
//! asserted, so that the failure stays visible in the test output.

mod common;

use locoman_compiler::ir::ProblemIr;
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_tracker::log::TrackingLog;
use locoman_tracker::plant::Push;
use locoman_tracker::playback::{TrackOptions, track};
use std::sync::OnceLock;

/// The obstacle task's IR and its plan, planned once per test binary.
fn obstacle_plan() -> &'static (ProblemIr, Plan) {
    static PLAN: OnceLock<(ProblemIr, Plan)> = OnceLock::new();
    PLAN.get_or_init(|| common::plan_example("obstacle.loco", "arm", 1))
}

/// The gripper's index among the plan's end effectors.
fn gripper(plan: &Plan) -> usize {
    plan.robot
        .end_effectors
        .iter()
        .position(|e| e == "gripper")
        .expect("a gripper")
}

/// The plan's first push: when the gripper first touches the box, and when the box the push
/// set sliding first comes to rest again (planar speed below 5 mm/s).
fn first_push(plan: &Plan) -> (f64, f64) {
    let g = gripper(plan);
    let start = plan
        .samples
        .iter()
        .position(|s| s.end_effectors[g].contact != "none")
        .expect("the plan pushes the box");
    let rest = plan.samples[start + 1..]
        .iter()
        .find(|s| s.object_velocities[0].hypot(s.object_velocities[1]) < 0.005)
        .expect("the box comes to rest after the first push");
    (plan.samples[start].t, rest.t)
}

/// The plan's box pose at `t` (the sample at or before it).
fn planned_box(plan: &Plan, t: f64) -> [f64; 3] {
    let s = plan
        .samples
        .iter()
        .rev()
        .find(|s| s.t <= t + 1e-9)
        .expect("samples");
    [
        s.object_positions[0],
        s.object_positions[1],
        s.object_positions[2],
    ]
}

fn report(name: &str, log: &TrackingLog) {
    let e = &log.errors;
    let last = log.samples.last().expect("samples");
    eprintln!(
        "{name}: {}; box (x, y, yaw) at the end {:.3?}, plan {:.3?}, error at the end {:.3?}, \
         box RMS {:.3?}; final base error {:.4} m; {:.2} s simulated",
        common::figures(log),
        last.object_positions,
        last.object_positions_ref,
        e.plan_end_object_errors,
        e.object_rms,
        e.final_base_error,
        log.duration
    );
}

/// Task success of the first push and the figures: the box was pushed forward by the
/// robot (by more than 1 cm; the plan pushes it 7 cm) and is within the tracker's object
/// tolerance (5 cm, 0.05 rad) of the plan when the box comes to rest (what `success` requires
/// of a run stopped there), no fall.
fn check_first_push(log: &TrackingLog, plan: &Plan, rest: f64) {
    assert!(log.object_simulated);
    common::assert_success_and_figures(log);
    let start = &log.samples[0].object_positions;
    let end = &log.samples.last().expect("samples").object_positions;
    let planned = planned_box(plan, rest);
    let planned_shift = planned[0] - start[0];
    assert!(
        planned_shift > 0.03,
        "the plan pushes the box {planned_shift} m"
    );
    let shift = end[0] - start[0];
    assert!(
        shift > 0.01,
        "the box moved {shift} m, the plan {planned_shift} m"
    );
    for (i, off) in log.errors.plan_end_object_errors.iter().enumerate() {
        assert!(
            *off <= 0.05,
            "box coordinate {i} {off} off the plan at rest"
        );
    }
}

#[test]
fn the_first_push_of_the_searched_obstacle_plan_is_executed_against_the_task_box() {
    let (ir, plan) = obstacle_plan();
    let (touch, rest) = first_push(plan);
    let options = TrackOptions {
        until: Some(rest),
        ..common::task_options(ir)
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report(
        &format!(
            "obstacle, first push (gripper on the box at {touch:.2} s, box at rest {rest:.2} s)"
        ),
        &log,
    );
    check_first_push(&log, plan, rest);
    common::report_whole_plan(ir, plan, Vec::new(), "obstacle", report);
}

#[test]
fn the_first_push_survives_a_50_n_lateral_push_on_the_base() {
    let (ir, plan) = obstacle_plan();
    let (touch, rest) = first_push(plan);
    for fy in [50.0, -50.0] {
        let push = Push {
            // While the gripper pushes the box.
            start: touch,
            duration: 0.2,
            force: Vector3::new(0.0, fy, 0.0),
        };
        let options = TrackOptions {
            pushes: vec![push],
            until: Some(rest),
            ..common::task_options(ir)
        };
        let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
        report(
            &format!("obstacle, first push, {fy} N lateral at {touch:.2} s"),
            &log,
        );
        check_first_push(&log, plan, rest);
    }
    common::report_whole_plan(
        ir,
        plan,
        vec![Push {
            start: touch,
            duration: 0.2,
            force: Vector3::new(0.0, 50.0, 0.0),
        }],
        "obstacle, 50 N lateral",
        report,
    );
}
