//! Smooth friction laws that a gradient-based solver can differentiate.
//!
//! Coulomb friction is a sign function of the sliding speed; stiction adds a bump
//! around zero speed. Both are replaced here by the smooth form of Drake's door
//! hinge (`multibody/tree/door_hinge.h`): with `s = tanh(v / ε)`,
//!
//! ```text
//! f(v) = f_d · s + f_s · 2 s (1 − s²)
//! ```
//!
//! which tends to `f_d · sign(v)` for `|v| ≫ ε` and peaks at `|s| = 1/√3`, where the
//! stiction bump adds `f_s · 4/(3√3) ≈ 0.77 f_s` to the resistance. The law is an odd,
//! analytic function of `v`, so its derivative exists everywhere (it is largest at
//! `v = 0`, where it is `(f_d + 2 f_s) / ε`).
//!
//! The planar body needs the isotropic version for a 2-D sliding velocity `u`:
//! `F(u) = −f(‖u‖) u / ‖u‖`. The factor `g(r) = f(r) / r` is even and analytic in
//! `r`, so `F(u) = −g(‖u‖) u` is smooth at `u = 0`; near zero it is evaluated by its
//! Taylor series to avoid the `0/0` of the direct formula.
//!
//! Invariants: `ε > 0`, `f_d ≥ 0`, `f_s ≥ 0` (checked by the object constructors).

use nalgebra::{Matrix2, Vector2};

/// Below this value of `x = r / ε` the isotropic law uses Taylor series.
///
/// The series below are truncated after the x⁴ term, so their relative error is
/// about x⁶ ≈ 1e-12 here, while the direct formula loses about 1e-12 to
/// cancellation at the same point: the switch is seamless to that level.
const SERIES_THRESHOLD: f64 = 1e-2;

/// Parameters of the smooth Coulomb + stiction law, in force (or torque) units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothFriction {
    /// Kinetic (Coulomb) friction magnitude `f_d`, reached for speeds `≫ ε`.
    pub kinetic: f64,
    /// Stiction bump magnitude `f_s` (0 for none).
    pub stiction: f64,
    /// Velocity scale `ε` of the smoothing (> 0). Drake uses 1e-3 rad/s for the
    /// door hinge; an SQP converges far better with 0.05–0.1.
    pub epsilon: f64,
}

impl SmoothFriction {
    /// The signed friction magnitude `f(v)` opposing motion is `−f(v)`; returns
    /// `(f(v), f'(v))`.
    pub fn scalar(&self, v: f64) -> (f64, f64) {
        let s = (v / self.epsilon).tanh();
        let ds = (1.0 - s * s) / self.epsilon;
        let f = self.kinetic * s + self.stiction * 2.0 * s * (1.0 - s * s);
        let df_ds = self.kinetic + self.stiction * 2.0 * (1.0 - 3.0 * s * s);
        (f, df_ds * ds)
    }

    /// Isotropic friction force `F(u) = −f(‖u‖) u/‖u‖` for a sliding velocity `u`
    /// and its Jacobian `∂F/∂u`, smooth at `u = 0`.
    pub fn planar(&self, u: &Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
        let eps = self.epsilon;
        let x = u.norm() / eps;
        let (g, dg_over_x) = self.g_factor(x);
        // F = −(1/ε) G(x) u with x = ‖u‖/ε;
        // ∂F/∂u = −(1/ε) [G I + G'(x) (1/ε) u ûᵀ] = −(1/ε) [G I + (G'(x)/x) u uᵀ / ε²].
        let force = -(g / eps) * u;
        let jac =
            -(g / eps) * Matrix2::identity() - (dg_over_x / (eps * eps * eps)) * u * u.transpose();
        (force, jac)
    }

    /// `G(x) = ε f(εx) / (εx)` and `G'(x) / x`, both even and finite at `x = 0`.
    fn g_factor(&self, x: f64) -> (f64, f64) {
        let (a, b) = (self.kinetic, self.stiction);
        // f = a s + 2b s (1 − s²) = s (a + 2b − 2b s²), s = tanh x = x T(x).
        // G = T (a + 2b) − 2b x² T³.
        let (t, dt_over_x) = tanh_over_x(x);
        let g = t * (a + 2.0 * b) - 2.0 * b * x * x * t * t * t;
        // G'/x = (a + 2b) T'/x − 2b (2 T³ + 3 x² T² (T'/x)).
        let dg_over_x = (a + 2.0 * b) * dt_over_x
            - 2.0 * b * (2.0 * t * t * t + 3.0 * x * x * t * t * dt_over_x);
        (g, dg_over_x)
    }
}

/// `T(x) = tanh(x)/x` and `T'(x)/x`, accurate at and near `x = 0`.
fn tanh_over_x(x: f64) -> (f64, f64) {
    if x < SERIES_THRESHOLD {
        let x2 = x * x;
        let t = 1.0 - x2 / 3.0 + 2.0 * x2 * x2 / 15.0;
        let dt_over_x = -2.0 / 3.0 + 8.0 * x2 / 15.0 - 34.0 * x2 * x2 / 105.0;
        (t, dt_over_x)
    } else {
        let th = x.tanh();
        let sech2 = 1.0 - th * th;
        (th / x, (x * sech2 - th) / (x * x * x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> SmoothFriction {
        SmoothFriction {
            kinetic: 3.0,
            stiction: 2.0,
            epsilon: 0.05,
        }
    }

    #[test]
    fn scalar_derivative_matches_central_difference() {
        let f = law();
        for &v in &[-0.3, -0.04, -1e-4, 0.0, 2e-3, 0.03, 0.5] {
            let h = 1e-7;
            let fd = (f.scalar(v + h).0 - f.scalar(v - h).0) / (2.0 * h);
            let (_, d) = f.scalar(v);
            assert!(
                (fd - d).abs() < 1e-6 * (1.0 + d.abs()),
                "v={v}: {fd} vs {d}"
            );
        }
        // Large speed: kinetic value; zero speed: slope (f_d + 2 f_s)/ε.
        assert!((f.scalar(10.0).0 - 3.0).abs() < 1e-12);
        assert!((f.scalar(0.0).1 - (3.0 + 4.0) / 0.05).abs() < 1e-9);
    }

    #[test]
    fn planar_law_is_continuous_across_series_switch_and_matches_scalar() {
        let f = law();
        for &r in &[0.0, 1e-9, 4.99e-4, 5.0e-4, 5.01e-4, 1e-3, 0.02, 0.4] {
            let dir = Vector2::new(0.6, -0.8);
            let (force, _) = f.planar(&(r * dir));
            let expected = -f.scalar(r).0 * dir;
            assert!(
                (force - expected).norm() < 1e-11,
                "r={r}: {force:?} vs {expected:?}"
            );
        }
    }

    #[test]
    fn planar_jacobian_matches_central_difference() {
        let f = law();
        for u in [
            Vector2::new(0.0, 0.0),
            Vector2::new(1e-5, -2e-5),
            Vector2::new(4e-4, 1e-4),
            Vector2::new(0.03, -0.02),
            Vector2::new(-0.5, 0.2),
        ] {
            let (_, jac) = f.planar(&u);
            let h = 1e-7;
            for k in 0..2 {
                let mut e = Vector2::zeros();
                e[k] = h;
                let fd = (f.planar(&(u + e)).0 - f.planar(&(u - e)).0) / (2.0 * h);
                let col = jac.column(k);
                assert!(
                    (fd - col).norm() < 1e-5 * (1.0 + col.norm()),
                    "u={u:?} k={k}: {fd:?} vs {col:?}"
                );
            }
        }
    }
}
