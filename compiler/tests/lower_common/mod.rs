//! Shared helpers of the lowering and pack tests: a filesystem loader (tests may do IO; the
//! compiler does not), the examples, and a plain-text rendering of diagnostics for snapshots.

#![allow(dead_code)]

use locoman_compiler::ir::{CompiledDocument, compile_document};
use locoman_dsl::{Diagnostic, Document, SourceLoader, SourceMap};
use std::path::{Path, PathBuf};

pub struct FsLoader;

impl SourceLoader for FsLoader {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            _ => e.to_string(),
        })
    }
}

/// The repository root (paths in snapshots are relative to it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .expect("repo root")
}

/// `examples/NAME.loco` for every example, sorted, relative to the repo root.
pub fn example_files() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(repo_root().join("examples"))
        .expect("examples dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loco"))
        .map(|p| format!("examples/{}", p.file_name().unwrap().to_str().unwrap()))
        .collect();
    v.sort();
    v
}

/// Loads and compiles `path` (relative to the repo root).
pub fn compile(path: &str) -> (Document, CompiledDocument) {
    std::env::set_current_dir(repo_root()).expect("cd repo root");
    let doc = Document::load(path, &FsLoader).expect("readable");
    let compiled = compile_document(&doc, &FsLoader);
    (doc, compiled)
}

/// `file:line:col: error[E0101]: message` plus labels and help, one diagnostic per block.
pub fn render(sources: &SourceMap, ds: &[Diagnostic]) -> String {
    let mut out = String::new();
    for d in ds {
        let loc = sources.location(d.span);
        let sev = if d.is_error() { "error" } else { "warning" };
        out += &format!("{loc}: {sev}[{}]: {}\n", d.code, d.message);
        if !d.span_label.is_empty() {
            out += &format!("  = at `{}`: {}\n", sources.snippet(d.span), d.span_label);
        }
        for l in &d.labels {
            out += &format!("  = {}: {}\n", sources.location(l.span), l.message);
        }
        if let Some(h) = &d.help {
            out += &format!("  = help: {h}\n");
        }
        if let Some(s) = &d.suggestion {
            out += &format!(
                "  = suggestion: replace `{}` with `{}`\n",
                sources.snippet(s.span),
                s.replacement
            );
        }
    }
    out
}
