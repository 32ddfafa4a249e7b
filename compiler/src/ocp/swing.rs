//! The swing-height reference `z_ref(t)` of a swinging foot (formulation.md §2, after OCS2's
//! swing trajectory planner): two cubic Hermite segments joined at mid-swing — liftoff
//! `(h_lo, +v_lo)` → apex `(max(h_lo, h_td) + clearance, 0)` → touchdown `(h_td, −v_td)`, the
//! clearance and both velocities scaled by `s = min(1, duration / 0.15 s)` so short swings stay
//! gentle. Choice against OCS2 (which uses `min`): `max` keeps the apex above a higher
//! touchdown surface.
//!
//! The profile's parameters are part of a structure's data; evaluating it is pure arithmetic,
//! so the compiler (which writes the data) and the planner (which imposes it) share this code.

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
}
