//! [`plan_task`]: a compiled problem, planned end to end — rule table, reference space, goal,
//! search settings and the OCP mode solver, then the search, then the plan.
//!
//! A plan is `solved` when its last state lies in the goal region and every segment passed the
//! consistency check: converged, with every constraint kind (dynamics defects included)
//! within the SQP's feasibility tolerance.

use locoman_compiler::RuleTable;
use locoman_compiler::ir::ProblemIr;

use super::TaskError;
use super::assemble::{PlanMeta, assemble_plan};
use super::settings::search_settings;
use super::solver::OcpModeSolver;
use super::space::{goal_region, reference_space};
use crate::ocp::{SqpSettings, SqpStatus};
use crate::plan::{Plan, PlanStats};
use crate::search::{ModeSolver, Planner, SearchControl, SearchProblem, SearchStats, StopReason};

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
}

/// Plans `ir` (see the module docs).
pub fn plan_task(
    ir: &ProblemIr,
    options: &PlanOptions,
    control: SearchControl<'_>,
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
    let result = planner.run(control)?;
    let path = result.path();
    let actions = result.modes().iter().map(|m| m.action.to_paper()).collect();
    let tree_nodes = result.tree.nodes().len();
    let plan = result.best().map(|best| {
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
            solved: consistent && solver.in_goal(last, &goal),
            stats: PlanStats {
                planning_time_s: stats.elapsed.as_secs_f64(),
                tree_nodes,
                tree_extensions: stats.extensions as usize,
                mean_extension_time_ms: stats.mean_extension_time().as_secs_f64() * 1e3,
                cost_before_polish: best.cost,
                cost_after_polish: best.cost,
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
    })
}
