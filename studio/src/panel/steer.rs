//! How a controller (the browser panel) steers the watch loop: the loop polls [`Steering`] for
//! [`Steer`] commands each turn and asks it for the task text to compile (the file with the
//! panel's overrides patched in, in memory). The file on disk is never written here.

use crate::watch::Compilation;
use crate::watch::loader::RecordingLoader;
use locoman_compiler::ir::compile_document;
use locoman_dsl::Document;
use std::path::Path;
use std::time::{Duration, Instant};

/// A command for the watch loop.
#[derive(Clone, Debug, PartialEq)]
pub enum Steer {
    /// Check and compile again now, for this variant (`None`: the base task).
    Recompile { variant: Option<String> },
    /// Plan again even when the problem is unchanged.
    Replan,
    /// Stop the planning in progress (its best plan so far is reported as usual).
    Cancel,
}

/// What the watch loop asks of a controller.
pub trait Steering {
    /// Commands since the last call, in order.
    fn poll(&mut self) -> Vec<Steer>;
    /// The task file's text to compile instead of the file on disk, if any.
    fn overlay(&mut self, file: &Path) -> Option<String>;
}

/// Like [`crate::watch::compile`], with `text` standing for the task file's contents when
/// given (its `use`s, URDFs and SRDFs still come from disk, and every path read is recorded).
pub fn compile_overlaid(file: &Path, variant: Option<&str>, text: Option<&str>) -> Compilation {
    let Some(text) = text else {
        return crate::watch::compile(file, variant);
    };
    let t0 = Instant::now();
    let loader = RecordingLoader::default();
    let path = file.to_string_lossy().into_owned();
    let doc = Document::from_text(&path, text, &loader);
    let compiled = compile_document(&doc, &loader);
    let mut c = Compilation {
        sources: Default::default(),
        diagnostics: Vec::new(),
        failure: None,
        ir: None,
        dependencies: Default::default(),
        elapsed: Duration::ZERO,
    };
    match compiled.variant(variant) {
        Some(v) => {
            c.diagnostics = v.diagnostics.clone();
            c.ir = v.ir.clone();
        }
        None => {
            c.diagnostics = compiled.diagnostics.clone();
            c.failure = Some(format!("there is no variant `{}`", variant.unwrap_or("")));
        }
    }
    c.sources = doc.sources;
    c.dependencies = loader.paths();
    c.dependencies.insert(file.to_path_buf());
    c.elapsed = t0.elapsed();
    c
}
