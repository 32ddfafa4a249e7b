//! Source files and how they are obtained. The dsl does no IO: files come through a
//! [`SourceLoader`], which studio implements on the filesystem and tests implement in memory
//! ([`MemoryLoader`]). Paths are plain `/`-separated strings; [`join_relative`] resolves a path
//! written in a file against that file's directory.

use crate::diagnostic::Diagnostic;
use crate::span::{FileId, Span};
use crate::syntax::SyntaxFile;
use std::collections::HashMap;

/// Provides file contents by path. `resolve` maps a path written in file `from` (a `use` target
/// or a URDF path) to the key `load` understands; the default joins it to `from`'s directory.
pub trait SourceLoader {
    /// Read a whole file. The error is a human-readable reason (e.g. "No such file").
    fn load(&self, path: &str) -> Result<Vec<u8>, String>;

    /// Resolve `target`, as written in the file `from`, to a path `load` accepts.
    fn resolve(&self, from: &str, target: &str) -> String {
        join_relative(from, target)
    }

    /// Parse `text`, the contents of `path`, as file `id`. The default parses; a loader that
    /// keeps earlier parses (studio's watch loop, keyed by path, content and id) may return
    /// one, so that an edit of one file does not re-parse every file it `use`s.
    fn parse(&self, path: &str, id: FileId, text: &str) -> (SyntaxFile, Vec<Diagnostic>) {
        let _ = path;
        crate::parser::parse(id, text)
    }
}

/// Files held in memory, for tests and editors.
#[derive(Clone, Debug, Default)]
pub struct MemoryLoader {
    files: HashMap<String, Vec<u8>>,
}

impl MemoryLoader {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add (or replace) a file; returns `self` for chaining.
    pub fn with(mut self, path: &str, contents: impl Into<Vec<u8>>) -> Self {
        self.insert(path, contents);
        self
    }

    pub fn insert(&mut self, path: &str, contents: impl Into<Vec<u8>>) {
        self.files.insert(normalize(path), contents.into());
    }
}

impl SourceLoader for MemoryLoader {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        self.files
            .get(&normalize(path))
            .cloned()
            .ok_or_else(|| "no such file".to_string())
    }
}

/// Join `target` to the directory of `from`, unless `target` is absolute; then normalise
/// `.` and `..` segments lexically.
pub fn join_relative(from: &str, target: &str) -> String {
    if target.starts_with('/') {
        return normalize(target);
    }
    let dir = match from.rfind('/') {
        Some(i) => &from[..=i],
        None => "",
    };
    normalize(&format!("{dir}{target}"))
}

/// Lexical normalisation of a `/`-separated path (`a/./b/../c` becomes `a/c`).
pub fn normalize(path: &str) -> String {
    let absolute = path.starts_with('/');
    let mut parts: Vec<&str> = Vec::new();
    for seg in path.split('/') {
        match seg {
            "" | "." => {}
            ".." => {
                if matches!(parts.last(), Some(p) if *p != "..") {
                    parts.pop();
                } else if !absolute {
                    parts.push("..");
                }
            }
            s => parts.push(s),
        }
    }
    let joined = parts.join("/");
    if absolute {
        format!("/{joined}")
    } else {
        joined
    }
}

/// One loaded file. `text` is the file's contents if it was valid UTF-8, else a lossy copy
/// used only for showing diagnostics (the file itself is not parsed then).
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub path: String,
    pub text: String,
    line_starts: Vec<u32>,
}

impl SourceFile {
    pub fn new(path: String, text: String) -> Self {
        let mut line_starts = vec![0u32];
        line_starts.extend(
            text.bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i as u32 + 1),
        );
        SourceFile {
            path,
            text,
            line_starts,
        }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: u32) -> (usize, usize) {
        let line = self.line_starts.partition_point(|&s| s <= offset) - 1;
        let start = self.line_starts[line] as usize;
        let end = (offset as usize).min(self.text.len());
        let col = self
            .text
            .get(start..end)
            .map_or(end - start, |s| s.chars().count());
        (line + 1, col + 1)
    }
}

/// All files of one load, indexed by [`FileId`].
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    pub fn add(&mut self, path: String, text: String) -> FileId {
        self.files.push(SourceFile::new(path, text));
        FileId(self.files.len() as u32 - 1)
    }

    pub fn get(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    pub fn find(&self, path: &str) -> Option<FileId> {
        self.files
            .iter()
            .position(|f| f.path == path)
            .map(|i| FileId(i as u32))
    }

    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files
            .iter()
            .enumerate()
            .map(|(i, f)| (FileId(i as u32), f))
    }

    /// The text a span covers (empty if out of range).
    pub fn snippet(&self, span: Span) -> &str {
        self.get(span.file).text.get(span.range()).unwrap_or("")
    }

    /// `path:line:col` of the start of a span.
    pub fn location(&self, span: Span) -> String {
        let f = self.get(span.file);
        let (l, c) = f.line_col(span.start);
        format!("{}:{l}:{c}", f.path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joins_relative_paths() {
        assert_eq!(
            join_relative("examples/door.loco", "robots/locobot.loco"),
            "examples/robots/locobot.loco"
        );
        assert_eq!(
            join_relative("examples/robots/locobot.loco", "locobot/locobot.urdf"),
            "examples/robots/locobot/locobot.urdf"
        );
        assert_eq!(join_relative("a/b/c.loco", "../d.loco"), "a/d.loco");
        assert_eq!(join_relative("c.loco", "../d.loco"), "../d.loco");
        assert_eq!(join_relative("/x/c.loco", "/abs/d.loco"), "/abs/d.loco");
    }

    #[test]
    fn line_col_counts_characters() {
        let f = SourceFile::new("f".into(), "ab\nçd e".into());
        assert_eq!(f.line_col(0), (1, 1));
        assert_eq!(f.line_col(3), (2, 1));
        assert_eq!(f.line_col(6), (2, 3));
    }
}
