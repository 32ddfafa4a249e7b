//! The rapier plant: state read-out round trip, actuation by torque, contact forces.

mod common;

use common::{FEET, locobot, standing_q};
use locoman_model::KinematicsData;
use locoman_tracker::plant::{PlantConfig, PlantError, RobotPlant};

fn config() -> PlantConfig {
    PlantConfig {
        contact_frames: FEET.iter().map(|s| s.to_string()).collect(),
        ..PlantConfig::default()
    }
}

#[test]
fn state_round_trips_through_the_plant() {
    let model = locobot();
    let q0 = standing_q(&model);
    let mut plant = RobotPlant::new(&model, &q0, config()).unwrap();
    let mut q = vec![0.0; model.nq()];
    let mut v = vec![0.0; model.nv()];
    // Right after construction the plant is at q0, at rest.
    plant.state(&mut q, &mut v);
    for i in 0..model.nq() {
        assert!(
            (q[i] - q0[i]).abs() < 1e-9,
            "initial q[{i}] = {} vs {}",
            q[i],
            q0[i]
        );
    }
    assert!(v.iter().all(|x| x.abs() < 1e-9), "initial v = {v:?}");
    // A tilted base, moved joints and a non-zero velocity.
    let mut q1 = q0.clone();
    q1[2] += 0.3;
    let (s, c) = (0.2f64).sin_cos();
    q1[3..7].copy_from_slice(&[s * 0.6, s * 0.8, 0.0, c]);
    for k in 0..model.joints.len() {
        q1[7 + k] += 0.05 * (k as f64 - 8.0) / 8.0;
    }
    let v1: Vec<f64> = (0..model.nv())
        .map(|i| 0.1 * ((i * 7 % 11) as f64 - 5.0))
        .collect();
    plant.set_state(&q1, &v1).unwrap();
    plant.state(&mut q, &mut v);
    for i in 0..model.nq() {
        assert!(
            (q[i] - q1[i]).abs() < 1e-9,
            "q[{i}] = {} vs {}",
            q[i],
            q1[i]
        );
    }
    for i in 0..model.nv() {
        assert!(
            (v[i] - v1[i]).abs() < 1e-9,
            "v[{i}] = {} vs {}",
            v[i],
            v1[i]
        );
    }
    // The plant's body poses are the model's forward kinematics.
    let mut kin = KinematicsData::new(&model);
    model.forward_kinematics(&mut kin, &q1);
    for (b, body) in model.bodies.iter().enumerate() {
        let f = model.frame_id(&body.link).unwrap();
        let err = (plant.body_pose(b).translation.vector - kin.frame_position(f)).norm();
        assert!(err < 1e-9, "body {} off by {err}", body.link);
    }
}

#[test]
fn unactuated_robot_collapses_falls_freely_and_pd_holds_it() {
    let model = locobot();
    let q0 = standing_q(&model);
    let mut q = vec![0.0; model.nq()];
    let mut v = vec![0.0; model.nv()];
    let mut limp = RobotPlant::new(&model, &q0, config()).unwrap();
    for _ in 0..200 {
        limp.step();
    }
    limp.state(&mut q, &mut v);
    let drop_limp = q0[2] - q[2];
    assert!(
        drop_limp > 0.05,
        "a limp robot must sag, dropped {drop_limp}"
    );
    // Free fall check: lifted 1 m, it falls ½ g t² in 0.2 s, unaffected by its joints.
    let mut lifted = q0.clone();
    lifted[2] += 1.0;
    let mut fall = RobotPlant::new(&model, &lifted, config()).unwrap();
    for _ in 0..80 {
        fall.step();
    }
    fall.state(&mut q, &mut v);
    let t = fall.time();
    let expected = 0.5 * 9.81 * t * t;
    assert!(
        ((lifted[2] - q[2]) - expected).abs() < 0.01,
        "fell {} in {t} s, expected {expected}",
        lifted[2] - q[2]
    );
    // Joints held by PD sag much less.
    let mut held = RobotPlant::new(&model, &q0, config()).unwrap();
    let (mut fz_sum, mut n) = (0.0, 0);
    for step in 0..1200 {
        held.state(&mut q, &mut v);
        // A stand-in for a controller: joint PD around the start posture.
        let tau: Vec<f64> = (0..model.joints.len())
            .map(|k| 400.0 * (q0[7 + k] - q[7 + k]) - 10.0 * v[6 + k])
            .collect();
        held.set_joint_torques(&tau).unwrap();
        held.step();
        if step >= 1000 {
            fz_sum += held.contact_forces().iter().map(|f| f.z).sum::<f64>();
            n += 1;
        }
    }
    held.state(&mut q, &mut v);
    let drop_held = q0[2] - q[2];
    assert!(
        drop_held < drop_limp / 2.0,
        "PD-held dropped {drop_held}, limp {drop_limp}"
    );
    // At rest, the ground carries the weight.
    let fz = fz_sum / n as f64;
    assert!((held.engine_mass() - model.mass()).abs() < 1e-9);
    let weight = model.mass() * 9.81;
    assert!(
        (fz - weight).abs() < 0.02 * weight,
        "contact forces {fz} N vs weight {weight} N"
    );
}

#[test]
fn bad_inputs_are_errors() {
    let model = locobot();
    let q0 = standing_q(&model);
    let bad = PlantConfig {
        contact_frames: vec!["NO_SUCH_FOOT".into()],
        ..PlantConfig::default()
    };
    assert_eq!(
        RobotPlant::new(&model, &q0, bad).err(),
        Some(PlantError::UnknownFrame("NO_SUCH_FOOT".into()))
    );
    assert!(matches!(
        RobotPlant::new(&model, &q0[..5], config()),
        Err(PlantError::Dimension { .. })
    ));
    let mut plant = RobotPlant::new(&model, &q0, config()).unwrap();
    assert!(plant.set_joint_torques(&[1.0]).is_err());
    for bad in [
        PlantConfig {
            effort_scale: -0.5,
            ..config()
        },
        PlantConfig {
            contact_frequency: 0.0,
            ..config()
        },
    ] {
        assert!(matches!(
            RobotPlant::new(&model, &q0, bad),
            Err(PlantError::Setting(_))
        ));
    }
}

/// Actuator limits as a disturbance: the plant's drives saturate at `effort_scale` × the URDF
/// effort, whatever the controller asks.
#[test]
fn effort_scale_limits_the_applied_torques() {
    let model = locobot();
    let q0 = standing_q(&model);
    let mut plant = RobotPlant::new(
        &model,
        &q0,
        PlantConfig {
            effort_scale: 0.25,
            ..config()
        },
    )
    .unwrap();
    let nj = model.joints.len();
    let asked: Vec<f64> = (0..nj)
        .map(|k| if k % 2 == 0 { 500.0 } else { -500.0 })
        .collect();
    plant.set_joint_torques(&asked).unwrap();
    for (k, (&got, j)) in plant.joint_torques().iter().zip(&model.joints).enumerate() {
        let limit = 0.25 * j.limits.effort;
        assert!(
            (got.abs() - limit).abs() < 1e-12 && got.signum() == asked[k].signum(),
            "joint {}: {got} N·m applied, limit {limit}",
            j.name
        );
    }
}

/// Other robots of the conformance set (../shared/robots): the plant builds and reads its state
/// back for each, so nothing is specific to locobot. Mesh collision shapes are reported.
#[test]
fn other_robots_build_and_round_trip() {
    use locoman_model::{LoadOptions, load_urdf};
    let shared = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/robots");
    let erd = shared.join("example-robot-data/robots");
    for path in [
        erd.join("anymal_b_simple_description/robots/anymal-kinova.urdf"),
        erd.join("b1_description/urdf/b1-z1.urdf"),
    ] {
        assert!(path.is_file(), "{} not found", path.display());
        let options = LoadOptions {
            package_paths: vec![shared.clone()],
            ..Default::default()
        };
        let model = load_urdf(&path, &options).unwrap_or_else(|e| panic!("{e}"));
        let mut q0 = model.neutral();
        q0[2] = 1.0;
        let mut plant = RobotPlant::new(&model, &q0, PlantConfig::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut q1 = q0.clone();
        for (k, j) in model.joints.iter().enumerate() {
            let (lo, hi) = (j.limits.lower.max(-1.0), j.limits.upper.min(1.0));
            q1[7 + k] = lo + (hi - lo) * ((k * 37 % 17) as f64 / 17.0);
        }
        let v1: Vec<f64> = (0..model.nv())
            .map(|i| 0.1 * ((i * 5 % 7) as f64 - 3.0))
            .collect();
        plant.set_state(&q1, &v1).unwrap();
        let mut q = vec![0.0; model.nq()];
        let mut v = vec![0.0; model.nv()];
        plant.state(&mut q, &mut v);
        let eq = q
            .iter()
            .zip(&q1)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let ev = v
            .iter()
            .zip(&v1)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!(
            "{}: {} joints, skipped shapes {:?}; round-trip error q {eq:.1e}, v {ev:.1e}",
            model.name,
            model.joints.len(),
            plant.skipped_shapes.len()
        );
        assert!(
            eq < 1e-9 && ev < 1e-9,
            "{}: q error {eq}, v error {ev}",
            model.name
        );
        for _ in 0..40 {
            plant.step();
        }
        plant.state(&mut q, &mut v);
        assert!(q.iter().chain(&v).all(|x| x.is_finite()));
    }
}
