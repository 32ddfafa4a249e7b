//! Where long-horizon polishing spends its time on the valve (`examples/valve.loco`, variant
//! `nonprehensile`, docs/planner.md "Long-horizon polishing"): plans the valve without
//! polishing, then polishes the searched path alone and prints the search time, the
//! polishing time with its split (model evaluation and QP assembly, QP solves, line search),
//! SQP and interior-point iterations, one line per SQP iteration, the costs before and after,
//! why the searched path was kept (if it was) and the peak resident memory of polishing.
//!
//! Run: `cargo run --release -p locoman-planner --example polish_valve -- [seed] [variant…]`
//! (seed 1 by default; another task with `POLISH_TASK=obstacle.loco POLISH_VARIANT=arm`;
//! `POLISH_PHASES=1` prints the long OCP's contact phases). Each variant polishes the same searched path once more, with
//! comma-separated `key=value` overrides of the defaults: `budget=N` (SQP iterations),
//! `ratio=r` (time budget relative to the search), `mindec=x`, `qptol=x` (of
//! [`PolishSettings`]), `qpfeas=x`, `refine=N`, `qpmax=N`, `eqreg=x`, `sreg=x` (of the QP solver), `gmax=x`
//! (the filter's largest violation, [`SqpSettings::g_max`]); an empty variant `""` is the
//! defaults.

#[path = "../tests/task_common/mod.rs"]
mod task_common;

use std::time::{Duration, Instant};

use locoman_planner::ocp::SqpSettings;
use locoman_planner::polish::{PolishReport, PolishSettings, polish_path};
use locoman_planner::search::SearchControl;
use locoman_planner::task::avoidance::Avoidance;
use locoman_planner::task::{OcpModeSolver, PlanOptions, goal_region, plan_task};

/// Resets the peak resident set size of this process (Linux `clear_refs` 5); false elsewhere.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Peak and current resident set size, MiB (Linux `/proc/self/status`).
fn resident() -> Option<(f64, f64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<f64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb / 1024.0)
    };
    Some((field("VmHWM:")?, field("VmRSS:")?))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let seed: u64 = match args.next().map(|s| s.parse()) {
        None => 1,
        Some(Ok(s)) => s,
        Some(Err(e)) => {
            eprintln!("the seed must be an unsigned integer: {e}");
            std::process::exit(2);
        }
    };
    // Another example: `POLISH_TASK=obstacle.loco POLISH_VARIANT=arm`.
    let task = std::env::var("POLISH_TASK").unwrap_or_else(|_| "valve.loco".into());
    let variant_name = std::env::var("POLISH_VARIANT").unwrap_or_else(|_| "nonprehensile".into());
    let ir = task_common::example(&task, Some(variant_name.as_str()).filter(|v| !v.is_empty()));
    let options = PlanOptions {
        task: task.clone(),
        seed: Some(seed),
        skip_polish: true,
        // The task's budget is for an idle machine; under load the search may need more.
        time_budget: Some(300.0),
        ..PlanOptions::default()
    };
    let t = Instant::now();
    let out = match plan_task(&ir, &options, SearchControl::new()) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("the task does not set up: {e}");
            std::process::exit(1);
        }
    };
    let search = t.elapsed();
    if out.plan.is_none() {
        eprintln!("no plan: {:?}", out.failure);
        std::process::exit(1);
    }
    let steps: usize = out
        .path
        .iter()
        .map(|e| e.segment.structure.intervals())
        .sum();
    println!(
        "seed {seed}: search {:.2} s (search stats {:.2} s), {} segments, {} stages",
        search.as_secs_f64(),
        out.stats.elapsed.as_secs_f64(),
        out.path.len(),
        steps
    );
    // The searched segments' QP cost per stage and interior-point iteration, to compare with
    // the long OCP's.
    let (mut qp_s, mut stage_its) = (0.0, 0usize);
    for e in &out.path {
        let r = &e.segment.result;
        qp_s += r.time.qp.as_secs_f64();
        stage_its += r.qp_iterations * e.segment.structure.intervals();
    }
    println!(
        "searched segments: QP {:.3} µs per stage and IPM iteration ({stage_its} stage-iterations)",
        1e6 * qp_s / stage_its.max(1) as f64
    );
    let solver = match OcpModeSolver::new(&ir, options.sqp.clone()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("the mode solver does not set up: {e}");
            std::process::exit(1);
        }
    };
    // Collision rows per node of the long OCP (no limb exempted: an upper bound).
    let object = out.path.iter().find_map(|e| e.segment.object);
    let model = solver.model_for(object);
    let rows = Avoidance::new(&ir, model.robot()).and_then(|a| {
        a.terms(model, object, &[], &out.path[0].segment.objects)
            .map_err(|e| e.to_string())
    });
    match rows {
        Ok(r) => println!(
            "long OCP: nx {}, nu {}, at most {} collision rows per node",
            model.layout().nx(),
            model.layout().nu(),
            r.map_or(0, |c| c.rows())
        ),
        Err(e) => println!("collision rows: {e}"),
    }
    let goal = goal_region(&ir);
    let path: Vec<_> = out.path.iter().collect();
    let variants: Vec<String> = args.collect();
    let variants = if variants.is_empty() {
        vec![String::new()]
    } else {
        variants
    };
    for v in &variants {
        let (sqp, settings) = match variant(v, &options.sqp) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("variant `{v}`: {e}");
                std::process::exit(2);
            }
        };
        println!("== variant `{v}`: {settings:?}");
        let before_mem = resident();
        let peak_reset = reset_peak();
        let report = polish_path(
            &ir,
            &solver,
            &path,
            &goal,
            &sqp,
            &settings,
            out.stats.elapsed,
        );
        print_report(&report, out.stats.elapsed, before_mem, peak_reset);
    }
}

/// The SQP and polishing settings of one variant: comma-separated `key=value` pairs over the
/// defaults (`budget`, `ratio`, `mindec`, `qptol` of [`PolishSettings`]; `qpfeas`, `refine`,
/// `qpmax` of the QP solver; `gmax` of the SQP filter).
fn variant(spec: &str, base: &SqpSettings) -> Result<(SqpSettings, PolishSettings), String> {
    let mut sqp = base.clone();
    let mut settings = PolishSettings::default();
    for kv in spec.split(',').filter(|s| !s.is_empty()) {
        let (k, val) = kv
            .split_once('=')
            .ok_or_else(|| format!("`{kv}` is not key=value"))?;
        let num = || -> Result<f64, String> {
            val.parse::<f64>()
                .map_err(|e| format!("`{k}`: `{val}` is not a number: {e}"))
        };
        let int = || -> Result<usize, String> {
            val.parse::<usize>()
                .map_err(|e| format!("`{k}`: `{val}` is not an unsigned integer: {e}"))
        };
        match k {
            "budget" => settings.max_iterations = int()?,
            "ratio" => settings.time_ratio = Some(num()?),
            "mindec" => settings.min_decrease = num()?,
            "qptol" => settings.qp_tolerance = num()?,
            "qpfeas" => {
                let t = num()?;
                (sqp.qp.tol_feas, sqp.qp.tol_gap_abs, sqp.qp.tol_gap_rel) = (t, t, t);
            }
            "refine" => sqp.qp.refine_max_iter = int()?,
            "qpmax" => sqp.qp.max_iter = int()?,
            "eqreg" => sqp.qp.eq_reg = num()?,
            "sreg" => sqp.qp.static_reg = num()?,
            "gmax" => sqp.g_max = num()?,
            _ => return Err(format!("unknown key `{k}`")),
        }
    }
    settings.validate()?;
    Ok((sqp, settings))
}

fn print_report(
    report: &PolishReport,
    search: Duration,
    before_mem: Option<(f64, f64)>,
    peak_reset: bool,
) {
    let after_mem = resident();
    if std::env::var_os("POLISH_PHASES").is_some()
        && let Some(solve) = &report.solve
    {
        for (e, ph) in solve.structure.contacts.iter().enumerate() {
            for p in ph {
                println!(
                    "phase: end effector {e} [{:.2}, {:.2}] {:?}",
                    p.t0, p.t1, p.kind
                );
            }
        }
    }
    println!(
        "polish {:.2} s = {:.0} % of the search; cost {:?} → {:?} (violation before {:?}); kept: {:?}; stopped: {:?}",
        report.time.as_secs_f64(),
        100.0 * report.time.as_secs_f64() / search.as_secs_f64(),
        report.cost_before,
        report.cost_after,
        report.violation_before,
        report.kept,
        report.stopped,
    );
    if let Some(s) = &report.solve {
        let r = &s.result;
        let stages = s.structure.intervals();
        println!(
            "long solve: {stages} stages, QP {:.3} µs per stage and IPM iteration",
            1e6 * r.time.qp.as_secs_f64() / (r.qp_iterations * stages).max(1) as f64
        );
        println!(
            "long solve: {:?}, {} SQP iterations, {} IPM iterations, max violation {:.2e}; model {:.2} s, QP {:.2} s, line search {:.2} s, total {:.2} s",
            r.status,
            r.iterations,
            r.qp_iterations,
            r.max_violation(),
            r.time.model.as_secs_f64(),
            r.time.qp.as_secs_f64(),
            r.time.line_search.as_secs_f64(),
            r.time.total.as_secs_f64(),
        );
        for (i, h) in r.history.iter().enumerate() {
            println!(
                "  it {:2}: alpha {:.4}, cost {:.6}, g {:.2e}, step {:.2e}, {} IPM iterations",
                i + 1,
                h.alpha,
                h.cost,
                h.violation,
                h.step,
                h.qp_iterations
            );
        }
    }
    match (before_mem, after_mem) {
        (Some((_, rss0)), Some((peak, rss1))) => println!(
            "memory: resident {rss0:.0} MiB before polishing, {rss1:.0} MiB after, peak during polishing {peak:.0} MiB{}",
            if peak_reset {
                ""
            } else {
                " (peak not reset: the process's peak)"
            }
        ),
        _ => println!("memory: /proc/self/status is not readable here"),
    }
}
