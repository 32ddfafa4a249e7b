//! Shared fixtures of the OCP tests: the locobot model and a nominal standing posture.
#![allow(dead_code)]

use std::path::PathBuf;

use locoman_model::{load_urdf, LoadOptions};
use locoman_planner::ocp::{CentroidalModel, ContactKind};
use nalgebra::{DVector, Vector3};

pub const FEET: [&str; 4] = ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"];

pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// locobot with its four feet (point contacts) and the gripper (wrench contact).
pub fn locobot() -> CentroidalModel {
    let path = workspace().join("examples/robots/locobot/locobot.urdf");
    let robot = load_urdf(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut ees: Vec<(&str, ContactKind)> = FEET.iter().map(|f| (*f, ContactKind::Point)).collect();
    ees.push(("gripper", ContactKind::Wrench));
    CentroidalModel::new(robot, &ees).unwrap()
}

/// Nominal joint posture: legs bent (knee = −2·hip so feet sit under the hips), arm folded.
pub fn nominal_joints(model: &CentroidalModel) -> Vec<f64> {
    let robot = model.robot();
    robot
        .joints
        .iter()
        .map(|j| {
            let n = j.name.as_str();
            let front = n.starts_with("LF") || n.starts_with("RF");
            match () {
                _ if n.ends_with("HAA") => 0.0,
                _ if n.ends_with("HFE") => if front { 0.6 } else { -0.6 },
                _ if n.ends_with("KFE") => if front { -1.2 } else { 1.2 },
                _ if n == "arm_j2" => -0.3,
                _ if n == "arm_j3" => 2.4,
                _ if n == "arm_j5" => -0.5,
                _ => 0.0,
            }
        })
        .collect()
}

/// A random-ish but deterministic state and input near the nominal posture, with motion.
pub fn generic_point(model: &CentroidalModel) -> (DVector<f64>, DVector<f64>) {
    let lay = model.layout();
    let qj: Vec<f64> = nominal_joints(model).iter().enumerate().map(|(i, q)| q + 0.1 * ((i as f64) * 1.7).sin()).collect();
    let mut x = model.state_at_rest(Vector3::new(0.3, -0.2, 0.5), Vector3::new(0.4, 0.1, -0.15), &qj).unwrap();
    for i in 0..6 {
        x[i] = 0.2 * ((i as f64) * 0.9 + 0.3).cos();
    }
    let mut u = DVector::zeros(lay.nu());
    for i in 0..lay.nu() {
        u[i] = 40.0 * ((i as f64) * 1.3 + 0.2).sin();
    }
    let o = lay.joint_velocities();
    for j in 0..lay.nj {
        u[o + j] = 0.8 * ((j as f64) * 2.1).cos();
    }
    (x, u)
}
