//! Syntax trees of the watched task's files kept across compilations, so that an edit of the
//! task file re-parses the task file alone and not every file it `use`s (a robot file such as
//! `examples/robots/locobot.loco` is read on every edit, but parsed only when its text changes).
//!
//! Keyed by path and [`FileId`]: a tree's spans name the file by its id, which the document
//! gives in load order, so a tree is reused only under the id it was parsed with (the same
//! `use`s in the same order give the same ids; anything else parses again). The value carries
//! the SHA-256 of the text, and a differing hash parses again — a cached tree is exactly what
//! the parser would return for that text and id.
//!
//! Only the entries of the latest compilation are kept ([`ParseCache::retain_used`]), so the
//! cache holds at most one tree per file of the current document.

use locoman_dsl::parser;
use locoman_dsl::syntax::SyntaxFile;
use locoman_dsl::{Diagnostic, FileId};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// How often a file was parsed and how often its earlier parse was reused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParseCount {
    pub parsed: usize,
    pub reused: usize,
}

struct Entry {
    hash: [u8; 32],
    tree: SyntaxFile,
    diagnostics: Vec<Diagnostic>,
}

/// Earlier parses by (path, id), with counts per path (see the module docs).
#[derive(Default)]
pub struct ParseCache {
    entries: HashMap<(String, FileId), Entry>,
    /// Keys looked up since the last [`ParseCache::retain_used`].
    used: BTreeSet<(String, FileId)>,
    counts: BTreeMap<String, ParseCount>,
}

impl ParseCache {
    /// The parse of `text` as file `id` of `path`: the cached one when the text is unchanged.
    pub fn parse(&mut self, path: &str, id: FileId, text: &str) -> (SyntaxFile, Vec<Diagnostic>) {
        let mut hash = [0u8; 32];
        hash.copy_from_slice(&Sha256::digest(text.as_bytes()));
        let key = (path.to_owned(), id);
        self.used.insert(key.clone());
        let count = self.counts.entry(path.to_owned()).or_default();
        if let Some(e) = self.entries.get(&key)
            && e.hash == hash
        {
            count.reused += 1;
            return (e.tree.clone(), e.diagnostics.clone());
        }
        count.parsed += 1;
        let (tree, diagnostics) = parser::parse(id, text);
        self.entries.insert(
            key,
            Entry {
                hash,
                tree: tree.clone(),
                diagnostics: diagnostics.clone(),
            },
        );
        (tree, diagnostics)
    }

    /// Drops the entries the compilation just finished did not look up (files no longer
    /// `use`d, or loaded under another id).
    pub fn retain_used(&mut self) {
        let used = std::mem::take(&mut self.used);
        self.entries.retain(|k, _| used.contains(k));
    }

    /// Parses and reuses so far, by file path.
    pub fn counts(&self) -> &BTreeMap<String, ParseCount> {
        &self.counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unchanged_text_is_reused_and_a_changed_one_or_another_id_parses_again() {
        let mut c = ParseCache::default();
        let a = "task {\n  gait = trot\n}\n";
        let first = c.parse("a.loco", FileId(1), a);
        let again = c.parse("a.loco", FileId(1), a);
        assert_eq!(first.0.entries, again.0.entries);
        assert_eq!(
            c.counts()["a.loco"],
            ParseCount {
                parsed: 1,
                reused: 1
            }
        );
        // Another id: spans would name the wrong file, so it parses again.
        let other = c.parse("a.loco", FileId(0), a);
        assert_ne!(other.0.entries, first.0.entries, "spans carry the id");
        c.parse("a.loco", FileId(1), "task {\n  gait = walk\n}\n");
        assert_eq!(c.counts()["a.loco"].parsed, 3);
        // A broken text's diagnostics are cached with its tree.
        let broken = c.parse("b.loco", FileId(2), "task {{");
        assert!(!broken.1.is_empty());
        assert_eq!(c.parse("b.loco", FileId(2), "task {{").1, broken.1);
    }

    #[test]
    fn only_the_latest_compilations_entries_are_kept() {
        let mut c = ParseCache::default();
        c.parse("a.loco", FileId(0), "task {}\n");
        c.parse("b.loco", FileId(1), "task {}\n");
        c.retain_used();
        c.parse("a.loco", FileId(0), "task {}\n");
        c.retain_used();
        c.parse("b.loco", FileId(1), "task {}\n");
        assert_eq!(c.counts()["a.loco"].reused, 1);
        assert_eq!(
            c.counts()["b.loco"].parsed,
            2,
            "b was dropped when a compilation did not use it"
        );
    }
}
