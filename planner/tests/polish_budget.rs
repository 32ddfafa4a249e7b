//! Anytime long-horizon polishing (`polish::PolishSettings`): on a walk plan found by the
//! search, a budget of one SQP iteration, a time budget that has run out at once, or a
//! minimum cost decrease no step can meet stop the long solve early; what polishing then
//! keeps is feasible and not costlier than the searched plan, or the searched plan itself with
//! the reason. A larger budget never ends costlier than a smaller one (it sees the same
//! iterates and more), and a settings error keeps the searched plan with its message. The
//! walk is searched on its own time step (`search_time_step = time_step`), so polishing is one stage, whose anytime rules
//! these are (the second stage, onto a finer plan grid, is `polish_walk`'s).

#[path = "task_common/mod.rs"]
mod task_common;

use std::sync::OnceLock;
use std::time::Duration;

use locoman_compiler::ir::ProblemIr;
use locoman_planner::ocp::SqpSettings;
use locoman_planner::polish::{PolishReport, PolishSettings, polish_path};
use locoman_planner::search::SearchControl;
use locoman_planner::task::{OcpModeSolver, PlanOptions, TaskOutcome, goal_region, plan_task};

/// The searched (unpolished) 2 m walk of the polishing tests.
fn searched() -> &'static (ProblemIr, TaskOutcome) {
    static SEARCHED: OnceLock<(ProblemIr, TaskOutcome)> = OnceLock::new();
    SEARCHED.get_or_init(|| {
        let ir = task_common::compile_text(
            "walk.loco",
            task_common::walk_task_on_plan_grid(2.0).as_bytes(),
            None,
        );
        let options = PlanOptions {
            task: "walk.loco".into(),
            skip_polish: true,
            ..PlanOptions::default()
        };
        let out = plan_task(&ir, &options, SearchControl::new()).expect("the task sets up");
        assert!(out.plan.is_some(), "no plan: {:?}", out.failure);
        (ir, out)
    })
}

fn polish(settings: &PolishSettings, search_time: Duration) -> PolishReport {
    let (ir, out) = searched();
    let sqp = SqpSettings::default();
    let solver = OcpModeSolver::new(ir, sqp.clone()).unwrap();
    let path: Vec<_> = out.path.iter().collect();
    let report = polish_path(
        ir,
        &solver,
        &path,
        &goal_region(ir),
        &sqp,
        settings,
        search_time,
    );
    eprintln!(
        "{settings:?}: cost {:?} → {:?}, stopped {:?}, kept {:?}, {:?} SQP iterations",
        report.cost_before,
        report.cost_after,
        report.stopped,
        report.kept,
        report.solve.as_ref().map(|s| s.result.iterations)
    );
    report
}

/// What every polishing run must give: a polished trajectory that is feasible and not
/// costlier than the searched one, or the searched trajectory with a reason.
fn assert_sound(report: &PolishReport) {
    let tol = SqpSettings::default().tol_feasibility;
    let before = report.cost_before.expect("the long OCP was set up");
    match &report.segments {
        Some(segs) => {
            assert!(report.kept.is_none());
            let r = &report
                .solve
                .as_ref()
                .expect("the long OCP was solved")
                .result;
            assert!(
                r.max_violation() <= tol,
                "polished but infeasible: {:.2e}",
                r.max_violation()
            );
            let after = report.cost_after.unwrap();
            assert!(after <= before, "cost {before} → {after}");
            assert_eq!(after, r.cost);
            let (_, out) = searched();
            assert_eq!(segs.len(), out.path.len());
            let (ir, _) = searched();
            let planner = &ir.data().planner;
            for (s, e) in segs.iter().zip(&out.path) {
                // The schedule is kept, rounded onto the plan's finer grid.
                let searched = &e.segment.structure;
                let on_plan_grid =
                    locoman_planner::polish::schedule::on_grid(searched, planner.time_step);
                assert_eq!(
                    s.structure.contacts, on_plan_grid.contacts,
                    "the schedule is kept"
                );
                assert!((searched.dt - planner.search_time_step).abs() < 1e-12);
                assert!((s.structure.dt - planner.time_step).abs() < 1e-12);
                assert_eq!(s.result.trajectory.u.len(), s.structure.intervals());
                assert!(s.result.max_violation() <= tol);
            }
        }
        None => {
            let why = report.kept.as_ref().expect("a kept path says why");
            assert!(!why.is_empty());
        }
    }
}

#[test]
fn one_iteration_gives_a_feasible_cheaper_plan_or_keeps_the_searched_one() {
    let settings = PolishSettings {
        max_iterations: 1,
        ..PolishSettings::default()
    };
    let report = polish(&settings, Duration::from_secs(1));
    let r = &report
        .solve
        .as_ref()
        .expect("the long OCP was solved")
        .result;
    assert_eq!(r.iterations, 1, "the budget bounds the SQP iterations");
    assert!(report.stopped.is_some());
    assert_sound(&report);
    if report.segments.is_none() {
        assert!(
            report
                .kept
                .as_ref()
                .unwrap()
                .contains("no feasible iterate"),
            "{:?}",
            report.kept
        );
    }
}

#[test]
fn a_larger_budget_is_never_costlier() {
    let small = polish(
        &PolishSettings {
            max_iterations: 2,
            ..PolishSettings::default()
        },
        Duration::from_secs(1),
    );
    let full = polish(&PolishSettings::default(), Duration::from_secs(1));
    assert_sound(&small);
    assert_sound(&full);
    assert!(
        full.segments.is_some(),
        "the default budget polishes the walk: {:?}",
        full.kept
    );
    let cost = |r: &PolishReport| {
        if r.segments.is_some() {
            r.cost_after.unwrap()
        } else {
            r.cost_before.unwrap()
        }
    };
    assert!(
        cost(&full) <= cost(&small),
        "{} vs {}",
        cost(&full),
        cost(&small)
    );
    assert_eq!(small.cost_before, full.cost_before);
}

#[test]
fn an_exhausted_time_budget_stops_after_the_first_iteration() {
    let settings = PolishSettings {
        time_ratio: Some(1e-9),
        ..PolishSettings::default()
    };
    let report = polish(&settings, Duration::from_millis(1));
    let r = &report.solve.as_ref().unwrap().result;
    assert!(r.iterations <= 1, "{} iterations", r.iterations);
    let stopped = report.stopped.as_deref().unwrap();
    assert!(
        stopped.contains("time budget") || stopped.contains("converged"),
        "{stopped}"
    );
    assert_sound(&report);
}

#[test]
fn an_unreachable_minimum_decrease_stops_at_the_first_feasible_iterate() {
    let settings = PolishSettings {
        min_decrease: 1e9,
        ..PolishSettings::default()
    };
    let report = polish(&settings, Duration::from_secs(1));
    assert_sound(&report);
    let r = &report.solve.as_ref().unwrap().result;
    let stopped = report.stopped.as_deref().unwrap();
    if stopped.contains("minimum decrease") {
        // Stopped at the first feasible iterate: no earlier iterate was feasible.
        let tol = SqpSettings::default().tol_feasibility;
        let feasible_before = r.history[..r.history.len() - 1]
            .iter()
            .filter(|h| h.alpha > 0.0)
            .any(|h| h.violation <= tol * 1e-3);
        assert!(!feasible_before, "{:?}", r.history);
    } else {
        assert!(stopped.contains("converged"), "{stopped}");
    }
}

#[test]
fn bad_settings_keep_the_searched_plan_with_the_reason() {
    let settings = PolishSettings {
        max_iterations: 0,
        ..PolishSettings::default()
    };
    let report = polish(&settings, Duration::from_secs(1));
    assert!(report.segments.is_none() && report.solve.is_none());
    assert!(
        report.kept.as_deref().unwrap().contains("max_iterations"),
        "{:?}",
        report.kept
    );
    let nan = PolishSettings {
        qp_tolerance: f64::NAN,
        ..PolishSettings::default()
    };
    assert!(polish(&nan, Duration::from_secs(1)).kept.is_some());
}
