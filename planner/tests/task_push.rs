//! The OCP mode solver on the push door without recoil (`examples/door.loco`,
//! `push_no_recoil`), through the IR bridge: the gripper establishes the door's front surface
//! inside a segment and pushes it open; the segment converges and is physically consistent
//! (dynamics, Newton–Euler balance, cones, sticking contacts) by an evaluation separate from the
//! solver's residuals.

#[path = "ocp_common/mod.rs"]
mod ocp_common;
#[path = "task_common/mod.rs"]
mod task_common;

use locoman_compiler::ir::ProblemIr;
use locoman_compiler::{Action, AffordanceId, EndEffectorId, RuleTable};
use locoman_planner::ocp::{PhaseKind, SqpStatus};
use locoman_planner::search::{Edge, Mode, ModeSolver, NodeId, RefPoint, SegmentRequest};
use locoman_planner::task::assemble::{PlanMeta, assemble_plan};
use locoman_planner::task::{OcpModeSolver, TaskSegment, TaskState};

fn door() -> ProblemIr {
    task_common::example("door.loco", Some("push_no_recoil"))
}

#[test]
fn gripper_establishes_the_door_surface_and_pushes_it_open() {
    let ir = door();
    let solver = OcpModeSolver::new(&ir, Default::default()).unwrap();
    let table = RuleTable::build(ir.rules().clone());
    let data = ir.data();
    let gripper = task_common::end_effector(&ir, "gripper");
    let front = task_common::affordance(&ir, "front");
    let horizon = data.planner.horizon;
    let start = solver.start().clone();
    // Walk up to the door (the gripper 0.74 m ahead of the base, the panel at 1.18 m).
    let keep = task_common::mode(&table, ir.start_state(), Action::Keep);
    let near = RefPoint::new([0.35, 0.0, 0.0], vec![0.0]);
    let walk = solver
        .solve(SegmentRequest {
            from: &start,
            mode: &keep,
            reference: &near,
            horizon,
            warm_start: None,
        })
        .expect("walking up to the door solves");
    let at_door = walk.terminal.clone();

    let push = task_common::mode(
        &table,
        ir.start_state(),
        Action::Establish(EndEffectorId(gripper as u16), AffordanceId(front as u16)),
    );
    let target = 0.2;
    let here = solver.reference_point(&at_door);
    let reference = RefPoint::new(here.base, vec![target]);
    let out = solver
        .solve(SegmentRequest {
            from: &at_door,
            mode: &push,
            reference: &reference,
            horizon,
            warm_start: None,
        })
        .unwrap_or_else(|f| panic!("the push segment fails: {}", f.reason));
    let seg = &out.segment;
    assert_eq!(seg.object, Some(0));
    assert_eq!(seg.result.status, SqpStatus::Converged);
    let arm = &seg.structure.contacts[gripper];
    assert_eq!(arm.len(), 2);
    assert_eq!(arm[0].kind, PhaseKind::Free);
    assert!(
        matches!(
            arm[1].kind,
            PhaseKind::Nonprehensile {
                establish: true,
                ..
            }
        ),
        "{:?}",
        arm[1].kind
    );
    assert!((arm[1].t0 - solver.switch_time()).abs() < 1e-9);
    let model = solver.model_for(seg.object);
    let p = ocp_common::check_physics(model, &seg.structure, &seg.result);
    eprintln!("{p:?}");
    ocp_common::assert_object_physical(model, solver.dt(), &p);
    let q_end = out.terminal.objects[0];
    eprintln!(
        "door at {:.1}° after the push (target {:.1}°), {} iterations",
        q_end.to_degrees(),
        target.to_degrees(),
        seg.result.iterations
    );
    assert!(q_end > 0.1, "the door opens: {q_end} rad");
    // The door only moves because it is pushed: it is at rest before the switch.
    let lay = model.layout();
    let k_s = (solver.switch_time() / solver.dt()).round() as usize;
    for x in &seg.result.trajectory.x[..=k_s] {
        assert!(x[lay.object_q()].abs() < 1e-6);
    }

    // The assembled plan: the door's angle follows the trajectory, the gripper's contact is
    // `none` before the switch and the door's front after it.
    let edge =
        |m: &Mode,
         r: &RefPoint,
         o: &locoman_planner::search::SegmentOutcome<TaskState, TaskSegment>| Edge {
            from: NodeId(0),
            to: NodeId(1),
            mode: m.clone(),
            reference: r.clone(),
            cost: o.merit,
            merit: o.merit,
            violation: o.violation,
            segment: o.segment.clone(),
            solve_time: std::time::Duration::ZERO,
        };
    let edges = [edge(&keep, &near, &walk), edge(&push, &reference, &out)];
    let plan = assemble_plan(&ir, &solver, &[&edges[0], &edges[1]], PlanMeta::default());
    let n = solver.intervals();
    assert_eq!(plan.samples.len(), 2 * n + 1);
    let traj = &seg.result.trajectory.x;
    for (k, sample) in plan.samples[n..].iter().enumerate() {
        assert!((sample.object_positions[0] - traj[k][lay.object_q()]).abs() < 1e-12);
        assert!((sample.object_velocities[0] - traj[k][lay.object_v()]).abs() < 1e-12);
        let contact = &sample.end_effectors[gripper].contact;
        if k < k_s {
            assert_eq!(contact, "none", "node {k}");
        } else {
            assert_eq!(contact, "front", "node {k}");
        }
        // The feet keep trotting while the arm pushes.
        assert!(["ground", "none"].contains(&sample.end_effectors[0].contact.as_str()));
    }
    assert!(
        plan.samples[..n]
            .iter()
            .all(|s| s.object_positions[0] == 0.0)
    );
}
