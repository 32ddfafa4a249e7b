#[path = "task_common/mod.rs"]
mod task_common;
use locoman_planner::search::SearchControl;
use locoman_planner::task::{PlanOptions, plan_task};
#[test]
fn probe() {
    let ir = task_common::example("door.loco", Some("push_no_recoil"));
    let options = PlanOptions {
        task: "door.loco".into(),
        seed: Some(1),
        time_budget: Some(25.0),
        ..PlanOptions::default()
    };
    let out = plan_task(&ir, &options, SearchControl::new()).expect("sets up");
    eprintln!(
        "PROBE stop {:?}, {} ext, {} solves ({} failed: {:?}) solved {}",
        out.stop,
        out.stats.extensions,
        out.stats.segment_solves,
        out.stats.failed_solves,
        out.stats.failures,
        out.plan.is_some()
    );
}
