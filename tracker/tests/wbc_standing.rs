//! The whole-body controller balancing locobot in the rapier plant at 400 Hz: quiet standing for
//! 5 s, and recovery from a 50 N, 0.2 s push on the base.

mod common;

use common::{FEET, locobot, standing_q};
use locoman_model::nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use locoman_model::{KinematicsData, RobotModel};
use locoman_tracker::plant::{PlantConfig, Push, RobotPlant};
use locoman_tracker::standing::ClosedLoop;
use locoman_tracker::wbc::{Contact, FrameReference, WbcConfig, WbcReference, WholeBodyController};

const RATE: f64 = 400.0;

fn setup(model: &RobotModel) -> (ClosedLoop, WbcReference, Vec<f64>) {
    let q0 = standing_q(model);
    let plant = RobotPlant::new(
        model,
        &q0,
        PlantConfig {
            dt: 1.0 / RATE,
            contact_frames: FEET.iter().map(|s| s.to_string()).collect(),
            ..PlantConfig::default()
        },
    )
    .unwrap();
    let contacts = FEET
        .iter()
        .map(|f| Contact {
            frame: model.frame_id(f).unwrap(),
            normal: Vector3::z(),
        })
        .collect();
    let controller = WholeBodyController::new(
        model,
        contacts,
        WbcConfig {
            dt: 1.0 / RATE,
            ..WbcConfig::default()
        },
    );
    let mut kin = KinematicsData::new(model);
    model.forward_kinematics(&mut kin, &q0);
    let base = controller.base_frame();
    let rot: Matrix3<f64> =
        *UnitQuaternion::from_quaternion(Quaternion::new(q0[6], q0[3], q0[4], q0[5]))
            .to_rotation_matrix()
            .matrix();
    let gripper = model.frame_id("gripper").unwrap();
    let reference = WbcReference {
        base: FrameReference::hold(base, Vector3::new(q0[0], q0[1], q0[2]), Some(rot)),
        frames: vec![FrameReference::hold(
            gripper,
            *kin.frame_position(gripper),
            Some(*kin.frame_rotation(gripper)),
        )],
        joints: q0[7..].to_vec(),
        joint_velocities: vec![0.0; model.joints.len()],
        stance: vec![true; 4],
        forces: vec![Vector3::new(0.0, 0.0, model.mass() * 9.81 / 4.0); 4],
    };
    let nq = model.nq();
    let nv = model.nv();
    (ClosedLoop::new(plant, controller, nq, nv), reference, q0)
}

#[test]
fn stands_still_for_five_seconds() {
    let model = locobot();
    let (mut sim, reference, q0) = setup(&model);
    let mut worst = 0.0f64;
    let mut worst_xy = 0.0f64;
    for _ in 0..(5.0 * RATE) as usize {
        sim.step(&reference).unwrap();
        worst = worst.max((sim.q[2] - q0[2]).abs());
        worst_xy = worst_xy.max(((sim.q[0] - q0[0]).powi(2) + (sim.q[1] - q0[1]).powi(2)).sqrt());
    }
    eprintln!(
        "standing 5 s: peak height deviation {worst:.2e} m, peak horizontal {worst_xy:.2e} m"
    );
    assert!(worst < 0.01, "base height deviated by {worst} m");
    assert!(worst_xy < 0.01, "base drifted horizontally by {worst_xy} m");
}

#[test]
fn recovers_from_a_50_newton_push() {
    let model = locobot();
    let (mut sim, reference, q0) = setup(&model);
    sim.plant.add_push(Push {
        force: Vector3::new(50.0, 0.0, 0.0),
        start: 1.0,
        duration: 0.2,
    });
    let mut peak = 0.0f64;
    let mut final_dev = 0.0;
    for _ in 0..(4.0 * RATE) as usize {
        sim.step(&reference).unwrap();
        let dev =
            ((sim.q[0] - q0[0]).powi(2) + (sim.q[1] - q0[1]).powi(2) + (sim.q[2] - q0[2]).powi(2))
                .sqrt();
        peak = peak.max(dev);
        final_dev = dev;
    }
    eprintln!("50 N × 0.2 s push: peak base deviation {peak:.4} m, after 3 s {final_dev:.4} m");
    assert!(peak > 1e-3, "the push must move the base (peak {peak})");
    assert!(peak < 0.10, "peak deviation {peak} m");
    assert!(
        final_dev < 0.01,
        "the base did not return: {final_dev} m off after 3 s"
    );
}
