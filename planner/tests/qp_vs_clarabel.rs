//! Random robot-shaped QPs (N = 10): the structured IPM and Clarabel agree to 1e-6.

mod qp_common;

use locoman_planner::qp::clarabel_ref::{self, ReferenceSettings};
use locoman_planner::qp::{IpmSettings, IpmSolver, OcpQp, QpSolution, QpStatus};
use qp_common::{GenOptions, robot_qp, robot_qp_with};

/// Tight settings: the random QPs have weakly active constraints, so a primal agreement of
/// 1e-6 needs both solvers well past their default 1e-8 tolerances (at 1e-8 the primal of
/// either solver is only good to ~1e-4, the objective to ~1e-9 relative). Clarabel does not
/// get much past 1e-11 on these; the structured IPM reaches 1e-12.
fn tight_reference() -> ReferenceSettings {
    ReferenceSettings {
        tol_feas: 1e-11,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        ..Default::default()
    }
}

fn tight_ipm() -> IpmSettings {
    IpmSettings {
        tol_feas: 1e-12,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        ..Default::default()
    }
}

fn converged(s: QpStatus) -> bool {
    matches!(s, QpStatus::Solved | QpStatus::AlmostSolved)
}

/// Count of inequality rows and cones active (within 1e-6) at a solution, to show that the
/// comparison is not between two unconstrained optima.
fn active_count(qp: &OcpQp, s: &QpSolution) -> usize {
    let mut n = 0;
    for (k, st) in qp.stages.iter().enumerate().skip(1) {
        for (j, &i) in st.x_bounds.idx.iter().enumerate() {
            let v = s.x[k][i];
            n += usize::from(
                (v - st.x_bounds.lb[j]).abs() < 1e-6 || (v - st.x_bounds.ub[j]).abs() < 1e-6,
            );
        }
        for (j, &i) in st.u_bounds.idx.iter().enumerate() {
            let v = s.u[k][i];
            n += usize::from(
                (v - st.u_bounds.lb[j]).abs() < 1e-6 || (v - st.u_bounds.ub[j]).abs() < 1e-6,
            );
        }
        for c in &st.cones {
            let w = &c.tx * &s.x[k] + &c.tu * &s.u[k] + &c.t;
            n += usize::from((w[0] - w.rows(1, w.len() - 1).norm()).abs() < 1e-6);
        }
    }
    n
}

fn compare(qp: &OcpQp, label: &str, check_primal: bool) {
    // Default settings: both must report Solved.
    let mut ipm = IpmSolver::new(qp, IpmSettings::default()).unwrap();
    let a = ipm.solve(qp).unwrap().clone();
    let b = clarabel_ref::solve(qp, &ReferenceSettings::default()).unwrap();
    assert_eq!(b.status, QpStatus::Solved, "{label}: clarabel");
    assert_eq!(
        a.status,
        QpStatus::Solved,
        "{label}: ipm after {} iterations ({:?})",
        a.info.iterations,
        a.info
    );
    let scale = a.objective.abs().max(1.0);
    assert!(
        (a.objective - b.objective).abs() <= 1e-6 * scale,
        "{label}: objective {} vs {}",
        a.objective,
        b.objective
    );
    if check_primal {
        // Tight settings (Solved, or AlmostSolved = within 100× of these tolerances).
        let mut ipm = IpmSolver::new(qp, tight_ipm()).unwrap();
        let at = ipm.solve(qp).unwrap().clone();
        let bt = clarabel_ref::solve(qp, &tight_reference()).unwrap();
        assert_eq!(at.status, QpStatus::Solved, "{label}: tight ipm");
        assert!(
            converged(bt.status),
            "{label}: tight clarabel {:?}",
            bt.status
        );
        assert!(
            (at.objective - bt.objective).abs() <= 1e-6 * scale,
            "{label}: tight objective"
        );
        // 1e-6 relative to the trajectory's magnitude (forces reach ~20 N here).
        let d = at.primal_distance(&bt);
        assert!(
            d <= 1e-6 * bt.primal_norm().max(1.0),
            "{label}: primal distance {d}"
        );
    }
    check_feasible(qp, &a, label);
}

/// Independent feasibility check of a primal on the original data.
fn check_feasible(qp: &OcpQp, a: &QpSolution, label: &str) {
    for (k, st) in qp.stages.iter().enumerate() {
        if let Some(dy) = &st.dynamics {
            let defect = &dy.a * &a.x[k] + &dy.b * &a.u[k] + &dy.c - &a.x[k + 1];
            assert!(
                defect.amax() < 1e-7,
                "{label}: dynamics defect at {k}: {}",
                defect.amax()
            );
        }
        let eq = &st.eq.cx * &a.x[k] + &st.eq.cu * &a.u[k] - &st.eq.rhs;
        assert!(eq.amax() < 1e-7, "{label}: equality at {k}");
        let gz = &st.ineq.gx * &a.x[k] + &st.ineq.gu * &a.u[k];
        for i in 0..gz.len() {
            assert!(
                gz[i] >= st.ineq.lb[i] - 1e-7 && gz[i] <= st.ineq.ub[i] + 1e-7,
                "{label}: ineq {k}/{i}"
            );
        }
        for (j, &i) in st.u_bounds.idx.iter().enumerate() {
            assert!(
                a.u[k][i] >= st.u_bounds.lb[j] - 1e-7 && a.u[k][i] <= st.u_bounds.ub[j] + 1e-7,
                "{label}: u bound"
            );
        }
        if k > 0 {
            for (j, &i) in st.x_bounds.idx.iter().enumerate() {
                assert!(
                    a.x[k][i] >= st.x_bounds.lb[j] - 1e-7 && a.x[k][i] <= st.x_bounds.ub[j] + 1e-7,
                    "{label}: x bound"
                );
            }
        }
        for c in &st.cones {
            let w = &c.tx * &a.x[k] + &c.tu * &a.u[k] + &c.t;
            assert!(
                w[0] >= w.rows(1, w.len() - 1).norm() - 1e-7,
                "{label}: cone at {k}"
            );
        }
    }
}

#[test]
fn random_robot_qps_agree_with_clarabel() {
    for seed in 0..5 {
        let qp = robot_qp(10, seed);
        compare(&qp, &format!("seed {seed}"), true);
    }
}

#[test]
fn random_robot_qps_have_active_constraints() {
    let qp = robot_qp(10, 7);
    let b = clarabel_ref::solve(&qp, &tight_reference()).unwrap();
    assert_eq!(b.status, QpStatus::Solved);
    let n = active_count(&qp, &b);
    assert!(
        n >= 20,
        "only {n} active rows: the comparison would be too easy"
    );
}

#[test]
fn psd_only_hessian_is_solved_and_brackets_the_regularised_optimum() {
    // Zero cost on the arm wrench: H is only PSD. Clarabel 0.11 stops with NumericalError on
    // these after one iteration, so the reference is the same QP with a 1e-6 weight put back
    // on the wrench, which Clarabel solves: the PSD optimum f0 and the regularised one f1
    // satisfy f0 ≤ f1 ≤ f0 + ½·1e-6·Σ‖w_k‖² (w from the PSD solution).
    for seed in 10..12 {
        let opt = GenOptions {
            psd_only: true,
            ..Default::default()
        };
        let qp0 = robot_qp_with(10, seed, opt);
        let qp1 = robot_qp_with(
            10,
            seed,
            GenOptions {
                wrench_reg: 1e-6,
                ..opt
            },
        );
        compare(&qp1, &format!("regularised seed {seed}"), true);
        let mut ipm = IpmSolver::new(&qp0, IpmSettings::default()).unwrap();
        let s0 = ipm.solve(&qp0).unwrap().clone();
        assert_eq!(s0.status, QpStatus::Solved, "psd seed {seed}");
        let s1 = clarabel_ref::solve(&qp1, &ReferenceSettings::default()).unwrap();
        assert_eq!(s1.status, QpStatus::Solved);
        let wsq: f64 =
            s0.u.iter()
                .filter(|u| !u.is_empty())
                .map(|u| u.rows(12, 6).norm_squared())
                .sum();
        let tol = 1e-7 * s1.objective.abs();
        assert!(
            s0.objective <= s1.objective + tol,
            "psd seed {seed}: {} > {}",
            s0.objective,
            s1.objective
        );
        assert!(
            s1.objective <= s0.objective + 0.5e-6 * wsq + tol,
            "psd seed {seed}"
        );
        check_feasible(&qp0, &s0, "psd");
    }
}

#[test]
fn resolving_after_updating_values_in_place_matches_a_fresh_solver() {
    let qp1 = robot_qp(6, 21);
    let qp2 = robot_qp(6, 22);
    let mut solver = IpmSolver::new(&qp1, tight_ipm()).unwrap();
    let _ = solver.solve(&qp1).unwrap();
    let second = solver.solve(&qp2).unwrap().clone();
    let mut fresh = IpmSolver::new(&qp2, tight_ipm()).unwrap();
    let again = fresh.solve(&qp2).unwrap();
    assert_eq!(second.status, QpStatus::Solved);
    assert_eq!(second.x, again.x, "same input, same output");
    assert_eq!(second.info.iterations, again.info.iterations);
}

#[test]
fn infeasible_random_qp_is_reported_by_both() {
    // A collision row that asks for more than the joint boxes allow at stage 3.
    let mut qp = robot_qp(10, 3);
    let st = &mut qp.stages[3];
    let mut reach = 0.0;
    for j in 0..st.ineq.gx.ncols() {
        let g = st.ineq.gx[(0, j)];
        if let Some(b) = st.x_bounds.idx.iter().position(|&i| i == j) {
            reach += if g > 0.0 {
                g * st.x_bounds.ub[b]
            } else {
                g * st.x_bounds.lb[b]
            };
        }
        if !(12..30).contains(&j) {
            st.ineq.gx[(0, j)] = 0.0;
        }
    }
    st.ineq.lb[0] = reach + 1.0;
    let b = clarabel_ref::solve(&qp, &ReferenceSettings::default()).unwrap();
    assert_eq!(b.status, QpStatus::PrimalInfeasible);
    let mut ipm = IpmSolver::new(&qp, IpmSettings::default()).unwrap();
    let a = ipm.solve(&qp).unwrap();
    assert_eq!(
        a.status,
        QpStatus::PrimalInfeasible,
        "after {} iterations",
        a.info.iterations
    );
}
