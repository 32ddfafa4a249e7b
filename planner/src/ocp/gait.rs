//! Contact schedules for legged end effectors: periodic gaits from per-foot phase offsets,
//! and the swing-height reference `z_ref(t)` of a swinging foot.
//!
//! Swing profile (formulation.md §2, after OCS2's swing trajectory planner): two cubic
//! Hermite segments joined at mid-swing — liftoff `(h_lo, +v_lo)` → apex
//! `(max(h_lo, h_td) + clearance, 0)` → touchdown `(h_td, −v_td)`, the clearance and both
//! velocities scaled by `s = min(1, duration / 0.15 s)` so short swings stay gentle. Choice
//! against OCS2 (which uses `min`): `max` keeps the apex above a higher touchdown surface.

use super::structure::{Phase, PhaseKind};

/// Shape parameters of the swing-height profile.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SwingProfile {
    /// Apex height above the higher of liftoff and touchdown, m. Default 0.1.
    pub clearance: f64,
    /// Upward speed at liftoff, m/s. Default 0.2.
    pub liftoff_speed: f64,
    /// Downward speed at touchdown, m/s. Default 0.4.
    pub touchdown_speed: f64,
    /// Swing duration below which the profile is scaled down, s. Default 0.15.
    pub full_scale_duration: f64,
}

impl Default for SwingProfile {
    fn default() -> Self {
        SwingProfile {
            clearance: 0.1,
            liftoff_speed: 0.2,
            touchdown_speed: 0.4,
            full_scale_duration: 0.15,
        }
    }
}

fn hermite(t: f64, t0: f64, t1: f64, p0: f64, v0: f64, p1: f64, v1: f64) -> (f64, f64) {
    let d = t1 - t0;
    let s = ((t - t0) / d).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let p = (2.0 * s3 - 3.0 * s2 + 1.0) * p0
        + (s3 - 2.0 * s2 + s) * d * v0
        + (-2.0 * s3 + 3.0 * s2) * p1
        + (s3 - s2) * d * v1;
    let dp = ((6.0 * s2 - 6.0 * s) * p0
        + (3.0 * s2 - 4.0 * s + 1.0) * d * v0
        + (-6.0 * s2 + 6.0 * s) * p1
        + (3.0 * s2 - 2.0 * s) * d * v1)
        / d;
    (p, dp)
}

impl SwingProfile {
    /// `(z_ref, ż_ref)` at time `t` of a swing over `[t0, t1]` from height `h_lo` to `h_td`.
    pub fn height(&self, t: f64, t0: f64, t1: f64, h_lo: f64, h_td: f64) -> (f64, f64) {
        let scale = ((t1 - t0) / self.full_scale_duration).min(1.0);
        let apex = h_lo.max(h_td) + scale * self.clearance;
        let tm = 0.5 * (t0 + t1);
        if t <= tm {
            hermite(t, t0, tm, h_lo, scale * self.liftoff_speed, apex, 0.0)
        } else {
            hermite(t, tm, t1, apex, 0.0, h_td, -scale * self.touchdown_speed)
        }
    }
}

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
    fn swing_profile_hits_its_boundary_values_and_is_smooth() {
        let p = SwingProfile::default();
        let (z0, v0) = p.height(0.0, 0.0, 0.35, 0.0, 0.0);
        let (z1, v1) = p.height(0.35, 0.0, 0.35, 0.0, 0.0);
        let (za, va) = p.height(0.175, 0.0, 0.35, 0.0, 0.0);
        assert!(z0.abs() < 1e-12 && (v0 - 0.2).abs() < 1e-12);
        assert!(z1.abs() < 1e-12 && (v1 + 0.4).abs() < 1e-12);
        assert!((za - 0.1).abs() < 1e-12 && va.abs() < 1e-12);
        for t in [0.05, 0.1, 0.2, 0.3] {
            let h = 1e-6;
            let fd = (p.height(t + h, 0.0, 0.35, 0.0, 0.0).0
                - p.height(t - h, 0.0, 0.35, 0.0, 0.0).0)
                / (2.0 * h);
            assert!((fd - p.height(t, 0.0, 0.35, 0.0, 0.0).1).abs() < 1e-6);
        }
    }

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
