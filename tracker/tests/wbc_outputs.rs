//! One controller step checked against the model: its output satisfies the full equations of
//! motion with its contact forces, the stance constraints, torque limits and friction cones —
//! also when torque limits bind and the QP path (clarabel) is taken.

mod common;

use common::{FEET, locobot, standing_q};
use locoman_model::KinematicsData;
use locoman_model::dynamics::DynamicsData;
use locoman_model::nalgebra::{DVector, Matrix6xX, Quaternion, UnitQuaternion, Vector3};
use locoman_tracker::wbc::{
    Contact, FrameReference, WbcConfig, WbcError, WbcReference, WholeBodyController,
};

fn check(torque_scale: f64, expect_qp: bool) {
    let model = locobot();
    let q = standing_q(&model);
    let nv = model.nv();
    let nj = model.joints.len();
    let v: Vec<f64> = (0..nv).map(|i| 0.05 * ((i % 5) as f64 - 2.0)).collect();
    let mut kin = KinematicsData::new(&model);
    model.forward_kinematics(&mut kin, &q);
    let contacts: Vec<Contact> = FEET
        .iter()
        .map(|f| Contact {
            frame: model.frame_id(f).unwrap(),
            normal: Vector3::z(),
        })
        .collect();
    let config = WbcConfig {
        torque_scale,
        ..WbcConfig::default()
    };
    let mu = config.friction;
    let mut wbc = WholeBodyController::new(&model, contacts.clone(), config);
    let rot = *UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]))
        .to_rotation_matrix()
        .matrix();
    let g = model.frame_id("gripper").unwrap();
    let reference = WbcReference {
        base: FrameReference::hold(
            wbc.base_frame(),
            Vector3::new(q[0] + 0.01, q[1], q[2] - 0.02),
            Some(rot),
        ),
        frames: vec![FrameReference::hold(
            g,
            kin.frame_position(g) + Vector3::new(0.02, 0.0, 0.0),
            Some(*kin.frame_rotation(g)),
        )],
        joints: q[7..].to_vec(),
        joint_velocities: vec![0.0; nj],
        stance: vec![true; 4],
        forces: vec![Vector3::new(0.0, 0.0, model.mass() * 9.81 / 4.0); 4],
    };
    let cmd = wbc.step(&q, &v, &reference).unwrap().clone();
    assert_eq!(cmd.qp_solves > 0, expect_qp, "qp solves {}", cmd.qp_solves);

    // Full equations of motion: M v̇ + h = [0; τ] + Σ J_cᵀ f.
    let mut dynd = DynamicsData::new(&model);
    model.mass_matrix(&kin, &mut dynd);
    let h = model.nonlinear_effects(&kin, &mut dynd, &v).clone();
    let mut rhs = DVector::zeros(nv);
    for k in 0..nj {
        rhs[6 + k] = cmd.tau[k];
    }
    let mut jac = Matrix6xX::zeros(nv);
    model.compute_acceleration_bias(&kin, &mut dynd, &v);
    for (c, f) in contacts.iter().zip(&cmd.forces) {
        model.frame_jacobian(&kin, c.frame, &mut jac);
        rhs += jac.fixed_rows::<3>(0).transpose() * f;
        // Stance: the foot's acceleration brings its velocity to rest at the contact gain
        // (J v̇ + J̇ v = −k J v; zero acceleration for a foot at rest).
        let foot_v = jac.fixed_rows::<3>(0) * DVector::from_column_slice(&v);
        let acc = jac.fixed_rows::<3>(0) * &cmd.vdot
            + model.frame_acceleration_bias(&kin, &dynd, c.frame).0
            + foot_v * wbc.config.contact_velocity_gain;
        assert!(
            acc.norm() < 1e-6,
            "stance foot accelerates off the contact law by {}",
            acc.norm()
        );
        // Friction pyramid (inscribed) and normal-force bounds.
        assert!(f.z >= 5.0 - 1e-6, "normal force {} below f_min", f.z);
        let lim = mu / 2f64.sqrt() * f.z + 1e-6;
        assert!(
            f.x.abs() <= lim && f.y.abs() <= lim,
            "force {f:?} outside the cone"
        );
    }
    let eom = dynd.mass_matrix() * &cmd.vdot + &h - rhs;
    assert!(
        eom.amax() < 1e-6,
        "equations of motion violated by {}",
        eom.amax()
    );
    for (k, j) in model.joints.iter().enumerate() {
        let lim = j.limits.effort * torque_scale;
        assert!(
            cmd.tau[k].abs() <= lim * (1.0 + 1e-6) + 1e-6,
            "joint {} torque {} beyond {lim}",
            j.name,
            cmd.tau[k]
        );
    }
}

#[test]
fn output_is_dynamically_consistent_with_ample_torque() {
    check(1.0, true);
}

#[test]
fn output_respects_binding_torque_limits() {
    check(0.12, true);
}

#[test]
fn wrong_reference_sizes_are_errors() {
    let model = locobot();
    let q = standing_q(&model);
    let mut wbc = WholeBodyController::new(&model, Vec::new(), WbcConfig::default());
    let reference = WbcReference {
        base: FrameReference::hold(0, Vector3::zeros(), None),
        frames: Vec::new(),
        joints: vec![0.0; 3],
        joint_velocities: vec![0.0; model.joints.len()],
        stance: Vec::new(),
        forces: Vec::new(),
    };
    let err = wbc
        .step(&q, &vec![0.0; model.nv()], &reference)
        .unwrap_err();
    assert!(
        matches!(
            err,
            WbcError::Dimension {
                what: "reference joints",
                ..
            }
        ),
        "{err}"
    );
}
