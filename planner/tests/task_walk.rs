//! End to end through the real pipeline: a locomotion-only task written here (locobot walks
//! 1 m forward to a base goal region, no object), compiled by the compiler, planned by the
//! bilevel search over the real segment OCP, assembled into a plan. Checks: the plan
//! validates and survives a JSON round trip, it ends in the goal, it is the same for the same
//! seed, and every segment passes the physical checks of the OCP issue (re-integrated
//! defects, Newton–Euler, cones, still stance feet on the ground, zero swing force, joint limits) with the
//! feet carrying the robot's weight.

#[path = "ocp_common/mod.rs"]
mod ocp_common;
#[path = "task_common/mod.rs"]
mod task_common;

use locoman_compiler::ir::ProblemIr;
use locoman_planner::ocp::PhaseKind;
use locoman_planner::plan::Plan;
use locoman_planner::search::SearchControl;
use locoman_planner::task::{OcpModeSolver, PlanOptions, TaskOutcome, plan_task};

/// Starts facing backwards (170°) and must end south-west of the start facing −150°..−120°:
/// the base turns across ±180°.
const TURN: &str = r#"
use "robots/locobot.loco"

task {
  start {
    base {
      x = 0 m
      y = 0 m
      yaw = 170 deg
    }
  }
  goal {
    base {
      x = -0.8 m..-0.4 m
      y = -0.6 m..-0.2 m
      yaw = -150 deg..-120 deg
    }
  }
  gait = trot
  planner {
    seed = 4
  }
}
"#;

fn compile() -> ProblemIr {
    compile_text(&task_common::walk_task(1.0))
}

fn compile_text(task: &str) -> ProblemIr {
    task_common::compile_text("walk.loco", task.as_bytes(), None)
}

fn plan_walk(ir: &ProblemIr) -> TaskOutcome {
    let options = PlanOptions {
        task: "walk.loco".into(),
        ..PlanOptions::default()
    };
    plan_task(ir, &options, SearchControl::new()).expect("the task sets up")
}

/// The plan without its wall-clock figures.
fn timeless(p: &Plan) -> Plan {
    let mut p = p.clone();
    p.stats.planning_time_s = 0.0;
    p.stats.mean_extension_time_ms = 0.0;
    p
}

#[test]
fn locobot_walks_one_metre_through_search_and_ocp() {
    let ir = compile();
    let t = std::time::Instant::now();
    let out = plan_walk(&ir);
    eprintln!(
        "planned in {:?}: stop {:?}, {} extensions, {} solves ({} failed: {:?}), actions {:?}",
        t.elapsed(),
        out.stop,
        out.stats.extensions,
        out.stats.segment_solves,
        out.stats.failed_solves,
        out.stats.failures,
        out.actions
    );
    let plan = out
        .plan
        .clone()
        .unwrap_or_else(|| panic!("{:?}", out.failure));
    assert!(out.failure.is_none());
    assert!(plan.solved, "the plan ends in the goal and is consistent");
    plan.validate().expect("the plan validates");
    assert_eq!(Plan::from_json(&plan.to_json()).unwrap(), plan);
    assert_eq!(Plan::from_binary(&plan.to_binary()).unwrap(), plan);
    assert!(plan.segments.len() >= 2, "1 m takes more than one segment");
    assert!(plan.segments.iter().all(|s| s.action.end_effector == 0));

    // The motion: fixed rate, continuous across segments, ending in the goal at rest.
    let dt = 1.0 / plan.sample_rate;
    for w in plan.samples.windows(2) {
        assert!((w[1].t - w[0].t - dt).abs() < 1e-9);
        let step: f64 = (0..3)
            .map(|i| (w[1].base_position[i] - w[0].base_position[i]).abs())
            .fold(0.0, f64::max);
        assert!(
            step < 0.1,
            "the base does not jump: {step} m at t = {}",
            w[1].t
        );
    }
    let last = plan.samples.last().unwrap();
    assert!((last.t - plan.segments.last().unwrap().t1).abs() < 1e-9);
    let [x, y, _] = last.base_position;
    assert!(
        (0.9..=1.1).contains(&x) && (-0.1..=0.1).contains(&y),
        "ends at {x}, {y}"
    );
    for s in &plan.samples {
        assert!(
            (0.3..0.8).contains(&s.com[2]),
            "the CoM stays up: {} m at t = {}",
            s.com[2],
            s.t
        );
    }
    assert!(
        plan.samples
            .iter()
            .any(|s| s.end_effectors[0].contact == "none"),
        "the feet lift"
    );
    // Feet carrying force are on the (flat) ground: every stance sample within 1 mm of the
    // median stance height.
    let mut heights: Vec<f64> = plan
        .samples
        .iter()
        .flat_map(|s| s.end_effectors.iter())
        .filter(|e| e.contact == "ground")
        .map(|e| e.position[2])
        .collect();
    heights.sort_by(f64::total_cmp);
    let ground = heights[heights.len() / 2];
    let (lo, hi) = (heights[0], heights[heights.len() - 1]);
    assert!(
        ground - lo <= 1e-3 && hi - ground <= 1e-3,
        "stance feet on the ground at {ground} m: {lo}..{hi} m"
    );

    // Same seed, same plan, also on one thread instead of the global pool.
    let options = PlanOptions {
        task: "walk.loco".into(),
        threads: 1,
        ..PlanOptions::default()
    };
    let again = plan_task(&ir, &options, SearchControl::new())
        .unwrap()
        .plan
        .expect("solved again");
    assert_eq!(timeless(&again), timeless(&plan));
}

#[test]
fn every_segment_of_the_walk_is_physically_consistent() {
    let ir = compile();
    let solver = OcpModeSolver::new(&ir, Default::default()).unwrap();
    let model = solver.model();
    let out = {
        let options = PlanOptions {
            task: "walk.loco".into(),
            seed: Some(11),
            ..PlanOptions::default()
        };
        use locoman_compiler::RuleTable;
        use locoman_planner::search::{Planner, SearchProblem};
        use locoman_planner::task::{goal_region, reference_space, search_settings};
        let mut p = ir.data().planner.clone();
        p.seed = options.seed.unwrap();
        let table = RuleTable::build(ir.rules().clone());
        let problem = SearchProblem {
            rules: &table,
            start_contacts: ir.start_state(),
            start: solver.start().clone(),
            space: reference_space(&ir),
            goal: goal_region(&ir),
        };
        let planner = Planner::new(problem, &solver, search_settings(&p).unwrap()).unwrap();
        planner.run(SearchControl::new()).unwrap()
    };
    assert!(out.solved(), "{:?}", out.failure());
    let weight = model.mass() * locoman_planner::ocp::GRAVITY;
    for (i, edge) in out.path().iter().enumerate() {
        let seg = &edge.segment;
        let p = ocp_common::check_physics(model, &seg.structure, &seg.result);
        let (x0, x1) = (
            &seg.result.trajectory.x[0],
            seg.result.trajectory.x.last().unwrap(),
        );
        eprintln!(
            "segment {i}: x {:.3} → {:.3} (reference {:.3}), y {:.3} → {:.3}, {} SQP iterations; {p:?}",
            x0[6], x1[6], edge.reference.base[0], x0[7], x1[7], seg.result.iterations
        );
        ocp_common::assert_physical(model, seg.structure.dt, &p);
        ocp_common::assert_grounded(&p);
        assert!(p.max_swing_height >= 0.05, "swing feet lift off: {p:?}");
        // The feet carry the weight: over the segment the mean vertical stance force is the
        // weight (to the momentum change), and only stance feet push.
        let tr = &seg.result.trajectory;
        let lay = model.layout();
        let mut total = 0.0;
        for (k, u) in tr.u.iter().enumerate() {
            let mut fz = 0.0;
            for e in 0..lay.n_ee() {
                let f = u[lay.wrench(e) + 2];
                match seg.structure.phase(e, k).kind {
                    PhaseKind::Stance { .. } => fz += f,
                    _ => assert!(f.abs() < 1e-9, "no force off the ground"),
                }
            }
            total += fz;
        }
        let mean = total / tr.u.len() as f64;
        let dvz = tr.x.last().unwrap()[2] - tr.x[0][2];
        let expected = weight + model.mass() * dvz / seg.structure.horizon;
        assert!(
            (mean - expected).abs() <= 0.01 * weight,
            "segment {i}: mean stance force {mean} N, weight {weight} N"
        );
    }
}

#[test]
fn turning_across_the_cut_reaches_a_yaw_goal() {
    let ir = compile_text(TURN);
    let out = plan_walk(&ir);
    let plan = out.plan.unwrap_or_else(|| panic!("{:?}", out.failure));
    assert!(plan.solved);
    plan.validate().unwrap();
    let last = plan.samples.last().unwrap();
    let [_, _, z, w] = last.base_quaternion;
    // Roll and pitch stay small, so the yaw is 2·atan2(q_z, q_w).
    let yaw = (2.0 * z.atan2(w)).to_degrees();
    let yaw = (yaw + 180.0).rem_euclid(360.0) - 180.0;
    assert!((-150.0..=-120.0).contains(&yaw), "ends facing {yaw}°");
    let [x, y, _] = last.base_position;
    assert!(
        (-0.8..=-0.4).contains(&x) && (-0.6..=-0.2).contains(&y),
        "ends at {x}, {y}"
    );
}
