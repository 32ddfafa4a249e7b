//! Same seed, same plan on 1 and 2 threads over the real OCP (walk example, with and
//! without batched extensions): the plans are byte-identical once the wall-clock figures
//! are zeroed.

#[path = "task_common/mod.rs"]
mod task_common;

use locoman_planner::plan::Plan;
use locoman_planner::search::SearchControl;
use locoman_planner::task::{PlanOptions, plan_task};

fn plan(threads: usize, batch: usize) -> Vec<u8> {
    let ir = task_common::example("walk.loco", None);
    let options = PlanOptions {
        task: "walk.loco".into(),
        threads,
        extension_batch: Some(batch),
        ..PlanOptions::default()
    };
    let out = plan_task(&ir, &options, SearchControl::new()).unwrap();
    let mut p: Plan = out.plan.unwrap_or_else(|| panic!("{:?}", out.failure));
    assert!(p.solved);
    p.stats.planning_time_s = 0.0;
    p.stats.mean_extension_time_ms = 0.0;
    serde_json::to_vec(&p).unwrap()
}

#[test]
fn one_and_two_threads_give_byte_identical_plans() {
    for batch in [1, 2] {
        assert!(plan(1, batch) == plan(2, batch), "batch {batch}");
    }
}
