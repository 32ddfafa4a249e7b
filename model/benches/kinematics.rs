//! Kinematics benchmarks, for comparison with Pinocchio (tools/bench-kinematics.sh runs both).
//!
//! Per robot: forward kinematics of every frame; five end-effector Jacobians (after FK); the
//! centroidal momentum matrix (after FK); the combined workload "FK all frames + 5 Jacobians +
//! A_G"; and the OCP derivatives (velocities, 5 × d(J v)/dq, d(A_G v)/dq, d(CoM)/dq) on top of it.
//! Robots: ANYmal B + Kinova arm (the peer-baseline robot, 18 joints) and locobot (18 joints).

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use locoman_model::nalgebra::{Matrix3xX, Matrix6xX};
use locoman_model::{KinematicsData, LoadOptions, RobotModel, load_urdf};
use std::path::PathBuf;
use std::time::Duration;

fn robots() -> Vec<(&'static str, PathBuf, [&'static str; 5])> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let erd = root.join("../shared/robots/example-robot-data/robots");
    vec![
        (
            "anymal_kinova",
            erd.join("anymal_b_simple_description/robots/anymal-kinova.urdf"),
            [
                "LF_FOOT",
                "RF_FOOT",
                "LH_FOOT",
                "RH_FOOT",
                "j2s6s200_end_effector",
            ],
        ),
        (
            "locobot",
            root.join("examples/robots/locobot/locobot.urdf"),
            ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT", "gripper"],
        ),
    ]
}

/// A fixed, non-trivial configuration and velocity.
fn state(model: &RobotModel) -> (Vec<f64>, Vec<f64>) {
    let mut q = model.neutral();
    q[..3].copy_from_slice(&[0.1, -0.2, 0.5]);
    let n = (0.1f64 * 0.1 + 0.2 * 0.2 + 0.3 * 0.3 + 0.9 * 0.9).sqrt();
    q[3..7].copy_from_slice(&[0.1 / n, -0.2 / n, 0.3 / n, 0.9 / n]);
    for (k, j) in model.joints.iter().enumerate() {
        let (lo, hi) = (j.limits.lower.max(-3.0), j.limits.upper.min(3.0));
        q[7 + k] = lo + (hi - lo) * (0.3 + 0.4 * ((k as f64 * 0.37).sin() * 0.5 + 0.5));
    }
    let v = (0..model.nv()).map(|i| ((i as f64) * 0.7).cos()).collect();
    (q, v)
}

fn bench(c: &mut Criterion) {
    for (name, path, ee) in robots() {
        let model = load_urdf(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let ee: Vec<usize> = ee.iter().map(|f| model.frame_id(f).unwrap()).collect();
        let (q, v) = state(&model);
        let nv = model.nv();
        let mut data = KinematicsData::new(&model);
        let mut jac = vec![Matrix6xX::zeros(nv); 5];
        let mut djv = vec![Matrix6xX::zeros(nv); 5];
        let mut dh = Matrix6xX::zeros(nv);
        let mut jcom = Matrix3xX::zeros(nv);
        let mut g = c.benchmark_group(format!("kinematics/{name}"));
        g.sample_size(30)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1));
        g.bench_function("fk_all_frames", |b| {
            b.iter(|| model.forward_kinematics(&mut data, black_box(&q)))
        });
        model.forward_kinematics(&mut data, &q);
        g.bench_function("jacobians_5_after_fk", |b| {
            b.iter(|| {
                for (k, &f) in ee.iter().enumerate() {
                    model.frame_jacobian(&data, f, &mut jac[k]);
                }
            })
        });
        g.bench_function("ag_after_fk", |b| {
            b.iter(|| model.centroidal_momentum_matrix(&mut data))
        });
        g.bench_function("combined", |b| {
            b.iter(|| {
                model.forward_kinematics(&mut data, black_box(&q));
                for (k, &f) in ee.iter().enumerate() {
                    model.frame_jacobian(&data, f, &mut jac[k]);
                }
                model.centroidal_momentum_matrix(&mut data);
            })
        });
        g.bench_function("combined_plus_derivatives", |b| {
            b.iter(|| {
                model.forward_kinematics(&mut data, black_box(&q));
                for (k, &f) in ee.iter().enumerate() {
                    model.frame_jacobian(&data, f, &mut jac[k]);
                }
                model.centroidal_momentum_matrix(&mut data);
                model.compute_velocities(&mut data, black_box(&v));
                for (k, &f) in ee.iter().enumerate() {
                    model.frame_velocity_derivative(&data, f, &mut djv[k]);
                }
                model.centroidal_momentum_derivative(&mut data, &mut dh);
                model.com_jacobian(&data, &mut jcom);
            })
        });
        g.bench_function("derivatives_only", |b| {
            b.iter(|| {
                model.compute_velocities(&mut data, black_box(&v));
                for (k, &f) in ee.iter().enumerate() {
                    model.frame_velocity_derivative(&data, f, &mut djv[k]);
                }
                model.centroidal_momentum_derivative(&mut data, &mut dh);
                model.com_jacobian(&data, &mut jcom);
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
