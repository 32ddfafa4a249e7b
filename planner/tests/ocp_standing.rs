//! Physical consistency of a converged standing solution, and an infeasible mode.

mod ocp_common;

use locoman_planner::ocp::{GRAVITY, SegmentSolver, SqpSettings, SqpStatus};
use ocp_common::*;

#[test]
fn standing_still_carries_the_weight() {
    let model = locobot();
    let x0 = standing_state(&model);
    let s = standing_structure(&model, 1.4, 0.05);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    // A poor initial guess: the weight split evenly (not balancing the arm's moment), joints
    // and momentum perturbed at every node.
    let mut guess = solver.default_guess(&x0);
    let lay = model.layout().clone();
    for (k, (x, u)) in guess.x.iter_mut().zip(guess.u.iter_mut()).enumerate() {
        for e in 0..4 {
            u[lay.wrench(e) + 2] = model.mass() * GRAVITY / 4.0;
        }
        if k > 0 {
            for (i, xi) in x.iter_mut().enumerate() {
                if !(6..12).contains(&i) {
                    *xi += 0.05 * ((k * 7 + i * 3) as f64).sin();
                }
            }
        }
    }
    let r = solver.solve(&x0, Some(&guess)).unwrap();
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    assert!(
        r.iterations >= 2,
        "the guess needed work: {} iterations",
        r.iterations
    );
    let p = check_physics(&model, &s, &r);
    eprintln!("{p:?}");
    let mg = model.mass() * GRAVITY;
    // The feet carry the weight to one part in a million: the converged point is an optimum
    // only to the SQP's stopping rule (a settled step), so the standing-still optimum's
    // exact balance is approached, not hit (the Newton–Euler balance of the motion actually
    // planned is checked to round-off by `check_physics`).
    let tol = 1e-6 * mg;
    for (k, u) in r.trajectory.u.iter().enumerate() {
        let fz: f64 = (0..4).map(|e| u[lay.wrench(e) + 2]).sum();
        assert!(
            (fz - mg).abs() <= tol,
            "node {k}: feet carry {fz} N, m g = {mg} N"
        );
    }
    assert_physical(&model, s.dt, &p);
    assert_grounded(&p);
    // Standing still: the base does not drift.
    let xn = r.trajectory.x.last().unwrap();
    assert!(
        (xn - &x0).rows(6, 6).amax() < 1e-3,
        "base moved to {:?}",
        xn.rows(6, 6)
    );
}

/// A start state whose knee is 1 rad beyond its limit cannot get back within one step at the
/// velocity limit: the mode is infeasible, reported as such (no panic, no NaN).
#[test]
fn unreachable_joint_limits_report_infeasible() {
    let model = locobot();
    let mut x0 = standing_state(&model);
    let knee = model.robot().joint_id("LF_KFE").unwrap();
    x0[12 + knee] = model.robot().joints[knee].limits.lower - 1.0;
    let s = standing_structure(&model, 1.4, 0.05);
    let mut solver = SegmentSolver::new(&model, s, SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    assert_eq!(r.status, SqpStatus::Infeasible, "{:?}", r.message);
    assert!(
        r.cost.is_finite()
            && r.trajectory
                .x
                .iter()
                .all(|x| x.iter().all(|v| v.is_finite()))
    );
}
