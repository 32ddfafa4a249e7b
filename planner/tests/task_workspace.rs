//! Workspace limits in the planner: a trotting segment asked to go beyond the task's
//! `workspace` keeps its base inside it at every node (the bounds are box bounds on the base
//! x/y state, exact in the QP), while the same request without a workspace leaves the box; and
//! the search's reference space and goal region are clipped to the workspace.

#[path = "task_common/mod.rs"]
mod task_common;

use locoman_compiler::Action;
use locoman_compiler::ir::ProblemIr;
use locoman_planner::ocp::TermKind;
use locoman_planner::search::{Mode, ModeSolver, RefPoint, SegmentRequest};
use locoman_planner::task::{OcpModeSolver, goal_region, reference_space};

const CORRIDOR: &str = r#"
use "robots/locobot.loco"

task {
  start {
    base {
      x = 0 m
      y = 0 m
    }
  }
  goal {
    base {
      x = 0.15 m..0.25 m
      y = -0.05 m..0.05 m
    }
  }
  workspace {
    x = -0.5 m..0.25 m
    y = -0.06 m..0.06 m
  }
  gait = trot
}

variant free {
  remove task.workspace
}

variant wide_goal {
  task.goal.base.x = 0.2 m..0.4 m
}
"#;

fn compile(variant: Option<&str>) -> ProblemIr {
    task_common::compile_text("corridor.loco", CORRIDOR.as_bytes(), variant)
}

/// The base x, y of every node of the keep segment toward `reference`.
fn walk(ir: &ProblemIr, reference: [f64; 3]) -> (Vec<[f64; 2]>, f64) {
    let solver = OcpModeSolver::new(ir, Default::default()).unwrap();
    let space = locoman_compiler::RuleTable::build(ir.rules().clone());
    let space = space.space();
    let state = ir.start_state();
    let mode = Mode {
        state,
        action: Action::Keep,
        next: state,
        from_contacts: space.state(state).unwrap(),
        to_contacts: space.state(state).unwrap(),
    };
    let out = solver
        .solve(SegmentRequest {
            from: solver.start(),
            mode: &mode,
            reference: &RefPoint::new(reference, vec![]),
            horizon: ir.data().planner.horizon,
            warm_start: None,
        })
        .unwrap_or_else(|f| panic!("the segment solves: {}", f.reason));
    let r = &out.segment.result;
    let base = r.trajectory.x.iter().map(|x| [x[6], x[7]]).collect();
    (base, r.violation_of(TermKind::Workspace))
}

#[test]
fn a_segment_keeps_its_base_inside_the_workspace() {
    let target = [0.6, 0.3, 0.0];
    let (bounded, violation) = walk(&compile(None), target);
    for (k, [x, y]) in bounded.iter().enumerate() {
        assert!(
            (-0.5 - 1e-6..=0.25 + 1e-6).contains(x) && y.abs() <= 0.06 + 1e-6,
            "node {k}: base ({x:.4}, {y:.4}) leaves the workspace"
        );
    }
    assert!(violation <= 1e-6, "workspace violation {violation}");
    // It does press against the bounds it was asked to cross.
    let [xe, ye] = *bounded.last().unwrap();
    assert!(xe > 0.2 && ye > 0.04, "ends at ({xe:.3}, {ye:.3})");

    // Without the workspace the same request leaves the box: the bounds are what held it.
    let (free, violation) = walk(&compile(Some("free")), target);
    let [xf, yf] = *free.last().unwrap();
    assert!(xf > 0.3 && yf > 0.1, "free walk ends at ({xf:.3}, {yf:.3})");
    assert_eq!(violation, 0.0, "no workspace, no violation");
}

#[test]
fn the_reference_space_is_clipped_to_the_workspace() {
    let bounded = reference_space(&compile(None));
    assert_eq!(bounded.base_bounds[0], [-0.5, 0.25]);
    assert_eq!(bounded.base_bounds[1], [-0.06, 0.06]);
    let free = reference_space(&compile(Some("free")));
    assert!(free.base_bounds[0][0] < -1.0 && free.base_bounds[0][1] > 1.5);
    assert!(free.base_bounds[1][0] < -1.0 && free.base_bounds[1][1] > 1.0);
    assert_eq!(free.base_bounds[2], bounded.base_bounds[2], "yaw unchanged");
    // A goal sticking out of the workspace (a compiler warning) is clipped to it.
    let goal = goal_region(&compile(Some("wide_goal")));
    assert_eq!(goal.base[0], Some([0.2, 0.25]));
    assert_eq!(goal.base[1], Some([-0.05, 0.05]));
}
