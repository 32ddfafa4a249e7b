//! The OCP mode solver on the examples' push door (`examples/door.loco`): a foot grasping
//! the handle is refused with the reason named, the gripper's grasp maps onto an establishing
//! prehensile phase, walking into the closed door is kept off it by the OCP's collision rows
//! (and refused by the final check without them), and a short walk short of it solves and
//! keeps the door where it is.

#[path = "ocp_common/mod.rs"]
mod ocp_common;
#[path = "task_common/mod.rs"]
mod task_common;

use locoman_compiler::ir::ProblemIr;
use locoman_compiler::{Action, AffordanceId, EndEffectorId, RuleTable};
use locoman_planner::search::{Mode, ModeSolver, RefPoint, SegmentRequest};
use locoman_planner::task::{OcpModeSolver, reference_space};

fn door() -> ProblemIr {
    task_common::example("door.loco", Some("push_no_recoil"))
}

fn mode(table: &RuleTable, ir: &ProblemIr, action: Action) -> Mode {
    let space = table.space();
    let state = ir.start_state();
    let next = space.apply_index(state, action).expect("a valid action");
    Mode {
        state,
        action,
        next,
        from_contacts: space.state(state).unwrap(),
        to_contacts: space.state(next).unwrap(),
    }
}

#[test]
fn object_modes_map_onto_phases_and_walls_are_not_walked_through() {
    let ir = door();
    let solver = OcpModeSolver::new(&ir, Default::default()).unwrap();
    let table = RuleTable::build(ir.rules().clone());
    let gripper = ir
        .data()
        .robot
        .end_effectors
        .iter()
        .position(|e| e.name == "gripper")
        .unwrap();
    let start = solver.start().clone();
    let horizon = ir.data().planner.horizon;
    let here = solver.reference_point(&start);
    assert_eq!(here.dim(), reference_space(&ir).dim());
    let solve = |mode: &Mode, reference: &RefPoint| {
        solver.solve(SegmentRequest {
            from: &start,
            mode,
            reference,
            horizon,
            warm_start: None,
        })
    };

    // A foot is a point contact: it cannot grasp the handle (affordance 0), whatever the
    // rules allow; the refusal names why.
    let foot = ir
        .data()
        .robot
        .end_effectors
        .iter()
        .position(|e| e.name == "LF_FOOT")
        .unwrap();
    let space = table.space();
    let grasp = Action::Establish(EndEffectorId(foot as u16), AffordanceId(0));
    if space.apply_index(ir.start_state(), grasp).is_ok() {
        let why = solve(&mode(&table, &ir, grasp), &here)
            .expect_err("a foot cannot grasp")
            .reason;
        assert!(
            why.contains("unsupported mode") && why.contains("cannot grasp"),
            "{why}"
        );
    }
    // The gripper grasping the handle is a mode the OCP expresses: its structure is Free,
    // then an establishing grasp at the switch time.
    let grasp = mode(
        &table,
        &ir,
        Action::Establish(EndEffectorId(gripper as u16), AffordanceId(0)),
    );
    let (s, object) = solver
        .structure(&start, &grasp.from_contacts, &grasp.to_contacts, &here)
        .expect("a grasp is expressible");
    assert_eq!(object, Some(0));
    assert_eq!(s.object_target, here.objects);
    assert!(matches!(
        s.contacts[gripper][1].kind,
        locoman_planner::ocp::PhaseKind::Prehensile {
            establish: true,
            ..
        }
    ));

    // The gripper sits 0.74 m ahead of the base and the door 1.2 m: 0.6 m forward would hit
    // it. The OCP's collision rows keep the robot off the door, so either the segment stays
    // in front of it (no end effector at any node beyond the panel's front face at 1.18 m,
    // and the final check finds no overlap) — by stopping short or by drawing the arm back —
    // or the solve fails; it never passes through.
    let keep = mode(&table, &ir, Action::Keep);
    let into_door = RefPoint::new([0.6, 0.0, 0.0], here.objects.clone());
    match solve(&keep, &into_door) {
        Err(f) => assert!(
            f.reason.contains("did not converge") || f.reason.contains("segment collides"),
            "{}",
            f.reason
        ),
        Ok(out) => {
            assert_eq!(out.segment.object, None, "the door at rest is not carried");
            let model = solver.model();
            let mut ws = model.workspace();
            let mut pos = vec![nalgebra::Vector3::zeros(); model.layout().n_ee()];
            for (k, x) in out.segment.result.trajectory.x.iter().enumerate() {
                model.end_effector_positions(&mut ws, x.as_slice(), &mut pos, None);
                for p in &pos {
                    assert!(
                        p.x < 1.18,
                        "node {k}: an end effector at {p:?}, past the door"
                    );
                }
            }
        }
    }
    // Without the rows, the converged walk goes through the door and the final check
    // rejects it.
    let unguarded = OcpModeSolver::new(&ir, Default::default())
        .unwrap()
        .with_collision_rows(false);
    let why = unguarded
        .solve(SegmentRequest {
            from: &start,
            mode: &keep,
            reference: &into_door,
            horizon,
            warm_start: None,
        })
        .expect_err("the door is closed")
        .reason;
    assert!(
        why.contains("segment collides") && why.contains("door"),
        "{why}"
    );

    let short = RefPoint::new([0.2, 0.0, 0.0], here.objects.clone());
    let out = solve(&keep, &short).expect("a short walk solves");
    let end = solver.reference_point(&out.terminal);
    assert!((end.base[0] - 0.2).abs() < 0.05, "walks to {:?}", end.base);
    assert_eq!(end.objects, here.objects, "nothing moves the door");
    assert!(out.merit.is_finite() && out.violation <= 1e-6);
    let gate = solver.gate(&out.terminal).expect("gate positions");
    assert_eq!(gate.affordances.len(), 3, "handle, front, back");
    assert_eq!(gate.limb_roots.len(), 5);
}

#[test]
fn the_door_task_maps_onto_the_search_problem() {
    use locoman_planner::task::{goal_region, search_settings};
    let ir = door();
    let space = reference_space(&ir);
    space.validate(3).expect("a valid space");
    assert_eq!(space.n_objects(), 1, "the hinge");
    let deg = std::f64::consts::PI / 180.0;
    let [lo, hi] = space.object_bounds[0];
    assert!((lo + 100.0 * deg).abs() < 1e-9 && (hi - 100.0 * deg).abs() < 1e-9);
    assert_eq!(
        space.object_drivers[0].len(),
        3,
        "every door contact drives the hinge"
    );
    // Start (0, 0) and goal x ∈ [2.0, 2.4] lie well inside the base bounds.
    let [xl, xh] = space.base_bounds[0];
    assert!(xl < -1.0 && xh > 3.0, "{:?}", space.base_bounds);
    // A trot of period 0.7 s on ~0.5 m legs: a few tenths of a metre per second.
    assert!(
        (0.2..0.6).contains(&space.max_base_speed),
        "{}",
        space.max_base_speed
    );
    let goal = goal_region(&ir);
    goal.validate(&space).unwrap();
    let [gl, gh] = goal.base[0].expect("a goal on base x");
    assert!((gl - 2.0).abs() < 1e-9 && (gh - 2.4).abs() < 1e-9);
    assert_eq!(goal.objects, vec![None]);
    let s = search_settings(&ir.data().planner).unwrap();
    assert_eq!(s.seed, 1);
    assert_eq!(s.time_budget, std::time::Duration::from_secs(120));
}
