//! The time grid of every segment OCP of a task: horizon `T = N · dt` and the switch time of
//! establishing and breaking actions.
//!
//! The segment grid is the planner's `search_time_step`: tree extensions are solved on it, and
//! polishing refines the searched plan onto `time_step`, of which it is a whole multiple (the
//! contact schedule, on the coarse grid, is then on the fine one too).
//!
//! Choice: the switch time is [`SWITCH_FRACTION`] of the horizon, rounded onto the grid with
//! at least one interval on each side — early enough that the contact carries the object for
//! most of the segment, late enough for the limb to travel to the affordance.

use serde::{Deserialize, Serialize};

use locoman_dsl::units::is_whole_multiple;

use super::OcpBuildError;
use super::gait::GridGait;
use crate::ir::{GaitKindIr, PlannerIr};

/// Coarsest default search grid, s: see [`default_search_step`].
pub const MAX_DEFAULT_SEARCH_TIME_STEP: f64 = 0.1;

/// Whether `gait` has the same event times (period, swing, liftoffs) rounded onto a grid of
/// `coarse` as onto one of `fine`.
fn same_events(gait: &GaitKindIr, coarse: f64, fine: f64, n_end_effectors: usize) -> bool {
    let (a, b) = (
        GridGait::new(gait, coarse, n_end_effectors),
        GridGait::new(gait, fine, n_end_effectors),
    );
    let same = |i: usize, j: usize| (i as f64 * coarse - j as f64 * fine).abs() < 1e-9;
    same(a.period, b.period)
        && same(a.swing, b.swing)
        && a.offsets.iter().zip(&b.offsets).all(|(x, y)| match (x, y) {
            (Some(i), Some(j)) => same(*i, *j),
            (None, None) => true,
            _ => false,
        })
}

/// The default search grid: the coarsest whole multiple of `time_step` up to
/// [`MAX_DEFAULT_SEARCH_TIME_STEP`] that divides the horizon and on which the gait has the same
/// event times as on `time_step`'s grid; `time_step` itself when none does. Why the gait
/// condition: polishing keeps the searched contact schedule, so a gait rounded differently on
/// the coarse grid would reach the plan — the 0.7 s trot of `examples/robots/locobot.loco` was
/// rounded to swings 0.4 s apart with no four-foot stance on every second switch, and the
/// walk planned on it fell in the tracker where the 0.05 s one tracks to 7 mm.
pub fn default_search_step(
    horizon: f64,
    time_step: f64,
    gait: &GaitKindIr,
    n_end_effectors: usize,
) -> f64 {
    if !(time_step > 0.0 && horizon > 0.0 && time_step.is_finite()) {
        return time_step;
    }
    let most = (MAX_DEFAULT_SEARCH_TIME_STEP / time_step + 1e-9)
        .floor()
        .clamp(1.0, 1e3) as u32;
    (1..=most)
        .rev()
        .map(|k| k as f64 * time_step)
        .find(|&s| {
            is_whole_multiple(horizon, s) && same_events(gait, s, time_step, n_end_effectors)
        })
        .unwrap_or(time_step)
}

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
    /// The segment grid of the task's planner settings: `horizon / search_time_step`
    /// intervals, which must be a whole number, as must `search_time_step / time_step`.
    pub fn new(p: &PlannerIr) -> Result<TimeGrid, OcpBuildError> {
        let step = p.search_time_step;
        let n = p.horizon / step;
        if !(step.is_finite() && step > 0.0 && n.is_finite()) {
            return Err(OcpBuildError::Grid(format!(
                "search_time_step must be positive, got {step}"
            )));
        }
        if (n - n.round()).abs() > 1e-6 || n.round() < 1.0 {
            return Err(OcpBuildError::Grid(format!(
                "horizon {} s is not a whole number of search time steps of {step} s",
                p.horizon
            )));
        }
        if !is_whole_multiple(step, p.time_step) {
            return Err(OcpBuildError::Grid(format!(
                "search_time_step {step} s is not a whole multiple of time_step {} s",
                p.time_step
            )));
        }
        let intervals = n.round() as usize;
        let switch_node = ((SWITCH_FRACTION * intervals as f64).round() as usize)
            .clamp(1, intervals.saturating_sub(1).max(1));
        Ok(TimeGrid {
            dt: step,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn trot(period: f64, duty_factor: f64) -> GaitKindIr {
        GaitKindIr::Periodic {
            period,
            duty_factor,
            phases: vec![Some(0.0), Some(0.5), Some(0.5), Some(0.0), None],
        }
    }

    #[test]
    fn the_default_search_grid_is_coarse_where_the_gait_keeps_its_events() {
        let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        let stand = GaitKindIr::Standing;
        close(default_search_step(1.4, 0.05, &stand, 5), 0.1);
        close(default_search_step(1.4, 0.1, &stand, 5), 0.1);
        close(default_search_step(1.4, 0.02, &stand, 5), 0.1);
        // 1.5 s: 0.09 s does not divide it, 0.06 s does.
        close(default_search_step(1.5, 0.03, &stand, 5), 0.06);
        // A 0.8 s trot with 0.3 s swings: liftoffs at 0 and 0.4 s on both grids.
        close(default_search_step(1.6, 0.05, &trot(0.8, 0.625), 5), 0.1);
        // A 0.7 s trot: its second pair lifts off at 0.35 s, which 0.1 s rounds to 0.4 s.
        close(default_search_step(1.4, 0.05, &trot(0.7, 0.6), 5), 0.05);
        close(default_search_step(1.4, 0.05, &trot(0.7, 0.5), 5), 0.05);
    }
}
