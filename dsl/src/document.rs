//! Loading a task file with everything it `use`s, and turning it into problems. A
//! [`Document`] owns the sources and syntax trees; [`Document::lower`] builds the typed
//! [`Problem`] for the base task or one variant; [`Document::check`] lowers all of them and
//! gathers every diagnostic. Invariants: each file is loaded and parsed once (diamonds are
//! shared), a cycle is reported at the `use` that closes it, and files are spliced in
//! post-order (a file's dependencies before the file).

use crate::ast::Problem;
use crate::diagnostic::{Code, Diagnostic, dedup};
use crate::source::{SourceLoader, SourceMap};
use crate::span::{FileId, Span, Spanned};
use crate::syntax::{Entry, SyntaxFile};

/// Deepest chain of `use` (a guard against generated chains, far above real use).
pub const MAX_USE_DEPTH: usize = 32;

pub struct Document {
    pub sources: SourceMap,
    pub root: FileId,
    syntax: Vec<SyntaxFile>,
    /// Files in splice order, root last.
    order: Vec<FileId>,
    /// Diagnostics from reading and parsing.
    pub diagnostics: Vec<Diagnostic>,
}

/// The problem for one variant and the diagnostics found building it.
pub struct Lowered {
    pub problem: Problem,
    pub diagnostics: Vec<Diagnostic>,
}

impl Document {
    /// Load `root` and everything it uses. Fails only if `root` itself cannot be read.
    pub fn load(root: &str, loader: &dyn SourceLoader) -> Result<Document, String> {
        let bytes = loader.load(root)?;
        let mut doc = Document {
            sources: SourceMap::default(),
            root: FileId(0),
            syntax: Vec::new(),
            order: Vec::new(),
            diagnostics: Vec::new(),
        };
        let mut stack = Vec::new();
        doc.root = doc.visit(root.to_string(), bytes, loader, &mut stack);
        Ok(doc)
    }

    /// Parse a single in-memory text (its `use`s resolve through `loader`).
    pub fn from_text(path: &str, text: &str, loader: &dyn SourceLoader) -> Document {
        let mut doc = Document {
            sources: SourceMap::default(),
            root: FileId(0),
            syntax: Vec::new(),
            order: Vec::new(),
            diagnostics: Vec::new(),
        };
        let mut stack = Vec::new();
        doc.root = doc.visit(
            path.to_string(),
            text.as_bytes().to_vec(),
            loader,
            &mut stack,
        );
        doc
    }

    fn add_file(&mut self, path: String, bytes: Vec<u8>, loader: &dyn SourceLoader) -> FileId {
        let (text, bad_at) = match String::from_utf8(bytes) {
            Ok(t) => (t, None),
            Err(e) => {
                let at = e.utf8_error().valid_up_to();
                (String::from_utf8_lossy(e.as_bytes()).into_owned(), Some(at))
            }
        };
        let id = self.sources.add(path.clone(), text);
        // The lossy copy shows the bad bytes as U+FFFD (3 bytes) at the same offset.
        let bad_end = bad_at.map(|at| at + '\u{FFFD}'.len_utf8());
        let (file, diags) = match bad_at {
            Some(at) => (
                SyntaxFile::default(),
                vec![
                    Diagnostic::error(
                        Code::InvalidUtf8,
                        Span::new(id, at, bad_end.unwrap_or(at)),
                        format!("invalid UTF-8 at byte {at}"),
                    )
                    .with_span_label("not UTF-8")
                    .with_help("save the file as UTF-8"),
                ],
            ),
            None => loader.parse(&path, id, &self.sources.get(id).text),
        };
        if bad_at.is_none() && file.entries.is_empty() && diags.is_empty() {
            self.diagnostics.push(Diagnostic::error(Code::EmptyFile, Span::new(id, 0, 0), "this file contains no entries").with_help(
                "a task file has `robot`, `object`, `environment`, `task` and `rules` blocks (or `use`s them)",
            ));
        }
        self.diagnostics.extend(diags);
        self.syntax.push(file);
        id
    }

    fn visit(
        &mut self,
        path: String,
        bytes: Vec<u8>,
        loader: &dyn SourceLoader,
        stack: &mut Vec<(String, Span)>,
    ) -> FileId {
        let id = self.add_file(path.clone(), bytes, loader);
        stack.push((path.clone(), Span::new(id, 0, 0)));
        let uses: Vec<Spanned<String>> = self.syntax[id.0 as usize]
            .entries
            .iter()
            .filter_map(|e| match e {
                Entry::Use(u) => Some(u.path.clone()),
                _ => None,
            })
            .collect();
        for u in uses {
            let target = loader.resolve(&path, &u.value);
            if let Some(pos) = stack.iter().position(|(p, _)| *p == target) {
                let mut d = Diagnostic::error(
                    Code::UseCycle,
                    u.span,
                    format!(
                        "`{}` is already being loaded: the files use each other in a cycle",
                        u.value
                    ),
                )
                .with_span_label("this `use` closes the cycle");
                let chain: Vec<&str> = stack[pos..]
                    .iter()
                    .map(|(p, _)| p.as_str())
                    .chain([target.as_str()])
                    .collect();
                d = d.with_help(format!("cycle: {}", chain.join(" -> ")));
                for (_, s) in &stack[pos..stack.len() - 1] {
                    d = d.with_label(*s, "used from here");
                }
                self.diagnostics.push(d);
                continue;
            }
            if self.sources.find(&target).is_some() {
                continue; // already loaded through another path: shared.
            }
            if stack.len() >= MAX_USE_DEPTH {
                self.diagnostics.push(Diagnostic::error(
                    Code::UseNotFound,
                    u.span,
                    format!("`use` chains deeper than {MAX_USE_DEPTH} files"),
                ));
                continue;
            }
            match loader.load(&target) {
                Ok(bytes) => {
                    stack.last_mut().expect("stack").1 = u.span;
                    self.visit(target, bytes, loader, stack);
                }
                Err(why) => self.diagnostics.push(
                    Diagnostic::error(
                        Code::UseNotFound,
                        u.span,
                        format!("cannot read `{}`: {why}", u.value),
                    )
                    .with_span_label(format!("resolved to `{target}`")),
                ),
            }
        }
        stack.pop();
        self.order.push(id);
        id
    }

    pub fn syntax(&self, id: FileId) -> &SyntaxFile {
        &self.syntax[id.0 as usize]
    }

    /// The entries of all files in splice order, `use` statements dropped.
    pub fn merged_entries(&self) -> Vec<Entry> {
        self.order
            .iter()
            .flat_map(|id| self.syntax[id.0 as usize].entries.iter())
            .filter(|e| !matches!(e, Entry::Use(_)))
            .cloned()
            .collect()
    }

    /// Like [`Document::merged_entries`], borrowed.
    pub fn merged_refs(&self) -> Vec<&Entry> {
        self.order
            .iter()
            .flat_map(|id| self.syntax[id.0 as usize].entries.iter())
            .filter(|e| !matches!(e, Entry::Use(_)))
            .collect()
    }

    /// Names of the variants, in order of definition.
    pub fn variants(&self) -> Vec<Spanned<String>> {
        self.order
            .iter()
            .flat_map(|id| self.syntax[id.0 as usize].entries.iter())
            .filter_map(|e| match e {
                Entry::Block(b) if b.kind.value == "variant" => {
                    b.label.as_ref().map(|l| l.name.clone())
                }
                _ => None,
            })
            .collect()
    }

    /// Build the problem for the base task (`None`) or a variant.
    pub fn lower(&self, variant: Option<&str>, loader: &dyn SourceLoader) -> Lowered {
        crate::lower::lower(self, variant, loader)
    }

    /// All diagnostics: reading and parsing, the base task and every variant (repeats removed).
    pub fn check(&self, loader: &dyn SourceLoader) -> Vec<Diagnostic> {
        let mut all = self.diagnostics.clone();
        all.extend(self.lower(None, loader).diagnostics);
        let mut seen: Vec<&str> = Vec::new();
        let variants = self.variants();
        for v in &variants {
            if seen.contains(&v.value.as_str()) {
                continue;
            }
            seen.push(&v.value);
            all.extend(self.lower(Some(&v.value), loader).diagnostics);
        }
        dedup(all)
    }
}
