//! The examples' first extensions (`planner/tests/task_common/extensions.rs`, the case set of
//! the segment bench), one cold solve each, with every SQP iteration: its QP's interior-point
//! iterations, the violation after the step and the step size. Load-independent counts for
//! comparing solver changes on a busy machine; the times are wall times.
//!
//! Run: `cargo run --release -p locoman-planner --example trace_extensions [-- FILTER]`
//! (FILTER: only cases whose label contains it). Environment overrides, to compare settings
//! side by side: `TRACE_DT` (every task's `search_time_step`), `TRACE_QP_VERBOSE`,
//! `TRACE_QP_TOL_INFEASIBLE`, `TRACE_REFINE`, `TRACE_SETTLE` (see below). A solve that does
//! not converge also prints its violated term kinds.

#[path = "../tests/task_common/mod.rs"]
mod task_common;

use std::time::Instant;

use locoman_planner::ocp::SqpSettings;
use task_common::extensions::{EXAMPLES, first_extensions};

fn main() {
    let filter = std::env::args().nth(1).unwrap_or_default();
    let (mut sqp_total, mut qp_total, mut cases) = (0, 0, 0);
    let mut time_total = 0.0;
    for (file, variant) in EXAMPLES {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../examples")
            .join(file);
        let text = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut ir = task_common::compile_text(file, &text, *variant);
        // TRACE_DT=S: the planner's `search_time_step` (the segment grid), to compare grids
        // (the plan's `time_step` becomes S too where S is finer).
        if let Some(dt) = std::env::var("TRACE_DT").ok().and_then(|v| v.parse().ok()) {
            let mut data = ir.data().clone();
            data.planner.search_time_step = dt;
            data.planner.time_step = data.planner.time_step.min(dt);
            ir = locoman_compiler::ir::ProblemIr::from_data(data).expect("valid IR");
        }
        let name = match variant {
            Some(v) => format!("{file}:{v}"),
            None => file.to_string(),
        };
        // TRACE_QP_VERBOSE=K: the interior-point log of every QP, SQP limited to K iterations.
        let mut sqp = SqpSettings::default();
        if let Some(k) = std::env::var("TRACE_QP_VERBOSE")
            .ok()
            .and_then(|v| v.parse().ok())
        {
            sqp.qp.verbose = true;
            sqp.max_iter = k;
        }
        // TRACE_QP_TOL_INFEASIBLE=T: `SqpSettings::qp_tol_infeasible`, to compare settings.
        if let Some(t) = std::env::var("TRACE_QP_TOL_INFEASIBLE")
            .ok()
            .and_then(|v| v.parse().ok())
        {
            sqp.qp_tol_infeasible = t;
        }
        // TRACE_REFINE=N: `IpmSettings::refine_max_iter`.
        if let Some(n) = std::env::var("TRACE_REFINE")
            .ok()
            .and_then(|v| v.parse().ok())
        {
            sqp.qp.refine_max_iter = n;
        }
        // TRACE_SETTLE=T: `SqpSettings::tol_settle`.
        if let Some(t) = std::env::var("TRACE_SETTLE")
            .ok()
            .and_then(|v| v.parse().ok())
        {
            sqp.tol_settle = t;
        }
        let set = first_extensions(&name, &ir, sqp);
        for i in 0..set.jobs.len() {
            let label = set.label(i);
            if !label.contains(&filter) {
                continue;
            }
            let t0 = Instant::now();
            let solved = set.solve_raw(i);
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            match solved {
                Ok(r) => {
                    let its: Vec<String> = r
                        .history
                        .iter()
                        .map(|h| format!("{}:{:.0e}@{}", h.qp_iterations, h.violation, h.alpha))
                        .collect();
                    let t = &r.time;
                    println!(
                        "{label}: {:?}, cost {:.6e}, {} SQP / {} QP its, {ms:.0} ms (model {:.0} / QP {:.0} / line search {:.0} ms)\n    {}",
                        r.status,
                        r.cost,
                        r.iterations,
                        r.qp_iterations,
                        t.model.as_secs_f64() * 1e3,
                        t.qp.as_secs_f64() * 1e3,
                        t.line_search.as_secs_f64() * 1e3,
                        its.join(" ")
                    );
                    // The violated kinds of a solve that did not converge.
                    if r.status != locoman_planner::ocp::SqpStatus::Converged {
                        let kinds: Vec<String> = r
                            .violation
                            .iter()
                            .filter(|(_, v)| *v > SqpSettings::default().tol_feasibility)
                            .map(|(k, v)| format!("{k:?} {v:.1e}"))
                            .collect();
                        println!("    violated: {}", kinds.join(", "));
                    }
                    sqp_total += r.iterations;
                    qp_total += r.qp_iterations;
                }
                Err(e) => println!("{label}: failed: {}, {ms:.0} ms", e.reason),
            }
            cases += 1;
            time_total += ms;
        }
    }
    println!(
        "{cases} cases: {sqp_total} SQP / {qp_total} QP iterations, {:.0} ms mean",
        time_total / cases.max(1) as f64
    );
}
