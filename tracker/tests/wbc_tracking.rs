//! The whole-body controller tracking moving references in the rapier plant at 400 Hz: the base
//! bobs 3 cm up and down while the gripper draws a 5 cm circle (both at 0.5 Hz), all four feet
//! in stance. Base and gripper RMS tracking errors are measured and bounded well inside the
//! issue's 3 cm / 2 cm.

mod common;

use common::{FEET, locobot, standing_q};
use locoman_model::KinematicsData;
use locoman_model::nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use locoman_tracker::plant::{PlantConfig, RobotPlant};
use locoman_tracker::standing::ClosedLoop;
use locoman_tracker::wbc::{Contact, FrameReference, WbcConfig, WbcReference, WholeBodyController};
use std::f64::consts::TAU;

#[test]
fn tracks_a_bobbing_base_and_a_gripper_circle() {
    let rate = 400.0;
    let model = locobot();
    let q0 = standing_q(&model);
    let plant = RobotPlant::new(
        &model,
        &q0,
        PlantConfig {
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
    let controller = WholeBodyController::new(&model, contacts, WbcConfig::default());
    let base = controller.base_frame();
    let mut sim = ClosedLoop::new(plant, controller, model.nq(), model.nv());
    let mut kin = KinematicsData::new(&model);
    model.forward_kinematics(&mut kin, &q0);
    let gripper = model.frame_id("gripper").unwrap();
    let g0 = *kin.frame_position(gripper);
    let rg = *kin.frame_rotation(gripper);
    let rot: Matrix3<f64> =
        *UnitQuaternion::from_quaternion(Quaternion::new(q0[6], q0[3], q0[4], q0[5]))
            .to_rotation_matrix()
            .matrix();
    let p0 = Vector3::new(q0[0], q0[1], q0[2]);
    let w = TAU * 0.5;
    let (amp_b, amp_g) = (0.03, 0.05);
    let mut reference = WbcReference {
        base: FrameReference::hold(base, p0, Some(rot)),
        frames: vec![FrameReference::hold(gripper, g0, Some(rg))],
        joints: q0[7..].to_vec(),
        joint_velocities: vec![0.0; model.joints.len()],
        stance: vec![true; 4],
        forces: vec![Vector3::new(0.0, 0.0, model.mass() * 9.81 / 4.0); 4],
    };
    let (mut se_base, mut se_grip, mut n) = (0.0, 0.0, 0);
    let steps = (4.0 * rate) as usize;
    for i in 0..steps {
        let t = i as f64 / rate;
        // Smooth start: the motion ramps in over the first second.
        let ramp = (t.min(1.0) * std::f64::consts::PI / 2.0).sin().powi(2);
        let (s, c) = (w * t).sin_cos();
        let b = &mut reference.base;
        b.position = p0 + Vector3::z() * (amp_b * ramp * (1.0 - c));
        b.linear_velocity = Vector3::z() * (amp_b * ramp * w * s);
        b.linear_acceleration = Vector3::z() * (amp_b * ramp * w * w * c);
        let g = &mut reference.frames[0];
        g.position = g0 + Vector3::new(0.0, s, 1.0 - c) * (amp_g * ramp);
        g.linear_velocity = Vector3::new(0.0, c, s) * (amp_g * ramp * w);
        g.linear_acceleration = Vector3::new(0.0, -s, c) * (amp_g * ramp * w * w);
        sim.step(&reference).unwrap();
        if t >= 1.0 {
            model.forward_kinematics(&mut kin, &sim.q);
            let t_next = t + 1.0 / rate;
            let (s, c) = (w * t_next).sin_cos();
            let want_b = p0 + Vector3::z() * (amp_b * (1.0 - c));
            let want_g = g0 + Vector3::new(0.0, s, 1.0 - c) * amp_g;
            se_base += (Vector3::new(sim.q[0], sim.q[1], sim.q[2]) - want_b).norm_squared();
            se_grip += (kin.frame_position(gripper) - want_g).norm_squared();
            n += 1;
        }
    }
    let rms_base = (se_base / n as f64).sqrt();
    let rms_grip = (se_grip / n as f64).sqrt();
    eprintln!("tracking over 3 s: base RMS {rms_base:.2e} m, gripper RMS {rms_grip:.2e} m");
    assert!(rms_base < 0.005, "base RMS error {rms_base} m");
    assert!(rms_grip < 0.005, "gripper RMS error {rms_grip} m");
}
