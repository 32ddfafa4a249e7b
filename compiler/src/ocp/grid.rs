//! The time grid of every segment OCP of a task: horizon `T = N · dt` and the switch time of
//! establishing and breaking actions.
//!
//! Choice: the switch time is [`SWITCH_FRACTION`] of the horizon, rounded onto the grid with
//! at least one interval on each side — early enough that the contact carries the object for
//! most of the segment, late enough for the limb to travel to the affordance.

use serde::{Deserialize, Serialize};

use super::OcpBuildError;
use crate::ir::PlannerIr;

/// Switch time of an establishing or breaking action, as a fraction of the horizon.
pub const SWITCH_FRACTION: f64 = 0.4;

/// The grid of a segment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeGrid {
    /// Grid step, s.
    pub dt: f64,
    /// Number of intervals `N`.
    pub intervals: usize,
    /// Node index of the switch time of an establishing or breaking action.
    pub switch_node: usize,
}

impl TimeGrid {
    /// The grid of the task's planner settings: `horizon / time_step` intervals, which must be
    /// a whole number.
    pub fn new(p: &PlannerIr) -> Result<TimeGrid, OcpBuildError> {
        let n = p.horizon / p.time_step;
        if !(p.time_step.is_finite() && p.time_step > 0.0 && n.is_finite()) {
            return Err(OcpBuildError::Grid(format!(
                "time_step must be positive, got {}",
                p.time_step
            )));
        }
        if (n - n.round()).abs() > 1e-6 || n.round() < 1.0 {
            return Err(OcpBuildError::Grid(format!(
                "horizon {} s is not a whole number of time steps of {} s",
                p.horizon, p.time_step
            )));
        }
        let intervals = n.round() as usize;
        let switch_node = ((SWITCH_FRACTION * intervals as f64).round() as usize)
            .clamp(1, intervals.saturating_sub(1).max(1));
        Ok(TimeGrid {
            dt: p.time_step,
            intervals,
            switch_node,
        })
    }

    /// Horizon `T = N · dt`, s.
    pub fn horizon(&self) -> f64 {
        self.intervals as f64 * self.dt
    }

    /// The switch time, s.
    pub fn switch_time(&self) -> f64 {
        self.switch_node as f64 * self.dt
    }
}
