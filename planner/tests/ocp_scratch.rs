mod ocp_common;
use locoman_planner::ocp::{SegmentSolver, Se2, SqpSettings};
use ocp_common::*;

#[test]
fn scratch() {
    let model = locobot();
    let x0 = standing_state(&model);
    for (name, dt, wf, wv, qtol, tstep, wxy) in [
        ("base", 0.05, 1e-3, 0.5, 1e-8, 1e-5, 100.0),
        ("wxy10", 0.05, 1e-3, 0.5, 1e-8, 1e-5, 10.0),
        ("wxy0", 0.05, 1e-3, 0.5, 1e-8, 1e-5, 0.0),
        ("dt07", 0.07, 1e-3, 0.5, 1e-8, 1e-5, 100.0),
    ] {
        let mut s = trot_structure(&model, 1.4, dt, 0.0, Se2 { x: 0.3, y: 0.0, yaw: 0.0 });
        s.weights.force = wf;
        s.weights.joint_velocity = wv;
        s.weights.base_xy = wxy;
        let mut set = SqpSettings::default();
        set.qp.tol_feas = qtol; set.qp.tol_gap_abs = qtol; set.qp.tol_gap_rel = qtol;
        set.tol_step = tstep;
        let mut solver = SegmentSolver::new(&model, s, set).unwrap();
        let r = solver.solve(&x0, None).unwrap();
        let costs: Vec<String> = r.history.iter().map(|h| format!("{:.1e}/{:.1e}/{}", h.violation, h.step, h.qp_iterations)).collect();
        eprintln!("{name}: {:?} it {} qp {} cost {:.6} viol {:.1e} t {:?} | {}", r.status, r.iterations, r.qp_iterations, r.cost, r.max_violation(), r.time.total, costs.join(" "));
    }
}
