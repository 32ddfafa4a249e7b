//! `locoman plan` end to end: a solved walk writes a valid plan (exit 0), an existing output is
//! kept without `--force` (exit 2), an unreachable goal within a short budget reports why
//! (exit 1, nothing written), a missing file is an I/O error (exit 2); `--no-polish` writes
//! the searched plan.

use std::path::{Path, PathBuf};

mod cli_common;
use cli_common::{code, locoman, scratch};

use locoman_planner::plan::Plan;

/// A walk of `x` m along x, using the examples' locobot.
fn walk_task(dir: &Path, x: f64) -> PathBuf {
    let robot = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/robots/locobot.loco")
        .canonicalize()
        .expect("the examples' robot");
    let text = format!(
        r#"use "{}"

task {{
  goal {{
    base {{
      x = around({x} m, 0.1 m)
      y = -0.1 m..0.1 m
    }}
  }}
  gait = trot
  planner {{
    seed = 2
  }}
}}
"#,
        robot.display()
    );
    let path = dir.join("walk.loco");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_solved_walk_is_written_once_and_replaced_only_with_force() {
    let dir = scratch("walk");
    walk_task(&dir, 1.0);
    let o = locoman(&dir, &["plan", "walk.loco", "-o", "out.plan.json"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 0, "{err}");
    assert!(err.contains("wrote out.plan.json"), "{err}");
    let text = std::fs::read_to_string(dir.join("out.plan.json")).unwrap();
    let plan = Plan::from_json(&text).expect("a valid plan");
    assert!(plan.solved && plan.task == "walk.loco" && plan.seed == 2);
    let again = locoman(
        &dir,
        &["plan", "walk.loco", "-o", "out.plan.json", "--seed", "5"],
    );
    assert_eq!(
        code(&again),
        2,
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("out.plan.json")).unwrap(),
        text
    );
    let forced = locoman(
        &dir,
        &[
            "plan",
            "walk.loco",
            "-o",
            "out.plan.json",
            "--seed",
            "5",
            "--force",
        ],
    );
    assert_eq!(
        code(&forced),
        0,
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    let plan =
        Plan::from_json(&std::fs::read_to_string(dir.join("out.plan.json")).unwrap()).unwrap();
    assert_eq!(plan.seed, 5);
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "no temporary files left: {names:?}");
}

#[test]
fn no_polish_writes_the_searched_plan() {
    let dir = scratch("walk-no-polish");
    walk_task(&dir, 1.0);
    let plan = |args: &[&str]| {
        let o = locoman(&dir, args);
        assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
        Plan::from_json(&std::fs::read_to_string(dir.join(args[3])).unwrap()).unwrap()
    };
    let searched = plan(&["plan", "walk.loco", "-o", "a.json", "--no-polish"]);
    let polished = plan(&["plan", "walk.loco", "-o", "b.json"]);
    assert!(searched.solved);
    assert_eq!(
        searched.stats.cost_before_polish,
        searched.stats.cost_after_polish
    );
    assert!(polished.stats.cost_after_polish <= polished.stats.cost_before_polish);
    // The same schedule either way.
    assert_eq!(searched.segments, polished.segments);
}

#[test]
fn an_unreachable_goal_in_a_short_budget_says_why_and_writes_nothing() {
    let dir = scratch("far");
    walk_task(&dir, 30.0);
    let o = locoman(&dir, &["plan", "walk.loco", "--time-budget", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 1, "{err}");
    assert!(err.contains("no plan reaches the goal"), "{err}");
    assert!(!dir.join("walk.plan.json").exists());
}

#[test]
fn usage_and_io_errors_exit_2() {
    let dir = scratch("io");
    let o = locoman(&dir, &["plan", "missing.loco"]);
    assert_eq!(code(&o), 2);
    walk_task(&dir, 1.0);
    let o = locoman(&dir, &["plan", "walk.loco", "--time-budget", "-1"]);
    assert_eq!(code(&o), 2);
}
