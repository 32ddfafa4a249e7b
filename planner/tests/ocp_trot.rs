//! Trotting: a standing-to-walking segment and 1 m forward over several segments.

mod ocp_common;

use locoman_planner::ocp::{SegmentSolver, Se2, SqpSettings, SqpStatus, TermKind};
use ocp_common::*;

#[test]
fn trot_segment_converges() {
    let model = locobot();
    let x0 = standing_state(&model);
    let s = trot_structure(&model, 1.4, 0.05, 0.0, Se2 { x: 0.3, y: 0.0, yaw: 0.0 });
    let mut solver = SegmentSolver::new(&model, s, SqpSettings::default()).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    eprintln!("{:?} it {} qp {} cost {} viol {:?} time {:?} msg {:?}", r.status, r.iterations, r.qp_iterations, r.cost, r.violation, r.time, r.message);
    for h in &r.history { eprintln!("{h:?}"); }
    let xn = r.trajectory.x.last().unwrap();
    eprintln!("final base {:?}", &xn.as_slice()[6..12]);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    assert!(r.violation_of(TermKind::Dynamics) <= 1e-6);
}
