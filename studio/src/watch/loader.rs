//! One check-and-compile of the watched task: the task file and everything it `use`s, read
//! through a loader that records every path it was asked for — found or not — so the watcher
//! knows exactly which files (the task, its `use`s, URDFs, SRDF candidates, even files that do
//! not exist yet) can change the result. The session compiles through
//! [`super::incremental::Incremental`], which reuses what an edit did not change.

use locoman_compiler::ir::ProblemIr;
use locoman_dsl::syntax::SyntaxFile;
use locoman_dsl::{Diagnostic, FileId, Severity, SourceLoader, SourceMap};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use super::parses::ParseCache;
use crate::commands::check::FsLoader;

/// A filesystem loader that remembers what it was asked to read, and parses through a
/// [`ParseCache`] lent to it for one compilation.
#[derive(Default)]
pub struct RecordingLoader {
    asked: Mutex<BTreeSet<PathBuf>>,
    parses: Mutex<ParseCache>,
}

impl RecordingLoader {
    /// A loader parsing through `parses` (take it back with [`Self::into_parses`]).
    pub fn with_parses(parses: ParseCache) -> Self {
        RecordingLoader {
            asked: Mutex::default(),
            parses: Mutex::new(parses),
        }
    }

    /// Every path asked for so far.
    pub fn paths(&self) -> BTreeSet<PathBuf> {
        self.asked.lock().map(|a| a.clone()).unwrap_or_default()
    }

    /// The parse cache, with the entries this compilation did not use dropped.
    pub fn into_parses(self) -> ParseCache {
        // A poisoned lock (a panic mid-parse) loses the cache, never the session.
        let mut p = self.parses.into_inner().unwrap_or_default();
        p.retain_used();
        p
    }
}

impl SourceLoader for RecordingLoader {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        if let Ok(mut a) = self.asked.lock() {
            a.insert(PathBuf::from(path));
        }
        FsLoader.load(path)
    }

    fn parse(&self, path: &str, id: FileId, text: &str) -> (SyntaxFile, Vec<Diagnostic>) {
        match self.parses.lock() {
            Ok(mut p) => p.parse(path, id, text),
            Err(_) => locoman_dsl::parser::parse(id, text),
        }
    }
}

/// What a compilation took over from the previous one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reuse {
    /// Compiled from scratch (the first compilation, a changed URDF or SRDF, or errors).
    Nothing,
    /// Recompiled, with the robot model of an earlier compilation (the URDF and SRDF unchanged).
    RobotModel,
    /// No input changed: the previous result as it was.
    Everything,
}

/// The result of checking and compiling the watched task once.
#[derive(Clone, Debug)]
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
    /// What was reused from the previous compilation.
    pub reuse: Reuse,
}

impl Compilation {
    /// Nothing read, nothing compiled.
    pub(crate) fn empty() -> Self {
        Compilation {
            sources: SourceMap::default(),
            diagnostics: Vec::new(),
            failure: None,
            ir: None,
            dependencies: BTreeSet::new(),
            elapsed: Duration::ZERO,
            reuse: Reuse::Nothing,
        }
    }

    /// Error diagnostics.
    pub fn errors(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }
}

/// Reads, checks and compiles `file` (absolute) for `variant`, once, with nothing to reuse.
pub fn compile(file: &Path, variant: Option<&str>) -> Compilation {
    super::incremental::Incremental::new().compile(file, variant, None)
}
