//! Trotting: a standing-to-walking segment and 1 m forward over three chained segments, each
//! checked for physical consistency; plus a warm start that reproduces its parent.

mod ocp_common;

use locoman_planner::ocp::{Se2, SegmentSolver, SqpSettings, SqpStatus, TermKind};
use ocp_common::*;

#[test]
fn trot_one_metre_over_three_segments() {
    let model = locobot();
    let mut x = standing_state(&model);
    let targets = [0.35, 0.7, 1.0];
    for (i, tx) in targets.iter().enumerate() {
        let s = trot_structure(
            &model,
            1.4,
            0.05,
            0.0,
            Se2 {
                x: *tx,
                y: 0.0,
                yaw: 0.0,
            },
        );
        let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
        let r = solver.solve(&x, None).unwrap();
        assert_eq!(
            r.status,
            SqpStatus::Converged,
            "segment {i}: {:?}",
            r.message
        );
        assert!(r.violation_of(TermKind::Dynamics) <= 1e-6);
        let p = check_physics(&model, &s, &r);
        eprintln!("segment {i}: {} iterations, {p:?}", r.iterations);
        assert_physical(&model, s.dt, &p);
        assert_grounded(&p);
        assert!(p.max_swing_height >= 0.05, "the swing feet lift: {p:?}");
        x = r.trajectory.x.last().unwrap().clone();
    }
    assert!(
        (x[6] - 1.0).abs() < 0.05,
        "base x after three segments: {}",
        x[6]
    );
    assert!(
        x[7].abs() < 0.05 && x[9].abs() < 0.05,
        "base stays on course: y {} yaw {}",
        x[7],
        x[9]
    );
}

#[test]
fn warm_start_from_the_solution_converges_at_once() {
    let model = locobot();
    let x0 = standing_state(&model);
    let s = trot_structure(
        &model,
        1.4,
        0.05,
        0.0,
        Se2 {
            x: 0.3,
            y: 0.0,
            yaw: 0.0,
        },
    );
    let mut solver = SegmentSolver::new(&model, s, SqpSettings::default()).unwrap();
    let cold = solver.solve(&x0, None).unwrap();
    assert_eq!(cold.status, SqpStatus::Converged);
    let warm = solver.solve(&x0, Some(&cold.trajectory)).unwrap();
    assert_eq!(warm.status, SqpStatus::Converged);
    eprintln!(
        "cold {} iterations, cost {}; warm {} iterations, cost {}",
        cold.iterations, cold.cost, warm.iterations, warm.cost
    );
    assert!(
        warm.iterations < cold.iterations,
        "warm start took {} iterations",
        warm.iterations
    );
    assert!(
        warm.cost <= cold.cost * (1.0 + 1e-6),
        "a warm start does not get worse"
    );
    assert!((warm.cost - cold.cost).abs() <= 1e-3 * cold.cost.abs().max(1.0));
    // Same input, same output.
    let again = solver.solve(&x0, None).unwrap();
    assert_eq!(again.trajectory, cold.trajectory);
}

/// Robust from a poor guess: no forces at all and every node's joints and momentum perturbed.
#[test]
fn trot_converges_from_a_poor_guess() {
    let model = locobot();
    let x0 = standing_state(&model);
    let s = trot_structure(
        &model,
        1.4,
        0.05,
        0.0,
        Se2 {
            x: 0.3,
            y: 0.0,
            yaw: 0.0,
        },
    );
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let mut guess = solver.default_guess(&x0);
    for u in guess.u.iter_mut() {
        u.fill(0.0);
    }
    for (k, x) in guess.x.iter_mut().enumerate().skip(1) {
        for (i, xi) in x.iter_mut().enumerate() {
            if !(6..12).contains(&i) {
                *xi += 0.1 * ((k * 5 + i * 11) as f64).cos();
            }
        }
    }
    let r = solver.solve(&x0, Some(&guess)).unwrap();
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    eprintln!(
        "poor guess: {} iterations, alphas {:?}",
        r.iterations,
        r.history.iter().map(|h| h.alpha).collect::<Vec<_>>()
    );
    assert_physical(&model, s.dt, &check_physics(&model, &s, &r));
}

/// A NaN in the warm start is an error, not a panic or a NaN result.
#[test]
fn non_finite_guess_is_rejected() {
    let model = locobot();
    let x0 = standing_state(&model);
    let s = trot_structure(&model, 1.4, 0.05, 0.0, Se2::default());
    let mut solver = SegmentSolver::new(&model, s, SqpSettings::default()).unwrap();
    let mut guess = solver.default_guess(&x0);
    guess.x[3][14] = f64::NAN;
    assert!(solver.solve(&x0, Some(&guess)).is_err());
    let mut bad = x0.clone();
    bad[0] = f64::INFINITY;
    assert!(solver.solve(&bad, None).is_err());
}
