//! Long-horizon polishing of a walk plan found by the search over the real OCP: the long OCP
//! spans the whole schedule (one phase per contact across segment boundaries), its solve
//! converges, the cost does not increase, the polished trajectory passes the physical
//! checks of the OCP issue (re-integrated defects, Newton–Euler by an independent evaluation,
//! cones, still stance feet on the ground, zero swing force, joint limits), and the plan is
//! assembled from it. The walk is searched on 0.1 s and planned on 0.05 s, so both stages run
//! (the second, segment by segment on the plan's grid, is what these checks see); a time
//! budget that runs out in the first keeps the plan on the search's grid.

#[path = "ocp_common/mod.rs"]
mod ocp_common;
#[path = "task_common/mod.rs"]
mod task_common;

use std::sync::OnceLock;

use locoman_compiler::ir::ProblemIr;
use locoman_planner::ocp::PhaseKind;
use locoman_planner::search::SearchControl;
use locoman_planner::task::{OcpModeSolver, PlanOptions, TaskOutcome, plan_task};

fn planned() -> &'static (ProblemIr, TaskOutcome) {
    static WALK_PLAN: OnceLock<(ProblemIr, TaskOutcome)> = OnceLock::new();
    WALK_PLAN.get_or_init(|| {
        let ir = task_common::compile_text(
            "walk.loco",
            task_common::walk_task_coarse(2.0).as_bytes(),
            None,
        );
        let options = PlanOptions {
            task: "walk.loco".into(),
            ..PlanOptions::default()
        };
        let out = plan_task(&ir, &options, SearchControl::new()).expect("the task sets up");
        (ir, out)
    })
}

#[test]
fn a_walk_plan_is_polished_without_raising_its_cost() {
    let (_, out) = planned();
    let plan = out
        .plan
        .as_ref()
        .unwrap_or_else(|| panic!("{:?}", out.failure));
    let report = out.polish.as_ref().expect("polishing ran");
    assert!(
        report.kept.is_none(),
        "polishing kept the search's path: {report:?}"
    );
    let (before, after) = (report.cost_before.unwrap(), report.cost_after.unwrap());
    assert!(after <= before, "cost {before} → {after}");
    assert_eq!(plan.stats.cost_before_polish, before);
    assert_eq!(plan.stats.cost_after_polish, after);
    assert!(plan.solved);
    assert!(
        plan.segments.len() >= 3,
        "a 2 m walk takes at least three segments, so boundaries are joined"
    );
}

#[test]
fn the_polished_trajectory_is_physically_consistent() {
    let (ir, out) = planned();
    let report = out.polish.as_ref().expect("polishing ran");
    let long = report.solve.as_ref().expect("the long OCP was solved");
    let solver = OcpModeSolver::new(ir, Default::default()).unwrap();
    let model = solver.model_for(long.object);
    // On the plan's grid, which polishing refined the search's coarser one onto.
    assert!((long.structure.dt - ir.data().planner.time_step).abs() < 1e-12);
    let p = ocp_common::check_physics(model, &long.structure, &long.result);
    ocp_common::assert_physical(model, long.structure.dt, &p);
    ocp_common::assert_grounded(&p);
    // The feet carry the robot: the mean vertical force balances the weight.
    let tr = &long.result.trajectory;
    let lay = model.layout();
    let fz: f64 =
        tr.u.iter()
            .map(|u| (0..lay.n_ee()).map(|e| u[lay.wrench(e) + 2]).sum::<f64>())
            .sum::<f64>()
            / tr.u.len() as f64;
    let weight = model.mass() * 9.81;
    assert!(
        (fz - weight).abs() < 0.05 * weight,
        "mean Σf_z {fz} vs weight {weight}"
    );
}

#[test]
fn the_long_schedule_is_the_searched_one_joined() {
    let (_, out) = planned();
    let plan = out.plan.as_ref().unwrap();
    let long = out.polish.as_ref().unwrap().solve.as_ref().unwrap();
    let end = plan.segments.last().unwrap().t1 - plan.segments[0].t0;
    assert!((long.structure.horizon - end).abs() < 1e-9);
    assert_eq!(long.result.trajectory.u.len(), long.structure.intervals());
    for phases in &long.structure.contacts {
        // Tiled without gaps, and no two neighbours are the same phase continued.
        for w in phases.windows(2) {
            assert!((w[0].t1 - w[1].t0).abs() < 1e-9);
            assert_ne!(w[0].kind, w[1].kind, "{phases:?}");
        }
        // A trot alternates stance and swing on every foot (the arm is free throughout).
        let foot = phases
            .iter()
            .any(|p| matches!(p.kind, PhaseKind::Stance { .. }));
        if foot {
            assert!(
                phases
                    .iter()
                    .any(|p| matches!(p.kind, PhaseKind::Swing { .. }))
            );
        } else {
            assert_eq!(phases.len(), 1, "{phases:?}");
        }
    }
    // The plan's samples are the polished trajectory's nodes.
    let tr = &long.result.trajectory;
    assert_eq!(plan.samples.len(), tr.x.len());
    for (s, x) in plan.samples.iter().zip(&tr.x) {
        assert!((s.base_position[0] - x[6]).abs() < 1e-12);
    }
}

/// The same walk planned with polishing skipped: the searched plan.
fn searched(ir: &ProblemIr) -> TaskOutcome {
    let options = PlanOptions {
        task: "walk.loco".into(),
        skip_polish: true,
        ..PlanOptions::default()
    };
    plan_task(ir, &options, SearchControl::new()).unwrap()
}

#[test]
fn skipping_polish_keeps_the_searched_trajectory() {
    let (ir, out) = planned();
    let raw = searched(ir);
    assert!(raw.polish.is_none());
    let (a, b) = (raw.plan.unwrap(), out.plan.clone().unwrap());
    assert_eq!(
        a.segments, b.segments,
        "polishing keeps the contact schedule"
    );
    // The search's plan is on its grid, the polished one on the plan's finer grid.
    let planner = &ir.data().planner;
    assert!(planner.search_time_step > planner.time_step, "{planner:?}");
    assert!((a.sample_rate * planner.search_time_step - 1.0).abs() < 1e-9);
    assert!((b.sample_rate * planner.time_step - 1.0).abs() < 1e-9);
    let factor = (planner.search_time_step / planner.time_step).round() as usize;
    assert_eq!(b.samples.len() - 1, factor * (a.samples.len() - 1));
    let end = |p: &locoman_planner::plan::Plan| p.samples.last().unwrap().t;
    assert!((end(&a) - end(&b)).abs() < 1e-9);
    assert_eq!(a.stats.cost_before_polish, a.stats.cost_after_polish);
    let moved = a
        .samples
        .iter()
        .zip(&b.samples)
        .any(|(p, q)| p.joint_positions != q.joint_positions);
    assert!(moved, "the polished plan differs from the searched one");
}

#[test]
fn an_exhausted_time_budget_keeps_the_plan_on_the_search_grid() {
    let (ir, _) = planned();
    let options = PlanOptions {
        task: "walk.loco".into(),
        polish: locoman_planner::polish::PolishSettings {
            time_ratio: Some(1e-9),
            ..Default::default()
        },
        ..PlanOptions::default()
    };
    let out = plan_task(ir, &options, SearchControl::new()).unwrap();
    let report = out.polish.as_ref().expect("polishing ran");
    let stopped = report.stopped.as_deref().unwrap_or_default();
    assert!(stopped.contains("before the plan's grid"), "{stopped}");
    let plan = out.plan.as_ref().unwrap();
    let search = ir.data().planner.search_time_step;
    assert!(
        (plan.sample_rate * search - 1.0).abs() < 1e-9,
        "{}",
        plan.sample_rate
    );
}

/// A `search_time_step` that is no whole multiple of `time_step` (0.07 s against 0.05 s, 20
/// steps of the 1.4 s horizon; the default for this trot, written out here): the trot's
/// 0.28 s swings are on the search grid, not on the plan's, so the second stage rounds the searched schedule onto 0.05 s
/// (`schedule::on_grid`) and carries the trajectory onto it by interpolation
/// (`guess::regrid`); the plan ends on the plan's grid, with the searched segments.
#[test]
fn a_search_grid_that_is_no_multiple_of_the_plans_is_polished_onto_it() {
    let text = task_common::walk_task(1.0).replace(
        "time_step = 0.05 s",
        "time_step = 0.05 s\n    search_time_step = 0.07 s",
    );
    let ir = task_common::compile_text("walk.loco", text.as_bytes(), None);
    assert_eq!(ir.data().planner.search_time_step, 0.07);
    let polished = |skip_polish| {
        let options = PlanOptions {
            task: "walk.loco".into(),
            skip_polish,
            ..PlanOptions::default()
        };
        plan_task(&ir, &options, SearchControl::new()).expect("the task sets up")
    };
    let (raw, out) = (polished(true), polished(false));
    let report = out.polish.as_ref().expect("polishing ran");
    let stopped = report.stopped.as_deref().unwrap_or_default();
    assert!(report.kept.is_none(), "{report:?}");
    assert!(!stopped.contains("grid is kept"), "{stopped}");
    let (a, b) = (raw.plan.unwrap(), out.plan.unwrap());
    assert!(
        (a.sample_rate * 0.07 - 1.0).abs() < 1e-9,
        "{}",
        a.sample_rate
    );
    assert!(
        (b.sample_rate * 0.05 - 1.0).abs() < 1e-9,
        "{}",
        b.sample_rate
    );
    assert_eq!(a.segments, b.segments, "polishing keeps the segments");
    let end = |p: &locoman_planner::plan::Plan| p.samples.last().unwrap().t;
    assert!((end(&a) - end(&b)).abs() < 1e-9);
    assert_eq!(a.samples.len() - 1, 20 * a.segments.len());
    assert_eq!(b.samples.len() - 1, 28 * a.segments.len());
    // Every polished segment's schedule is on the plan's grid.
    for e in &out.path {
        let s = &e.segment.structure;
        assert!((s.dt - 0.05).abs() < 1e-12);
        for p in s.contacts.iter().flatten() {
            for t in [p.t0, p.t1] {
                assert!(((t / 0.05) - (t / 0.05).round()).abs() < 1e-9, "{p:?}");
            }
        }
    }
}

/// The polished plan ends slower than the searched one: the long OCP's terminal momentum
/// is pulled to rest (`OcpStructure::terminal_at_rest`), a tree extension's to its mean
/// velocity, so the walk the search ends striding is brought towards a stop.
#[test]
fn the_polished_plan_ends_slower_than_the_searched_one() {
    let (ir, out) = planned();
    let raw = searched(ir);
    let end_speed = |p: &locoman_planner::plan::Plan| {
        let h = &p.samples.last().unwrap().centroidal_momentum;
        (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt()
    };
    let (searched, polished) = (
        end_speed(&raw.plan.unwrap()),
        end_speed(out.plan.as_ref().unwrap()),
    );
    eprintln!("final linear momentum: searched {searched:.3}, polished {polished:.3}");
    // Measured: 20.0 → 11.9 kg·m/s; polished to the last segment's mean velocity instead,
    // 20.0 → 21.0.
    assert!(polished < 0.75 * searched, "{searched} → {polished}");
}
