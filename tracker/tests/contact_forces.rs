//! The plant's contact-force read-out (`RobotPlant::contact_forces`, `friction_forces`) against
//! Newton: locobot balanced by the WBC on four feet, at rest, the ground reactions measured
//! from rapier's contact impulses must carry exactly the weight (vertical) and, under a steady
//! horizontal push on the base, the friction forces must cancel the push.

mod common;

use common::{FEET, locobot, standing_q};
use locoman_model::nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use locoman_model::{KinematicsData, RobotModel};
use locoman_tracker::plant::{PlantConfig, Push, RobotPlant};
use locoman_tracker::standing::ClosedLoop;
use locoman_tracker::wbc::{Contact, FrameReference, WbcConfig, WbcReference, WholeBodyController};

const RATE: f64 = 400.0;

fn setup(model: &RobotModel, push: Vector3<f64>) -> (ClosedLoop, WbcReference) {
    let q0 = standing_q(model);
    let mut plant = RobotPlant::new(
        model,
        &q0,
        PlantConfig {
            dt: 1.0 / RATE,
            contact_frames: FEET.iter().map(|s| s.to_string()).collect(),
            ..PlantConfig::default()
        },
    )
    .unwrap();
    plant.add_push(Push {
        force: push,
        start: 0.0,
        duration: 1e9,
    });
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
    let rot: Matrix3<f64> =
        *UnitQuaternion::from_quaternion(Quaternion::new(q0[6], q0[3], q0[4], q0[5]))
            .to_rotation_matrix()
            .matrix();
    let gripper = model.frame_id("gripper").unwrap();
    let reference = WbcReference {
        base: FrameReference::hold(
            controller.base_frame(),
            Vector3::new(q0[0], q0[1], q0[2]),
            Some(rot),
        ),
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
    let (nq, nv) = (model.nq(), model.nv());
    (ClosedLoop::new(plant, controller, nq, nv), reference)
}

/// Mean total ground reaction and friction over the last second of a 2 s run.
fn measure(push: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, f64) {
    let model = locobot();
    let (mut sim, reference) = setup(&model, push);
    let (mut total, mut friction, mut n) = (Vector3::zeros(), Vector3::zeros(), 0.0);
    for k in 0..(2.0 * RATE) as usize {
        sim.step(&reference).unwrap();
        if k as f64 >= RATE {
            total += sim.plant.contact_forces().iter().sum::<Vector3<f64>>();
            friction += sim.plant.friction_forces().iter().sum::<Vector3<f64>>();
            n += 1.0;
        }
    }
    eprintln!("base at the end: {:?}, v {:?}", &sim.q[..3], &sim.v[..3]);
    (total / n, friction / n, model.mass() * 9.81)
}

#[test]
fn feet_carry_the_weight_standing() {
    let (total, friction, weight) = measure(Vector3::zeros());
    eprintln!("standing: ground reaction {total:?}, friction {friction:?}, weight {weight:.2} N");
    assert!(
        (total.z - weight).abs() < 0.01 * weight,
        "vertical reaction {} N vs weight {weight} N",
        total.z
    );
    assert!(total.xy().norm() < 0.01 * weight, "{total:?}");
}

#[test]
fn friction_cancels_a_steady_push() {
    let push = Vector3::new(30.0, -20.0, 0.0);
    let (total, friction, weight) = measure(push);
    eprintln!("pushed by {push:?}: ground reaction {total:?}, friction {friction:?}");
    assert!(
        (friction.xy() + push.xy()).norm() < 0.05 * push.norm(),
        "friction {friction:?} does not cancel the push {push:?}"
    );
    assert!((total.xy() - friction.xy()).norm() < 1e-9);
    assert!((total.z - weight).abs() < 0.01 * weight, "{total:?}");
}
