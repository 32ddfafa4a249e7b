//! Simulation speed of plan playback: the first 2 s of the walk plan (`tests/fixtures/
//! walk.plan.json`, planned from `tests/fixtures/walk.loco` and stored so the bench does not
//! plan) tracked in the plant — rapier at 800 Hz, the WBC at 400 Hz, logging at 100 Hz — with
//! the dense level solver and with Clarabel. One iteration is 2 simulated seconds: a median
//! below 2 s is faster than real time. Also the door push (`tests/door_plan`, planned in the
//! bench's setup, not measured) tracked whole against the task's door: 2.8 s of plan plus the
//! 0.5 s hold per iteration, so a median below 3.3 s is faster than real time.
//! Run: `cargo bench -p locoman-tracker --bench playback`.

#[path = "../tests/door_plan/mod.rs"]
mod door_plan;

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use locoman_model::{LoadOptions, load_urdf};
use locoman_planner::plan::Plan;
use locoman_tracker::hqp::QpSolver;
use locoman_tracker::mpc::{MpcConfig, MpcSolver};
use locoman_tracker::playback::{TrackOptions, track};
use locoman_tracker::task_objects::task_objects;
use std::path::PathBuf;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let plan = Plan::from_json(
        &std::fs::read_to_string(dir.join("tests/fixtures/walk.plan.json")).unwrap(),
    )
    .unwrap();
    let model = load_urdf(
        &dir.join("../examples/robots/locobot/locobot.urdf"),
        &LoadOptions::default(),
    )
    .unwrap();
    let mut group = c.benchmark_group("playback");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(20));
    for (name, solver) in [
        ("walk_2s_dense", QpSolver::Dense),
        ("walk_2s_clarabel", QpSolver::Clarabel),
    ] {
        let mut options = TrackOptions {
            until: Some(2.0),
            ..TrackOptions::default()
        };
        options.hqp.solver = solver;
        group.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    track(&plan, &model, &options)
                        .unwrap()
                        .errors
                        .base_position_rms,
                )
            })
        });
    }
    // With the MPC layer at 100 Hz: the specialised solver (default) and, side by side, the
    // planner's generic IPM it replaced.
    for (name, solver) in [
        ("walk_2s_dense_mpc", MpcSolver::Specialised),
        ("walk_2s_dense_mpc_generic", MpcSolver::Generic),
    ] {
        let options = TrackOptions {
            until: Some(2.0),
            mpc: Some(MpcConfig {
                solver,
                ..MpcConfig::default()
            }),
            ..TrackOptions::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    track(&plan, &model, &options)
                        .unwrap()
                        .errors
                        .base_position_rms,
                )
            })
        });
    }
    let (ir, door) = door_plan::plan_door_push();
    let options = TrackOptions {
        objects: task_objects(ir.data()).unwrap(),
        ..TrackOptions::default()
    };
    group.bench_function("door_push_3_3s_dense", |b| {
        b.iter(|| {
            black_box(
                track(&door, ir.robot_model(), &options)
                    .unwrap()
                    .errors
                    .base_position_rms,
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
