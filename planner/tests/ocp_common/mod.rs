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

use locoman_planner::ocp::{
    Derivatives, OcpStructure, PeriodicGait, Phase, PhaseKind, Scheme, Se2, SwingProfile, Weights,
};

pub const MU: f64 = 0.6;

/// The standing state: nominal posture with the feet on the ground at z = 0, zero momentum.
pub fn standing_state(model: &CentroidalModel) -> DVector<f64> {
    let qj = nominal_joints(model);
    let x = model.state_at_rest(Vector3::zeros(), Vector3::zeros(), &qj).unwrap();
    let mut ws = model.workspace();
    let mut ev = model.node_eval();
    let u = DVector::zeros(model.layout().nu());
    model.evaluate(&mut ws, x.as_slice(), u.as_slice(), Derivatives::None, &mut ev).unwrap();
    let lowest = (0..4).map(|e| ev.ee_pos[e].z).fold(f64::INFINITY, f64::min);
    model.state_at_rest(Vector3::new(0.0, 0.0, -lowest), Vector3::zeros(), &qj).unwrap()
}

/// A segment structure: feet follow `feet` phases, the arm is free; target `target`.
pub fn structure(model: &CentroidalModel, horizon: f64, dt: f64, feet: Vec<Vec<Phase>>, target: Se2) -> OcpStructure {
    let x0 = standing_state(model);
    let mut contacts = feet;
    contacts.push(vec![Phase { t0: 0.0, t1: horizon, kind: PhaseKind::Free }]);
    OcpStructure {
        horizon,
        dt,
        scheme: Scheme::Rk2,
        contacts,
        weights: Weights::default(),
        nominal_joints: nominal_joints(model),
        nominal_height: x0[8],
        target,
        swing: SwingProfile::default(),
        swing_gain: 10.0,
        joint_limits: true,
    }
}

/// All four feet in stance over the horizon.
pub fn standing_structure(model: &CentroidalModel, horizon: f64, dt: f64) -> OcpStructure {
    let stance = vec![Phase { t0: 0.0, t1: horizon, kind: PhaseKind::Stance { ground_height: 0.0, mu: MU } }];
    structure(model, horizon, dt, vec![stance; 4], Se2::default())
}

/// A trot (period 0.7 s: LF+RH swing, then RF+LH) starting at `t_start`, towards `target`.
pub fn trot_structure(model: &CentroidalModel, horizon: f64, dt: f64, t_start: f64, target: Se2) -> OcpStructure {
    let gait = PeriodicGait::trot(0.7);
    let feet = (0..4).map(|f| gait.phases(f, t_start, horizon, 0.0, MU)).collect();
    structure(model, horizon, dt, feet, target)
}
