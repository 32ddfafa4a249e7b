//! One segment of a compiled task, solved on its own: the mode `(s, a)` and reference r̃ given
//! by the caller (`locoman solve`), from the task's start state, written as a one-segment
//! [`Plan`]. The same [`OcpModeSolver`] as the search, so a segment solved here is the one the
//! search would get for the same request.
//!
//! A mode whose state is not the task's start contact state is solved as asked (the OCP
//! starts from the start configuration with those contacts closed); the caller is told.

use std::time::Instant;

use locoman_compiler::ir::ProblemIr;
use locoman_compiler::{Action, RuleTable, StateIndex};

use super::TaskError;
use super::assemble::{PlanMeta, assemble_plan};
use super::solver::OcpModeSolver;
use crate::ocp::{SegmentResult, SqpSettings, SqpStatus};
use crate::plan::{Plan, PlanStats};
use crate::search::{Edge, Mode, ModeSolver, NodeId, RefPoint, SegmentRequest};

/// What solving one segment produced.
#[derive(Clone, Debug)]
pub struct SingleOutcome {
    /// The one-segment plan (when the solve converged; `solved` when it is also consistent).
    pub plan: Option<Plan>,
    /// Why there is no plan.
    pub failure: Option<String>,
    /// The converged solve's result (iterations, cost, violation per term kind).
    pub result: Option<SegmentResult>,
}

/// Solves mode `(state, action)` toward `reference` from the task's start, with or without
/// the OCP's collision rows (see [`OcpModeSolver::with_collision_rows`]).
pub fn solve_mode(
    ir: &ProblemIr,
    state: StateIndex,
    action: Action,
    reference: &RefPoint,
    sqp: SqpSettings,
    collision_rows: bool,
    task: &str,
) -> Result<SingleOutcome, TaskError> {
    let tol = sqp.tol_feasibility;
    let solver = OcpModeSolver::new(ir, sqp)?.with_collision_rows(collision_rows);
    let table = RuleTable::build(ir.rules().clone());
    let space = table.space();
    let bad = |e: &dyn std::fmt::Display| TaskError::Settings(format!("mode: {e}"));
    let next = space.apply_index(state, action).map_err(|e| bad(&e))?;
    let mode = Mode {
        state,
        action,
        next,
        from_contacts: space.state(state).map_err(|e| bad(&e))?,
        to_contacts: space.state(next).map_err(|e| bad(&e))?,
    };
    let dim = solver.reference_point(solver.start()).dim();
    if reference.dim() != dim {
        return Err(TaskError::Settings(format!(
            "the reference has {} coordinates, the task's reference space {dim} (x, y, yaw, then object coordinates)",
            reference.dim()
        )));
    }
    let clock = Instant::now();
    let out = solver.solve(SegmentRequest {
        from: solver.start(),
        mode: &mode,
        reference,
        horizon: ir.data().planner.horizon,
        warm_start: None,
    });
    let elapsed = clock.elapsed();
    let out = match out {
        Ok(o) => o,
        Err(f) => {
            return Ok(SingleOutcome {
                plan: None,
                failure: Some(f.reason),
                result: None,
            });
        }
    };
    let r = &out.segment.result;
    let consistent = r.status == SqpStatus::Converged && r.max_violation() <= tol;
    let edge = Edge {
        from: NodeId(0),
        to: NodeId(1),
        mode,
        reference: reference.clone(),
        cost: out.merit,
        merit: out.merit,
        violation: out.violation,
        segment: out.segment.clone(),
        solve_time: elapsed,
    };
    let meta = PlanMeta {
        task: task.to_owned(),
        seed: ir.data().planner.seed,
        solved: consistent,
        stats: PlanStats {
            planning_time_s: elapsed.as_secs_f64(),
            tree_nodes: 2,
            tree_extensions: 1,
            mean_extension_time_ms: elapsed.as_secs_f64() * 1e3,
            cost_before_polish: out.merit,
            cost_after_polish: out.merit,
        },
    };
    let plan = assemble_plan(ir, &solver, &[&edge], meta);
    Ok(SingleOutcome {
        plan: Some(plan),
        failure: None,
        result: Some(out.segment.result),
    })
}
