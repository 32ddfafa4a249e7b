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

/// The OCP grid: `horizon / time_step` intervals, which must be a whole number.
pub fn grid_intervals(p: &PlannerIr) -> Result<usize, TaskError> {
    let n = p.horizon / p.time_step;
    if !(p.time_step.is_finite() && p.time_step > 0.0 && n.is_finite()) {
        return Err(TaskError::Settings(format!(
            "time_step must be positive, got {}",
            p.time_step
        )));
    }
    if (n - n.round()).abs() > 1e-6 || n.round() < 1.0 {
        return Err(TaskError::Settings(format!(
            "horizon {} s is not a whole number of time steps of {} s",
            p.horizon, p.time_step
        )));
    }
    Ok(n.round() as usize)
}
