//! Tasks for the planner's task-level tests: compiled from text through the real dsl and
//! compiler, with the examples' robot files served from memory (no working-directory
//! dependence).
#![allow(dead_code)]

use locoman_compiler::ir::{ProblemIr, compile_document};
use locoman_compiler::{Action, RuleTable, StateIndex};
use locoman_dsl::{Document, MemoryLoader};
use locoman_planner::search::Mode;
use std::path::PathBuf;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .join("examples")
}

fn read(path: &str) -> Vec<u8> {
    std::fs::read(examples().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A loader holding `name` with `task` as its text, plus the robot block and URDF it uses.
pub fn loader_with(name: &str, task: &[u8]) -> MemoryLoader {
    MemoryLoader::new()
        .with(name, task.to_vec())
        .with("robots/locobot.loco", read("robots/locobot.loco"))
        .with(
            "robots/locobot/locobot.urdf",
            read("robots/locobot/locobot.urdf"),
        )
        .with(
            "robots/locobot/locobot.srdf",
            read("robots/locobot/locobot.srdf"),
        )
}

/// A locomotion-only task on locobot: walk forward from the origin to `x = goal_x ± 0.1 m`,
/// `|y| ≤ 0.1 m`, trotting, seed 7, T = 1.4 s on a 0.05 s grid.
/// [`walk_task`] searched on a 0.1 s grid (`search_time_step`), twice its 0.05 s time step,
/// so polishing runs both of its stages. The trot's second pair then lifts off at 0.4 s
/// instead of 0.35 s (why the default does not put trotting tasks on 0.1 s); the polishing
/// tests check the mechanics, not the gait.
pub fn walk_task_coarse(goal_x_m: f64) -> String {
    walk_task(goal_x_m).replace(
        "time_step = 0.05 s",
        "time_step = 0.05 s\n    search_time_step = 0.1 s",
    )
}

/// [`walk_task`] searched on its 0.05 s time step (the default would be 0.07 s), so polishing
/// is one stage.
pub fn walk_task_on_plan_grid(goal_x_m: f64) -> String {
    walk_task(goal_x_m).replace(
        "time_step = 0.05 s",
        "time_step = 0.05 s\n    search_time_step = 0.05 s",
    )
}

pub fn walk_task(goal_x_m: f64) -> String {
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
      x = around({goal_x_m} m, 0.1 m)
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

/// The IR of one variant of a task text named `name`; panics with the diagnostics on errors.
pub fn compile_text(name: &str, task: &[u8], variant: Option<&str>) -> ProblemIr {
    let loader = loader_with(name, task);
    let doc = Document::load(name, &loader).expect("readable");
    let c = compile_document(&doc, &loader);
    assert!(!c.has_errors(), "{name}: {:#?}", c.diagnostics);
    c.variant(variant)
        .and_then(|v| v.ir.clone())
        .unwrap_or_else(|| panic!("{name}: no IR for variant {variant:?}"))
}

/// The IR of one variant of an example task file (`examples/NAME`).
pub fn example(name: &str, variant: Option<&str>) -> ProblemIr {
    compile_text(name, &read(name), variant)
}

/// The mode that `action` takes from `state` (panics on an action that does not apply).
pub fn mode(table: &RuleTable, state: StateIndex, action: Action) -> Mode {
    let space = table.space();
    let next = space.apply_index(state, action).expect("a valid action");
    Mode {
        state,
        action,
        next,
        from_contacts: space.state(state).unwrap(),
        to_contacts: space.state(next).unwrap(),
    }
}

/// The index of end effector `name` in the task.
pub fn end_effector(ir: &ProblemIr, name: &str) -> usize {
    ir.data()
        .robot
        .end_effectors
        .iter()
        .position(|e| e.name == name)
        .unwrap_or_else(|| panic!("no end effector `{name}`"))
}

/// The index of affordance `name` among all the task's object affordances.
pub fn affordance(ir: &ProblemIr, name: &str) -> usize {
    ir.data()
        .objects
        .iter()
        .flat_map(|o| &o.affordances)
        .position(|a| a.name == name)
        .unwrap_or_else(|| panic!("no affordance `{name}`"))
}

/// Plans example `name` (its IR `ir`) by the whole-task search with `seed` (and `time_budget`
/// in s, if given), prints the search's statistics and returns the plan, which must end in the
/// goal, pass the consistency check and validate.
pub fn plan_solved(
    ir: &ProblemIr,
    name: &str,
    seed: u64,
    time_budget: Option<f64>,
) -> locoman_planner::plan::Plan {
    use locoman_planner::search::SearchControl;
    use locoman_planner::task::{PlanOptions, plan_task};
    let options = PlanOptions {
        task: name.into(),
        seed: Some(seed),
        time_budget,
        ..PlanOptions::default()
    };
    let out = plan_task(ir, &options, SearchControl::new()).expect("the task sets up");
    eprintln!(
        "stop {:?}: {} extensions, {} solves ({} failed), actions {:?}, {:.1} s",
        out.stop,
        out.stats.extensions,
        out.stats.segment_solves,
        out.stats.failed_solves,
        out.actions,
        out.stats.elapsed.as_secs_f64()
    );
    let plan = out
        .plan
        .unwrap_or_else(|| panic!("no plan: {:?}", out.failure));
    assert!(plan.solved, "the plan ends in the goal and is consistent");
    plan.validate().expect("the plan validates");
    plan
}

pub mod extensions;
