//! Second-order cone algebra for the interior-point method: Jordan product and its inverse,
//! Nesterov–Todd scaling, and the longest step that stays in the cone.
//!
//! Conventions (CVXOPT's): `K = {w : w₀ ≥ ‖w₁‖}`, `J = diag(1, −I)`, identity `e = (1, 0…)`,
//! `x ∘ y = (xᵀy, x₀y₁ + y₀x₁)`. The NT scaling of a pair `(s, λ)` in the interior is
//! `W = β (2vvᵀ − J)` (symmetric), with `W λ = W⁻¹ s = ν`, the scaled point.
//! The orthant is handled inline by the solver (`W = diag(√(s/λ))`).
//!
//! Invariant: all functions take slices of one cone's entries and never allocate.

/// `x₀ − ‖x₁‖`: the smallest eigenvalue of `x` in the Jordan algebra.
pub(crate) fn min_eig(x: &[f64]) -> f64 {
    x[0] - norm(&x[1..])
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `√(xᵀJx)`, computed as `√((x₀ − ‖x₁‖)(x₀ + ‖x₁‖))` to keep accuracy near the boundary.
/// `None` when `x` is not in the interior.
fn jnorm(x: &[f64]) -> Option<f64> {
    let t = norm(&x[1..]);
    let a = x[0] - t;
    let b = x[0] + t;
    (a > 0.0 && b > 0.0 && (a * b).is_finite()).then(|| (a * b).sqrt())
}

/// Compute the NT scaling of `(s, λ)`: writes `v` (same length) and returns `β`.
/// `None` if either point is not strictly inside the cone.
pub(crate) fn nt_scaling(s: &[f64], lam: &[f64], v: &mut [f64]) -> Option<f64> {
    let ns = jnorm(s)?;
    let nl = jnorm(lam)?;
    let beta = (ns / nl).sqrt();
    // s̄ = s/‖s‖_J, λ̄ = λ/‖λ‖_J, γ = √((1 + s̄ᵀλ̄)/2), w̄ = (s̄ + Jλ̄)/(2γ).
    let sl = dot(s, lam) / (ns * nl);
    let gamma = ((1.0 + sl) / 2.0).sqrt();
    let m = s.len();
    v[0] = (s[0] / ns + lam[0] / nl) / (2.0 * gamma);
    for i in 1..m {
        v[i] = (s[i] / ns - lam[i] / nl) / (2.0 * gamma);
    }
    // v = (w̄ + e) / √(2(w̄₀ + 1)).
    let denom = (2.0 * (v[0] + 1.0)).sqrt();
    v[0] += 1.0;
    for vi in v.iter_mut() {
        *vi /= denom;
    }
    (beta.is_finite() && denom.is_finite()).then_some(beta)
}

/// `out = W x = β (2 v (vᵀx) − J x)`.
pub(crate) fn apply_w(beta: f64, v: &[f64], x: &[f64], out: &mut [f64]) {
    let vx = 2.0 * dot(v, x);
    out[0] = beta * (v[0] * vx - x[0]);
    for i in 1..x.len() {
        out[i] = beta * (v[i] * vx + x[i]);
    }
}

/// `out = W⁻¹ x = β⁻¹ (2 (Jv)((Jv)ᵀx) − J x)`.
pub(crate) fn apply_winv(beta: f64, v: &[f64], x: &[f64], out: &mut [f64]) {
    let mut jvx = v[0] * x[0];
    for i in 1..x.len() {
        jvx -= v[i] * x[i];
    }
    let jvx = 2.0 * jvx;
    out[0] = (v[0] * jvx - x[0]) / beta;
    for i in 1..x.len() {
        out[i] = (-v[i] * jvx + x[i]) / beta;
    }
}

/// `out = x ∘ y`.
pub(crate) fn jordan_prod(x: &[f64], y: &[f64], out: &mut [f64]) {
    out[0] = dot(x, y);
    for i in 1..x.len() {
        out[i] = x[0] * y[i] + y[0] * x[i];
    }
}

/// Solve `ν ∘ d = r` for `d` (ν in the interior).
pub(crate) fn jordan_div(nu: &[f64], r: &[f64], out: &mut [f64]) {
    let det = (nu[0] - norm(&nu[1..])) * (nu[0] + norm(&nu[1..]));
    let d0 = (nu[0] * r[0] - dot(&nu[1..], &r[1..])) / det;
    out[0] = d0;
    for i in 1..nu.len() {
        out[i] = (r[i] - nu[i] * d0) / nu[0];
    }
}

/// The largest `α ≥ 0` (capped at `cap`) with `x + α dx` in the cone, for `x` in the interior.
pub(crate) fn max_step(x: &[f64], dx: &[f64], cap: f64) -> f64 {
    // q(α) = (x₀ + α d₀)² − ‖x₁ + α d₁‖² = a α² + b α + c, c > 0; the feasible set is
    // [0, first positive root] (it is convex and contains 0 in its interior).
    let a = dx[0] * dx[0] - dot(&dx[1..], &dx[1..]);
    let b = 2.0 * (x[0] * dx[0] - dot(&x[1..], &dx[1..]));
    let c = (min_eig(x) * (x[0] + norm(&x[1..]))).max(0.0);
    let mut alpha = cap;
    // The head must stay nonnegative as well (q ≥ 0 also holds on −K).
    if dx[0] < 0.0 {
        alpha = alpha.min(-x[0] / dx[0]);
    }
    let scale = a.abs().max(b.abs()).max(c);
    if scale == 0.0 {
        return alpha;
    }
    if a.abs() <= 1e-14 * scale {
        if b < 0.0 {
            alpha = alpha.min(-c / b);
        }
        return alpha.max(0.0);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return alpha.max(0.0);
    }
    let sq = disc.sqrt();
    let t = -0.5 * (b + b.signum() * sq);
    for root in [t / a, if t != 0.0 { c / t } else { f64::INFINITY }] {
        if root > 0.0 {
            alpha = alpha.min(root);
        }
    }
    alpha.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nt_scaling_maps_lambda_and_s_to_the_same_point() {
        let s = [2.0, 0.3, -1.1];
        let lam = [1.5, -0.9, 0.4];
        let mut v = [0.0; 3];
        let beta = nt_scaling(&s, &lam, &mut v).unwrap();
        let mut wl = [0.0; 3];
        let mut wis = [0.0; 3];
        apply_w(beta, &v, &lam, &mut wl);
        apply_winv(beta, &v, &s, &mut wis);
        for i in 0..3 {
            assert!((wl[i] - wis[i]).abs() < 1e-12, "{wl:?} vs {wis:?}");
        }
        // W⁻¹ W = I
        let x = [0.7, 0.2, -0.5];
        let mut y = [0.0; 3];
        let mut z = [0.0; 3];
        apply_w(beta, &v, &x, &mut y);
        apply_winv(beta, &v, &y, &mut z);
        for i in 0..3 {
            assert!((z[i] - x[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn jordan_div_inverts_jordan_prod() {
        let nu = [2.0, 0.5, -0.7];
        let d = [0.3, -1.0, 2.0];
        let mut r = [0.0; 3];
        jordan_prod(&nu, &d, &mut r);
        let mut back = [0.0; 3];
        jordan_div(&nu, &r, &mut back);
        for i in 0..3 {
            assert!((back[i] - d[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn max_step_lands_on_the_boundary() {
        let x = [2.0, 0.5, 0.0];
        let dx = [-1.0, 1.0, 0.5];
        let a = max_step(&x, &dx, 10.0);
        let y: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + a * d).collect();
        assert!(min_eig(&y).abs() < 1e-12, "{y:?}");
        assert!(a > 0.0);
        // A direction that stays inside: capped.
        assert_eq!(max_step(&x, &[1.0, 0.0, 0.0], 3.0), 3.0);
        // The head shrinking to the apex and beyond.
        let a = max_step(&[1.0, 0.0], &[-1.0, 0.0], 5.0);
        assert!((a - 1.0).abs() < 1e-12);
    }
}
