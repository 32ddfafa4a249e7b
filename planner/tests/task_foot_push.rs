//! A foot that pushes and lets go (`examples/obstacle.loco`, variant `feet`), through the IR
//! bridge: walk up to the box, the left front foot establishes the box's near side and pushes
//! it, then breaks the contact. A foot's open slot is the ground, so the breaking segment must
//! land the foot: after its release and free swing the foot stands on the ground for the rest
//! of the segment (the compiler's foot phases, the planner's touchdown row), and the next
//! segment starts with every foot grounded. Each segment converges and is physically
//! consistent by an evaluation separate from the solver's residuals.

#[path = "ocp_common/mod.rs"]
mod ocp_common;
#[path = "task_common/mod.rs"]
mod task_common;

use locoman_compiler::{Action, AffordanceId, EndEffectorId, RuleTable};
use locoman_planner::ocp::{PhaseKind, SqpStatus};
use locoman_planner::search::{ModeSolver, RefPoint, SegmentRequest};
use locoman_planner::task::OcpModeSolver;

#[test]
fn a_foot_pushes_the_box_then_lands_back_on_the_ground() {
    let ir = task_common::example("obstacle.loco", Some("feet"));
    let solver = OcpModeSolver::new(&ir, Default::default()).unwrap();
    let table = RuleTable::build(ir.rules().clone());
    let horizon = ir.data().planner.horizon;
    let foot = task_common::end_effector(&ir, "LF_FOOT");
    let near = task_common::affordance(&ir, "near_side");
    let start = solver.start().clone();

    // Walk up to the box (its near side at x = 1.2 m).
    let keep = task_common::mode(&table, ir.start_state(), Action::Keep);
    let box_start = solver.reference_point(&start).objects;
    let close = RefPoint::new([0.55, 0.0, 0.0], box_start.clone());
    let walk = solver
        .solve(SegmentRequest {
            from: &start,
            mode: &keep,
            reference: &close,
            horizon,
            warm_start: None,
        })
        .unwrap_or_else(|f| panic!("walking up to the box fails: {}", f.reason));

    // The left front foot establishes the near side and pushes the box 5 cm on.
    let push = task_common::mode(
        &table,
        ir.start_state(),
        Action::Establish(EndEffectorId(foot as u16), AffordanceId(near as u16)),
    );
    let here = solver.reference_point(&walk.terminal);
    let mut pushed = here.objects.clone();
    pushed[0] += 0.05;
    let pushing = solver
        .solve(SegmentRequest {
            from: &walk.terminal,
            mode: &push,
            reference: &RefPoint::new(here.base, pushed),
            horizon,
            warm_start: None,
        })
        .unwrap_or_else(|f| panic!("the foot's push fails: {}", f.reason));
    let phases = &pushing.segment.structure.contacts[foot];
    assert!(
        matches!(phases[0].kind, PhaseKind::Stance { .. }),
        "{phases:?}"
    );
    let model = solver.model_for(pushing.segment.object);
    let p = ocp_common::check_physics(model, &pushing.segment.structure, &pushing.segment.result);
    eprintln!("push: {p:?}");
    ocp_common::assert_object_physical(model, solver.dt(), &p);
    ocp_common::assert_grounded(&p);

    // Let go: release, swing free, land and stand.
    let release = task_common::mode(&table, push.next, Action::Break(EndEffectorId(foot as u16)));
    let here = solver.reference_point(&pushing.terminal);
    let off = solver
        .solve(SegmentRequest {
            from: &pushing.terminal,
            mode: &release,
            reference: &RefPoint::new(here.base, here.objects),
            horizon,
            warm_start: None,
        })
        .unwrap_or_else(|f| panic!("letting go of the box fails: {}", f.reason));
    let seg = &off.segment;
    assert_eq!(seg.result.status, SqpStatus::Converged);
    let phases = &seg.structure.contacts[foot];
    assert!(
        matches!(
            phases.last().map(|p| p.kind),
            Some(PhaseKind::Stance { .. })
        ),
        "{phases:?}"
    );
    let model = solver.model_for(seg.object);
    let p = ocp_common::check_physics(model, &seg.structure, &seg.result);
    eprintln!("release: {p:?}");
    ocp_common::assert_physical(model, solver.dt(), &p);
    // The landed foot stands on the ground (with the others) and carries weight at the end.
    ocp_common::assert_grounded(&p);
    let (_, feet) = ocp_common::kinematics(model, seg.result.trajectory.x.last().unwrap());
    let radius = 0.03;
    assert!(
        (feet[foot].z - radius).abs() < 1e-3,
        "the foot ends at z = {:.4} m",
        feet[foot].z
    );
    let lay = model.layout();
    let u_last = seg.result.trajectory.u.last().unwrap();
    let fz = u_last[lay.wrench(foot) + 2];
    assert!(fz > 1.0, "the landed foot carries {fz:.2} N");
    eprintln!(
        "push {} / release {} SQP iterations; the landed foot carries {fz:.1} N",
        pushing.segment.result.iterations, seg.result.iterations
    );
}
