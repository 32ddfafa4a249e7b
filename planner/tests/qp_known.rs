//! Tiny hand-built QPs with known optima, solved by the structured IPM and by Clarabel.

use locoman_planner::qp::clarabel_ref::{self, ReferenceSettings};
use locoman_planner::qp::{
    IpmSettings, IpmSolver, OcpQp, QpError, QpSolution, QpStatus, StageDims,
};
use nalgebra::{DMatrix, DVector, dmatrix, dvector};

fn solve_both(qp: &OcpQp) -> (QpSolution, QpSolution) {
    let mut ipm = IpmSolver::new(qp, IpmSettings::default()).unwrap();
    let a = ipm.solve(qp).unwrap().clone();
    let b = clarabel_ref::solve(qp, &ReferenceSettings::default()).unwrap();
    (a, b)
}

fn plain(nx: usize, nu: usize, n: usize) -> Vec<StageDims> {
    (0..=n)
        .map(|k| StageDims {
            nx,
            nu: if k == n { 0 } else { nu },
            ..Default::default()
        })
        .collect()
}

/// Unconstrained LQR against the discrete Riccati difference equation.
#[test]
fn unconstrained_lqr_matches_the_riccati_closed_form() {
    let n = 20;
    let a = dmatrix![1.0, 0.1; 0.0, 1.0];
    let b = dmatrix![0.005; 0.1];
    let q = dmatrix![1.0, 0.2; 0.2, 0.5];
    let r = dmatrix![0.1];
    let qf = dmatrix![10.0, 0.0; 0.0, 5.0];
    let x0 = dvector![1.0, -0.5];
    let mut qp = OcpQp::new(&plain(2, 1, n)).unwrap();
    qp.x0 = x0.clone();
    for k in 0..=n {
        let st = &mut qp.stages[k];
        if k < n {
            st.q = q.clone();
            st.r = r.clone();
            let d = st.dynamics.as_mut().unwrap();
            d.a = a.clone();
            d.b = b.clone();
        } else {
            st.q = qf.clone();
        }
    }
    // Closed form: P_N = Q_f, K_k = (R + BᵀPB)⁻¹BᵀPA, P_k = Q + AᵀP(A − BK).
    let mut p = qf.clone();
    let mut gains = vec![DMatrix::zeros(1, 2); n];
    for k in (0..n).rev() {
        let rb = &r + b.transpose() * &p * &b;
        let kk = rb.try_inverse().unwrap() * b.transpose() * &p * &a;
        p = &q + a.transpose() * &p * (&a - &b * &kk);
        gains[k] = kk;
    }
    let cost = 0.5 * (x0.transpose() * &p * &x0)[0];
    let mut x = x0.clone();
    let mut us = Vec::new();
    for kk in &gains {
        let u = -(kk * &x);
        x = &a * &x + &b * &u;
        us.push(u);
    }
    let (ipm, cl) = solve_both(&qp);
    for s in [&ipm, &cl] {
        assert_eq!(s.status, QpStatus::Solved);
        assert!(
            (s.objective - cost).abs() < 1e-8 * cost.max(1.0),
            "{} vs {cost}",
            s.objective
        );
        for (k, u) in us.iter().enumerate() {
            assert!(
                (&s.u[k] - u).amax() < 1e-6,
                "stage {k}: {} vs {}",
                s.u[k],
                u
            );
        }
        assert!((&s.x[n] - &x).amax() < 1e-6);
    }
    // The structured solver is exact here: one Newton step, no inequality.
    assert!((ipm.objective - cost).abs() < 1e-10 * cost);
    assert!(ipm.info.iterations <= 2, "{}", ipm.info.iterations);
}

/// x1 = x0 + u0, minimise ½x1² + ½·0.01·u0² with |u0| ≤ 0.5: the bound is active.
#[test]
fn box_constrained_step_stops_at_the_bound() {
    let mut dims = plain(1, 1, 1);
    dims[0].u_bounded = vec![0];
    let mut qp = OcpQp::new(&dims).unwrap();
    qp.x0 = dvector![2.0];
    qp.stages[0].r = dmatrix![0.01];
    qp.stages[0].u_bounds.lb = vec![-0.5];
    qp.stages[0].u_bounds.ub = vec![0.5];
    let d = qp.stages[0].dynamics.as_mut().unwrap();
    d.a = dmatrix![1.0];
    d.b = dmatrix![1.0];
    qp.stages[1].q = dmatrix![1.0];
    let (ipm, cl) = solve_both(&qp);
    for s in [&ipm, &cl] {
        assert_eq!(s.status, QpStatus::Solved);
        assert!((s.u[0][0] + 0.5).abs() < 1e-7, "{}", s.u[0][0]);
        assert!((s.x[1][0] - 1.5).abs() < 1e-7);
        assert!((s.objective - 1.12625).abs() < 1e-7, "{}", s.objective);
    }
}

/// min ½‖u − p‖² over the cone ‖(u1, u2)‖ ≤ u0: the projection of p = (1, 3, 0) is (2, 2, 0).
#[test]
fn soc_projection_has_the_closed_form_optimum() {
    let mut dims = plain(1, 3, 1);
    dims[0].cones = vec![3];
    let mut qp = OcpQp::new(&dims).unwrap();
    let st = &mut qp.stages[0];
    st.r = DMatrix::identity(3, 3);
    st.rv = dvector![-1.0, -3.0, 0.0];
    st.cones[0].tu = DMatrix::identity(3, 3);
    qp.stages[1].q = dmatrix![1.0];
    let (ipm, cl) = solve_both(&qp);
    // ½‖u − p‖² = ½‖u‖² − pᵀu + ½‖p‖²; the constant ½‖p‖² = 5 is not in the QP.
    for s in [&ipm, &cl] {
        assert_eq!(s.status, QpStatus::Solved);
        assert!(
            (&s.u[0] - dvector![2.0, 2.0, 0.0]).amax() < 1e-6,
            "{}",
            s.u[0]
        );
        assert!((s.objective - (1.0 - 5.0)).abs() < 1e-7, "{}", s.objective);
    }
}

/// The same friction cone with a scaled head: ‖(f_x, f_y)‖ ≤ μ f_z with μ = 0.5 and the force
/// pushed sideways; the optimum lies on the cone's surface.
#[test]
fn friction_cone_is_active_on_a_sideways_push() {
    let mut dims = plain(1, 3, 1);
    dims[0].cones = vec![3];
    let mut qp = OcpQp::new(&dims).unwrap();
    let st = &mut qp.stages[0];
    st.r = DMatrix::identity(3, 3);
    st.rv = dvector![-4.0, 0.0, -2.0]; // target f = (4, 0, 2)
    st.cones[0].tu = dmatrix![0.0, 0.0, 0.5; 1.0, 0.0, 0.0; 0.0, 1.0, 0.0];
    qp.stages[1].q = dmatrix![1.0];
    let (ipm, cl) = solve_both(&qp);
    // Projection onto {|f_x| ≤ 0.5 f_z} in the (f_x, f_z) plane: minimise (f_x−4)² + (f_z−2)²
    // on f_x = 0.5 f_z → f_z = (2·4·0.5 + 2·2)/(2(1 + 0.25)) … solved: f_z = 3.2, f_x = 1.6.
    for s in [&ipm, &cl] {
        assert_eq!(s.status, QpStatus::Solved);
        assert!(
            (&s.u[0] - dvector![1.6, 0.0, 3.2]).amax() < 1e-6,
            "{}",
            s.u[0]
        );
    }
}

/// A state-only terminal equality: reach x_N = 0 in N steps of a double integrator, no cost
/// on the state; the Riccati recursion must carry the constraint back through the stages.
#[test]
fn terminal_state_equality_is_met_exactly() {
    let n = 5;
    let mut dims = plain(2, 1, n);
    dims[n].n_eq = 2;
    let mut qp = OcpQp::new(&dims).unwrap();
    qp.x0 = dvector![1.0, 0.0];
    for k in 0..n {
        qp.stages[k].r = dmatrix![1.0];
        let d = qp.stages[k].dynamics.as_mut().unwrap();
        d.a = dmatrix![1.0, 1.0; 0.0, 1.0];
        d.b = dmatrix![0.5; 1.0];
    }
    qp.stages[n].eq.cx = DMatrix::identity(2, 2);
    let (ipm, cl) = solve_both(&qp);
    assert_eq!(ipm.status, QpStatus::Solved);
    assert_eq!(cl.status, QpStatus::Solved);
    assert!(ipm.x[n].amax() < 1e-9, "{}", ipm.x[n]);
    assert!((ipm.objective - cl.objective).abs() < 1e-7);
    assert!(ipm.primal_distance(&cl) < 1e-6);
    assert!((&ipm.eq_multipliers[n] - &cl.eq_multipliers[n]).amax() < 1e-5);
    for k in 0..n {
        assert!(
            (&ipm.costates[k] - &cl.costates[k]).amax() < 1e-5,
            "stage {k}"
        );
    }
}

/// An equality forcing u0 = 2 against the box |u0| ≤ 1 (on stage 1 of three): infeasible.
fn equality_against_bound() -> OcpQp {
    let mut dims = plain(1, 1, 3);
    dims[1].n_eq = 1;
    dims[1].u_bounded = vec![0];
    let mut qp = OcpQp::new(&dims).unwrap();
    for k in 0..3 {
        qp.stages[k].r = dmatrix![1.0];
        let d = qp.stages[k].dynamics.as_mut().unwrap();
        d.a = dmatrix![1.0];
        d.b = dmatrix![1.0];
    }
    qp.stages[1].eq.cu = dmatrix![1.0];
    qp.stages[1].eq.rhs = dvector![2.0];
    qp.stages[1].u_bounds.lb = vec![-1.0];
    qp.stages[1].u_bounds.ub = vec![1.0];
    qp
}

/// An equality forcing u0 = 2 against the box |u0| ≤ 1.
#[test]
fn conflicting_equality_and_bound_are_primal_infeasible() {
    let qp = equality_against_bound();
    let (ipm, cl) = solve_both(&qp);
    assert_eq!(cl.status, QpStatus::PrimalInfeasible);
    assert_eq!(
        ipm.status,
        QpStatus::PrimalInfeasible,
        "after {} iterations",
        ipm.info.iterations
    );
}

/// The same infeasible QP with the certificate test out of reach (`tol_infeas` 1e-300):
/// the stall rule reports it — the residuals stop falling while the duals grow — well before
/// the iteration limit; with the rule out of reach too (`stall_iter` above the limit) the
/// solve runs to the limit instead and ends unsolved.
#[test]
fn a_stalled_infeasible_qp_is_reported_without_a_certificate() {
    let qp = equality_against_bound();
    let no_certificate = IpmSettings {
        tol_infeas: 1e-300,
        ..Default::default()
    };
    let mut ipm = IpmSolver::new(&qp, no_certificate.clone()).unwrap();
    let stalled = ipm.solve(&qp).unwrap().clone();
    assert_eq!(stalled.status, QpStatus::PrimalInfeasible);
    assert!(
        stalled.info.iterations < no_certificate.max_iter / 2,
        "after {} iterations",
        stalled.info.iterations
    );
    let neither = IpmSettings {
        stall_iter: no_certificate.max_iter + 1,
        ..no_certificate
    };
    let mut ipm = IpmSolver::new(&qp, neither).unwrap();
    let ran_on = ipm.solve(&qp).unwrap().clone();
    assert_ne!(ran_on.status, QpStatus::PrimalInfeasible);
    assert_ne!(ran_on.status, QpStatus::Solved);
    assert!(
        ran_on.info.iterations > stalled.info.iterations,
        "{:?} after {} against {} iterations",
        ran_on.status,
        ran_on.info.iterations,
        stalled.info.iterations
    );
}

/// A bound on the fixed x0 that x0 violates: infeasible before any iteration.
#[test]
fn violated_bound_on_the_initial_state_is_primal_infeasible() {
    let mut dims = plain(1, 1, 2);
    dims[0].x_bounded = vec![0];
    let mut qp = OcpQp::new(&dims).unwrap();
    qp.x0 = dvector![3.0];
    qp.stages[0].x_bounds.ub = vec![1.0];
    qp.stages[0].r = dmatrix![1.0];
    qp.stages[1].r = dmatrix![1.0];
    let (ipm, cl) = solve_both(&qp);
    assert_eq!(ipm.status, QpStatus::PrimalInfeasible);
    assert_eq!(cl.status, QpStatus::PrimalInfeasible);
    assert_eq!(ipm.info.iterations, 0);
    assert_eq!(ipm.objective, f64::INFINITY);
    assert_eq!(ipm.x[0], qp.x0);
}

#[test]
fn bad_input_is_an_error_naming_the_stage() {
    let mut qp = OcpQp::new(&plain(2, 1, 3)).unwrap();
    let mut solver = IpmSolver::new(&qp, IpmSettings::default()).unwrap();
    qp.stages[2].r[(0, 0)] = f64::NAN;
    match solver.solve(&qp) {
        Err(QpError::NonFinite {
            stage: 2,
            field: "r",
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    qp.stages[2].r[(0, 0)] = 1.0;
    // An infinity past the first entries, in the dynamics: the reported index is its own
    // (column-major).
    qp.stages[0].dynamics.as_mut().unwrap().a[(1, 1)] = f64::NEG_INFINITY;
    assert_eq!(
        solver.solve(&qp).err(),
        Some(QpError::NonFinite {
            stage: 0,
            field: "dynamics.a",
            index: 3,
        })
    );
    qp.stages[0].dynamics.as_mut().unwrap().a[(1, 1)] = 1.0;
    qp.stages[1].dynamics.as_mut().unwrap().b = DMatrix::zeros(3, 1);
    assert!(matches!(
        solver.solve(&qp),
        Err(QpError::Dimension {
            stage: 1,
            field: "dynamics.b",
            ..
        })
    ));
    let other = OcpQp::new(&plain(2, 2, 3)).unwrap();
    assert!(matches!(solver.solve(&other), Err(QpError::Structure(_))));
    let mut dims = plain(2, 1, 1);
    dims[0].u_bounded = vec![4];
    assert!(matches!(
        OcpQp::new(&dims),
        Err(QpError::IndexOutOfRange { stage: 0, .. })
    ));
    let mut qp = OcpQp::new(&plain(1, 1, 1)).unwrap();
    qp.stages[0].ineq = locoman_planner::qp::Inequalities {
        gx: DMatrix::zeros(1, 1),
        gu: DMatrix::zeros(1, 1),
        lb: DVector::from_element(1, 2.0),
        ub: DVector::from_element(1, 1.0),
    };
    assert!(matches!(
        qp.validate(),
        Err(QpError::BoundOrder { stage: 0, .. })
    ));
}

#[test]
fn settings_are_validated() {
    assert!(IpmSettings::default().validate().is_ok());
    let rejected = |bad: IpmSettings, field: &str| matches!(bad.validate(), Err(QpError::Settings { field: f, .. }) if f == field);
    assert!(rejected(
        IpmSettings {
            step_fraction: 1.0,
            ..Default::default()
        },
        "step_fraction"
    ));
    assert!(rejected(
        IpmSettings {
            tol_feas: f64::NAN,
            ..Default::default()
        },
        "tol_feas"
    ));
    assert!(rejected(
        IpmSettings {
            stall_iter: 0,
            ..Default::default()
        },
        "stall_iter"
    ));
    let qp = OcpQp::new(&plain(1, 1, 1)).unwrap();
    assert!(
        IpmSolver::new(
            &qp,
            IpmSettings {
                max_iter: 0,
                ..Default::default()
            }
        )
        .is_err()
    );
}

/// A free input with a linear cost and no effect on anything: unbounded below.
#[test]
fn unbounded_qp_is_dual_infeasible() {
    let mut qp = OcpQp::new(&plain(1, 2, 2)).unwrap();
    for k in 0..2 {
        qp.stages[k].r = dmatrix![1.0, 0.0; 0.0, 0.0];
        qp.stages[k].rv = dvector![0.0, -1.0];
        qp.stages[k].q = dmatrix![1.0];
        let d = qp.stages[k].dynamics.as_mut().unwrap();
        d.a = dmatrix![0.5];
        d.b = dmatrix![1.0, 0.0];
    }
    qp.stages[2].q = dmatrix![1.0];
    let (ipm, cl) = solve_both(&qp);
    assert_eq!(cl.status, QpStatus::DualInfeasible);
    assert_eq!(
        ipm.status,
        QpStatus::DualInfeasible,
        "after {} iterations",
        ipm.info.iterations
    );
}

/// Stages of different sizes (nx 3 → 2 → 4 → 1, nu 2 → 3 → 1), every constraint kind, a
/// state-only cone at the terminal stage: both solvers agree.
#[test]
fn varying_stage_dimensions_agree_with_clarabel() {
    use rand::{Rng, SeedableRng};
    let nxs = [3usize, 2, 4, 1];
    let nus = [2usize, 3, 1, 0];
    let dims: Vec<StageDims> = (0..4)
        .map(|k| StageDims {
            nx: nxs[k],
            nu: nus[k],
            n_eq: usize::from(k == 1),
            n_ineq: 2,
            x_bounded: vec![0],
            u_bounded: if nus[k] > 0 { vec![nus[k] - 1] } else { vec![] },
            cones: if k == 3 || nus[k] >= 2 {
                vec![2]
            } else {
                vec![]
            },
        })
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut r = |s: f64| s * rng.random_range(-1.0..1.0);
    let mut qp = OcpQp::new(&dims).unwrap();
    qp.x0 = DVector::from_fn(3, |_, _| r(1.0));
    for k in 0..4 {
        let (nx, nu) = (nxs[k], nus[k]);
        let st = &mut qp.stages[k];
        let m = DMatrix::from_fn(nx + nu, nx + nu, |_, _| r(1.0));
        let h = &m * m.transpose() + DMatrix::identity(nx + nu, nx + nu) * 0.5;
        st.q.copy_from(&h.view((0, 0), (nx, nx)));
        st.s.copy_from(&h.view((nx, 0), (nu, nx)));
        st.r.copy_from(&h.view((nx, nx), (nu, nu)));
        st.qv = DVector::from_fn(nx, |_, _| r(3.0));
        st.rv = DVector::from_fn(nu, |_, _| r(3.0));
        if let Some(d) = st.dynamics.as_mut() {
            d.a = DMatrix::from_fn(d.a.nrows(), nx, |_, _| r(0.5));
            d.b = DMatrix::from_fn(d.b.nrows(), nu, |_, _| r(1.0));
            d.c = DVector::from_fn(d.c.len(), |_, _| r(0.2));
        }
        // Inequalities around zero with room: a box on the first state, one linear row.
        st.x_bounds.lb = vec![-2.0];
        st.x_bounds.ub = vec![2.0];
        if nu > 0 {
            st.u_bounds.lb = vec![-0.3];
            st.u_bounds.ub = vec![f64::INFINITY];
        }
        st.ineq.gx = DMatrix::from_fn(2, nx, |_, _| r(1.0));
        st.ineq.gu = DMatrix::from_fn(2, nu, |_, _| r(1.0));
        st.ineq.lb = DVector::from_vec(vec![-1.0, f64::NEG_INFINITY]);
        st.ineq.ub = DVector::from_vec(vec![1.0, 1.5]);
        if !st.cones.is_empty() {
            // ‖v‖ ≤ 1 + 0.1·v as a 2-D cone on the last variable.
            let c = &mut st.cones[0];
            c.t = DVector::from_vec(vec![1.0, 0.0]);
            if nu >= 2 {
                c.tu[(0, 0)] = 0.1;
                c.tu[(1, 0)] = 1.0;
            } else {
                c.tx[(0, 0)] = 0.1;
                c.tx[(1, 0)] = 1.0;
            }
        }
    }
    qp.stages[1].eq.cx = DMatrix::from_fn(1, 2, |_, _| 0.5);
    qp.stages[1].eq.cu = DMatrix::from_fn(1, 3, |_, j| 1.0 + j as f64);
    qp.stages[1].eq.rhs = DVector::from_element(1, 0.1);
    // The stage-0 box on x0[0] is a constant (x0 ∈ [−1, 1]); it is dropped by both solvers.
    let settings = IpmSettings {
        tol_feas: 1e-11,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        ..Default::default()
    };
    let mut ipm = IpmSolver::new(&qp, settings).unwrap();
    let a = ipm.solve(&qp).unwrap().clone();
    let tight = ReferenceSettings {
        tol_feas: 1e-11,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        ..Default::default()
    };
    let b = clarabel_ref::solve(&qp, &tight).unwrap();
    assert_eq!(a.status, QpStatus::Solved);
    assert!(matches!(
        b.status,
        QpStatus::Solved | QpStatus::AlmostSolved
    ));
    assert!(
        (a.objective - b.objective).abs() < 1e-7 * a.objective.abs().max(1.0),
        "{} vs {}",
        a.objective,
        b.objective
    );
    assert!(a.primal_distance(&b) < 1e-6, "{}", a.primal_distance(&b));
    for k in 0..3 {
        assert!(
            (&a.costates[k] - &b.costates[k]).amax() < 1e-5,
            "costate {k}"
        );
    }
}

/// A single terminal stage (N = 0): nothing to decide, the objective is the cost of x0.
#[test]
fn horizon_zero_returns_the_initial_state() {
    let mut qp = OcpQp::new(&plain(2, 0, 0)).unwrap();
    qp.x0 = dvector![1.0, 2.0];
    qp.stages[0].q = DMatrix::identity(2, 2);
    let (ipm, cl) = solve_both(&qp);
    assert_eq!(ipm.status, QpStatus::Solved);
    assert_eq!(ipm.x[0], qp.x0);
    assert!((ipm.objective - 2.5).abs() < 1e-12);
    assert!((cl.objective - 2.5).abs() < 1e-12, "{:?}", cl.status);
}

/// A nonconvex QP (negative input weight) is outside the solver's contract: it must still
/// come back without a panic, with finite numbers and without claiming an optimum it did not
/// verify (a `Solved` status must satisfy the KKT residuals it reports).
#[test]
fn nonconvex_cost_never_panics_or_returns_nan() {
    let mut dims = plain(1, 1, 3);
    for d in dims.iter_mut().take(3) {
        d.u_bounded = vec![0];
    }
    let mut qp = OcpQp::new(&dims).unwrap();
    qp.x0 = dvector![0.3];
    for k in 0..3 {
        qp.stages[k].q = dmatrix![1.0];
        qp.stages[k].r = dmatrix![-1.0];
        qp.stages[k].u_bounds.lb = vec![-1.0];
        qp.stages[k].u_bounds.ub = vec![1.0];
        let d = qp.stages[k].dynamics.as_mut().unwrap();
        d.a = dmatrix![1.0];
        d.b = dmatrix![0.1];
    }
    let mut ipm = IpmSolver::new(&qp, IpmSettings::default()).unwrap();
    let s = ipm.solve(&qp).unwrap();
    assert!(
        s.x.iter()
            .chain(&s.u)
            .all(|v| v.iter().all(|x| x.is_finite())),
        "{s:?}"
    );
    assert!(s.objective.is_finite() || s.status != QpStatus::Solved);
    if s.status == QpStatus::Solved {
        assert!(s.info.primal_residual < 1e-6 && s.info.dual_residual < 1e-6);
    }
}
