//! Parse + check of each example (base task and all variants), the work `locoman check` and
//! watch mode do per file. Target: under 1 ms per example. `load` and `check` split the work
//! (reading and parsing both files, versus lowering the base task and every variant). On a
//! shared machine, compare CPU time: `perf stat -e task-clock` over a fixed number of runs.

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_dsl::{Document, MemoryLoader};
use std::path::Path;
use std::time::Duration;

fn examples() -> Vec<(String, MemoryLoader)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let robot = std::fs::read(dir.join("robots/locobot.loco")).expect("robot file");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("examples")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".loco"))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|n| {
            let text = std::fs::read(dir.join(&n)).expect("example");
            let loader = MemoryLoader::new()
                .with("robots/locobot.loco", robot.clone())
                .with(&n, text);
            (n, loader)
        })
        .collect()
}

fn parse_and_check(c: &mut Criterion) {
    let mut g = c.benchmark_group("parse_check");
    g.sample_size(30)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    for (name, loader) in examples() {
        g.bench_function(&name, |b| {
            b.iter(|| {
                let doc = Document::load(&name, &loader).expect("in memory");
                let diags = doc.check(&loader);
                assert!(diags.is_empty());
                diags
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("split");
    g.sample_size(30)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    for (name, loader) in examples().into_iter().filter(|(n, _)| n == "door.loco") {
        g.bench_function(format!("load/{name}"), |b| {
            b.iter(|| Document::load(&name, &loader).expect("in memory"))
        });
        let doc = Document::load(&name, &loader).expect("in memory");
        g.bench_function(format!("check/{name}"), |b| b.iter(|| doc.check(&loader)));
    }
    g.finish();
}

criterion_group!(benches, parse_and_check);
criterion_main!(benches);
