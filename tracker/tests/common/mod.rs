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
