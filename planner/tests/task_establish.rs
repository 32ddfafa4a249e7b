//! The SQP's filter on the door's establish-contact mode (`examples/door.loco`,
//! `push_no_recoil`, the gripper reaching the door's `front` from the start state): with a
//! filter that only compares against the current iterate, these segments cycle through the
//! same three to eight iterates forever (lower cost, then lower violation, then back); with the
//! filter's memory of earlier iterates they converge.

#[path = "task_common/mod.rs"]
mod task_common;

use locoman_compiler::{Action, AffordanceId, EndEffectorId, RuleTable};
use locoman_planner::ocp::{SqpSettings, SqpStatus};
use locoman_planner::search::{ModeSolver, RefPoint, SegmentRequest};
use locoman_planner::task::OcpModeSolver;

#[test]
fn establishing_the_door_contact_from_the_start_converges() {
    let ir = task_common::example("door.loco", Some("push_no_recoil"));
    let settings = SqpSettings {
        max_iter: 100,
        ..SqpSettings::default()
    };
    let solver = OcpModeSolver::new(&ir, settings).unwrap();
    let table = RuleTable::build(ir.rules().clone());
    let data = ir.data();
    let gripper = task_common::end_effector(&ir, "gripper");
    let front = task_common::affordance(&ir, "front");
    let action = Action::Establish(EndEffectorId(gripper as u16), AffordanceId(front as u16));
    let mode = task_common::mode(&table, ir.start_state(), action);
    let start = solver.start().clone();
    // (base x, door angle): references that cycled at the iteration limit before.
    for (x, door) in [(0.3, 0.0), (0.45, 0.1), (0.2, 0.05)] {
        let reference = RefPoint::new([x, 0.0, 0.0], vec![door]);
        let out = solver
            .solve(SegmentRequest {
                from: &start,
                mode: &mode,
                reference: &reference,
                horizon: data.planner.horizon,
                warm_start: None,
            })
            .unwrap_or_else(|f| panic!("reference ({x}, {door}): {}", f.reason));
        let result = &out.segment.result;
        eprintln!(
            "reference ({x}, {door}): {} iterations, door at {:.3} rad",
            result.iterations, out.terminal.objects[0]
        );
        assert_eq!(result.status, SqpStatus::Converged);
        assert!(out.violation <= 1e-6, "violation {}", out.violation);
    }
}
