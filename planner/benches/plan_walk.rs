//! Parallel tree extensions over the real segment OCP: `examples/walk.loco` planned end to
//! end (search and polishing) with the successors solved on 1 and 2 threads, with and
//! without batched goal-directed extensions (`extension_batch` 2). Every configuration of a
//! batch size builds the same tree whatever the thread count (tests/search_threads.rs), so
//! the time ratio at equal batch size is the parallel speed-up.
//!
//! Run: `cargo bench -p locoman-planner --bench plan_walk`.

#[path = "../tests/task_common/mod.rs"]
mod task_common;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_planner::search::SearchControl;
use locoman_planner::task::{PlanOptions, plan_task};

fn bench(c: &mut Criterion) {
    let ir = task_common::example("walk.loco", None);
    let mut group = c.benchmark_group("plan_walk");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(20));
    for batch in [1, 2] {
        for threads in [1, 2] {
            let options = PlanOptions {
                threads,
                extension_batch: Some(batch),
                ..PlanOptions::default()
            };
            let out = plan_task(&ir, &options, SearchControl::new()).unwrap();
            println!(
                "batch {batch}, threads {threads}: {} extensions, {} segment solves, solved {}",
                out.stats.extensions,
                out.stats.segment_solves,
                out.plan.as_ref().is_some_and(|p| p.solved)
            );
            group.bench_function(format!("batch_{batch}_threads_{threads}"), |b| {
                b.iter(|| plan_task(&ir, &options, SearchControl::new()).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
