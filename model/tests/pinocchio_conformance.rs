//! Conformance with Pinocchio 4.0.0 (PyPI `pin`): frame placements, LOCAL_WORLD_ALIGNED frame
//! Jacobians, CoM, total mass and the centroidal momentum matrix over 100 seeded random
//! configurations per robot, maximum error ≤ 1e-9 relative to each quantity's magnitude.
//!
//! The test builds its own virtual environment under the target directory (`peer-venv`) on first
//! use and fails — never skips — when that is impossible.

mod common;
mod peer;

use common::{Rng, random_q, robots};
use locoman_model::{KinematicsData, RobotModel};
use nalgebra::Matrix6xX;
use peer::{flat, python, rel_err, run, target_dir};
use serde_json::{Value, json};
use std::process::Command;

const CONFIGS: usize = 100;
const TOL: f64 = 1e-9;

fn row_major(m: &Matrix6xX<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(m.len());
    for r in 0..6 {
        for c in 0..m.ncols() {
            out.push(m[(r, c)]);
        }
    }
    out
}

fn check_robot(name: &str, seed: u64) {
    let (_, urdf) = robots().into_iter().find(|(n, _)| *n == name).unwrap();
    assert!(
        urdf.is_file(),
        "robot {name}: URDF {} not found (is ../shared beside the repository?)",
        urdf.display()
    );
    let model: RobotModel = common::load(&urdf);
    let mut rng = Rng::new(seed);
    let configs: Vec<Vec<f64>> = (0..CONFIGS).map(|_| random_q(&model, &mut rng)).collect();
    let frames: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
    let dir = target_dir().join("peer-conformance");
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join(format!("{name}-in.json"));
    let output = dir.join(format!("{name}-out.json"));
    let request = json!({
        "urdf": urdf.canonicalize().unwrap(),
        "joints": model.joint_names().collect::<Vec<_>>(),
        "frames": frames,
        "configs": configs,
    });
    std::fs::write(&input, serde_json::to_vec(&request).unwrap()).unwrap();
    let script = common::workspace().join("tools/peer/pinocchio_reference.py");
    run(Command::new(python()).arg(&script).arg(&input).arg(&output))
        .unwrap_or_else(|e| panic!("{e}"));
    let reference: Value = serde_json::from_slice(&std::fs::read(&output).unwrap()).unwrap();

    let pin_mass = reference["mass"].as_f64().unwrap();
    assert!(
        (model.mass() - pin_mass).abs() <= TOL * pin_mass,
        "{name}: mass {} vs Pinocchio {pin_mass}",
        model.mass()
    );
    let results = reference["results"].as_array().unwrap();
    assert_eq!(results.len(), CONFIGS);
    let mut data = KinematicsData::new(&model);
    let mut jac = Matrix6xX::zeros(model.nv());
    let mut worst = [0.0f64; 5];
    for (q, res) in configs.iter().zip(results) {
        model.forward_kinematics(&mut data, q);
        model.centroidal_momentum_matrix(&mut data);
        for (fid, fname) in frames.iter().enumerate() {
            let r = &res["frames"][*fname];
            let pos = data.frame_position(fid);
            let rot = data.frame_rotation(fid);
            let rot_rm: Vec<f64> = (0..9).map(|k| rot[(k / 3, k % 3)]).collect();
            model.frame_jacobian(&data, fid, &mut jac);
            let errs = [
                rel_err(pos.as_slice(), &flat(&r["position"])),
                rel_err(&rot_rm, &flat(&r["rotation"])),
                rel_err(&row_major(&jac), &flat(&r["jacobian"])),
            ];
            for (k, e) in errs.iter().enumerate() {
                assert!(
                    *e <= TOL,
                    "{name}: frame {fname} {} error {e:e} at q = {q:?}",
                    ["position", "rotation", "jacobian"][k]
                );
                worst[k] = worst[k].max(*e);
            }
        }
        let e_com = rel_err(data.com().as_slice(), &flat(&res["com"]));
        let e_ag = rel_err(
            &row_major(data.centroidal_momentum_matrix()),
            &flat(&res["ag"]),
        );
        assert!(e_com <= TOL, "{name}: CoM error {e_com:e} at q = {q:?}");
        assert!(e_ag <= TOL, "{name}: A_G error {e_ag:e} at q = {q:?}");
        worst[3] = worst[3].max(e_com);
        worst[4] = worst[4].max(e_ag);
    }
    eprintln!(
        "{name}: {CONFIGS} configs, {} frames; worst relative errors: position {:.1e}, rotation {:.1e}, jacobian {:.1e}, com {:.1e}, A_G {:.1e}",
        frames.len(),
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4]
    );
}

#[test]
fn anymal_b_with_kinova_arm_matches_pinocchio() {
    check_robot("anymal_kinova", 1);
}

#[test]
fn anymal_c_matches_pinocchio() {
    check_robot("anymal_c", 2);
}

#[test]
fn b1_with_z1_arm_matches_pinocchio() {
    check_robot("b1_z1", 3);
}

#[test]
fn locobot_matches_pinocchio() {
    check_robot("locobot", 4);
}

#[test]
fn mixed_joint_kinds_match_pinocchio() {
    check_robot("mixed_joints", 5);
}
