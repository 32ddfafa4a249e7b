//! One segment solve of the contact-driven OCP: locobot from standing into a trot towards a
//! base target 0.3 m ahead, T = 1.4 s, dt = 0.05 s (N = 28), RK2, default settings.
//!
//! `cargo bench -p locoman-planner --bench segment` — criterion medians of
//! - `cold`: from the default guess (every node at the start state, weight-compensating forces);
//! - `warm`: the tree-extension case, warm-started from the converged trajectory of a nearby
//!   problem (target 0.25 m) as a parent node would provide.
//!
//! - `door_push_cold`: locobot standing and pushing a no-recoil door 20° open through a
//!   nonprehensile surface contact of the gripper (object state and dynamics in the OCP;
//!   fixtures in `tests/ocp_common/objects.rs`), from the default guess.
//!
//! - `first_extensions`: the examples' first extensions (`tests/task_common/extensions.rs`:
//!   every action the rule table admits at each example's start state, toward the centre of
//!   its goal region, through the task layer's `OcpModeSolver` with its collision rows), all
//!   solved cold one after the other; the mean per segment is the time ÷ the number of cases.
//!
//! Before timing, one line per case prints status, SQP and QP iterations, time per SQP
//! iteration and the time split (model evaluation, QP, line search) of a single solve.

#[path = "../tests/ocp_common/mod.rs"]
mod ocp_common;
#[path = "../tests/task_common/mod.rs"]
mod task_common;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_planner::ocp::{Se2, SegmentResult, SegmentSolver, SqpSettings, SqpStatus};

fn report(name: &str, r: &SegmentResult) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "{name}: {:?}, {} SQP iterations ({} QP iterations), {:.1} ms total, {:.2} ms/SQP iteration; model {:.1} ms, QP {:.1} ms, line search {:.1} ms; max violation {:.1e}",
        r.status,
        r.iterations,
        r.qp_iterations,
        ms(r.time.total),
        ms(r.time.total) / r.iterations.max(1) as f64,
        ms(r.time.model),
        ms(r.time.qp),
        ms(r.time.line_search),
        r.max_violation(),
    );
}

/// The first-extension case set, with one line per case and the mean of one cold pass.
fn first_extensions() -> Vec<task_common::extensions::FirstExtensions> {
    let sets: Vec<_> = task_common::extensions::EXAMPLES
        .iter()
        .map(|&(file, variant)| {
            let ir = task_common::example(file, variant);
            let name = variant.map_or(file.to_owned(), |v| format!("{file}:{v}"));
            task_common::extensions::first_extensions(&name, &ir, SqpSettings::default())
        })
        .collect();
    let (mut total, mut count, mut converged) = (Duration::ZERO, 0, 0);
    for set in &sets {
        for i in 0..set.jobs.len() {
            let t = std::time::Instant::now();
            let out = set.solve_raw(i);
            total += t.elapsed();
            count += 1;
            let label = set.label(i);
            match out {
                Ok(r) => {
                    converged += usize::from(r.status == SqpStatus::Converged);
                    report(&label, &r);
                }
                Err(f) => println!("{label}: failed: {}", f.reason),
            }
        }
    }
    println!(
        "first extensions: {count} segments, {converged} converged, mean {:.1} ms per segment (one cold pass)",
        total.as_secs_f64() * 1e3 / count.max(1) as f64
    );
    sets
}

fn bench(c: &mut Criterion) {
    let firsts = first_extensions();
    let model = ocp_common::locobot();
    let x0 = ocp_common::standing_state(&model);
    let target = Se2 {
        x: 0.3,
        y: 0.0,
        yaw: 0.0,
    };
    let s = ocp_common::trot_structure(&model, 1.4, 0.05, 0.0, target);
    let mut solver =
        SegmentSolver::new(&model, s, SqpSettings::default()).expect("valid structure");
    let cold = solver.solve(&x0, None).expect("solvable");
    assert_eq!(cold.status, SqpStatus::Converged);
    report("cold", &cold);
    solver.set_target(Se2 { x: 0.25, ..target });
    let parent = solver.solve(&x0, None).expect("solvable").trajectory;
    solver.set_target(target);
    let warm = solver.solve(&x0, Some(&parent)).expect("solvable");
    assert_eq!(warm.status, SqpStatus::Converged);
    report("warm", &warm);

    let (door_model, door_x0) = ocp_common::objects::with_object(ocp_common::objects::door_at(
        ocp_common::objects::gripper_at_standing(),
    ));
    let door_s = ocp_common::objects::pushing_structure(
        &door_model,
        &door_x0,
        1.4,
        0.05,
        ocp_common::objects::pressing(1.4),
        20f64.to_radians(),
    );
    let mut door =
        SegmentSolver::new(&door_model, door_s, SqpSettings::default()).expect("valid structure");
    let push = door.solve(&door_x0, None).expect("solvable");
    assert_eq!(push.status, SqpStatus::Converged);
    report("door_push_cold", &push);

    let mut group = c.benchmark_group("segment");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5));
    group.bench_function("trot_0.3m_cold", |b| {
        b.iter(|| solver.solve(&x0, None).expect("solvable").status)
    });
    group.bench_function("trot_0.3m_warm", |b| {
        b.iter(|| solver.solve(&x0, Some(&parent)).expect("solvable").status)
    });
    group.bench_function("door_push_20deg_cold", |b| {
        b.iter(|| door.solve(&door_x0, None).expect("solvable").status)
    });
    let n_cases: usize = firsts.iter().map(|s| s.jobs.len()).sum();
    group.bench_function(format!("first_extensions_all_{n_cases}"), |b| {
        b.iter(|| {
            let mut ok = 0;
            for set in &firsts {
                ok += (0..set.jobs.len())
                    .filter(|&i| set.solve(i).is_ok())
                    .count();
            }
            ok
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
