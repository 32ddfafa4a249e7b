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
    assert!(
        warm.iterations <= 2,
        "warm start took {} iterations",
        warm.iterations
    );
    assert!((warm.cost - cold.cost).abs() <= 1e-4 * cold.cost.abs().max(1.0));
    // Same input, same output.
    let again = solver.solve(&x0, None).unwrap();
    assert_eq!(again.trajectory, cold.trajectory);
}
