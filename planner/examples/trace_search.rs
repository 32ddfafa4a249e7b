//! Where a task's planning time goes: plans one example (search only, no polishing) and
//! prints every segment solve of the search — the mode's action, the outcome (converged with
//! its SQP / QP iterations, or the failure reason) and its wall time — then a summary per
//! outcome. The tool behind the per-extension figures of `docs/benchmarks.md`.
//!
//! Run: `cargo run --release -p locoman-planner --example trace_search -- FILE [VARIANT]
//! [SEED] [BUDGET_S]`, FILE relative to `examples/` (e.g. `door.loco push_no_recoil 1 40`).

#[path = "../tests/task_common/mod.rs"]
mod task_common;

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use locoman_compiler::RuleTable;
use locoman_planner::search::{
    GatePositions, GoalRegion, ModeSolver, Planner, RefPoint, SearchControl, SearchProblem,
    SegmentFailure, SegmentOutcome, SegmentRequest,
};
use locoman_planner::task::{
    OcpModeSolver, TaskSegment, TaskState, goal_region, reference_space, search_settings,
};

/// One solve as the search saw it.
struct Record {
    action: (usize, usize),
    outcome: String,
    time: Duration,
}

/// The task's mode solver, recording every solve.
struct Tracing<'a> {
    inner: &'a OcpModeSolver,
    log: Mutex<Vec<Record>>,
}

impl ModeSolver for Tracing<'_> {
    type State = TaskState;
    type Segment = TaskSegment;

    fn reference_point(&self, x: &TaskState) -> RefPoint {
        self.inner.reference_point(x)
    }

    fn gate(&self, x: &TaskState) -> Option<GatePositions> {
        self.inner.gate(x)
    }

    fn in_goal(&self, x: &TaskState, goal: &GoalRegion) -> bool {
        self.inner.in_goal(x, goal)
    }

    fn solve(
        &self,
        request: SegmentRequest<'_, TaskState, TaskSegment>,
    ) -> Result<SegmentOutcome<TaskState, TaskSegment>, SegmentFailure> {
        let action = request.mode.action.to_paper();
        let warm = request.warm_start.is_some();
        let t0 = Instant::now();
        let history = std::env::var_os("TRACE_HISTORY").is_some();
        let details = history.then(|| self.inner.solve_segment(&request));
        let out = self.inner.solve(request);
        let time = t0.elapsed() / if history { 2 } else { 1 };
        if let Some(Ok((_, _, r))) = details {
            let its: Vec<String> = r
                .history
                .iter()
                .map(|h| format!("{}:{:.0e}@{}", h.qp_iterations, h.violation, h.alpha))
                .collect();
            println!(
                "    ({},{}) {:?}, cost {:.6e}: {}",
                action.0,
                action.1,
                r.status,
                r.cost,
                its.join(" ")
            );
        }
        let outcome = match &out {
            Ok(o) => {
                let r = &o.segment.result;
                format!(
                    "converged {} SQP / {} QP its{}",
                    r.iterations,
                    r.qp_iterations,
                    if warm { ", warm" } else { "" }
                )
            }
            Err(f) => f.reason.clone(),
        };
        self.log.lock().expect("log").push(Record {
            action,
            outcome,
            time,
        });
        out
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(file) = args.first() else {
        eprintln!("usage: trace_search FILE [VARIANT] [SEED] [BUDGET_S]");
        std::process::exit(2);
    };
    let variant = args.get(1).map(String::as_str).filter(|v| *v != "-");
    let seed: Option<u64> = args.get(2).map(|s| s.parse().expect("SEED is an integer"));
    let budget: f64 = args.get(3).map_or(40.0, |s| s.parse().expect("BUDGET_S"));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(file);
    let text = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let ir = task_common::compile_text(file, &text, variant);

    let mut planner_ir = ir.data().planner.clone();
    if let Some(s) = seed {
        planner_ir.seed = s;
    }
    planner_ir.time_budget = budget;
    let settings = search_settings(&planner_ir).expect("search settings");
    let inner = OcpModeSolver::new(&ir, Default::default()).expect("mode solver");
    let solver = Tracing {
        inner: &inner,
        log: Mutex::new(Vec::new()),
    };
    let table = RuleTable::build(ir.rules().clone());
    let problem = SearchProblem {
        rules: &table,
        start_contacts: ir.start_state(),
        start: inner.start().clone(),
        space: reference_space(&ir),
        goal: goal_region(&ir),
    };
    let planner = Planner::new(problem, &solver, settings).expect("planner");
    let t0 = Instant::now();
    let result = planner.run(SearchControl::new()).expect("search");
    let elapsed = t0.elapsed();

    let log = solver.log.into_inner().expect("log");
    let mut by_outcome: BTreeMap<String, (usize, Duration)> = BTreeMap::new();
    for r in &log {
        println!(
            "({},{}) {:8.1} ms  {}",
            r.action.0,
            r.action.1,
            r.time.as_secs_f64() * 1e3,
            r.outcome
        );
        let key = if r.outcome.starts_with("converged") {
            "converged".to_string()
        } else {
            r.outcome.clone()
        };
        let e = by_outcome.entry(key).or_default();
        e.0 += 1;
        e.1 += r.time;
    }
    println!(
        "\n{} solves in {:.1} s ({:?}, solution: {}), {} extensions",
        log.len(),
        elapsed.as_secs_f64(),
        result.stop,
        result.best().is_some(),
        result.stats.extensions
    );
    if result.best().is_some() {
        let modes: Vec<String> = result
            .modes()
            .iter()
            .map(|m| {
                let (e, c) = m.action.to_paper();
                format!("({e},{c})")
            })
            .collect();
        println!("solution: {} segments: {}", modes.len(), modes.join(" "));
    }
    for (k, (n, t)) in by_outcome {
        println!(
            "{n:5} × {k}: {:.1} s in all, {:.0} ms mean",
            t.as_secs_f64(),
            t.as_secs_f64() * 1e3 / n as f64
        );
    }
}
