//! The examples' first extensions (`task_common/extensions.rs`: every action the rule table
//! admits at the start state, toward the goal's centre): the door's (`push_no_recoil`) end in
//! few SQP iterations — walking next to the door with its collision rows active and
//! establishing the gripper's contact with either face of the panel converge, the handle's
//! nearly degenerate grasp ends with a verdict — (they took 20–30 and mostly ended at the
//! iteration limit before the SQP's progress monitor, `locoman_planner::ocp::progress`); and the dishwasher's get past the first QP, where all
//! but the no-contact mode ended primal infeasible before the door's range became a stop.

#[path = "task_common/mod.rs"]
mod task_common;

use locoman_planner::ocp::{SqpSettings, SqpStatus};
use task_common::extensions::first_extensions;

/// SQP iterations a converged first extension of the door may take.
const DOOR_ITERATIONS: usize = 15;

#[test]
fn the_doors_first_extensions_converge_in_few_iterations() {
    let ir = task_common::example("door.loco", Some("push_no_recoil"));
    let set = first_extensions("door", &ir, SqpSettings::default());
    assert!(set.jobs.len() >= 4, "{} admitted actions", set.jobs.len());
    for i in 0..set.jobs.len() {
        let r = set.solve_raw(i).unwrap_or_else(|f| panic!("{}", f.reason));
        eprintln!(
            "{}: {:?}, {} iterations, violation {:.1e}",
            set.label(i),
            r.status,
            r.iterations,
            r.max_violation()
        );
        assert!(
            r.iterations <= DOOR_ITERATIONS,
            "{}: {} iterations",
            set.label(i),
            r.iterations
        );
        // The handle's grasp (5,1) is nearly degenerate from this start: its status flips
        // with the last bits of the factorisation (converged in 10 iterations with the
        // Riccati products through `P`, `Infeasible` after 15 with the square-root products,
        // docs/benchmarks.md "Square-root Riccati"). The push through the door (this task's
        // plan goes through its front surface) does not use it; it must end with a verdict
        // within the budget, not at the iteration limit.
        if set.label(i).contains("(5,1)") {
            assert!(
                matches!(r.status, SqpStatus::Converged | SqpStatus::Infeasible),
                "{}: {:?} {:?}",
                set.label(i),
                r.status,
                r.message
            );
            continue;
        }
        assert_eq!(
            r.status,
            SqpStatus::Converged,
            "{}: {:?}",
            set.label(i),
            r.message
        );
        assert!(r.max_violation() <= 1e-6);
    }
}

/// The dishwasher's first extensions get past the first QP: the door shut on its upper stop
/// is held there by the stop (`locoman_planner::ocp::stop`) instead of being pushed through
/// the range bound by gravity and its spring, which made every mode that carries the door
/// primal infeasible at the first QP. The gripper's three contacts — the grasp of the handle
/// (whose restoration under the 12 N·m stiction needs growing steps,
/// `locoman_planner::ocp::progress::RESTORATION_GROWTH`) and the pushes on either face —
/// converge; no mode runs into the iteration limit.
#[test]
fn the_dishwashers_first_extensions_pass_the_first_qp() {
    let ir = task_common::example("dishwasher.loco", None);
    let set = first_extensions("dishwasher", &ir, SqpSettings::default());
    let mut gripper = 0;
    for i in 0..set.jobs.len() {
        let r = set.solve_raw(i).unwrap_or_else(|f| panic!("{}", f.reason));
        let label = set.label(i);
        eprintln!(
            "{label}: {:?}, {} iterations, {:?}",
            r.status, r.iterations, r.message
        );
        assert!(
            r.status == SqpStatus::Converged || r.iterations > 1,
            "{label}: {:?} {:?}",
            r.status,
            r.message
        );
        assert!(r.cost.is_finite() && r.violation_norm.is_finite());
        let finite = r
            .trajectory
            .x
            .iter()
            .chain(&r.trajectory.u)
            .all(|v| v.iter().all(|a| a.is_finite()));
        assert!(finite, "{label}: non-finite trajectory");
        // The front feet on the door's faces are nearly infeasible: their projection QPs go
        // unsolved, and the solve ends `Infeasible` after a few abandoned restorations
        // (`locoman_planner::ocp::progress::UNTRUSTED_RESTORATIONS`) instead of spending the
        // 30-iteration limit on steps of 0.03–0.25.
        assert_ne!(
            r.status,
            SqpStatus::IterationLimit,
            "{label}: {:?}",
            r.message
        );
        if label.contains(" (5,") {
            gripper += 1;
            assert_eq!(r.status, SqpStatus::Converged, "{label}: {:?}", r.message);
            assert!(r.max_violation() <= 1e-6);
        }
    }
    assert_eq!(gripper, 3, "the gripper's grasp and pushes are admitted");
}
