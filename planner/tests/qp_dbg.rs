mod qp_common;
use locoman_planner::qp::clarabel_ref::{self, ReferenceSettings};
use locoman_planner::qp::{IpmSettings, IpmSolver};
#[test]
fn dbg() {
    let seed: u64 = std::env::var("SEED").unwrap_or("2".into()).parse().unwrap();
    let n: usize = std::env::var("NN").unwrap_or("10".into()).parse().unwrap();
    let qp = qp_common::robot_qp(n, seed);
    let set = IpmSettings { tol_feas: 1e-11, tol_gap_abs: 1e-11, tol_gap_rel: 1e-11, verbose: std::env::var("V").is_ok(), ..Default::default() };
    let mut s = IpmSolver::new(&qp, set).unwrap();
    let a = s.solve(&qp).unwrap().clone();
    let b = clarabel_ref::solve(&qp, &ReferenceSettings { tol_feas: 1e-12, tol_gap_abs: 1e-12, tol_gap_rel: 1e-12, ..Default::default() }).unwrap();
    eprintln!("{:?} {:?} obj {} vs {} dist {} iters {} vs {} time {:?} vs {:?}", a.status, b.status, a.objective, b.objective, a.primal_distance(&b), a.info.iterations, b.info.iterations, a.info.solve_time, b.info.solve_time);
}
