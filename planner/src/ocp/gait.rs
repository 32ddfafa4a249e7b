//! Contact schedules for legged end effectors: periodic gaits from per-foot phase offsets.
//! The swing-height reference `z_ref(t)` of a swinging foot ([`SwingProfile`]) is compiler
//! data (`locoman_compiler::ocp::swing`, formulation.md §2).

use super::structure::{Phase, PhaseKind};

/// The swing-height profile (compiler data, part of a structure; evaluated by the swing term).
pub use locoman_compiler::ocp::SwingProfile;

/// A periodic gait: the cycle period, each foot's liftoff phase offset (fraction of the cycle)
/// and its swing duty (fraction of the cycle spent swinging).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodicGait {
    /// Cycle period, s.
    pub period: f64,
    /// Per foot: phase in `[0, 1)` at which its swing starts.
    pub offsets: Vec<f64>,
    /// Fraction of the cycle each foot swings, `(0, 1)`.
    pub swing_fraction: f64,
}

impl PeriodicGait {
    /// A trot for feet ordered LF, RF, LH, RH: the diagonals LF+RH and RF+LH alternate, each
    /// swinging for half a cycle (`period` = two swings), as in OCS2's `trot`.
    pub fn trot(period: f64) -> Self {
        PeriodicGait {
            period,
            offsets: vec![0.0, 0.5, 0.5, 0.0],
            swing_fraction: 0.5,
        }
    }

    /// The phases of foot `foot` over `[0, horizon]`, starting the cycle at `t_start`
    /// (before it, the foot stands), on flat ground at `ground` with friction `mu`.
    pub fn phases(
        &self,
        foot: usize,
        t_start: f64,
        horizon: f64,
        ground: f64,
        mu: f64,
    ) -> Vec<Phase> {
        let stance = PhaseKind::Stance {
            ground_height: ground,
            mu,
        };
        let mut phases = Vec::new();
        let push = |t0: f64, t1: f64, kind: PhaseKind, phases: &mut Vec<Phase>| {
            let (t0, t1) = (t0.max(0.0), t1.min(horizon));
            if t1 - t0 <= 1e-12 {
                return;
            }
            match phases.last_mut() {
                Some(Phase {
                    t1: last, kind: k, ..
                }) if *k == kind && (*last - t0).abs() < 1e-12 => *last = t1,
                _ => phases.push(Phase { t0, t1, kind }),
            }
        };
        let sw = self.swing_fraction * self.period;
        let mut t = t_start;
        push(0.0, t_start, stance, &mut phases);
        while t < horizon {
            let lo = t + self.offsets[foot] * self.period;
            push(t, lo, stance, &mut phases);
            let swing = PhaseKind::Swing {
                liftoff_height: ground,
                touchdown_height: ground,
                start: lo,
                end: lo + sw,
            };
            push(lo, lo + sw, swing, &mut phases);
            push(lo + sw, t + self.period, stance, &mut phases);
            t += self.period;
        }
        phases
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trot_alternates_diagonals() {
        let g = PeriodicGait::trot(0.7);
        let lf = g.phases(0, 0.0, 1.4, 0.0, 0.5);
        let rf = g.phases(1, 0.0, 1.4, 0.0, 0.5);
        let rh = g.phases(3, 0.0, 1.4, 0.0, 0.5);
        assert_eq!(lf, rh);
        assert!(matches!(lf[0].kind, PhaseKind::Swing { .. }) && (lf[0].t1 - 0.35).abs() < 1e-12);
        assert!(
            matches!(rf[0].kind, PhaseKind::Stance { .. })
                && matches!(rf[1].kind, PhaseKind::Swing { .. })
        );
        assert!((lf.last().unwrap().t1 - 1.4).abs() < 1e-12);
    }
}
