//! The benchmark runner of `locoman bench` on the walk example with a small budget: a run is
//! recorded, seeds are summarised, the table shows the row, and the generated section of a
//! document is replaced without touching the rest.

#[path = "task_common/mod.rs"]
mod task_common;

use locoman_planner::bench::{
    RunRecord, SCENARIOS, SECTION_BEGIN, SECTION_END, Spread, peak_memory_bytes, replace_section,
    run_once, scenario, summarize, table,
};
use locoman_planner::task::PlanOptions;

fn walk_ir() -> locoman_compiler::ir::ProblemIr {
    task_common::example("walk.loco", None)
}

#[test]
fn walk_runs_are_recorded_and_summarised() {
    let ir = walk_ir();
    let options = PlanOptions {
        time_budget: Some(30.0),
        ..PlanOptions::default()
    };
    let runs: Vec<RunRecord> = (0..2)
        .map(|seed| {
            let mut r = run_once(&ir, seed, &options).unwrap();
            r.peak_memory_bytes = peak_memory_bytes();
            r
        })
        .collect();
    for r in &runs {
        assert!(r.solved, "{r:?}");
        assert!(r.planning_time_s > 0.0 && r.extensions > 0 && r.behaviour_s > 0.0);
        assert!(!r.modes.is_empty() && r.failure.is_none());
        let (before, after) = r.polish_costs.unwrap();
        assert!(after <= before);
    }
    // A record survives the JSON the binary passes between processes.
    let json = serde_json::to_string(&runs[0]).unwrap();
    assert_eq!(serde_json::from_str::<RunRecord>(&json).unwrap(), runs[0]);
    let s = summarize(*scenario("walk").unwrap(), runs.clone());
    assert_eq!(s.solved, 2);
    let t = s.time.unwrap();
    assert!(t.min <= t.mean && t.mean <= t.max && t.std >= 0.0);
    assert!(s.modes.is_some());
    let text = table(&[s]);
    let row = text.lines().find(|l| l.starts_with("| walk |")).unwrap();
    assert!(row.contains("| 2/2 |"), "{row}");
    if cfg!(target_os = "linux") {
        assert!(runs[0].peak_memory_bytes.unwrap() > 1 << 20);
    }
}

#[test]
fn unsolved_runs_are_counted_with_their_reason() {
    let mut a = RunRecord {
        seed: 0,
        solved: true,
        planning_time_s: 2.0,
        extensions: 10,
        mean_extension_ms: 100.0,
        segment_solves: 40,
        failed_solves: 10,
        tree_nodes: 20,
        behaviour_s: 2.8,
        modes: vec![(0, 0), (5, 1)],
        polish_costs: Some((3.0, 2.0)),
        polish_kept: None,
        failure: None,
        peak_memory_bytes: Some(100 << 20),
    };
    let mut b = a.clone();
    b.seed = 1;
    b.solved = false;
    b.failure = Some("time budget".into());
    b.extensions = 30;
    b.mean_extension_ms = 200.0;
    b.segment_solves = 60;
    b.failed_solves = 50;
    b.peak_memory_bytes = Some(200 << 20);
    a.planning_time_s = 4.0;
    let s = summarize(SCENARIOS[0], vec![a, b]);
    assert_eq!(s.solved, 1);
    assert_eq!(s.time, Spread::of(&[4.0]));
    assert!(
        (s.mean_extension_ms - 175.0).abs() < 1e-9,
        "weighted by extensions"
    );
    assert!((s.failed_fraction - 0.6).abs() < 1e-12);
    assert_eq!(s.peak_memory_bytes, Some(200 << 20));
    assert_eq!(s.failures, vec![("time budget".to_string(), 1)]);
    let text = table(&[s]);
    assert!(
        text.contains("| 1/2 |") && text.contains("1× time budget"),
        "{text}"
    );
    assert!(
        text.contains("9.6 (4.6–25.9, 9.2)"),
        "the paper's row: {text}"
    );
}

#[test]
fn the_generated_section_is_replaced_and_the_rest_kept() {
    let doc = "# Benchmarks\n\n## Other\n\ntext\n";
    let once = replace_section(doc, "table 1").unwrap();
    assert!(once.starts_with(doc.trim_end()));
    assert!(once.contains(SECTION_BEGIN) && once.contains("table 1"));
    let twice = replace_section(&once, "table 2").unwrap();
    assert!(!twice.contains("table 1") && twice.contains("table 2"));
    assert_eq!(twice.matches(SECTION_BEGIN).count(), 1);
    assert_eq!(replace_section(&twice, "table 1").unwrap(), once);
    let broken = format!("{SECTION_END}\n{SECTION_BEGIN}\n");
    assert!(replace_section(&broken, "x").is_err());
    assert!(replace_section(&format!("{once}{SECTION_BEGIN}"), "x").is_err());
}
