mod common;
use common::*;
use locoman_model::nalgebra::{Quaternion, UnitQuaternion, Vector3};
use locoman_model::KinematicsData;
use locoman_tracker::wbc::*;
#[test]
fn prof() {
    let model = locobot();
    let q = standing_q(&model);
    let mut kin = KinematicsData::new(&model);
    model.forward_kinematics(&mut kin, &q);
    let contacts = FEET.iter().map(|f| Contact { frame: model.frame_id(f).unwrap(), normal: Vector3::z() }).collect();
    let mut wbc = WholeBodyController::new(&model, contacts, WbcConfig::default());
    let rot = *UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5])).to_rotation_matrix().matrix();
    let g = model.frame_id("gripper").unwrap();
    let reference = WbcReference {
        base: FrameReference::hold(wbc.base_frame(), Vector3::new(q[0] + 0.01, q[1], q[2] - 0.02), Some(rot)),
        frames: vec![FrameReference::hold(g, kin.frame_position(g) + Vector3::new(0.02, 0.0, 0.0), Some(*kin.frame_rotation(g)))],
        joints: q[7..].to_vec(),
        joint_velocities: vec![0.0; model.joints.len()],
        stance: vec![true; 4],
        forces: vec![Vector3::new(0.0, 0.0, model.mass() * 9.81 / 4.0); 4],
    };
    let v: Vec<f64> = (0..model.nv()).map(|i| 0.05 * ((i % 5) as f64 - 2.0)).collect();
    for _ in 0..3 {
        let t = std::time::Instant::now();
        let c = wbc.step(&q, &v, &reference).unwrap();
        eprintln!("step {:?} qp {} forces {:?}", t.elapsed(), c.qp_solves, c.forces);
    }
}
