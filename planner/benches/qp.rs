//! Structured IPM vs Clarabel on the same random robot-shaped QPs (n_x = 32, n_u = 36,
//! `shared/notes/clarabel-sizing.md`), side by side, at N = 28 and N = 47.
//!
//! `cargo bench -p locoman-planner --bench qp` — criterion medians; before the timing, one
//! line per size prints the iteration counts and the per-iteration time of each solver, and
//! checks that both solved the QP to the same objective.

#[path = "../tests/qp_common/mod.rs"]
mod qp_common;

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use locoman_planner::qp::clarabel_ref::{self, ReferenceSettings};
use locoman_planner::qp::{IpmSettings, IpmSolver, QpStatus};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("qp");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for n in [28usize, 47] {
        let qp = qp_common::robot_qp(n, 2026);
        let mut ipm = IpmSolver::new(&qp, IpmSettings::default()).expect("valid QP");
        let a = ipm.solve(&qp).expect("valid QP").clone();
        let b = clarabel_ref::solve(&qp, &ReferenceSettings::default()).expect("valid QP");
        assert_eq!(a.status, QpStatus::Solved);
        assert_eq!(b.status, QpStatus::Solved);
        assert!((a.objective - b.objective).abs() <= 1e-6 * b.objective.abs().max(1.0));
        let per = |t: Duration, it: usize| t.as_secs_f64() * 1e3 / it.max(1) as f64;
        println!(
            "N = {n}: structured {} iterations ({:.2} ms/iter), clarabel {} iterations ({:.2} ms/iter), |Δobjective| {:.1e}",
            a.info.iterations,
            per(a.info.solve_time, a.info.iterations),
            b.info.iterations,
            per(b.info.solve_time, b.info.iterations),
            (a.objective - b.objective).abs()
        );
        group.bench_with_input(BenchmarkId::new("structured_ipm", n), &qp, |bch, qp| {
            bch.iter(|| ipm.solve(qp).expect("valid QP").status)
        });
        group.bench_with_input(BenchmarkId::new("clarabel", n), &qp, |bch, qp| {
            bch.iter(|| {
                clarabel_ref::solve(qp, &ReferenceSettings::default())
                    .expect("valid QP")
                    .status
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
