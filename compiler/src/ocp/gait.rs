//! The task's gait on the OCP grid: which feet stand and which swing at every grid step of
//! the whole plan, so consecutive segments continue one gait cycle.
//!
//! Choice: the gait's period, each foot's liftoff offset and the swing duration are rounded to
//! whole grid steps (a swing of at least one step, a stance of at least one step per cycle),
//! because the OCP puts every contact event on its grid. The language's phase offset of a foot
//! is read as the fraction of the cycle at which it lifts off, and its swing lasts
//! `(1 − duty_factor) · period`. A standing gait, or one whose swing rounds to no step (a duty
//! factor of 1), keeps every foot in stance.

use serde::{Deserialize, Serialize};

use super::phase::{Phase, PhaseKind};
use crate::ir::GaitKindIr;

/// A gait with every event on a grid of step `dt`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridGait {
    /// Grid step, s.
    pub dt: f64,
    /// Cycle length in steps (0 for a standing gait).
    pub period: usize,
    /// Swing length in steps.
    pub swing: usize,
    /// Per end effector: its liftoff step within the cycle (`None`: no gait, e.g. an arm).
    pub offsets: Vec<Option<usize>>,
}

impl GridGait {
    /// Rounds `kind` onto the grid for `n_end_effectors` end effectors.
    pub fn new(kind: &GaitKindIr, dt: f64, n_end_effectors: usize) -> Self {
        match kind {
            GaitKindIr::Standing => GridGait {
                dt,
                period: 0,
                swing: 0,
                offsets: vec![None; n_end_effectors],
            },
            GaitKindIr::Periodic {
                period,
                duty_factor,
                phases,
            } => {
                let p = ((period / dt).round() as usize).max(2);
                let swing = ((1.0 - duty_factor) * period / dt).round() as usize;
                if swing == 0 {
                    // A duty factor of (nearly) 1: every foot stands through the cycle.
                    return GridGait::new(&GaitKindIr::Standing, dt, n_end_effectors);
                }
                let swing = swing.min(p - 1);
                let offsets = (0..n_end_effectors)
                    .map(|e| {
                        phases
                            .get(e)
                            .copied()
                            .flatten()
                            .map(|o| ((o.rem_euclid(1.0) * p as f64).round() as usize) % p)
                    })
                    .collect();
                GridGait {
                    dt,
                    period: p,
                    swing,
                    offsets,
                }
            }
        }
    }

    /// Whether end effector `e` follows the gait (a foot of a periodic gait).
    pub fn walks(&self, e: usize) -> bool {
        self.period > 0 && self.offsets.get(e).copied().flatten().is_some()
    }

    /// The distinct gait situations a segment of `intervals` steps can start in: segments
    /// start at global steps `j · intervals`, so their cycle positions repeat after
    /// `period / gcd(period, intervals)` segments. Returns one start step per situation
    /// (`0, intervals, 2·intervals, …`); `[0]` for a standing gait.
    pub fn segment_starts(&self, intervals: usize) -> Vec<usize> {
        if self.period == 0 || intervals == 0 {
            return vec![0];
        }
        let (mut a, mut b) = (self.period, intervals);
        while b != 0 {
            (a, b) = (b, a % b);
        }
        (0..self.period / a).map(|j| j * intervals).collect()
    }

    /// The index in [`Self::segment_starts`] of the start with the same cycle position as
    /// global step `step` (`None` when no segment start has it).
    pub fn segment_start_index(&self, step: usize, intervals: usize) -> Option<usize> {
        if self.period == 0 {
            return Some(0);
        }
        let pos = step % self.period;
        self.segment_starts(intervals)
            .iter()
            .position(|&s| s % self.period == pos)
    }

    /// Cycle position of foot `e` at global step `k`, when it walks.
    fn position(&self, e: usize, k: usize) -> Option<usize> {
        let off = self.offsets.get(e).copied().flatten()?;
        (self.period > 0).then(|| (k + self.period - off) % self.period)
    }

    /// The phases of foot `e` over the `n` steps from global step `start`, on flat ground at
    /// `ground` (the height of the foot frame in stance) with friction `mu`.
    pub fn foot_phases(
        &self,
        e: usize,
        start: usize,
        n: usize,
        ground: f64,
        mu: f64,
    ) -> Vec<Phase> {
        let dt = self.dt;
        let stance = PhaseKind::Stance {
            ground_height: ground,
            mu,
        };
        let kind_at = |k: usize| match self.position(e, start + k) {
            Some(c) if c < self.swing => {
                let t0 = (k as f64 - c as f64) * dt;
                PhaseKind::Swing {
                    liftoff_height: ground,
                    touchdown_height: ground,
                    start: t0,
                    end: t0 + self.swing as f64 * dt,
                }
            }
            _ => stance,
        };
        let mut phases: Vec<Phase> = Vec::new();
        for k in 0..n {
            let kind = kind_at(k);
            match phases.last_mut() {
                Some(last) if last.kind == kind => last.t1 = (k + 1) as f64 * dt,
                _ => phases.push(Phase {
                    t0: k as f64 * dt,
                    t1: (k + 1) as f64 * dt,
                    kind,
                }),
            }
        }
        phases
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trot() -> GridGait {
        let kind = GaitKindIr::Periodic {
            period: 0.7,
            duty_factor: 0.6,
            phases: vec![Some(0.0), Some(0.5), Some(0.5), Some(0.0), None],
        };
        GridGait::new(&kind, 0.05, 5)
    }

    #[test]
    fn trot_rounds_onto_the_grid_and_alternates() {
        let g = trot();
        assert_eq!((g.period, g.swing), (14, 6)); // 0.28 s swing → 6 steps
        assert_eq!(g.offsets, vec![Some(0), Some(7), Some(7), Some(0), None]);
        let lf = g.foot_phases(0, 0, 28, 0.03, 0.7);
        assert!(
            matches!(lf[0].kind, PhaseKind::Swing { start, end, .. } if start == 0.0 && (end - 0.3).abs() < 1e-12)
        );
        assert!((lf[0].t1 - 0.3).abs() < 1e-12);
        assert!(matches!(lf[1].kind, PhaseKind::Stance { .. }));
        assert!((lf.last().unwrap().t1 - 1.4).abs() < 1e-12);
        let rf = g.foot_phases(1, 0, 28, 0.03, 0.7);
        assert!(matches!(rf[0].kind, PhaseKind::Stance { .. }) && (rf[0].t1 - 0.35).abs() < 1e-12);
        assert!(!g.walks(4) && g.walks(0));
        let always = GaitKindIr::Periodic {
            period: 0.7,
            duty_factor: 1.0,
            phases: vec![Some(0.0); 4],
        };
        let g = GridGait::new(&always, 0.05, 4);
        assert!(!g.walks(0));
        assert!(g.foot_phases(0, 3, 28, 0.0, 0.7).len() == 1);
    }

    #[test]
    fn segment_starts_repeat_after_the_cycle() {
        let g = trot(); // period 14
        assert_eq!(g.segment_starts(28), vec![0]);
        assert_eq!(g.segment_starts(8), vec![0, 8, 16, 24, 32, 40, 48]);
        assert_eq!(g.segment_start_index(56, 8), Some(0));
        assert_eq!(g.segment_start_index(24, 8), Some(3));
        assert_eq!(g.segment_starts(7), vec![0, 7]);
        assert_eq!(g.segment_start_index(3, 7), None);
        let stand = GridGait::new(&GaitKindIr::Standing, 0.05, 4);
        assert_eq!(stand.segment_starts(28), vec![0]);
    }

    #[test]
    fn a_segment_starting_mid_swing_continues_the_same_swing() {
        let g = trot();
        // Global step 3 is half-way through LF's first swing (steps 0..6).
        let lf = g.foot_phases(0, 3, 10, 0.0, 0.7);
        match lf[0].kind {
            PhaseKind::Swing { start, end, .. } => {
                assert!((start + 0.15).abs() < 1e-12 && (end - 0.15).abs() < 1e-12);
            }
            k => panic!("{k:?}"),
        }
        assert!((lf[0].t1 - 0.15).abs() < 1e-12);
    }
}
