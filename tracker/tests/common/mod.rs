//! Shared by the tracker tests: the locobot model, a standing configuration and the issue's
//! tracking figures.
#![allow(dead_code)]

use locoman_model::{KinematicsData, LoadOptions, RobotModel, load_urdf};
use locoman_tracker::log::TrackingLog;
use std::path::PathBuf;

pub const FEET: [&str; 4] = ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"];
pub const FOOT_RADIUS: f64 = 0.03;

pub fn locobot() -> RobotModel {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/robots/locobot/locobot.urdf");
    load_urdf(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The nominal stance: legs bent (HFE ±0.6, KFE ∓1.2), the arm folded, base height chosen so
/// the foot balls touch the ground.
pub fn standing_q(model: &RobotModel) -> Vec<f64> {
    let mut q = model.neutral();
    let set = |q: &mut Vec<f64>, name: &str, val: f64| {
        let k = model
            .joint_id(name)
            .unwrap_or_else(|| panic!("no joint {name}"));
        q[7 + k] = val;
    };
    for leg in ["LF", "RF"] {
        set(&mut q, &format!("{leg}_HFE"), 0.6);
        set(&mut q, &format!("{leg}_KFE"), -1.2);
    }
    for leg in ["LH", "RH"] {
        set(&mut q, &format!("{leg}_HFE"), -0.6);
        set(&mut q, &format!("{leg}_KFE"), 1.2);
    }
    set(&mut q, "arm_j2", -1.2);
    set(&mut q, "arm_j3", 2.0);
    set(&mut q, "arm_j5", -0.8);
    let mut kin = KinematicsData::new(model);
    model.forward_kinematics(&mut kin, &q);
    let lowest = FEET
        .iter()
        .map(|f| kin.frame_position(model.frame_id(f).unwrap()).z)
        .fold(f64::INFINITY, f64::min);
    q[2] = FOOT_RADIUS - lowest;
    q
}

/// Task success and the tracking figures the tracker issue asks of every executed plan: base
/// position RMS ≤ 3 cm, end-effector position RMS ≤ 2 cm.
pub fn assert_success_and_figures(log: &TrackingLog) {
    assert!(log.success, "{:?}", log.failure);
    assert!(
        log.errors.base_position_rms <= 0.03,
        "base RMS {}",
        log.errors.base_position_rms
    );
    assert!(
        log.errors.ee_position_rms_all <= 0.02,
        "EE RMS {}",
        log.errors.ee_position_rms_all
    );
}

struct Fs;

impl locoman_dsl::SourceLoader for Fs {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

/// `examples/<file>`, variant `variant`, compiled through the real dsl and compiler and
/// planned end to end by the planner's bilevel search with `seed`, without long-horizon
/// polishing (the searched segments chained: a complete, consistent plan in the same format),
/// on the plan's grid ([`on_plan_grid`]).
/// The time budget is generous: the search is deterministic for a seed as long as it does not
/// run out, and a loaded CI machine must not turn a plan into a time-out.
pub fn plan_example(
    file: &str,
    variant: &str,
    seed: u64,
) -> (locoman_compiler::ir::ProblemIr, locoman_planner::plan::Plan) {
    use locoman_planner::search::SearchControl;
    use locoman_planner::task::{PlanOptions, plan_task};
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .join("examples")
        .join(file);
    let path = path.to_string_lossy().into_owned();
    let doc = locoman_dsl::Document::load(&path, &Fs).expect("the example loads");
    let compiled = locoman_compiler::ir::compile_document(&doc, &Fs);
    assert!(!compiled.has_errors(), "{:#?}", compiled.diagnostics);
    let ir = on_plan_grid(
        compiled
            .variant(Some(variant))
            .and_then(|v| v.ir.clone())
            .unwrap_or_else(|| panic!("an IR for {file} variant {variant}")),
    );
    let options = PlanOptions {
        task: file.into(),
        seed: Some(seed),
        time_budget: Some(PLAN_BUDGET_S),
        skip_polish: true,
        ..PlanOptions::default()
    };
    let out = plan_task(&ir, &options, SearchControl::new()).expect("the task sets up");
    let plan = out
        .plan
        .unwrap_or_else(|| panic!("no plan for {file} {variant}: {:?}", out.failure));
    assert!(plan.solved, "the plan ends in the goal");
    (ir, plan)
}

/// `ir` searched on the plan's grid (`search_time_step = time_step`, 0.05 s): the tracked
/// plans are unpolished, and a plan's grid is `time_step` (polishing refines the search's
/// coarser grid onto it). The door and obstacle tests plan with it: the plans they were
/// written for were searched on 0.05 s (the trotting tasks' default is 0.07 s now, the
/// standing valve's 0.1 s).
pub fn on_plan_grid(ir: locoman_compiler::ir::ProblemIr) -> locoman_compiler::ir::ProblemIr {
    let mut data = ir.data().clone();
    data.planner.search_time_step = data.planner.time_step;
    locoman_compiler::ir::ProblemIr::from_data(data).expect("a valid IR")
}

/// The search's time budget in [`plan_example`], s.
pub const PLAN_BUDGET_S: f64 = 300.0;

/// The default tracking options with the compiled task's objects in the plant.
pub fn task_options(
    ir: &locoman_compiler::ir::ProblemIr,
) -> locoman_tracker::playback::TrackOptions {
    locoman_tracker::playback::TrackOptions {
        objects: locoman_tracker::task_objects::task_objects(ir.data())
            .expect("the task's objects are simulable"),
        ..locoman_tracker::playback::TrackOptions::default()
    }
}

/// The figures of a tracking run, for the tests' reports: task success (and why
/// not), base and end-effector position RMS and maximum, and each end effector's RMS.
pub fn figures(log: &TrackingLog) -> String {
    let e = &log.errors;
    format!(
        "success {} ({:?}); base RMS {:.4} m (max {:.4}), EE RMS {:.4} m (max {:.4}) per EE {:?}",
        log.success,
        log.failure,
        e.base_position_rms,
        e.base_position_max,
        e.ee_position_rms_all,
        e.ee_position_max,
        e.ee_position_rms
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
    )
}

/// Tracks the whole plan with `pushes` and the task's default options and prints it with
/// `report` (not asserted: the tests that call it assert the part of the plan that holds).
pub fn report_whole_plan(
    ir: &locoman_compiler::ir::ProblemIr,
    plan: &locoman_planner::plan::Plan,
    pushes: Vec<locoman_tracker::plant::Push>,
    name: &str,
    report: fn(&str, &TrackingLog),
) {
    let options = locoman_tracker::playback::TrackOptions {
        pushes,
        ..task_options(ir)
    };
    let log =
        locoman_tracker::playback::track(plan, ir.robot_model(), &options).expect("the plan runs");
    report(&format!("{name}, the whole plan (not asserted)"), &log);
}
