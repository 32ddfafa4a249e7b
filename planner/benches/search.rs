//! Search throughput on the kinematic planar test model (tests/search_common), with the
//! successors of each node solved on 1 and on 2 threads. The test model is made CPU-heavy
//! (many integration substeps per segment) so a solve costs about a millisecond of real work
//! and the parallel speed-up of the extension step shows.
//!
//! Run: `cargo bench -p locoman-planner --bench search`. Both runs build the same tree (same
//! seed, same extension limit), so the time ratio is the speed-up of the whole search.

#[path = "../tests/search_common/mod.rs"]
mod search_common;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_planner::search::{Planner, SearchControl, SearchSettings, StopRule};

fn bench(c: &mut Criterion) {
    let mut world = search_common::door_world(true);
    world.substeps = 20_000;
    {
        let settings = SearchSettings {
            seed: 3,
            threads: 1,
            stop: StopRule::Budget,
            max_extensions: 60,
            ..SearchSettings::default()
        };
        let r = Planner::new(world.problem(), &world, settings)
            .unwrap()
            .run(SearchControl::new())
            .unwrap();
        println!(
            "tree: {} extensions, {} segment solves ({:.1} per extension), {} nodes, mean solve {:.2} ms",
            r.stats.extensions,
            r.stats.segment_solves,
            r.stats.segment_solves as f64 / r.stats.extensions as f64,
            r.tree.nodes().len(),
            r.stats.solve_time.as_secs_f64() * 1e3 / r.stats.segment_solves as f64
        );
    }
    let mut group = c.benchmark_group("search_door_panel_60_extensions");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));
    for threads in [1, 2] {
        let settings = SearchSettings {
            seed: 3,
            threads,
            stop: StopRule::Budget,
            max_extensions: 60,
            ..SearchSettings::default()
        };
        let planner = Planner::new(world.problem(), &world, settings).unwrap();
        group.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| {
                let r = planner.run(SearchControl::new()).unwrap();
                assert_eq!(r.stats.extensions, 60);
                r.stats.segment_solves
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
