//! A walk plan executed in the plant: `tests/fixtures/walk.loco` (locobot trots 1 m) is
//! compiled and planned through the real dsl, compiler and planner, then tracked to its end
//! (plus the 0.5 s hold) by the WBC in the rapier plant at 400 Hz, with and without pushes on
//! the base. Checks the
//! issue's figures (base RMS ≤ 3 cm, end-effector RMS ≤ 2 cm), task success, the log's shape
//! and its JSON round trip, and that the measured ground reactions carry the robot.

mod common;

use locoman_compiler::ir::{ProblemIr, compile_document};
use locoman_dsl::{Document, SourceLoader};
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_planner::search::SearchControl;
use locoman_planner::task::{PlanOptions, plan_task};
use locoman_tracker::log::TrackingLog;
use locoman_tracker::mpc::MpcConfig;
use locoman_tracker::plant::Push;
use locoman_tracker::playback::{FootholdFeedback, TrackOptions, track};
use std::path::PathBuf;
use std::sync::OnceLock;

struct Fs;

impl SourceLoader for Fs {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

fn compile() -> ProblemIr {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/walk.loco");
    let path = path.to_string_lossy().into_owned();
    let doc = Document::load(&path, &Fs).expect("the fixture loads");
    let c = compile_document(&doc, &Fs);
    assert!(!c.has_errors(), "{:#?}", c.diagnostics);
    c.variant(None).and_then(|v| v.ir.clone()).expect("an IR")
}

/// The walk plan and the IR it came from, planned once per test binary.
fn walk() -> &'static (ProblemIr, Plan) {
    static WALK: OnceLock<(ProblemIr, Plan)> = OnceLock::new();
    WALK.get_or_init(|| {
        let ir = compile();
        let options = PlanOptions {
            task: "walk.loco".into(),
            ..PlanOptions::default()
        };
        let out = plan_task(&ir, &options, SearchControl::new()).expect("the task sets up");
        let plan = out.plan.unwrap_or_else(|| panic!("{:?}", out.failure));
        assert!(plan.solved);
        (ir, plan)
    })
}

/// The whole plan, then the final reference held for 0.5 s.
fn whole() -> TrackOptions {
    TrackOptions::default()
}

fn report(name: &str, log: &TrackingLog) {
    let e = &log.errors;
    eprintln!(
        "{name}: success {} ({:?}); base RMS {:.4} m (max {:.4}), orientation RMS {:.4} rad, \
         EE RMS {:.4} m (max {:.4}, 3-D incl. stance heights {:.4}) per EE {:?}, joint RMS \
         {:.4} rad, final base error {:.4} m, {} QP solves ({} stalled) over {:.2} s",
        log.success,
        log.failure,
        e.base_position_rms,
        e.base_position_max,
        e.base_orientation_rms,
        e.ee_position_rms_all,
        e.ee_position_max,
        e.ee_position_rms_raw,
        e.ee_position_rms
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>(),
        e.joint_rms,
        e.final_base_error,
        log.qp_solves,
        log.qp_fallbacks,
        log.duration
    );
}

fn check_figures(log: &TrackingLog) {
    common::assert_success_and_figures(log);
}

#[test]
fn walk_plan_is_tracked_in_the_plant() {
    let (ir, plan) = walk();
    let model = ir.robot_model();
    let t = std::time::Instant::now();
    let log = track(plan, model, &whole()).expect("the plan runs");
    let wall = t.elapsed().as_secs_f64();
    report("walk", &log);
    eprintln!(
        "simulated {:.2} s in {wall:.2} s wall ({:.2}× real time)",
        log.duration,
        log.duration / wall
    );
    check_figures(&log);

    // The log: shape, duration, round trip.
    let duration = plan.samples.last().unwrap().t + 0.5;
    assert!((log.duration - duration).abs() < 1e-6, "{} s", log.duration);
    assert_eq!(log.samples.len(), (duration * 100.0).round() as usize + 1);
    for s in &log.samples {
        assert_eq!(s.joints.len(), model.joints.len());
        assert_eq!(s.ee_positions.len(), plan.robot.end_effectors.len());
        assert_eq!(s.forces.len(), plan.robot.end_effectors.len());
    }
    assert_eq!(TrackingLog::from_json(&log.to_json()).unwrap(), log);

    // The measured ground reactions (normal + friction, read out of rapier) carry the weight
    // on average, with friction forces present while trotting.
    let weight = model.mass() * 9.81;
    let n = log.samples.len() as f64;
    let mean: Vector3<f64> = log
        .samples
        .iter()
        .map(|s| {
            s.forces
                .iter()
                .map(|f| Vector3::from(*f))
                .sum::<Vector3<f64>>()
        })
        .sum::<Vector3<f64>>()
        / n;
    eprintln!("mean ground reaction {mean:?}, weight {weight:.1} N");
    assert!((mean.z - weight).abs() < 0.1 * weight, "{mean:?}");
    let friction_peak = log
        .samples
        .iter()
        .flat_map(|s| s.friction_forces.iter())
        .map(|f| Vector3::from(*f).norm())
        .fold(0.0, f64::max);
    assert!(friction_peak > 1.0, "friction forces are read out");
    // Same plan and options, same log.
    assert_eq!(track(plan, model, &whole()).unwrap(), log);
}

#[test]
fn walk_plan_survives_a_50_newton_push() {
    let (ir, plan) = walk();
    let options = TrackOptions {
        pushes: vec![Push {
            force: Vector3::new(50.0, 0.0, 0.0),
            start: 1.0,
            duration: 0.2,
        }],
        ..TrackOptions::default()
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report("walk + 50 N forward push", &log);
    check_figures(&log);
    assert_eq!(log.pushes.len(), 1);
}

/// A lateral push during diagonal support is harder than a forward one (the base can only be
/// moved sideways through the two stance feet's line). On the walk of 2026-12-17, 20 N × 0.2 s
/// is recovered within the figures and 25 N falls (docs/tracker.md has the sweep); the test
/// pushes 15 N so that it checks recovery with some margin against plan changes.
#[test]
fn walk_plan_survives_a_15_newton_lateral_push() {
    let (ir, plan) = walk();
    let options = TrackOptions {
        pushes: vec![Push {
            force: Vector3::new(0.0, 15.0, 0.0),
            start: 1.0,
            duration: 0.2,
        }],
        ..whole()
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report("walk + 15 N lateral push", &log);
    check_figures(&log);
}

/// The 50 N × 0.2 s lateral push within the figures: the MPC layer plus foothold
/// feedback with gains (k_p 0.5, k_v 0.1 s) that move the footholds enough to catch the push
/// and little enough to keep the feet near the plan's. Measured 2026-12-18 on this test's
/// plan: +50 N base RMS 29.2 mm, EE RMS 18.3 mm (a thin margin: neighbouring gains land at
/// 20.3–21 mm EE RMS); −50 N 17.2 / 12.3 mm. The same gains without the MPC give 68 / 43 mm
/// and the default foothold gains with the MPC 24 / 32 mm (docs/tracker.md, "Pushes").
#[test]
fn walk_plan_survives_a_50_newton_lateral_push_with_mpc_and_footholds() {
    let (ir, plan) = walk();
    for fy in [50.0, -50.0] {
        let options = TrackOptions {
            pushes: vec![Push {
                force: Vector3::new(0.0, fy, 0.0),
                start: 1.0,
                duration: 0.2,
            }],
            mpc: Some(MpcConfig::default()),
            footholds: Some(FootholdFeedback {
                position_gain: 0.5,
                velocity_gain: 0.1,
                ..FootholdFeedback::default()
            }),
            ..whole()
        };
        let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
        report(
            &format!("walk + {fy} N lateral push, MPC + footholds"),
            &log,
        );
        check_figures(&log);
    }
}

/// The two-layer controller: the centroidal MPC (1 s horizon, 0.015 s stages, friction cones,
/// the plan's schedule) at 100 Hz supplies the WBC's contact-force references and corrects its
/// base acceleration feed-forward.
#[test]
fn walk_plan_is_tracked_with_the_mpc_layer() {
    let (ir, plan) = walk();
    let options = TrackOptions {
        mpc: Some(MpcConfig::default()),
        ..whole()
    };
    let log = track(plan, ir.robot_model(), &options).expect("the plan runs");
    report("walk with MPC", &log);
    check_figures(&log);
    assert_eq!(log.mpc_solves, (log.duration * 100.0).round() as usize);
    // The hold after the plan is at rest for the MPC too: the walk plan ends moving, and
    // while the held reference kept its final momentum the MPC pushed the robot on, 22 mm
    // past the final pose (measured 2.0 mm since; 0.1 mm without the MPC).
    assert!(
        log.errors.final_base_error < 0.01,
        "final base error {}",
        log.errors.final_base_error
    );
}
