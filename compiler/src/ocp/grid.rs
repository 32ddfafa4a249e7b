//! The time grid of every segment OCP of a task: horizon `T = N · dt` and the switch time of
//! establishing and breaking actions.
//!
//! The segment grid is the planner's `search_time_step`: tree extensions are solved on it, and
//! polishing carries the searched plan onto `time_step`'s grid (both divide the horizon; the
//! search step is at least the time step but need not be a whole multiple of it — a 0.7 s trot
//! with 0.35 s swings lifts off and touches down every 0.35 s, which 0.0875 s and 0.05 s both
//! hold, 0.1 s not).
//!
//! Choice: the switch time is [`SWITCH_FRACTION`] of the horizon, rounded onto the grid with
//! at least one interval on each side — early enough that the contact carries the object for
//! most of the segment, late enough for the limb to travel to the affordance. Where some of
//! the segment grid's nodes are not on the plan's grid, the switch goes to the nearest node
//! that is on both (the plan's contact schedule then switches where the searched one did).

use serde::{Deserialize, Serialize};

use locoman_dsl::units::is_whole_multiple;

use super::OcpBuildError;
use super::gait::GridGait;
use crate::ir::{GaitKindIr, PlannerIr};

/// Coarsest default search grid, s: see [`default_search_step`].
pub const MAX_DEFAULT_SEARCH_TIME_STEP: f64 = 0.1;

/// Whether `gait` on a grid of `coarse`, its events rounded onto a grid of `fine` (as
/// polishing rounds the searched schedule onto the plan's grid), has the event times it has
/// on `fine` itself: the same period, and every foot's liftoff and touchdown on the same fine
/// node.
fn same_events(gait: &GaitKindIr, coarse: f64, fine: f64, n_end_effectors: usize) -> bool {
    let (a, b) = (
        GridGait::new(gait, coarse, n_end_effectors),
        GridGait::new(gait, fine, n_end_effectors),
    );
    let onto_fine = |steps: usize| (steps as f64 * coarse / fine).round() as usize;
    (a.period as f64 * coarse - b.period as f64 * fine).abs() < 1e-9
        && a.offsets.iter().zip(&b.offsets).all(|(x, y)| match (x, y) {
            (Some(i), Some(j)) => onto_fine(*i) == *j && onto_fine(i + a.swing) == j + b.swing,
            (None, None) => true,
            _ => false,
        })
}

/// The default search grid: the coarsest `horizon / n` up to [`MAX_DEFAULT_SEARCH_TIME_STEP`]
/// and no finer than `time_step` on which the gait, its events rounded onto `time_step`'s
/// grid, has the events it has there; `time_step` itself when none does. Why the gait
/// condition: polishing keeps the searched contact schedule (rounded onto the plan's grid),
/// so a gait rounded differently on the coarse grid would reach the plan — the 0.7 s trot of
/// `examples/robots/locobot.loco` was rounded on 0.1 s to swings 0.4 s apart with no
/// four-foot stance on every second switch, and the walk planned on it fell in the tracker
/// where the 0.05 s one tracks to 7 mm. Why not only whole multiples of `time_step`: that
/// trot's liftoffs (every 0.35 s) and 0.28 s swings are on 0.07 s (20 steps of 1.4 s), its
/// touchdowns rounded onto 0.05 s where 0.05 s puts them (0.3 s after liftoff), and the
/// examples' first tree extensions on it are faster than on 0.05 s (docs/benchmarks.md, "A
/// search grid that follows the gait").
pub fn default_search_step(
    horizon: f64,
    time_step: f64,
    gait: &GaitKindIr,
    n_end_effectors: usize,
) -> f64 {
    if !(time_step > 0.0 && horizon > 0.0 && time_step.is_finite() && horizon.is_finite()) {
        return time_step;
    }
    let first = (horizon / MAX_DEFAULT_SEARCH_TIME_STEP - 1e-9)
        .ceil()
        .max(1.0) as u64;
    let last = (horizon / time_step + 1e-9).floor().min(1e5) as u64;
    (first..=last)
        .map(|n| tidy(horizon / n as f64, time_step))
        .find(|&s| {
            s >= time_step * (1.0 - 1e-9) && same_events(gait, s, time_step, n_end_effectors)
        })
        .unwrap_or(time_step)
}

/// `s` without the quotient's rounding noise (1.4 / 14 is 0.09999999999999999): a whole
/// multiple of `time_step` is that multiple, and the result is rounded to 12 significant
/// digits (3 · 0.1 is 0.30000000000000004), so the value the IR, a pack and a plan carry is
/// the one a user would write.
fn tidy(s: f64, time_step: f64) -> f64 {
    let m = if is_whole_multiple(s, time_step) {
        (s / time_step).round() * time_step
    } else {
        s
    };
    let scale = 10f64.powi(11 - m.abs().log10().floor() as i32);
    (m * scale).round() / scale
}

/// Switch time of an establishing or breaking action, as a fraction of the horizon.
pub const SWITCH_FRACTION: f64 = 0.4;

/// The switch node of a grid of `intervals` steps of `step`: the node nearest
/// [`SWITCH_FRACTION`] of the horizon, with at least one interval on each side, among those
/// whose time is also on the plan's grid (`time_step`) when there are such nodes (the earlier
/// one on a tie).
fn switch_node(intervals: usize, step: f64, time_step: f64) -> usize {
    let (lo, hi) = (1, intervals.saturating_sub(1).max(1));
    let ideal = SWITCH_FRACTION * intervals as f64;
    let nearest = (ideal.round() as usize).clamp(lo, hi);
    (lo..=hi)
        .filter(|&k| is_whole_multiple(k as f64 * step, time_step))
        .min_by(|&a, &b| {
            let (da, db) = ((a as f64 - ideal).abs(), (b as f64 - ideal).abs());
            da.total_cmp(&db).then(a.cmp(&b))
        })
        .unwrap_or(nearest)
}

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
    /// intervals, which must be a whole number; `search_time_step` is at least `time_step`.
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
        if !(p.time_step > 0.0 && step >= p.time_step * (1.0 - 1e-9)) {
            return Err(OcpBuildError::Grid(format!(
                "search_time_step {step} s is finer than time_step {} s",
                p.time_step
            )));
        }
        let intervals = n.round() as usize;
        let switch_node = switch_node(intervals, step, p.time_step);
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
        assert_eq!(default_search_step(1.4, 0.05, &stand, 5), 0.1);
        close(default_search_step(1.4, 0.1, &stand, 5), 0.1);
        assert_eq!(default_search_step(0.9, 0.3, &stand, 5), 0.3);
        close(default_search_step(1.4, 0.02, &stand, 5), 0.1);
        // 1.5 s in 15 steps of 0.1 s, though 0.1 s is no whole multiple of 0.03 s.
        close(default_search_step(1.5, 0.03, &stand, 5), 0.1);
        // 1.3 s: 13 steps of 0.1 s; 0.8 s on 0.4 s: no coarser divisor, the time step.
        close(default_search_step(1.3, 0.05, &stand, 5), 0.1);
        close(default_search_step(0.8, 0.4, &stand, 5), 0.4);
        // A 0.8 s trot with 0.3 s swings: liftoffs at 0 and 0.4 s on both grids.
        close(default_search_step(1.6, 0.05, &trot(0.8, 0.625), 5), 0.1);
        // A 0.7 s trot: its second pair lifts off at 0.35 s, which 0.1 s rounds to 0.4 s;
        // with 0.35 s swings (OCS2's trot) both events are on 16 steps of 0.0875 s …
        assert_eq!(default_search_step(1.4, 0.05, &trot(0.7, 0.5), 5), 0.0875);
        // … with 0.28 s swings (0.3 s on 0.05 s) 0.0875 s touches down at 0.2625 s, which
        // 0.05 s rounds to 0.25 s; 0.07 s at 0.28 s, rounded to 0.3 s.
        assert_eq!(default_search_step(1.4, 0.05, &trot(0.7, 0.6), 5), 0.07);
        // A 0.8 s trot with 0.25 s swings on a 1.6 s horizon: 0.1 s touches down at 0.2 s
        // or 0.3 s where 0.05 s puts 0.25 s; 0.08 s at 0.24 s, rounded to 0.25 s.
        assert_eq!(default_search_step(1.6, 0.05, &trot(0.8, 0.6875), 5), 0.08);
    }

    fn planner(horizon: f64, time_step: f64, search_time_step: f64) -> PlannerIr {
        PlannerIr {
            horizon,
            time_step,
            search_time_step,
            seed: 0,
            time_budget: 60.0,
            goal_bias: 0.5,
            heuristic_weight: 3.0,
            switch_cost: 1.0,
            max_extensions: 100,
        }
    }

    #[test]
    fn the_switch_is_on_both_grids() {
        let grid = |h, t, s| TimeGrid::new(&planner(h, t, s)).expect("a valid grid");
        // Every node of 0.1 s is on 0.05 s: the node nearest 40 % (5.6 → 6).
        let g = grid(1.4, 0.05, 0.1);
        assert_eq!((g.intervals, g.switch_node), (14, 6));
        assert_eq!(grid(1.4, 0.05, 0.05).switch_node, 11);
        // On 0.0875 s only nodes 4, 8 and 12 are on 0.05 s: 8 (0.7 s) is nearest 6.4.
        let g = grid(1.4, 0.05, 0.0875);
        assert_eq!((g.intervals, g.switch_node), (16, 8));
        assert!((g.switch_time() - 0.7).abs() < 1e-12);
        // A search grid finer than the plan's, or not dividing the horizon, is refused.
        assert!(TimeGrid::new(&planner(1.4, 0.1, 0.05)).is_err());
        assert!(TimeGrid::new(&planner(1.4, 0.05, 0.15)).is_err());
    }
}
