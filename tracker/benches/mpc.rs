//! One MPC solve (real-time iteration: one Riccati-IPM QP, horizon 1 s at 0.015 s = 67 stages)
//! on the walk plan of `tests/fixtures/walk.loco`, planned first through the real dsl,
//! compiler and planner. Measured mid-trot (t = 1.0 s), from the plan's state, warm (the
//! previous solution at the same time is the linearisation point, the solver cached), with
//! the planner's generic Riccati IPM (the earlier default) and the specialised fixed-size one
//! (`mpc_ipm`, today's default), at the default tolerances 1e-4 and at 1e-6; and a sequence
//! of real-time iterations as playback runs them (t advancing by 0.01 s, states off the plan),
//! where the repeated solve at one instant is the easiest case for a warm start.
//! Run: `cargo bench -p locoman-tracker --bench mpc`.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use locoman_compiler::ir::compile_document;
use locoman_dsl::{Document, SourceLoader};
use locoman_planner::search::SearchControl;
use locoman_planner::task::{PlanOptions, plan_task};
use locoman_tracker::mpc::{CentroidalMpc, MpcConfig, MpcSolver};
use locoman_tracker::reference::PlanReference;
use std::path::PathBuf;
use std::time::Duration;

struct Fs;

impl SourceLoader for Fs {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/walk.loco");
    let path = path.to_string_lossy().into_owned();
    let doc = Document::load(&path, &Fs).expect("the fixture loads");
    let compiled = compile_document(&doc, &Fs);
    let ir = compiled
        .variant(None)
        .and_then(|v| v.ir.clone())
        .expect("an IR");
    let out = plan_task(&ir, &PlanOptions::default(), SearchControl::new()).expect("sets up");
    let plan = out.plan.expect("a plan");
    let model = ir.robot_model();
    let reference = PlanReference::new(&plan, model).expect("the plan fits the robot");
    let t = 1.0;
    let r = reference.at(t);
    let x0 = [
        r.com.x,
        r.com.y,
        r.com.z,
        r.linear_momentum.x,
        r.linear_momentum.y,
        r.linear_momentum.z,
        r.angular_momentum.x,
        r.angular_momentum.y,
        r.angular_momentum.z,
    ];
    let mut g = c.benchmark_group("mpc");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (name, solver, tol) in [
        ("generic IPM, tol 1e-4", MpcSolver::Generic, 1e-4),
        ("specialised IPM, tol 1e-4", MpcSolver::Specialised, 1e-4),
        ("generic IPM, tol 1e-6", MpcSolver::Generic, 1e-6),
        ("specialised IPM, tol 1e-6", MpcSolver::Specialised, 1e-6),
    ] {
        let mut config = MpcConfig {
            solver,
            ..MpcConfig::default()
        };
        config.ipm.tol_feas = tol;
        config.ipm.tol_gap_abs = tol;
        config.ipm.tol_gap_rel = tol;
        let mut mpc = CentroidalMpc::new(
            &reference,
            model.mass(),
            locoman_model::nalgebra::Vector3::new(0.0, 0.0, -9.81),
            config,
        )
        .unwrap();
        let first = mpc.solve(t, &x0, &reference).expect("solves").iterations;
        let warm = mpc.solve(t, &x0, &reference).expect("solves").iterations;
        eprintln!(
            "MPC ({name}): {} stages, {first} IPM iterations cold, {warm} warm",
            mpc.stages()
        );
        g.bench_function(
            format!("centroidal MPC solve, walk at t = 1 s, {name}"),
            |b| {
                b.iter(|| {
                    mpc.solve(black_box(t), &x0, &reference).expect("solves");
                })
            },
        );
    }
    // Closed-loop-like sequence: each call is the next real-time iteration (t advances by the
    // 100 Hz MPC period over the trot t ∈ [0.5, 1.5) s, cyclically) from a state off the plan,
    // so the linearisation point and warm start are the previous call's, as in playback.
    let states: Vec<(f64, [f64; 9])> = (0..100)
        .map(|i| {
            let t = 0.5 + 0.01 * i as f64;
            let r = reference.at(t);
            let dc = 0.002 * (i % 7) as f64;
            let dl = 0.5 * (i % 5) as f64;
            let x = [
                r.com.x + dc,
                r.com.y,
                r.com.z,
                r.linear_momentum.x,
                r.linear_momentum.y + dl,
                r.linear_momentum.z,
                r.angular_momentum.x,
                r.angular_momentum.y,
                r.angular_momentum.z,
            ];
            (t, x)
        })
        .collect();
    for (name, solver) in [
        ("generic IPM", MpcSolver::Generic),
        ("specialised IPM", MpcSolver::Specialised),
    ] {
        let config = MpcConfig {
            solver,
            ..MpcConfig::default()
        };
        let mut mpc = CentroidalMpc::new(
            &reference,
            model.mass(),
            locoman_model::nalgebra::Vector3::new(0.0, 0.0, -9.81),
            config,
        )
        .unwrap();
        let iterations: usize = states
            .iter()
            .map(|(t, x)| mpc.solve(*t, x, &reference).expect("solves").iterations)
            .sum();
        eprintln!(
            "MPC sequence ({name}): {:.2} IPM iterations per real-time iteration",
            iterations as f64 / states.len() as f64
        );
        let mut i = 0;
        g.bench_function(
            format!("centroidal MPC real-time iteration sequence, walk t = 0.5..1.5 s, {name}"),
            |b| {
                b.iter(|| {
                    let (t, x) = &states[i % states.len()];
                    i += 1;
                    mpc.solve(black_box(*t), x, &reference).expect("solves");
                })
            },
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
