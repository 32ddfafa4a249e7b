//! The centroidal model against finite differences and against the multibody model.

mod ocp_common;

use locoman_planner::ocp::{Derivatives, Layout};
use nalgebra::{DMatrix, DVector};
use ocp_common::*;

/// Central differences of a vector function of `x` (or `u`).
fn fd<F: FnMut(&DVector<f64>) -> DVector<f64>>(
    at: &DVector<f64>,
    rows: usize,
    h: f64,
    mut f: F,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(rows, at.len());
    for c in 0..at.len() {
        let mut p = at.clone();
        let mut m = at.clone();
        p[c] += h;
        m[c] -= h;
        j.set_column(c, &((f(&p) - f(&m)) / (2.0 * h)));
    }
    j
}

fn assert_close(name: &str, a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) {
    let scale = b.amax().max(1.0);
    let (mut worst, mut at) = (0.0, (0, 0));
    for r in 0..a.nrows() {
        for c in 0..a.ncols() {
            let d = (a[(r, c)] - b[(r, c)]).abs();
            if d > worst {
                worst = d;
                at = (r, c);
            }
        }
    }
    assert!(
        worst <= tol * scale,
        "{name}: max error {worst:e} at {at:?} (analytic {}, fd {})",
        a[at],
        b[at]
    );
}

#[test]
fn dynamics_jacobians_match_finite_differences() {
    let model = locobot();
    let lay = model.layout().clone();
    let (x, u) = generic_point(&model);
    let mut ws = model.workspace();
    let mut ev = model.node_eval();
    model
        .evaluate(
            &mut ws,
            x.as_slice(),
            u.as_slice(),
            Derivatives::First,
            &mut ev,
        )
        .unwrap();
    let mut ws2 = model.workspace();
    let mut ev2 = model.node_eval();
    let mut eval = |x: &DVector<f64>, u: &DVector<f64>| {
        model
            .evaluate(
                &mut ws2,
                x.as_slice(),
                u.as_slice(),
                Derivatives::None,
                &mut ev2,
            )
            .unwrap();
        ev2.clone()
    };
    let fx = fd(&x, lay.nx(), 1e-6, |xp| eval(xp, &u).f);
    let fu = fd(&u, lay.nx(), 1e-6, |up| eval(&x, up).f);
    assert_close("df/dx", &ev.fx, &fx, 1e-6);
    assert_close("df/du", &ev.fu, &fu, 1e-6);
    for e in 0..lay.n_ee() {
        let rows = ev.ee_vel[e].len();
        let vx = fd(&x, rows, 1e-6, |xp| eval(xp, &u).ee_vel[e].clone());
        let vu = fd(&u, rows, 1e-6, |up| eval(&x, up).ee_vel[e].clone());
        let px = fd(&x, 3, 1e-6, |xp| {
            DVector::from_column_slice(eval(xp, &u).ee_pos[e].as_slice())
        });
        assert_close(&format!("dv_{e}/dx"), &ev.ee_vel_x[e], &vx, 1e-6);
        assert_close(&format!("dv_{e}/du"), &ev.ee_vel_u[e], &vu, 1e-6);
        assert_close(&format!("dp_{e}/dx"), &ev.ee_pos_x[e], &px, 1e-6);
    }
}

/// The base rate recovered through A_b⁻¹ reproduces the momentum state through the model's
/// own A_G (a separate evaluation), and end-effector velocities are time derivatives of positions.
#[test]
fn base_velocity_reproduces_momentum_and_positions() {
    let model = locobot();
    let lay = model.layout().clone();
    let (x, u) = generic_point(&model);
    let mut ws = model.workspace();
    let mut ev = model.node_eval();
    model
        .evaluate(
            &mut ws,
            x.as_slice(),
            u.as_slice(),
            Derivatives::None,
            &mut ev,
        )
        .unwrap();
    // Advance the configuration along q̇ = f_q for a tiny time and compare CoM motion to v_com.
    let h = 1e-6;
    let mut xp = x.clone();
    let mut xm = x.clone();
    for i in Layout::BASE_POS..lay.nx() {
        xp[i] += h * ev.f[i];
        xm[i] -= h * ev.f[i];
    }
    let cp = model.com(&mut ws, xp.as_slice());
    let cm = model.com(&mut ws, xm.as_slice());
    let v_com = (cp - cm) / (2.0 * h);
    for a in 0..3 {
        assert!(
            (v_com[a] - x[a]).abs() < 1e-6,
            "v_com[{a}]: kinematic {} vs state {}",
            v_com[a],
            x[a]
        );
    }
    let mut evp = model.node_eval();
    let mut evm = model.node_eval();
    model
        .evaluate(
            &mut ws,
            xp.as_slice(),
            u.as_slice(),
            Derivatives::None,
            &mut evp,
        )
        .unwrap();
    model
        .evaluate(
            &mut ws,
            xm.as_slice(),
            u.as_slice(),
            Derivatives::None,
            &mut evm,
        )
        .unwrap();
    for e in 0..lay.n_ee() {
        let v = (evp.ee_pos[e] - evm.ee_pos[e]) / (2.0 * h);
        assert!(
            (v - ev.ee_vel[e].fixed_rows::<3>(0)).amax() < 1e-6,
            "end effector {e}"
        );
    }
}

/// Interval sensitivities `A = ∂F/∂x`, `B = ∂F/∂u` of both Runge–Kutta schemes.
#[test]
fn shooting_sensitivities_match_finite_differences() {
    use locoman_planner::ocp::{Scheme, Shooting};
    let model = locobot();
    let lay = model.layout().clone();
    let (x, u) = generic_point(&model);
    let dt = 0.05;
    for scheme in [Scheme::Rk2, Scheme::Rk4] {
        let mut ws = model.workspace();
        let mut sh = Shooting::new(&model);
        sh.step(&model, &mut ws, scheme, &x, &u, dt, Derivatives::First)
            .unwrap();
        let (a, b) = (sh.a.clone(), sh.b.clone());
        let mut step = |x: &DVector<f64>, u: &DVector<f64>| {
            sh.step(&model, &mut ws, scheme, x, u, dt, Derivatives::None)
                .unwrap();
            sh.x_next.clone()
        };
        let fa = fd(&x, lay.nx(), 1e-6, |xp| step(xp, &u));
        let fb = fd(&u, lay.nx(), 1e-6, |up| step(&x, up));
        assert_close(&format!("{scheme:?} A"), &a, &fa, 1e-6);
        assert_close(&format!("{scheme:?} B"), &b, &fb, 1e-6);
    }
}
