//! Compiling each example, URDF load included: read (from memory), parse, lower every variant,
//! build the rule tables and the OCP structures of every admitted pair, and encode the pack.
//! Target ≤ 50 ms per example (issue 4).
//! `cargo bench -p locoman-compiler --bench compile`.

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_compiler::ir::compile_document;
use locoman_compiler::pack::Pack;
use locoman_dsl::{Document, MemoryLoader};
use std::path::Path;
use std::time::Duration;

/// The examples and the robot they use, held in memory so the benchmark measures compiling,
/// not the disk (the URDF is still parsed on every iteration).
fn loader() -> (MemoryLoader, Vec<String>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut loader = MemoryLoader::new();
    let mut examples = Vec::new();
    for rel in [
        "robots/locobot.loco",
        "robots/locobot/locobot.urdf",
        "robots/locobot/locobot.srdf",
    ] {
        loader.insert(
            &format!("examples/{rel}"),
            std::fs::read(root.join(rel)).expect("example file"),
        );
    }
    let mut names: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "loco"))
        .collect();
    names.sort();
    for p in names {
        let name = format!("examples/{}", p.file_name().unwrap().to_str().unwrap());
        loader.insert(&name, std::fs::read(&p).unwrap());
        examples.push(name);
    }
    (loader, examples)
}

fn compile_examples(c: &mut Criterion) {
    let (loader, examples) = loader();
    let mut group = c.benchmark_group("compile");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    for name in &examples {
        let short = name
            .trim_start_matches("examples/")
            .trim_end_matches(".loco");
        group.bench_function(short, |b| {
            b.iter(|| {
                let doc = Document::load(name, &loader).expect("in memory");
                let compiled = compile_document(&doc, &loader);
                let files: Vec<(String, Vec<u8>)> = doc
                    .sources
                    .files()
                    .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
                    .collect();
                // A document with errors (a variant starting in collision) still runs every
                // check; only the encoding is skipped.
                match Pack::build(&compiled, &files) {
                    Ok(p) => p.to_bytes().len(),
                    Err(_) => compiled.diagnostics.len(),
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, compile_examples);
criterion_main!(benches);
