//! Every term kind: value and Jacobian against central finite differences of the value.

mod ocp_common;

use locoman_planner::ocp::cost::{
    Quadratic, base_tracking, force_reference, input_penalty, posture,
};
use locoman_planner::ocp::terms::swing::Swing;
use locoman_planner::ocp::terms::{friction_cone, joint_limits, stance, swing};
use locoman_planner::ocp::{
    CentroidalModel, Derivatives, GRAVITY, Layout, Scheme, Se2, Shooting, SwingProfile, Weights,
};
use nalgebra::{DMatrix, DVector};
use ocp_common::*;

/// A row term `g(ev, x, u)` evaluated through the model, with analytic Jacobians.
type Term<'a> = Box<
    dyn Fn(
            &locoman_planner::ocp::NodeEval,
            &DVector<f64>,
            &mut [f64],
            Option<(&mut DMatrix<f64>, &mut DMatrix<f64>)>,
        ) + 'a,
>;

fn check_term(model: &CentroidalModel, rows: usize, term: Term<'_>) {
    let (x, u) = generic_point(model);
    let (nx, nu) = (x.len(), u.len());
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
    let mut v = vec![0.0; rows];
    let (mut jx, mut ju) = (DMatrix::zeros(rows, nx), DMatrix::zeros(rows, nu));
    term(&ev, &u, &mut v, Some((&mut jx, &mut ju)));
    let value = |x: &DVector<f64>, u: &DVector<f64>| {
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
        let mut v = vec![0.0; rows];
        term(&ev, u, &mut v, None);
        DVector::from_vec(v)
    };
    let h = 1e-6;
    for (z, j, is_x) in [(&x, &jx, true), (&u, &ju, false)] {
        for c in 0..z.len() {
            let (mut p, mut m) = (z.clone(), z.clone());
            p[c] += h;
            m[c] -= h;
            let fd = if is_x {
                (value(&p, &u) - value(&m, &u)) / (2.0 * h)
            } else {
                (value(&x, &p) - value(&x, &m)) / (2.0 * h)
            };
            let err = (fd - j.column(c)).amax();
            assert!(
                err <= 1e-6 * j.amax().max(1.0),
                "column {c} ({}): error {err:e}",
                if is_x { "x" } else { "u" }
            );
        }
    }
    assert!(
        jx.amax() + ju.amax() > 0.0,
        "the Jacobian is not trivially zero"
    );
}

/// The stance term `(p(F(x, u)) − p(x)) / dt` against finite differences through a fresh
/// Runge–Kutta interval.
#[test]
fn stance_displacement_matches_finite_differences() {
    let model = locobot();
    let (x, u) = generic_point(&model);
    let nx = x.len();
    let dt = 0.05;
    let n_ee = model.layout().n_ee();
    let eval = |x: &DVector<f64>, u: &DVector<f64>, deriv: Derivatives| {
        let mut ws = model.workspace();
        let mut sh = Shooting::new(&model);
        sh.step(&model, &mut ws, Scheme::Rk2, x, u, dt, deriv)
            .unwrap();
        let mut pn = vec![nalgebra::Vector3::zeros(); n_ee];
        let mut jn = vec![DMatrix::zeros(3, nx); n_ee];
        model.end_effector_positions(&mut ws, sh.x_next.as_slice(), &mut pn, Some(&mut jn));
        let ev = &sh.stages[0];
        let d = stance::Displacement {
            p: &ev.ee_pos[1],
            p_next: &pn[1],
            jac: &ev.ee_pos_x[1],
            jac_next: &jn[1],
            a: &sh.a,
            b: &sh.b,
            dt,
        };
        let mut v = vec![0.0; 3];
        let (mut jx, mut ju) = (DMatrix::zeros(3, nx), DMatrix::zeros(3, u.len()));
        stance::evaluate(&d, &mut v, Some((jx.as_view_mut(), ju.as_view_mut())));
        let mut v2 = vec![0.0; 3];
        stance::value(&ev.ee_pos[1], &pn[1], dt, &mut v2);
        assert_eq!(v, v2);
        (DVector::from_vec(v), jx, ju)
    };
    let (_, jx, ju) = eval(&x, &u, Derivatives::First);
    let h = 1e-6;
    for (z, j, is_x) in [(&x, &jx, true), (&u, &ju, false)] {
        for c in 0..z.len() {
            let (mut p, mut m) = (z.clone(), z.clone());
            p[c] += h;
            m[c] -= h;
            let (vp, vm) = if is_x {
                (
                    eval(&p, &u, Derivatives::None).0,
                    eval(&m, &u, Derivatives::None).0,
                )
            } else {
                (
                    eval(&x, &p, Derivatives::None).0,
                    eval(&x, &m, Derivatives::None).0,
                )
            };
            let err = ((vp - vm) / (2.0 * h) - j.column(c)).amax();
            assert!(err <= 1e-5 * j.amax().max(1.0), "column {c}: error {err:e}");
        }
    }
}

/// The touchdown row `p_z(F(x, u)) − h` against finite differences through a fresh
/// Runge–Kutta interval.
#[test]
fn touchdown_matches_finite_differences() {
    let model = locobot();
    let (x, u) = generic_point(&model);
    let nx = x.len();
    let dt = 0.05;
    let n_ee = model.layout().n_ee();
    let h_ground = 0.03;
    let eval = |x: &DVector<f64>, u: &DVector<f64>, deriv: Derivatives| {
        let mut ws = model.workspace();
        let mut sh = Shooting::new(&model);
        sh.step(&model, &mut ws, Scheme::Rk2, x, u, dt, deriv)
            .unwrap();
        let mut pn = vec![nalgebra::Vector3::zeros(); n_ee];
        let mut jn = vec![DMatrix::zeros(3, nx); n_ee];
        model.end_effector_positions(&mut ws, sh.x_next.as_slice(), &mut pn, Some(&mut jn));
        let mut v = vec![0.0; 1];
        let (mut jx, mut ju) = (DMatrix::zeros(1, nx), DMatrix::zeros(1, u.len()));
        let jac = Some((jx.as_view_mut(), ju.as_view_mut()));
        swing::touchdown(pn[2].z, h_ground, &jn[2], &sh.a, &sh.b, &mut v, jac);
        assert_eq!(v[0], pn[2].z - h_ground);
        (DVector::from_vec(v), jx, ju)
    };
    let (_, jx, ju) = eval(&x, &u, Derivatives::First);
    assert!(
        jx.amax() > 0.0 && ju.amax() > 0.0,
        "the row depends on x and u"
    );
    let h = 1e-6;
    for (z, j, is_x) in [(&x, &jx, true), (&u, &ju, false)] {
        for c in 0..z.len() {
            let (mut p, mut m) = (z.clone(), z.clone());
            p[c] += h;
            m[c] -= h;
            let (vp, vm) = if is_x {
                (
                    eval(&p, &u, Derivatives::None).0,
                    eval(&m, &u, Derivatives::None).0,
                )
            } else {
                (
                    eval(&x, &p, Derivatives::None).0,
                    eval(&x, &m, Derivatives::None).0,
                )
            };
            let err = ((vp - vm) / (2.0 * h) - j.column(c)).amax();
            assert!(err <= 1e-5 * j.amax().max(1.0), "column {c}: error {err:e}");
        }
    }
}

#[test]
fn swing_height_matches_finite_differences() {
    let model = locobot();
    let sw = Swing {
        start: 0.0,
        end: 0.35,
        liftoff_height: 0.0,
        touchdown_height: 0.02,
    };
    let prof = SwingProfile::default();
    check_term(
        &model,
        1,
        Box::new(move |ev, _u, v, jac| match jac {
            Some((jx, ju)) => swing::swing_height(
                ev,
                2,
                0.12,
                &sw,
                &prof,
                10.0,
                v,
                Some((jx.as_view_mut(), ju.as_view_mut())),
            ),
            None => swing::swing_height(ev, 2, 0.12, &sw, &prof, 10.0, v, None),
        }),
    );
}

#[test]
fn zero_wrench_matches_finite_differences() {
    let model = locobot();
    let o = model.layout().wrench(4);
    check_term(
        &model,
        6,
        Box::new(move |_ev, u, v, jac| match jac {
            Some((jx, ju)) => swing::zero_wrench(
                u.as_slice(),
                o,
                6,
                v,
                Some((jx.as_view_mut(), ju.as_view_mut())),
            ),
            None => swing::zero_wrench(u.as_slice(), o, 6, v, None),
        }),
    );
}

#[test]
fn friction_cone_map_is_the_exact_cone() {
    let model = locobot();
    let nu = model.layout().nu();
    let o = model.layout().wrench(0);
    let mut u = DVector::zeros(nu);
    let mut tu = DMatrix::zeros(3, nu);
    let mut w = DVector::zeros(3);
    for (f, inside) in [
        ([3.0, 4.0, 10.0], true),
        ([3.0, 4.0, 8.0], false),
        ([0.0, 0.0, -1.0], false),
        ([0.0, 0.0, 0.0], true),
    ] {
        u.rows_mut(o, 3).copy_from_slice(&f);
        friction_cone::evaluate(u.as_slice(), o, 0.5, &mut tu, &mut w);
        assert!((&tu * &u - &w).amax() < 1e-12, "the map is linear: w = T u");
        assert_eq!(w[0] >= w.rows(1, 2).norm(), inside, "{f:?}");
        assert_eq!(
            friction_cone::violation(u.as_slice(), o, 0.5) == 0.0,
            inside,
            "{f:?}"
        );
    }
    assert!((friction_cone::violation(&[3.0, 4.0, 8.0], 0, 0.5) - 1.0).abs() < 1e-12);
}

#[test]
fn joint_limits_bound_the_step_exactly() {
    let model = locobot();
    let lim = joint_limits::position_limits(model.robot());
    let vel = joint_limits::velocity_limits(model.robot());
    let j6 = model.robot().joint_id("arm_j6").unwrap();
    assert!(lim[j6].0.is_infinite(), "continuous joint is unbounded");
    assert!(vel.iter().all(|(lo, hi)| *lo == -*hi && hi.is_finite()));
    let q: Vec<f64> = lim
        .iter()
        .map(|(lo, hi)| if lo.is_finite() { hi + 0.1 } else { 0.0 })
        .collect();
    let (mut lb, mut ub) = (vec![0.0; q.len()], vec![0.0; q.len()]);
    joint_limits::step_bounds(&q, &lim, &mut lb, &mut ub);
    for i in 0..q.len() {
        if lim[i].0.is_finite() {
            assert!(
                (q[i] + ub[i] - lim[i].1).abs() < 1e-12 && (q[i] + lb[i] - lim[i].0).abs() < 1e-12
            );
        }
    }
    assert!((joint_limits::violation(&q, &lim) - 0.1).abs() < 1e-12);
}

/// A cost term under test: adds itself at `(x, u)`.
type CostTerm<'a> = &'a dyn Fn(&DVector<f64>, &DVector<f64>, &mut Quadratic);

/// Gradient and (diagonal, exact) Hessian of a cost term against finite differences.
fn check_cost(nx: usize, nu: usize, x: &DVector<f64>, u: &DVector<f64>, add: CostTerm<'_>) {
    let mut q = Quadratic::new(nx, nu);
    q.clear(true);
    add(x, u, &mut q);
    let value = |x: &DVector<f64>, u: &DVector<f64>| {
        let mut q = Quadratic::new(nx, nu);
        q.clear(false);
        add(x, u, &mut q);
        q.value
    };
    let h = 1e-5;
    for (z, grad, hess, is_x) in [(x, &q.qv, &q.q, true), (u, &q.rv, &q.r, false)] {
        for c in 0..z.len() {
            let (mut p, mut m) = (z.clone(), z.clone());
            p[c] += h;
            m[c] -= h;
            let (vp, vm) = if is_x {
                (value(&p, u), value(&m, u))
            } else {
                (value(x, &p), value(x, &m))
            };
            let v0 = value(x, u);
            let g = (vp - vm) / (2.0 * h);
            let hh = (vp - 2.0 * v0 + vm) / (h * h);
            assert!(
                (g - grad[c]).abs() <= 1e-5 * grad.amax().max(1.0),
                "gradient {c}: fd {g} vs {}",
                grad[c]
            );
            assert!(
                (hh - hess[(c, c)]).abs() <= 1e-3 * hess.amax().max(1.0),
                "hessian {c}: fd {hh} vs {}",
                hess[(c, c)]
            );
        }
    }
    assert!(q.value > 0.0);
}

#[test]
fn cost_terms_match_finite_differences() {
    let model = locobot();
    let lay = model.layout().clone();
    let (x, u) = generic_point(&model);
    let (nx, nu) = (lay.nx(), lay.nu());
    let w = Weights::default();
    let nominal = nominal_joints(&model);
    let h_ref = [0.2, 0.0, 0.0, 0.0, 0.0, 0.0];
    check_cost(nx, nu, &x, &u, &|x, _u, q| {
        posture::add(x.as_slice(), &w, &nominal, 0.5, &h_ref, 0.05, q)
    });
    let r = base_tracking::interpolate(
        &Se2 {
            x: 0.0,
            y: 0.0,
            yaw: 3.0,
        },
        &Se2 {
            x: 1.0,
            y: 0.5,
            yaw: -3.0,
        },
        0.5,
    );
    assert!(
        (r.yaw - (3.0 + std::f64::consts::PI - 3.0)).abs() < 1e-12,
        "yaw interpolates the short way: {}",
        r.yaw
    );
    check_cost(nx, nu, &x, &u, &|x, _u, q| {
        base_tracking::add(x.as_slice(), &r, 10.0, 5.0, q)
    });
    let mut u_ref = DVector::zeros(nu);
    let com = nalgebra::Vector3::new(0.05, 0.02, 0.5);
    let feet: Vec<_> = [
        (0.35, 0.18),
        (0.35, -0.18),
        (-0.35, 0.18),
        (-0.35, -0.18),
        (0.5, 0.0),
    ]
    .iter()
    .map(|(x, y)| nalgebra::Vector3::new(*x, *y, 0.0))
    .collect();
    force_reference::write(
        &lay,
        model.mass(),
        GRAVITY,
        &[true, true, true, true, false],
        &com,
        &feet,
        u_ref.as_mut_slice(),
    );
    let (mut fz, mut mx, mut my) = (0.0, 0.0, 0.0);
    for e in 0..4 {
        let f = u_ref[lay.wrench(e) + 2];
        fz += f;
        mx += f * (feet[e].y - com.y);
        my += f * (feet[e].x - com.x);
    }
    assert!(
        (fz - model.mass() * GRAVITY).abs() < 1e-9,
        "carries the weight: {fz}"
    );
    assert!(
        mx.abs() < 1e-9 && my.abs() < 1e-9,
        "balances the moment about the CoM: {mx}, {my}"
    );
    assert!(u_ref[lay.wrench(4) + 2] == 0.0);
    check_cost(nx, nu, &x, &u, &|_x, u, q| {
        input_penalty::add(
            &lay,
            u.as_slice(),
            u_ref.as_slice(),
            (1e-3, 1e-2, 0.5),
            0.05,
            q,
        )
    });
    let _ = Layout::JOINTS;
}
