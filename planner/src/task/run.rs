//! [`plan_task`]: a compiled problem, planned end to end — rule table, reference space, goal,
//! search settings and the OCP mode solver, then the search, then the plan.
//!
//! A plan is `solved` when its last state lies in the goal region and every segment passed the
//! consistency check: converged, with every constraint kind (dynamics defects included)
//! within the SQP's feasibility tolerance.
//!
//! The best path is polished ([`crate::polish`]) before assembly unless
//! [`PlanOptions::skip_polish`]; the plan's `cost_before_polish` / `cost_after_polish` are the
//! long OCP's costs of the searched and the polished trajectory (equal when the searched one
//! was kept; the search's cost when the long OCP could not be set up).

use locoman_compiler::RuleTable;
use locoman_compiler::ir::ProblemIr;

use super::TaskError;
use super::assemble::{PlanMeta, assemble_plan};
use super::settings::search_settings;
use super::solver::{OcpModeSolver, TaskSegment};
use super::space::{goal_region, reference_space};
use crate::ocp::{SqpSettings, SqpStatus};
use crate::plan::{Plan, PlanStats};
use crate::polish::{PolishReport, PolishSettings, polish_path};
use crate::search::{
    Edge, ModeSolver, Planner, SearchControl, SearchProblem, SearchStats, SeedStep, StopReason,
};

/// Overrides of the task's planner block, and solver settings.
#[derive(Clone, Debug, Default)]
pub struct PlanOptions {
    /// The task file's name, recorded in the plan.
    pub task: String,
    /// Replaces the task's seed.
    pub seed: Option<u64>,
    /// Replaces the task's time budget, s.
    pub time_budget: Option<f64>,
    /// Threads for the successors of a node (0: rayon's global pool).
    pub threads: usize,
    /// Settings of every segment solve.
    pub sqp: SqpSettings,
    /// Assemble the searched path without long-horizon polishing.
    pub skip_polish: bool,
    /// Budget and stopping rules of long-horizon polishing ([`PolishSettings`]).
    pub polish: PolishSettings,
    /// Replaces the search's [`extension_batch`](crate::search::SearchSettings::extension_batch).
    pub extension_batch: Option<usize>,
}

/// What planning a task produced.
#[derive(Clone, Debug)]
pub struct TaskOutcome {
    /// The plan of the best solution, when the search found one.
    pub plan: Option<Plan>,
    /// Why the search stopped.
    pub stop: StopReason,
    /// The search's counters and timings.
    pub stats: SearchStats,
    /// Tree nodes at the end.
    pub tree_nodes: usize,
    /// Why there is no plan (`None` when there is one).
    pub failure: Option<String>,
    /// The best solution's mode sequence as (e, c) pairs, 1-based.
    pub actions: Vec<(usize, usize)>,
    /// What long-horizon polishing did (`None` without a plan or with `skip_polish`).
    pub polish: Option<PolishReport>,
    /// The best path's edges as assembled (polished segments when polishing was kept), root
    /// first: what [`replan_task`] replays. Empty without a plan.
    pub path: Vec<Edge<TaskSegment>>,
}

/// Plans `ir` (see the module docs).
pub fn plan_task(
    ir: &ProblemIr,
    options: &PlanOptions,
    control: SearchControl<'_>,
) -> Result<TaskOutcome, TaskError> {
    plan_seeded(ir, options, control, &[])
}

/// Warm-started replanning (watch mode): plans `ir`, an edited version of the task that
/// produced `previous`, replaying `previous.path` first ([`Planner::run_seeded`]): every step
/// whose action the new rule table still admits is solved again toward its old reference,
/// warm-started from its old segment, and the search continues from there. When the edit
/// leaves the old schedule feasible and in the goal, the new plan costs one segment solve per
/// step instead of a search; otherwise the search grows from the part that still fits. The
/// result does not depend on timing: same `ir`, options and `previous`, same plan.
pub fn replan_task(
    ir: &ProblemIr,
    options: &PlanOptions,
    control: SearchControl<'_>,
    previous: &TaskOutcome,
) -> Result<TaskOutcome, TaskError> {
    // Polished segments are on the plan's grid; the search solves on its own.
    let dt = ir.data().planner.search_time_step;
    let segments: Vec<TaskSegment> = previous
        .path
        .iter()
        .map(|e| crate::polish::guess::coarsen_segment(&e.segment, dt))
        .collect();
    let seed: Vec<SeedStep<'_, TaskSegment>> = previous
        .path
        .iter()
        .zip(&segments)
        .map(|(e, segment)| SeedStep {
            action: e.mode.action,
            reference: e.reference.clone(),
            segment: Some(segment),
        })
        .collect();
    plan_seeded(ir, options, control, &seed)
}

fn plan_seeded(
    ir: &ProblemIr,
    options: &PlanOptions,
    control: SearchControl<'_>,
    seed: &[SeedStep<'_, TaskSegment>],
) -> Result<TaskOutcome, TaskError> {
    let mut planner_ir = ir.data().planner.clone();
    if let Some(seed) = options.seed {
        planner_ir.seed = seed;
    }
    if let Some(budget) = options.time_budget {
        planner_ir.time_budget = budget;
    }
    let mut settings = search_settings(&planner_ir)?;
    settings.threads = options.threads;
    if let Some(k) = options.extension_batch {
        settings.extension_batch = k;
    }
    let solver = OcpModeSolver::new(ir, options.sqp.clone())?;
    let table = RuleTable::build(ir.rules().clone());
    let problem = SearchProblem {
        rules: &table,
        start_contacts: ir.start_state(),
        start: solver.start().clone(),
        space: reference_space(ir),
        goal: goal_region(ir),
    };
    let goal = problem.goal.clone();
    let planner = Planner::new(problem, &solver, settings.clone())?;
    let result = planner.run_seeded(control, seed)?;
    let path = result.path();
    let actions = result.modes().iter().map(|m| m.action.to_paper()).collect();
    let tree_nodes = result.tree.nodes().len();
    let mut polish = None;
    let mut assembled = Vec::new();
    let plan = result.best().map(|best| {
        let report = (!options.skip_polish).then(|| {
            let (sqp, polish) = (&options.sqp, &options.polish);
            polish_path(ir, &solver, &path, &goal, sqp, polish, result.stats.elapsed)
        });
        let polished = report.as_ref().map(|r| r.edges(&path));
        let path: Vec<_> = match &polished {
            Some(edges) => edges.iter().collect(),
            None => path.clone(),
        };
        let before = report
            .as_ref()
            .and_then(|r| r.cost_before)
            .unwrap_or(best.cost);
        let after = report
            .as_ref()
            .filter(|r| r.segments.is_some())
            .and_then(|r| r.cost_after)
            .unwrap_or(before);
        let polished_in_goal = report.as_ref().is_some_and(|r| r.segments.is_some());
        polish = report;
        assembled = path.iter().map(|e| (*e).clone()).collect();
        let tol = options.sqp.tol_feasibility;
        let consistent = path.iter().all(|e| {
            let r = &e.segment.result;
            r.status == SqpStatus::Converged && r.max_violation() <= tol
        });
        let last = &result.tree.node(best.goal).state;
        let stats = &result.stats;
        let meta = PlanMeta {
            task: options.task.clone(),
            seed: settings.seed,
            solved: consistent && (polished_in_goal || solver.in_goal(last, &goal)),
            stats: PlanStats {
                planning_time_s: stats.elapsed.as_secs_f64(),
                tree_nodes,
                tree_extensions: stats.extensions as usize,
                mean_extension_time_ms: stats.mean_extension_time().as_secs_f64() * 1e3,
                cost_before_polish: before,
                cost_after_polish: after,
            },
        };
        assemble_plan(ir, &solver, &path, meta)
    });
    Ok(TaskOutcome {
        failure: result.failure().map(|f| f.message),
        plan,
        stop: result.stop,
        stats: result.stats.clone(),
        tree_nodes,
        actions,
        polish,
        path: assembled,
    })
}
