//! The push door opened and traversed (`examples/door.loco`, variant `push_no_recoil`), the
//! whole searched plan rather than `track_door.rs`'s two hand-chained segments: planned end
//! to end at test time by the planner's bilevel search (seed 1, without polishing, as
//! `track_valve.rs`) and executed in the plant against the task's door (`task_objects`: hinge,
//! inertia, damping, Coulomb friction, the front and back surfaces as one-sided pads). The
//! plan walks up, pushes the door open with the gripper while walking, lets go, walks through
//! the doorway and, in its last segment, reaches back to push the door to its final angle.
//!
//! What holds and what does not (docs/tracker.md, "The searched obstacle and door plans"):
//! every segment but the last is executed within the figures — the door opened to
//! within 0.05 rad of the plan, the robot through the doorway past the door plane — with and
//! without a 50 N, 0.2 s push on the base while the gripper pushes the door. The last segment
//! is not: it brakes the walk on one foot (the plan puts the whole weight and −211 N of
//! braking friction on the right front foot for 0.3 s, its diagonal partner unloaded), the
//! controller does not reproduce that braking and the base runs 0.3 m ahead of the plan
//! (6.1 s on the plan of 2026-12-18). The whole plan's outcome is run and printed, not
//! asserted, so that the failure stays visible in the test output.

mod common;

use locoman_compiler::ir::{ObjectKindIr, ProblemIr};
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_tracker::log::TrackingLog;
use locoman_tracker::plant::Push;
use locoman_tracker::playback::{TrackOptions, track};
use std::sync::OnceLock;

/// The door task's IR and its plan, planned once per test binary.
fn door_plan() -> &'static (ProblemIr, Plan) {
    static PLAN: OnceLock<(ProblemIr, Plan)> = OnceLock::new();
    PLAN.get_or_init(|| common::plan_example("door.loco", "push_no_recoil", 1))
}

/// Where the tracked part of the plan ends: one sample before its last segment begins.
fn before_last_segment(plan: &Plan) -> f64 {
    let last = plan.segments.last().expect("segments");
    last.t0 - 1.0 / plan.sample_rate
}

/// The door plane: x of the hinge anchor (the door is closed across the corridor at x).
fn door_plane(ir: &ProblemIr) -> f64 {
    match &ir.data().objects[0].kind {
        ObjectKindIr::Articulated { anchor, .. } => anchor[0],
        ObjectKindIr::Planar { .. } => panic!("the door is articulated"),
    }
}

fn report(name: &str, log: &TrackingLog) {
    let e = &log.errors;
    let last = log.samples.last().expect("samples");
    eprintln!(
        "{name}: {}; door at the end {:.4} rad (plan {:.4}), error at the end {:?} rad, door \
         RMS {:?} rad; base at the end {:.3?}, final base error {:.4} m; {:.2} s simulated",
        common::figures(log),
        last.object_positions[0],
        last.object_positions_ref[0],
        e.plan_end_object_errors,
        e.object_rms,
        last.base_position,
        e.final_base_error,
        log.duration
    );
}

/// Task success up to the last segment and the figures: the door within 0.05 rad of
/// the plan (what `success` requires of a run stopped there), opened by the robot (closed at
/// the start, the plan has it past 0.9 rad there), the robot past the door plane at the plan's
/// base position within the tracker's 5 cm, no fall.
fn check(log: &TrackingLog, ir: &ProblemIr) {
    assert!(log.object_simulated);
    common::assert_success_and_figures(log);
    assert!(log.samples[0].object_positions[0].abs() < 1e-6);
    let last = log.samples.last().expect("samples");
    assert!(
        last.object_positions_ref[0] > 0.9,
        "the plan has the door open: {} rad",
        last.object_positions_ref[0]
    );
    let off = log.errors.plan_end_object_errors[0];
    assert!(off <= 0.05, "door {off} rad off the plan");
    // Past the door plane by more than the robot's half length (0.35 m hip offset + feet).
    let plane = door_plane(ir);
    assert!(
        last.base_position[0] > plane + 0.4,
        "base at x = {} m, door plane at {plane} m",
        last.base_position[0]
    );
    assert!(log.errors.final_base_error <= 0.05);
}

#[test]
fn the_searched_door_plan_opens_the_door_and_walks_through_it() {
    let (ir, plan) = door_plan();
    let until = before_last_segment(plan);
    let options = TrackOptions {
        until: Some(until),
        ..common::task_options(ir)
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report(&format!("door traverse, up to {until:.2} s"), &log);
    check(&log, ir);
    common::report_whole_plan(ir, plan, Vec::new(), "door traverse", report);
}

#[test]
fn the_door_traverse_survives_a_50_n_push_on_the_base() {
    let (ir, plan) = door_plan();
    let until = before_last_segment(plan);
    // Half-way through the push: the plan's door at half its angle where the run stops, the
    // gripper on the door's front.
    let at_stop = plan
        .samples
        .iter()
        .rev()
        .find(|s| s.t <= until + 1e-9)
        .expect("samples")
        .object_positions[0];
    let mid = plan
        .samples
        .iter()
        .find(|s| s.object_positions[0] >= at_stop / 2.0)
        .expect("the plan opens the door");
    let g = plan
        .robot
        .end_effectors
        .iter()
        .position(|e| e == "gripper")
        .expect("a gripper");
    assert_eq!(mid.end_effectors[g].contact, "front", "t = {} s", mid.t);
    let push = Push {
        start: mid.t,
        duration: 0.2,
        force: Vector3::new(50.0, 0.0, 0.0),
    };
    let options = TrackOptions {
        pushes: vec![push],
        until: Some(until),
        ..common::task_options(ir)
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report(
        &format!(
            "door traverse, 50 N forward at {:.2} s, up to {until:.2} s",
            mid.t
        ),
        &log,
    );
    check(&log, ir);
    common::report_whole_plan(ir, plan, vec![push], "door traverse, 50 N forward", report);
}
