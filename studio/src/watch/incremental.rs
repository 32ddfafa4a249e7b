//! Recompiling the watched task after an edit without redoing what did not change.
//!
//! Four reuses, from the cheapest to the deepest:
//! - unchanged inputs: every file the last compilation depended on (the task, its `use`s, the
//!   URDF, SRDF candidates, files that did not exist) is hashed (SHA-256, with "missing" as a
//!   state of its own); when all hash as before — an editor's save without a change, a `touch`,
//!   an atomic save of the same text — the last compilation is returned as it was;
//! - only the watched variant: `compile_document` lowers the base task and every variant (what
//!   `locoman compile` must check); the watch loop plans one, so only that one is lowered;
//! - the robot model: the compiler's [`RobotCache`] lives as long as the session, so an edit of
//!   the task that leaves the URDF and SRDF texts unchanged does not rebuild the robot model
//!   (keyed by the texts, so any change of them rebuilds it);
//! - the syntax trees: every file is still read (its hash decides), but parsed only when its
//!   text changed ([`ParseCache`]), so an edit of the task file re-parses the task file alone,
//!   not the robot file it `use`s.

use locoman_compiler::ir::{RobotCache, lower_with_cache};
use locoman_dsl::diagnostic::dedup;
use locoman_dsl::{Diagnostic, Document};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::loader::{Compilation, RecordingLoader, Reuse};
use super::parses::{ParseCache, ParseCount};

/// A dependency's state when it was read: its content hash, or `None` when it did not exist
/// (or could not be read).
type Fingerprint = Vec<(PathBuf, Option<[u8; 32]>)>;

/// The last compilation and what it was made from.
struct Memo {
    file: PathBuf,
    variant: Option<String>,
    overlay: Option<String>,
    inputs: Fingerprint,
    compilation: Compilation,
}

/// A compiler that remembers its last result and its robot models (see the module docs).
#[derive(Default)]
pub struct Incremental {
    robots: RobotCache,
    parses: ParseCache,
    last: Option<Memo>,
}

fn fingerprint<'a>(paths: impl IntoIterator<Item = &'a PathBuf>) -> Fingerprint {
    paths
        .into_iter()
        .map(|p| {
            let hash = std::fs::read(p).ok().map(|b| {
                let mut h = [0u8; 32];
                h.copy_from_slice(&Sha256::digest(&b));
                h
            });
            (p.clone(), hash)
        })
        .collect()
}

impl Incremental {
    /// A compiler with nothing cached.
    pub fn new() -> Self {
        Self::default()
    }

    /// Robot models built from a URDF so far (the cache's misses).
    pub fn robot_builds(&self) -> usize {
        self.robots.builds()
    }

    /// Parses and reuses of earlier parses so far, by file path (as the task file names it,
    /// resolved).
    pub fn parse_counts(&self) -> &BTreeMap<String, ParseCount> {
        self.parses.counts()
    }

    /// Reads, checks and compiles `file` (absolute) for `variant`, with `overlay` standing for
    /// the task file's text when given (the browser panel's overrides; `use`s, URDFs and SRDFs
    /// still come from disk). Never fails: problems are in the result.
    pub fn compile(
        &mut self,
        file: &Path,
        variant: Option<&str>,
        overlay: Option<&str>,
    ) -> Compilation {
        let t0 = Instant::now();
        if let Some(m) = &self.last
            && m.file.as_path() == file
            && m.variant.as_deref() == variant
            && m.overlay.as_deref() == overlay
            && fingerprint(m.inputs.iter().map(|(p, _)| p)) == m.inputs
        {
            let mut c = m.compilation.clone();
            c.reuse = Reuse::Everything;
            c.elapsed = t0.elapsed();
            return c;
        }
        let builds = self.robots.builds();
        let mut c = self.compile_fresh(file, variant, overlay);
        c.reuse = if c.ir.is_some() && self.robots.builds() == builds {
            Reuse::RobotModel
        } else {
            Reuse::Nothing
        };
        c.elapsed = t0.elapsed();
        // Hashed after compiling: an edit landing in between makes the memo stale, and the
        // file event it raises recompiles (the hashes then differ).
        self.last = Some(Memo {
            file: file.to_path_buf(),
            variant: variant.map(str::to_owned),
            overlay: overlay.map(str::to_owned),
            inputs: fingerprint(&c.dependencies),
            compilation: c.clone(),
        });
        c
    }

    fn compile_fresh(
        &mut self,
        file: &Path,
        variant: Option<&str>,
        overlay: Option<&str>,
    ) -> Compilation {
        let loader = RecordingLoader::with_parses(std::mem::take(&mut self.parses));
        let c = self.compile_with(&loader, file, variant, overlay);
        self.parses = loader.into_parses();
        c
    }

    fn compile_with(
        &mut self,
        loader: &RecordingLoader,
        file: &Path,
        variant: Option<&str>,
        overlay: Option<&str>,
    ) -> Compilation {
        let path = file.to_string_lossy().into_owned();
        let mut c = Compilation::empty();
        let doc = match overlay {
            Some(text) => Document::from_text(&path, text, loader),
            None => match Document::load(&path, loader) {
                Ok(doc) => doc,
                Err(why) => {
                    c.failure = Some(format!("cannot read `{path}`: {why}"));
                    c.dependencies = loader.paths();
                    c.dependencies.insert(file.to_path_buf());
                    return c;
                }
            },
        };
        let known: Vec<String> = doc.variants().into_iter().map(|v| v.value).collect();
        let mut diagnostics: Vec<Diagnostic> = doc.diagnostics.clone();
        match variant {
            Some(v) if !known.iter().any(|k| k == v) => {
                c.failure = Some(format!(
                    "there is no variant `{v}` (variants: {})",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ));
            }
            _ => {
                let lowered = doc.lower(variant, loader);
                diagnostics.extend(lowered.diagnostics);
                if !diagnostics.iter().any(Diagnostic::is_error) {
                    let l = lower_with_cache(&lowered.problem, loader, &mut self.robots);
                    diagnostics.extend(l.diagnostics);
                    c.ir = l.ir;
                }
            }
        }
        c.diagnostics = dedup(diagnostics);
        c.sources = doc.sources;
        c.dependencies = loader.paths();
        c.dependencies.insert(file.to_path_buf());
        c
    }
}
