//! Physical consistency of a converged standing solution.

mod ocp_common;

use locoman_planner::ocp::{SegmentSolver, SqpSettings, SqpStatus, TermKind};
use ocp_common::*;

#[test]
fn standing_still_carries_the_weight() {
    let model = locobot();
    let x0 = standing_state(&model);
    let s = standing_structure(&model, 1.4, 0.05);
    let mut solver = SegmentSolver::new(&model, s, SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    eprintln!("{:?} it {} qp {} cost {} viol {:?} time {:?} msg {:?}", r.status, r.iterations, r.qp_iterations, r.cost, r.violation, r.time, r.message);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    assert!(r.violation_of(TermKind::Dynamics) <= 1e-6);
}
