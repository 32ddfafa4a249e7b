//! The search settings of a task: the task language's `planner` block mapped onto
//! [`SearchSettings`] field by field; the fields the language does not have keep the search's
//! documented defaults.

use std::time::Duration;

use locoman_compiler::ir::PlannerIr;

use super::TaskError;
use crate::search::SearchSettings;

/// `seed`, `horizon`, `time_budget`, `max_extensions`, `switch_cost` → `switch_penalty`,
/// `goal_bias`, and `heuristic_weight` → ANA*'s weight before the first solution.
pub fn search_settings(p: &PlannerIr) -> Result<SearchSettings, TaskError> {
    if !(p.time_budget.is_finite() && p.time_budget > 0.0) {
        return Err(TaskError::Settings(format!(
            "time_budget must be a positive number of seconds, got {}",
            p.time_budget
        )));
    }
    let s = SearchSettings {
        seed: p.seed,
        horizon: p.horizon,
        time_budget: Duration::from_secs_f64(p.time_budget),
        max_extensions: p.max_extensions,
        switch_penalty: p.switch_cost,
        goal_bias: p.goal_bias,
        initial_weight: Some(p.heuristic_weight),
        ..SearchSettings::default()
    };
    s.validate()?;
    Ok(s)
}

/// The segment OCP grid: `horizon / search_time_step` intervals, the compiler's
/// [`TimeGrid`](locoman_compiler::ocp::TimeGrid) (which checks both grids).
pub fn grid_intervals(p: &PlannerIr) -> Result<usize, TaskError> {
    locoman_compiler::ocp::TimeGrid::new(p)
        .map(|g| g.intervals)
        .map_err(|e| TaskError::Settings(e.to_string()))
}
