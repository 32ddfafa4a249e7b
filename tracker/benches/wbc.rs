//! One whole-body-controller step (dynamics, task assembly, cascaded QPs, inverse dynamics) for
//! locobot on four feet holding its gripper, in three situations: quiet standing (every level
//! takes the unconstrained fast path), tracking a 2 cm base / gripper offset (friction and
//! force bounds bind, two levels need a QP), and the same with torque limits binding; the binding
//! cases with the dense active-set level solver (default) and with Clarabel, side by side.
//! Also CRBA + RNEA alone, for scale.
//! Run: `cargo bench -p locoman-tracker --bench wbc`.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use locoman_model::nalgebra::{Quaternion, UnitQuaternion, Vector3};
use locoman_model::{KinematicsData, LoadOptions, RobotModel, load_urdf};
use locoman_tracker::hqp::QpSolver;
use locoman_tracker::wbc::{Contact, FrameReference, WbcConfig, WbcReference, WholeBodyController};
use std::path::PathBuf;
use std::time::Duration;

const FEET: [&str; 4] = ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"];

fn setup() -> (RobotModel, Vec<f64>, WholeBodyController, WbcReference) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/robots/locobot/locobot.urdf");
    let model = load_urdf(&path, &LoadOptions::default()).unwrap();
    let mut q = model.neutral();
    for (name, val) in [
        ("LF_HFE", 0.6),
        ("LF_KFE", -1.2),
        ("RF_HFE", 0.6),
        ("RF_KFE", -1.2),
        ("LH_HFE", -0.6),
        ("LH_KFE", 1.2),
        ("RH_HFE", -0.6),
        ("RH_KFE", 1.2),
        ("arm_j2", -1.2),
        ("arm_j3", 2.0),
        ("arm_j5", -0.8),
    ] {
        q[7 + model.joint_id(name).unwrap()] = val;
    }
    let mut kin = KinematicsData::new(&model);
    model.forward_kinematics(&mut kin, &q);
    let low = FEET
        .iter()
        .map(|f| kin.frame_position(model.frame_id(f).unwrap()).z)
        .fold(f64::INFINITY, f64::min);
    q[2] = 0.03 - low;
    model.forward_kinematics(&mut kin, &q);
    let contacts = FEET
        .iter()
        .map(|f| Contact {
            frame: model.frame_id(f).unwrap(),
            normal: Vector3::z(),
        })
        .collect();
    let wbc = WholeBodyController::new(&model, contacts, WbcConfig::default());
    let rot = *UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]))
        .to_rotation_matrix()
        .matrix();
    let g = model.frame_id("gripper").unwrap();
    let reference = WbcReference {
        // A base 2 cm below and 1 cm ahead of where it is, so the tracking levels do work.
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
        joint_velocities: vec![0.0; model.joints.len()],
        stance: vec![true; 4],
        forces: vec![Vector3::new(0.0, 0.0, model.mass() * 9.81 / 4.0); 4],
    };
    (model, q, wbc, reference)
}

fn bench(c: &mut Criterion) {
    let (model, q, mut wbc, reference) = setup();
    let v: Vec<f64> = (0..model.nv())
        .map(|i| 0.05 * ((i % 5) as f64 - 2.0))
        .collect();
    let mut group = c.benchmark_group("wbc");
    // Quiet standing: the reference is the current state.
    let mut still = reference.clone();
    still.base.position = Vector3::new(q[0], q[1], q[2]);
    still.frames[0].position -= Vector3::new(0.02, 0.0, 0.0);
    let zero = vec![0.0; model.nv()];
    let qp = wbc.step(&q, &zero, &still).unwrap().qp_solves;
    eprintln!("quiet standing: {qp} QP solves");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    group.bench_function("step_locobot_standing", |b| {
        b.iter(|| {
            black_box(
                wbc.step(black_box(&q), black_box(&zero), &still)
                    .unwrap()
                    .tau[0],
            )
        })
    });
    {
        use locoman_model::dynamics::DynamicsData;
        let mut kin = KinematicsData::new(&model);
        let mut dynd = DynamicsData::new(&model);
        group.bench_function("crba_rnea_locobot", |b| {
            b.iter(|| {
                model.forward_kinematics(&mut kin, black_box(&q));
                model.mass_matrix(&kin, &mut dynd);
                black_box(model.inverse_dynamics(&kin, &mut dynd, &v, &v)[0])
            })
        });
    }
    let qp = wbc.step(&q, &v, &reference).unwrap().qp_solves;
    eprintln!("tracking offset: {qp} QP solves");
    group.bench_function("step_locobot_tracking_offset", |b| {
        b.iter(|| {
            black_box(
                wbc.step(black_box(&q), black_box(&v), &reference)
                    .unwrap()
                    .tau[0],
            )
        })
    });
    // Tight torque limits make level 2 bind too.
    wbc.config.torque_scale = 0.12;
    let qp = wbc.step(&q, &v, &reference).unwrap().qp_solves;
    eprintln!("torque-limited: {qp} QP solves");
    group.bench_function("step_locobot_torque_limited", |b| {
        b.iter(|| {
            black_box(
                wbc.step(black_box(&q), black_box(&v), &reference)
                    .unwrap()
                    .tau[0],
            )
        })
    });
    // The same two binding cases with Clarabel as the level solver (the reference), side by
    // side with the dense active-set solver above.
    wbc.hqp.solver = QpSolver::Clarabel;
    group.bench_function("step_locobot_torque_limited_clarabel", |b| {
        b.iter(|| {
            black_box(
                wbc.step(black_box(&q), black_box(&v), &reference)
                    .unwrap()
                    .tau[0],
            )
        })
    });
    wbc.config.torque_scale = 1.0;
    group.bench_function("step_locobot_tracking_offset_clarabel", |b| {
        b.iter(|| {
            black_box(
                wbc.step(black_box(&q), black_box(&v), &reference)
                    .unwrap()
                    .tau[0],
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
