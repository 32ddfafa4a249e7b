//! Conformance of rigid-body dynamics with Pinocchio 4.0.0 (PyPI `pin`): the mass matrix (CRBA),
//! inverse dynamics (RNEA), nonlinear effects, generalised gravity and the frame acceleration bias
//! `J̇ v` over 100 seeded random (q, v, a) per robot, maximum error ≤ 1e-9 relative to each
//! quantity's magnitude.
//!
//! Uses the same virtual environment as `pinocchio_conformance.rs` (`target/peer-venv`), building
//! it on first use; fails — never skips — when that is impossible.

mod common;
mod peer;

use common::{Rng, random_q, random_v, robots};
use locoman_model::dynamics::DynamicsData;
use locoman_model::{KinematicsData, RobotModel};
use peer::{flat, python, rel_err, run, target_dir};
use serde_json::{Value, json};
use std::process::Command;

const SAMPLES: usize = 100;
const TOL: f64 = 1e-9;

fn check_robot(name: &str, seed: u64) {
    let (_, urdf) = robots().into_iter().find(|(n, _)| *n == name).unwrap();
    assert!(
        urdf.is_file(),
        "robot {name}: URDF {} not found",
        urdf.display()
    );
    let model: RobotModel = common::load(&urdf);
    let mut rng = Rng::new(seed);
    let samples: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..SAMPLES)
        .map(|_| {
            let q = random_q(&model, &mut rng);
            let v = random_v(&model, &mut rng);
            let a: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-10.0, 10.0)).collect();
            (q, v, a)
        })
        .collect();
    let frames: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
    let dir = target_dir().join("peer-conformance");
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join(format!("{name}-dyn-in.json"));
    let output = dir.join(format!("{name}-dyn-out.json"));
    let request = json!({
        "urdf": urdf.canonicalize().unwrap(),
        "joints": model.joint_names().collect::<Vec<_>>(),
        "frames": frames,
        "samples": samples.iter().map(|(q, v, a)| json!({"q": q, "v": v, "a": a})).collect::<Vec<_>>(),
    });
    std::fs::write(&input, serde_json::to_vec(&request).unwrap()).unwrap();
    let script = common::workspace().join("tools/peer/pinocchio_dynamics.py");
    run(Command::new(python()).arg(&script).arg(&input).arg(&output))
        .unwrap_or_else(|e| panic!("{e}"));
    let reference: Value = serde_json::from_slice(&std::fs::read(&output).unwrap()).unwrap();
    let results = reference["results"].as_array().unwrap();
    assert_eq!(results.len(), SAMPLES);

    let nv = model.nv();
    let mut kin = KinematicsData::new(&model);
    let mut dynd = DynamicsData::new(&model);
    let mut worst = [0.0f64; 5];
    let labels = ["M", "rnea", "nle", "gravity", "J̇v"];
    for ((q, v, a), res) in samples.iter().zip(results) {
        model.forward_kinematics(&mut kin, q);
        model.mass_matrix(&kin, &mut dynd);
        let m = dynd.mass_matrix();
        let m_rm: Vec<f64> = (0..nv * nv).map(|k| m[(k / nv, k % nv)]).collect();
        let mut errs = [0.0; 5];
        errs[0] = rel_err(&m_rm, &flat(&res["M"]));
        errs[1] = rel_err(
            model.inverse_dynamics(&kin, &mut dynd, v, a).as_slice(),
            &flat(&res["tau"]),
        );
        errs[2] = rel_err(
            model.nonlinear_effects(&kin, &mut dynd, v).as_slice(),
            &flat(&res["nle"]),
        );
        errs[3] = rel_err(
            model.gravity_forces(&kin, &mut dynd).as_slice(),
            &flat(&res["g"]),
        );
        model.compute_acceleration_bias(&kin, &mut dynd, v);
        for (fid, fname) in frames.iter().enumerate() {
            let (lin, ang) = model.frame_acceleration_bias(&kin, &dynd, fid);
            let ours = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
            errs[4] = errs[4].max(rel_err(&ours, &flat(&res["bias"][*fname])));
        }
        for k in 0..5 {
            assert!(
                errs[k] <= TOL,
                "{name}: {} error {:e} at q = {q:?}, v = {v:?}, a = {a:?}",
                labels[k],
                errs[k]
            );
            worst[k] = worst[k].max(errs[k]);
        }
    }
    eprintln!(
        "{name}: {SAMPLES} samples; worst relative errors: M {:.1e}, rnea {:.1e}, nle {:.1e}, gravity {:.1e}, J̇v {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
}

#[test]
fn locobot_dynamics_match_pinocchio() {
    check_robot("locobot", 11);
}

#[test]
fn anymal_b_with_kinova_arm_dynamics_match_pinocchio() {
    check_robot("anymal_kinova", 12);
}

#[test]
fn b1_with_z1_arm_dynamics_match_pinocchio() {
    check_robot("b1_z1", 13);
}

#[test]
fn mixed_joint_kinds_dynamics_match_pinocchio() {
    check_robot("mixed_joints", 14);
}
