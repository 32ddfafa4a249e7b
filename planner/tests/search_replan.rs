//! Warm-started replanning ([`replan_task`], watch mode): an earlier walk plan's schedule is
//! replayed as the seed of a new search. Unchanged task: the old schedule is replayed step by
//! step and is the plan, with no tree extension. Goal moved farther: the replayed steps stay
//! in the tree and the search grows on from them to the new goal.

#[path = "task_common/mod.rs"]
mod task_common;

use locoman_planner::search::SearchControl;
use locoman_planner::task::{PlanOptions, TaskOutcome, plan_task, replan_task};

fn walk(goal_x: f64) -> String {
    format!(
        r#"
use "robots/locobot.loco"

task {{
  start {{
    base {{
      x = 0 m
      y = 0 m
      yaw = 0 deg
    }}
  }}
  goal {{
    base {{
      x = around({goal_x} m, 0.1 m)
      y = -0.1 m..0.1 m
    }}
  }}
  gait = trot
  planner {{
    seed = 7
    horizon = 1.4 s
    time_step = 0.05 s
    time_budget = 120 s
  }}
}}
"#
    )
}

fn options() -> PlanOptions {
    PlanOptions {
        task: "walk.loco".into(),
        ..PlanOptions::default()
    }
}

fn first_plan() -> (locoman_compiler::ir::ProblemIr, TaskOutcome) {
    let ir = task_common::compile_text("walk.loco", walk(1.0).as_bytes(), None);
    let out = plan_task(&ir, &options(), SearchControl::new()).unwrap();
    assert!(
        out.plan.as_ref().is_some_and(|p| p.solved),
        "{:?}",
        out.failure
    );
    assert_eq!(out.path.len(), out.actions.len());
    (ir, out)
}

#[test]
fn an_unchanged_task_replays_its_schedule_without_searching() {
    let (ir, first) = first_plan();
    let again = replan_task(&ir, &options(), SearchControl::new(), &first).unwrap();
    let plan = again
        .plan
        .as_ref()
        .expect("the replayed schedule is a plan");
    assert!(plan.solved);
    assert_eq!(again.stats.replayed as usize, first.path.len());
    assert_eq!(again.stats.extensions, 0, "no tree extension was needed");
    assert_eq!(again.actions, first.actions);
    assert_eq!(again.stats.segment_solves as usize, first.path.len());
    // Deterministic: the same seed steps give the same plan.
    let third = replan_task(&ir, &options(), SearchControl::new(), &first).unwrap();
    let strip = |p: &locoman_planner::plan::Plan| {
        let mut p = p.clone();
        p.stats.planning_time_s = 0.0;
        p.stats.mean_extension_time_ms = 0.0;
        p
    };
    assert_eq!(strip(plan), strip(third.plan.as_ref().unwrap()));
}

#[test]
fn a_moved_goal_grows_the_search_from_the_replayed_schedule() {
    let (_, first) = first_plan();
    let ir = task_common::compile_text("walk.loco", walk(1.6).as_bytes(), None);
    let out = replan_task(&ir, &options(), SearchControl::new(), &first).unwrap();
    let plan = out
        .plan
        .as_ref()
        .unwrap_or_else(|| panic!("{:?}", out.failure));
    assert!(plan.solved);
    assert_eq!(out.stats.replayed as usize, first.path.len());
    assert!(
        out.stats.extensions > 0,
        "the old schedule ends short of the new goal"
    );
    let end = plan.samples.last().unwrap().base_position[0];
    assert!((1.5..=1.7).contains(&end), "ends at x = {end}");
}
