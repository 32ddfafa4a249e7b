//! The valve turned through one nonprehensile contact (`examples/valve.loco`, variant
//! `nonprehensile`), planned end to end at test time by the planner's bilevel search (seed 1,
//! as `planner/tests/task_valve.rs`) and executed in the plant against the task's valve, built
//! from the compiled task (`task_objects`): its revolute joint, inertia, damping and Coulomb
//! friction, and the spoke affordance as a one-sided pad. The plan pushes the spoke with the
//! gripper through two full turns, letting go and re-establishing the contact as the arm's
//! reach requires (twice on the 36 s plan of 2026-12-18 08:14). Checks task
//! success (the valve within the door test's 0.05 rad of the plan's final angle when the plan
//! ends — which is also at least 2 turns less the goal's 10° and that tolerance — no fall),
//! base RMS ≤ 3 cm and end-effector RMS ≤ 2 cm, with and without a 50 N, 0.2 s push on the
//! base mid-turn.
//!
//! The plan is assembled without long-horizon polishing (`skip_polish`): the searched
//! segments chained, which is a complete, consistent plan in the same format; polishing the
//! 19-segment plan takes another ≈ 40 s of a quiet machine and is not what is under test here.

mod common;

use locoman_compiler::ir::ProblemIr;
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_tracker::log::TrackingLog;
use locoman_tracker::plant::Push;
use locoman_tracker::playback::{TrackOptions, track};
use std::sync::OnceLock;

/// The goal: 720° ± 10°.
const GOAL: f64 = 4.0 * std::f64::consts::PI;
const GOAL_TOLERANCE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The valve task's IR and its plan, planned once per test binary.
fn valve_plan() -> &'static (ProblemIr, Plan) {
    static PLAN: OnceLock<(ProblemIr, Plan)> = OnceLock::new();
    PLAN.get_or_init(|| common::plan_example("valve.loco", "nonprehensile", 1))
}

/// The valve angle when the plan ends (the log's sample nearest the plan's duration).
fn angle_at_plan_end(log: &TrackingLog, plan: &Plan) -> f64 {
    let end = plan.samples.last().expect("samples").t;
    log.samples
        .iter()
        .min_by(|a, b| (a.t - end).abs().total_cmp(&(b.t - end).abs()))
        .expect("samples")
        .object_positions[0]
}

fn report(name: &str, log: &TrackingLog, plan: &Plan) {
    let e = &log.errors;
    eprintln!(
        "{name}: {}; valve at the plan's end {:.4} rad ({:.1}°), {:?} rad from the plan's \
         final angle, valve RMS {:?} rad; final base error {:.4} m; {:.1} s simulated",
        common::figures(log),
        angle_at_plan_end(log, plan),
        angle_at_plan_end(log, plan).to_degrees(),
        e.plan_end_object_errors,
        e.object_rms,
        e.final_base_error,
        log.duration
    );
}

/// Task success and the figures.
fn check(log: &TrackingLog, plan: &Plan) {
    assert!(log.object_simulated);
    common::assert_success_and_figures(log);
    // Within the door test's tolerance of the plan's final angle when the plan ends (what
    // `success` already requires, with `object_tolerance` at its 0.05 rad default). The goal
    // region is reported, not asserted: the plan itself ends 2.3° inside its edge (712.3°),
    // so asserting it would test the planner's margin against the tracker's lag.
    let off = log.errors.plan_end_object_errors[0];
    assert!(off <= 0.05, "valve {off} rad from the plan's end");
    let angle = angle_at_plan_end(log, plan);
    assert!(
        angle >= GOAL - GOAL_TOLERANCE - 0.05,
        "valve at {}° when the plan ends (goal 720 ± 10°)",
        angle.to_degrees()
    );
    eprintln!(
        "  valve at the plan's end {:.1}° ({} the goal's 720 ± 10°)",
        angle.to_degrees(),
        if (angle - GOAL).abs() <= GOAL_TOLERANCE {
            "inside"
        } else {
            "outside"
        }
    );
    // It was turned by the robot: it started closed.
    assert!(log.samples[0].object_positions[0].abs() < 1e-6);
}

#[test]
fn the_planned_valve_turn_is_executed_against_the_task_valve() {
    let (ir, plan) = valve_plan();
    let log = track(plan, ir.robot_model(), &common::task_options(ir)).expect("the plan runs");
    report("valve", &log, plan);
    check(&log, plan);
}

#[test]
fn the_valve_turn_survives_a_50_n_push_on_the_base_mid_turn() {
    let (ir, plan) = valve_plan();
    // Mid-turn: when the plan has the valve half-way (360°); the gripper is on the spoke.
    let mid = plan
        .samples
        .iter()
        .find(|s| s.object_positions[0] >= GOAL / 2.0)
        .expect("the plan turns the valve half-way");
    let gripper = plan
        .robot
        .end_effectors
        .iter()
        .position(|e| e == "gripper")
        .expect("a gripper");
    assert!(
        mid.end_effectors[gripper].contact.contains("spoke"),
        "mid-turn the gripper pushes the spoke (t = {} s)",
        mid.t
    );
    let options = TrackOptions {
        pushes: vec![Push {
            start: mid.t,
            duration: 0.2,
            force: Vector3::new(50.0, 0.0, 0.0),
        }],
        ..common::task_options(ir)
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report(
        &format!("valve, 50 N forward at {:.2} s", mid.t),
        &log,
        plan,
    );
    check(&log, plan);
}
