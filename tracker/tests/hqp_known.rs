//! The cascaded QP on small hand-built hierarchies with known lexicographic optima.

use locoman_tracker::hqp::{HqpSettings, Level, solve};
use nalgebra::{DMatrix, DVector};

fn level(name: &'static str, a: &[&[f64]], b: &[f64], c: &[&[f64]], d: &[f64], n: usize) -> Level {
    let mut l = Level::new(name, n);
    l.a = DMatrix::from_fn(a.len(), n, |i, j| a[i][j]);
    l.b = DVector::from_column_slice(b);
    l.c = DMatrix::from_fn(c.len(), n, |i, j| c[i][j]);
    l.d = DVector::from_column_slice(d);
    l
}

#[test]
fn higher_priority_wins_a_conflict() {
    // Level 1 wants x0 + x1 = 2; level 2 wants x0 = 3 and x1 = 3 (impossible together with 1).
    let l1 = level("sum", &[&[1.0, 1.0]], &[2.0], &[], &[], 2);
    let l2 = level(
        "targets",
        &[&[1.0, 0.0], &[0.0, 1.0]],
        &[3.0, 3.0],
        &[],
        &[],
        2,
    );
    let s = solve(&[l1, l2], 2, &HqpSettings::default()).unwrap();
    assert!(
        (s.x[0] + s.x[1] - 2.0).abs() < 1e-9,
        "level 1 violated: {}",
        s.x
    );
    assert!(
        (s.x[0] - 1.0).abs() < 1e-6 && (s.x[1] - 1.0).abs() < 1e-6,
        "x = {}",
        s.x
    );
    assert_eq!(s.qp_solves, 0);
}

#[test]
fn inequalities_above_bind_the_tracking_below() {
    // Level 1: x0 ≤ 1 and x1 ≥ −1 (hard); level 2: x = (4, −5); level 3: x2 = 7 (free variable).
    let l1 = level(
        "bounds",
        &[],
        &[],
        &[&[1.0, 0.0, 0.0], &[0.0, -1.0, 0.0]],
        &[1.0, 1.0],
        3,
    );
    let l2 = level(
        "track",
        &[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0]],
        &[4.0, -5.0],
        &[],
        &[],
        3,
    );
    let l3 = level("third", &[&[0.0, 0.0, 1.0]], &[7.0], &[], &[], 3);
    let s = solve(&[l1, l2, l3], 3, &HqpSettings::default()).unwrap();
    assert!(
        (s.x[0] - 1.0).abs() < 1e-5 && (s.x[1] + 1.0).abs() < 1e-5,
        "x = {}",
        s.x
    );
    assert!((s.x[2] - 7.0).abs() < 1e-5, "x = {}", s.x);
    assert!(s.qp_solves >= 1);
    assert!(s.slacks[0] < 1e-9);
}

#[test]
fn infeasible_inequalities_are_relaxed_minimally_and_kept() {
    // Level 1 (soft inequalities): x0 ≥ 2 and x0 ≤ 1: the least-squares compromise is x0 = 1.5
    // with slacks 0.5 each; level 2 wants x0 = 0 but may not undo level 1.
    let l1 = level("conflict", &[], &[], &[&[-1.0], &[1.0]], &[-2.0, 1.0], 1);
    let l2 = level("pull", &[&[1.0]], &[0.0], &[], &[], 1);
    let s = solve(&[l1, l2], 1, &HqpSettings::default()).unwrap();
    assert!((s.x[0] - 1.5).abs() < 1e-5, "x = {}", s.x);
    assert!(
        (s.slacks[0] - 0.5f64.sqrt()).abs() < 1e-4,
        "slack {}",
        s.slacks[0]
    );
}

#[test]
fn size_mismatch_is_an_error() {
    let mut l = Level::new("bad", 2);
    l.a = DMatrix::zeros(1, 3);
    l.b = DVector::zeros(1);
    assert!(solve(&[l], 2, &HqpSettings::default()).is_err());
}
