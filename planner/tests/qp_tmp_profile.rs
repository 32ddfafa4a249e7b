#[path = "qp_common/mod.rs"]
mod qp_common;
use locoman_planner::qp::{IpmSettings, IpmSolver};
#[test]
fn tmp_profile() {
    let qp = qp_common::robot_qp(28, 2026);
    let set = IpmSettings {
        verbose: std::env::var("V").is_ok(),
        ..Default::default()
    };
    let mut ipm = IpmSolver::new(&qp, set).unwrap();
    let n: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    for _ in 0..n {
        let s = ipm.solve(&qp).unwrap();
        if n == 1 {
            eprintln!(
                "{:?} obj {:.12e} it {} ref {} piv {} t {:?}",
                s.status,
                s.objective,
                s.info.iterations,
                s.info.refinement_steps,
                s.info.regularized_pivots,
                s.info.solve_time
            );
        }
    }
}
