//! One check-and-compile of the watched task: the task file and everything it `use`s, read
//! through a loader that records every path it was asked for — found or not — so the watcher
//! knows exactly which files (the task, its `use`s, URDFs, SRDF candidates, even files that do
//! not exist yet) can change the result.

use locoman_compiler::ir::{ProblemIr, compile_document};
use locoman_dsl::{Diagnostic, Document, Severity, SourceLoader, SourceMap};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::commands::check::FsLoader;

/// A filesystem loader that remembers what it was asked to read.
#[derive(Default)]
pub struct RecordingLoader {
    asked: Mutex<BTreeSet<PathBuf>>,
}

impl RecordingLoader {
    /// Every path asked for so far.
    pub fn paths(&self) -> BTreeSet<PathBuf> {
        self.asked.lock().map(|a| a.clone()).unwrap_or_default()
    }
}

impl SourceLoader for RecordingLoader {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        if let Ok(mut a) = self.asked.lock() {
            a.insert(PathBuf::from(path));
        }
        FsLoader.load(path)
    }
}

/// The result of checking and compiling the watched task once.
#[derive(Debug)]
pub struct Compilation {
    /// The sources read (empty when the task file itself could not be read).
    pub sources: SourceMap,
    /// Diagnostics of the chosen variant (errors and warnings).
    pub diagnostics: Vec<Diagnostic>,
    /// Why nothing could be compiled, besides diagnostics: an unreadable task file or an
    /// unknown variant.
    pub failure: Option<String>,
    /// The IR when the variant has no errors.
    pub ir: Option<ProblemIr>,
    /// Every file the result depends on.
    pub dependencies: BTreeSet<PathBuf>,
    /// Time to read, check and compile.
    pub elapsed: Duration,
}

impl Compilation {
    /// Error diagnostics.
    pub fn errors(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }
}

/// Reads, checks and compiles `file` (absolute) for `variant`.
pub fn compile(file: &Path, variant: Option<&str>) -> Compilation {
    let t0 = Instant::now();
    let loader = RecordingLoader::default();
    let path = file.to_string_lossy().into_owned();
    let mut c = Compilation {
        sources: SourceMap::default(),
        diagnostics: Vec::new(),
        failure: None,
        ir: None,
        dependencies: BTreeSet::new(),
        elapsed: Duration::ZERO,
    };
    match Document::load(&path, &loader) {
        Err(why) => c.failure = Some(format!("cannot read `{path}`: {why}")),
        Ok(doc) => {
            let compiled = compile_document(&doc, &loader);
            match compiled.variant(variant) {
                Some(v) => {
                    c.diagnostics = v.diagnostics.clone();
                    c.ir = v.ir.clone();
                }
                None => {
                    let known: Vec<String> = doc.variants().into_iter().map(|v| v.value).collect();
                    c.diagnostics = compiled.diagnostics.clone();
                    c.failure = Some(format!(
                        "there is no variant `{}` (variants: {})",
                        variant.unwrap_or(""),
                        if known.is_empty() {
                            "none".to_string()
                        } else {
                            known.join(", ")
                        }
                    ));
                }
            }
            c.sources = doc.sources;
        }
    }
    c.dependencies = loader.paths();
    c.dependencies.insert(file.to_path_buf());
    c.elapsed = t0.elapsed();
    c
}
