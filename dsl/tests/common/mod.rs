//! Shared test helpers: a filesystem loader (tests may do IO; the library does not) and a
//! plain-text rendering of diagnostics for expect files.

#![allow(dead_code)]

use locoman_dsl::{Diagnostic, Document, SourceLoader, SourceMap};
use std::path::{Path, PathBuf};

pub struct FsLoader;

impl SourceLoader for FsLoader {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

/// The repository's `examples/` directory.
pub fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .canonicalize()
        .expect("examples dir")
}

pub fn example_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(examples_dir())
        .expect("examples dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loco"))
        .collect();
    v.sort();
    v
}

pub fn load(path: &Path) -> Document {
    Document::load(path.to_str().expect("utf-8 path"), &FsLoader).expect("readable")
}

/// `file:line:col: error[E0101]: message` plus labels and help, one diagnostic per block.
pub fn render(sources: &SourceMap, ds: &[Diagnostic], strip: &str) -> String {
    let mut out = String::new();
    for d in ds {
        let loc = sources.location(d.span).replace(strip, "");
        let sev = if d.is_error() { "error" } else { "warning" };
        out += &format!("{loc}: {sev}[{}]: {}\n", d.code, d.message);
        if !d.span_label.is_empty() {
            out += &format!("  = at `{}`: {}\n", sources.snippet(d.span), d.span_label);
        }
        for l in &d.labels {
            out += &format!(
                "  = {}: {}\n",
                sources.location(l.span).replace(strip, ""),
                l.message
            );
        }
        if let Some(h) = &d.help {
            out += &format!("  = help: {h}\n");
        }
    }
    out
}
