//! The semantic-error corpus: every file under `tests/semantic/` must lower with at least one
//! compiler error (the dsl accepts it) and no panic, and its rendered diagnostics must match
//! the committed snapshot `tests/semantic/NAME.expected`. Refresh snapshots with
//! `UPDATE_EXPECT=1 cargo test -p locoman-compiler --release --test lower_semantic`.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;

#[test]
fn corpus_matches_snapshots() {
    let root = repo_root();
    let dir = root.join("compiler/tests/semantic");
    let mut cases: Vec<String> = std::fs::read_dir(&dir)
        .expect("tests/semantic")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loco"))
        .map(|p| {
            format!(
                "compiler/tests/semantic/{}",
                p.file_name().unwrap().to_str().unwrap()
            )
        })
        .collect();
    cases.sort();
    assert!(cases.len() >= 10, "only {} semantic cases", cases.len());
    let update = std::env::var_os("UPDATE_EXPECT").is_some();
    let mut failures = Vec::new();
    for case in &cases {
        let (doc, c) = compile(case);
        // The dsl accepts every case: the errors are the compiler's.
        let dsl_errors: Vec<_> = doc
            .check(&FsLoader)
            .into_iter()
            .filter(|d| d.is_error())
            .collect();
        assert!(
            dsl_errors.is_empty(),
            "{case}: the dsl already rejects it:\n{}",
            render(&doc.sources, &dsl_errors)
        );
        assert!(c.has_errors(), "{case}: no semantic error found");
        assert!(
            c.variants.iter().any(|v| v.ir.is_none()),
            "{case}: every variant has an IR"
        );
        for d in &c.diagnostics {
            let len = doc.sources.get(d.span.file).text.len() as u32;
            assert!(
                d.span.start <= d.span.end && d.span.end <= len,
                "{case}: span out of bounds {d:?}"
            );
        }
        let rendered = render(&doc.sources, &c.diagnostics);
        let snap = root.join(case).with_extension("expected");
        if update {
            std::fs::write(&snap, &rendered).expect("write snapshot");
        } else if std::fs::read_to_string(&snap).unwrap_or_default() != rendered {
            failures.push(format!("--- {}\n+++ actual\n{rendered}", snap.display()));
        }
    }
    assert!(
        failures.is_empty(),
        "snapshots differ (UPDATE_EXPECT=1 to accept):\n{}",
        failures.join("\n")
    );
}
