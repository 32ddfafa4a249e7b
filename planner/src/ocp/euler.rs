//! ZYX Euler angles `e = (ψ, θ, φ)` (yaw, pitch, roll) for the base orientation, as in OCS2.
//!
//! `R(e) = Rz(ψ) Ry(θ) Rx(φ)`. With this parametrisation the base pose `(p, e)` integrates as
//! `q̇_b = v_b` in plain coordinates, so the OCP stays Euclidean. The world angular velocity is
//! `ω_W = E_W(e) ė` and the body one `ω_B = Rᵀ ω_W = E_B(e) ė`. Singular at `θ = ±π/2`, a pitch a
//! walking robot never reaches; [`is_regular`] lets callers refuse such states.
//!
//! First-order perturbation identity used by the derivatives: `R(e + δe) = R(e) Exp(E_B(e) δe)`.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// `R(e) = Rz(ψ) Ry(θ) Rx(φ)`.
pub fn rotation(e: &Vector3<f64>) -> Matrix3<f64> {
    let (sz, cz) = e[0].sin_cos();
    let (sy, cy) = e[1].sin_cos();
    let (sx, cx) = e[2].sin_cos();
    Matrix3::new(
        cz * cy,
        cz * sy * sx - sz * cx,
        cz * sy * cx + sz * sx,
        sz * cy,
        sz * sy * sx + cz * cx,
        sz * sy * cx - cz * sx,
        -sy,
        cy * sx,
        cy * cx,
    )
}

/// The unit quaternion of `R(e)` (for the model's configuration vector).
pub fn quaternion(e: &Vector3<f64>) -> UnitQuaternion<f64> {
    let (sz, cz) = (0.5 * e[0]).sin_cos();
    let (sy, cy) = (0.5 * e[1]).sin_cos();
    let (sx, cx) = (0.5 * e[2]).sin_cos();
    UnitQuaternion::from_quaternion(Quaternion::new(
        cz * cy * cx + sz * sy * sx,
        cz * cy * sx - sz * sy * cx,
        cz * sy * cx + sz * cy * sx,
        sz * cy * cx - cz * sy * sx,
    ))
}

/// ZYX Euler angles of a rotation matrix (`θ ∈ [−π/2, π/2]`).
pub fn from_rotation(r: &Matrix3<f64>) -> Vector3<f64> {
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    Vector3::new(yaw, pitch, roll)
}

/// `E_W(e)`: world angular velocity per Euler rate, `ω_W = E_W ė`.
pub fn rate_to_world(e: &Vector3<f64>) -> Matrix3<f64> {
    let (sz, cz) = e[0].sin_cos();
    let (sy, cy) = e[1].sin_cos();
    Matrix3::new(0.0, -sz, cz * cy, 0.0, cz, sz * cy, 1.0, 0.0, -sy)
}

/// `∂(E_W(e) ė)/∂e` for a fixed rate vector `ė` (3 × 3, columns ψ, θ, φ).
pub fn rate_to_world_derivative(e: &Vector3<f64>, rate: &Vector3<f64>) -> Matrix3<f64> {
    let (sz, cz) = e[0].sin_cos();
    let (sy, cy) = e[1].sin_cos();
    let (dt, dp) = (rate[1], rate[2]);
    Matrix3::new(
        -dt * cz - dp * sz * cy,
        -dp * cz * sy,
        0.0,
        -dt * sz + dp * cz * cy,
        -dp * sz * sy,
        0.0,
        0.0,
        -dp * cy,
        0.0,
    )
}

/// Whether the parametrisation is regular at `e` (pitch away from ±π/2 by a margin).
pub fn is_regular(e: &Vector3<f64>) -> bool {
    e[1].is_finite() && e[1].cos().abs() > 1e-3
}

/// Wrap an angle to `(−π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut w = a % two_pi;
    if w > std::f64::consts::PI {
        w -= two_pi;
    } else if w <= -std::f64::consts::PI {
        w += two_pi;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
    }

    #[test]
    fn rotation_matches_quaternion_and_inverse() {
        let e = Vector3::new(0.7, -0.3, 0.4);
        let r = rotation(&e);
        let q = quaternion(&e);
        assert!((q.to_rotation_matrix().matrix() - r).amax() < 1e-14);
        assert!((from_rotation(&r) - e).amax() < 1e-12);
        let composed = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), e[0])
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), e[1])
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), e[2]);
        assert!((composed.to_rotation_matrix().matrix() - r).amax() < 1e-14);
    }

    #[test]
    fn rate_map_matches_finite_differences() {
        let e = Vector3::new(0.7, -0.3, 0.4);
        let rate = Vector3::new(0.3, -1.1, 0.8);
        let h = 1e-6;
        let rdot = (rotation(&(e + rate * h)) - rotation(&(e - rate * h))) / (2.0 * h);
        let w_skew = rdot * rotation(&e).transpose();
        let w = Vector3::new(w_skew[(2, 1)], w_skew[(0, 2)], w_skew[(1, 0)]);
        assert!((w - rate_to_world(&e) * rate).amax() < 1e-8);
        assert!((w_skew - skew(&w)).amax() < 1e-8);
        let d = rate_to_world_derivative(&e, &rate);
        for c in 0..3 {
            let mut ep = e;
            let mut em = e;
            ep[c] += h;
            em[c] -= h;
            let fd = (rate_to_world(&ep) * rate - rate_to_world(&em) * rate) / (2.0 * h);
            assert!((fd - d.column(c)).amax() < 1e-8, "column {c}");
        }
    }

    #[test]
    fn wrap_is_in_range() {
        for a in [-10.0, -3.2, -1.0, 0.0, 3.0, 3.2, 7.0] {
            let w = wrap_angle(a);
            assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI);
            assert!(
                ((a - w) / std::f64::consts::TAU).fract().abs() < 1e-12
                    || ((a - w) / std::f64::consts::TAU).fract().abs() > 1.0 - 1e-12
            );
        }
    }
}
