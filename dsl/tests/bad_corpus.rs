//! The bad-input corpus: every file under `tests/bad/` must produce diagnostics (never a
//! panic), including the codes its `// expect:` header names, and its rendered diagnostics
//! must match the committed snapshot `tests/bad/NAME.expected`. Refresh snapshots with
//! `UPDATE_EXPECT=1 cargo test -p locoman-dsl --release --test bad_corpus`.

mod common;
use common::*;
use locoman_dsl::{Code, Document, MemoryLoader};
use std::path::Path;

fn expected_codes(bytes: &[u8]) -> Vec<String> {
    let text = String::from_utf8_lossy(bytes);
    text.lines()
        .find_map(|l| l.strip_prefix("// expect:"))
        .map(|codes| codes.split_whitespace().map(str::to_string).collect())
        .unwrap_or_default()
}

#[test]
fn corpus_matches_snapshots() {
    let dir = Path::new("tests/bad");
    let mut cases: Vec<_> = std::fs::read_dir(dir)
        .expect("tests/bad")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loco"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 40, "only {} bad cases", cases.len());
    let update = std::env::var_os("UPDATE_EXPECT").is_some();
    let mut failures = Vec::new();
    for case in &cases {
        let path = case.to_str().expect("utf-8 path");
        let bytes = std::fs::read(case).expect("readable");
        let doc = Document::load(path, &FsLoader).expect("root readable");
        let diags = doc.check(&FsLoader);
        assert!(!diags.is_empty(), "{path}: no diagnostics");
        let codes: Vec<&str> = diags.iter().map(|d| d.code.as_str()).collect();
        for want in expected_codes(&bytes) {
            assert!(
                codes.contains(&want.as_str()),
                "{path}: expected {want}, got {codes:?}"
            );
        }
        for d in &diags {
            let len = doc.sources.get(d.span.file).text.len() as u32;
            assert!(
                d.span.start <= d.span.end && d.span.end <= len,
                "{path}: span out of bounds {d:?}"
            );
            assert!(!d.message.is_empty());
        }
        let rendered = render(&doc.sources, &diags, "");
        let snap = case.with_extension("expected");
        if update {
            std::fs::write(&snap, &rendered).expect("write snapshot");
        } else {
            let want = std::fs::read_to_string(&snap).unwrap_or_default();
            if want != rendered {
                failures.push(format!("--- {}\n+++ actual\n{rendered}", snap.display()));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "snapshots differ (UPDATE_EXPECT=1 to accept):\n{}",
        failures.join("\n")
    );
}

#[test]
fn one_run_reports_errors_from_several_blocks() {
    let doc = Document::load("tests/bad/many_errors.loco", &FsLoader).expect("readable");
    let diags = doc.check(&FsLoader);
    assert!(diags.len() >= 5, "{diags:#?}");
    let lines: std::collections::BTreeSet<usize> = diags
        .iter()
        .map(|d| doc.sources.get(d.span.file).line_col(d.span.start).0)
        .collect();
    assert!(
        lines.len() >= 5,
        "errors should be spread over the file: {lines:?}"
    );
}

/// A 10 MB file: thousands of constants and one error at the very end.
#[test]
fn ten_megabyte_file_is_fine() {
    let mut text = String::with_capacity(10_500_000);
    let mut i = 0usize;
    while text.len() < 10_000_000 {
        text.push_str(&format!("let c{i} = {i} m * 2 + 1 cm // constant {i}\n"));
        i += 1;
    }
    text.push_str("let last = c0 + undefined_thing\n");
    let doc = Document::from_text("big.loco", &text, &MemoryLoader::new());
    let diags = doc.check(&MemoryLoader::new());
    let codes: Vec<Code> = diags.iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::UnknownConstant], "{diags:#?}");
    let (line, _) = doc
        .sources
        .get(diags[0].span.file)
        .line_col(diags[0].span.start);
    assert_eq!(line, i + 1);
}

#[test]
fn very_deep_nesting_does_not_overflow() {
    for open in ["(", "[", "{", "a { "] {
        let text = format!("let x = {}1", open.repeat(200_000));
        let doc = Document::from_text("deep.loco", &text, &MemoryLoader::new());
        let diags = doc.check(&MemoryLoader::new());
        assert_eq!(diags[0].code, Code::TooDeep, "{open}");
    }
}
