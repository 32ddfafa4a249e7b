mod qp_common;
use locoman_planner::qp::clarabel_ref::{self, ReferenceSettings};
use locoman_planner::qp::{IpmSettings, IpmSolver};
#[test]
fn dbg() {
    let seed: u64 = std::env::var("SEED").unwrap_or("2".into()).parse().unwrap();
    let n: usize = std::env::var("NN").unwrap_or("10".into()).parse().unwrap();
    let qp = qp_common::robot_qp_with(n, seed, qp_common::GenOptions { psd_only: std::env::var("PSD").is_ok(), wrench_reg: std::env::var("WR").map(|v| v.parse().unwrap()).unwrap_or(0.0), ..Default::default() });
    let t: f64 = std::env::var("TI").unwrap_or("1e-11".into()).parse().unwrap(); let tc: f64 = std::env::var("TC").unwrap_or("1e-12".into()).parse().unwrap(); let set = IpmSettings { tol_feas: t, tol_gap_abs: t, tol_gap_rel: t, verbose: std::env::var("V").is_ok(), ..Default::default() };
    let mut s = IpmSolver::new(&qp, set).unwrap();
    let a = s.solve(&qp).unwrap().clone();
    let b = clarabel_ref::solve(&qp, &ReferenceSettings { tol_feas: tc, tol_gap_abs: tc, tol_gap_rel: tc, ..Default::default() }).unwrap();
    eprintln!("{:?} {:?} obj {} vs {} dist {} iters {} vs {} time {:?} vs {:?}", a.status, b.status, a.objective, b.objective, a.primal_distance(&b), a.info.iterations, b.info.iterations, a.info.solve_time, b.info.solve_time);
}
