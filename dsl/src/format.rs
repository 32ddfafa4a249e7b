//! The formatter: prints a syntax tree back in one canonical style, keeping every comment.
//!
//! Style: two-space indentation, one entry per line, `key = value`, blocks as
//! `kind label {` … `}` (`{}` when empty), at most one blank line between entries (kept
//! where the source had one, never right after `{`), binary operators spaced, ranges and
//! units tight (`0 deg..90 deg`, `1.5 N*m/rad`), lists on one line unless that line would
//! pass [`MAX_WIDTH`], then one item per line with trailing commas. Comments on their own
//! line stay before the entry that follows them; a comment after an entry on the same line
//! stays there. Comments inside an expression move to just before its entry. Invariant:
//! formatting is idempotent, and never changes what the file means.
//! Files with syntax errors are not formatted (their diagnostics are returned instead).

use crate::diagnostic::{Diagnostic, Severity};
use crate::parser;
use crate::span::FileId;
use crate::syntax::*;

/// Longest line the formatter produces for lists before breaking them.
pub const MAX_WIDTH: usize = 100;
const INDENT: &str = "  ";

/// Format a file's text. Errors are the syntax diagnostics that prevent formatting.
pub fn format_source(text: &str) -> Result<String, Vec<Diagnostic>> {
    let (file, diags) = parser::parse(FileId(0), text);
    let errors: Vec<Diagnostic> = diags
        .into_iter()
        .filter(|d| d.severity == Severity::Error)
        .collect();
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(format_file(&file, text))
}

#[derive(Debug)]
struct Comment {
    start: usize,
    end: usize,
}

/// Line comments outside string literals.
fn scan_comments(text: &str) -> Vec<Comment> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                let start = i;
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                out.push(Comment { start, end: i });
            }
            _ => i += 1,
        }
    }
    out
}

struct Printer<'t> {
    text: &'t str,
    comments: Vec<Comment>,
    next: usize,
    out: String,
    line_starts: Vec<usize>,
}

/// Format an already parsed, error-free file.
pub fn format_file(file: &SyntaxFile, text: &str) -> String {
    let mut line_starts = vec![0];
    line_starts.extend(
        text.bytes()
            .enumerate()
            .filter(|(_, c)| *c == b'\n')
            .map(|(i, _)| i + 1),
    );
    let mut p = Printer {
        text,
        comments: scan_comments(text),
        next: 0,
        out: String::new(),
        line_starts,
    };
    p.entries(&file.entries, 0, text.len(), true);
    while p.out.ends_with("\n\n") {
        p.out.pop();
    }
    if !p.out.is_empty() && !p.out.ends_with('\n') {
        p.out.push('\n');
    }
    p.out
}

impl Printer<'_> {
    fn line_of(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= offset)
    }

    fn comment_text(&self, c: &Comment) -> &str {
        self.text[c.start..c.end].trim_end()
    }

    fn indent(&mut self, level: usize) {
        for _ in 0..level {
            self.out.push_str(INDENT);
        }
    }

    /// Was there an empty line in the source between `from` and `to`?
    fn blank_between(&self, from: usize, to: usize) -> bool {
        let gap = &self.text[from.min(to)..to];
        let mut lines = gap.split('\n');
        lines.next();
        let mut middle: Vec<&str> = lines.collect();
        middle.pop();
        middle.iter().any(|l| l.trim().is_empty())
    }

    /// Print own-line comments starting before `limit`; `prev_end` tracks blank lines.
    fn leading_comments(&mut self, limit: usize, level: usize, prev_end: &mut Option<usize>) {
        while self.next < self.comments.len() && self.comments[self.next].start < limit {
            let c = &self.comments[self.next];
            let (start, end) = (c.start, c.end);
            if prev_end.is_some_and(|p| self.blank_between(p, start)) {
                self.out.push('\n');
            }
            self.indent(level);
            let t = self.comment_text(&self.comments[self.next]).to_string();
            self.out.push_str(&t);
            self.out.push('\n');
            self.next += 1;
            *prev_end = Some(end);
        }
    }

    /// Append a comment that starts on the same line as `end_offset` (and before `limit`).
    fn trailing_comment(&mut self, end_offset: usize, limit: usize) -> Option<usize> {
        let c = self.comments.get(self.next)?;
        if c.start < limit
            && c.start >= end_offset
            && self.line_of(c.start) == self.line_of(end_offset.saturating_sub(1))
        {
            let end = c.end;
            let t = self.comment_text(c).to_string();
            self.out.push(' ');
            self.out.push_str(&t);
            self.next += 1;
            return Some(end);
        }
        None
    }

    fn entries(&mut self, entries: &[Entry], level: usize, limit: usize, top: bool) {
        let mut prev_end: Option<usize> = None;
        for (i, e) in entries.iter().enumerate() {
            let span = e.span();
            let (start, end) = (span.start as usize, span.end as usize);
            self.leading_comments(start, level, &mut prev_end);
            if prev_end.is_some_and(|p| self.blank_between(p, start))
                || (top
                    && i > 0
                    && prev_end.is_some()
                    && self.blank_between(prev_end.unwrap_or(0), start))
            {
                self.out.push('\n');
            }
            // Comments inside a non-block entry move before it.
            if !matches!(e, Entry::Block(_) | Entry::Repeat(_)) {
                let mut dummy = None;
                self.leading_comments(end, level, &mut dummy);
            }
            self.indent(level);
            self.entry(e, level);
            let next_start = entries
                .get(i + 1)
                .map_or(limit, |n| n.span().start as usize);
            let trailing = self.trailing_comment(end, next_start);
            self.out.push('\n');
            prev_end = Some(trailing.unwrap_or(end));
        }
        // Comments after the last entry, before the closing brace.
        let mut p = prev_end;
        self.leading_comments(limit, level, &mut p);
    }

    fn entry(&mut self, e: &Entry, level: usize) {
        match e {
            Entry::Use(u) => {
                self.out.push_str("use ");
                self.out.push_str(&quote(&u.path.value));
            }
            Entry::Let(l) => {
                let prefix = format!("let {} = ", l.name.value);
                self.out.push_str(&prefix);
                let col = level * INDENT.len() + prefix.len();
                let v = expr(&l.value, level, col);
                self.out.push_str(&v);
            }
            Entry::Remove(r) => {
                self.out.push_str("remove ");
                self.out.push_str(&path(&r.path));
            }
            Entry::Forbid(f) => {
                let s = format!(
                    "forbid {} with {}",
                    expr(&f.end_effector, level, 0),
                    expr(&f.affordance, level, 0)
                );
                self.out.push_str(&s);
            }
            Entry::Property(p) => {
                let prefix = format!("{} = ", path(&p.key));
                self.out.push_str(&prefix);
                let col = level * INDENT.len() + prefix.len();
                let v = expr(&p.value, level, col);
                self.out.push_str(&v);
            }
            Entry::Repeat(r) => {
                let head = format!("repeat {} in {} {{", r.var.value, expr(&r.range, level, 0));
                self.block_body(
                    &head,
                    r.open_brace.start as usize,
                    &r.entries,
                    r.span.end as usize,
                    level,
                );
            }
            Entry::Block(b) => {
                let mut head = b.kind.value.clone();
                if let Some(l) = &b.label {
                    head.push(' ');
                    head.push_str(&l.name.value);
                    if let Some(ix) = &l.index {
                        head.push('[');
                        head.push_str(&expr(ix, level, 0));
                        head.push(']');
                    }
                }
                head.push_str(" {");
                // Comments between the kind and `{` go before the block.
                let brace = b.open_brace.start as usize;
                if self
                    .comments
                    .get(self.next)
                    .is_some_and(|c| c.start < brace)
                {
                    // The block header was already indented; put the comments on lines above.
                    let saved = std::mem::take(&mut self.out);
                    let trimmed_len = saved.trim_end_matches(' ').len();
                    self.out = saved[..trimmed_len].to_string();
                    let mut dummy = None;
                    self.leading_comments(brace, level, &mut dummy);
                    self.indent(level);
                }
                self.block_body(&head, brace, &b.entries, b.span.end as usize, level);
            }
            Entry::Bad(b) => self.out.push_str(b.text.trim()),
        }
    }

    fn block_body(
        &mut self,
        head: &str,
        brace: usize,
        entries: &[Entry],
        end: usize,
        level: usize,
    ) {
        self.out.push_str(head);
        // The closing brace is the last byte of the span.
        let close = end.saturating_sub(1);
        let first_start = entries.first().map_or(close, |e| e.span().start as usize);
        let header_comment = self.trailing_comment(brace + 1, first_start);
        let has_inner_comments = self
            .comments
            .get(self.next)
            .is_some_and(|c| c.start < close);
        if entries.is_empty() && header_comment.is_none() && !has_inner_comments {
            self.out.push('}');
            return;
        }
        self.out.push('\n');
        self.entries(entries, level + 1, close, false);
        self.indent(level);
        self.out.push('}');
    }
}

fn path(p: &Path) -> String {
    p.text()
}

fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// One-line form of an expression.
fn flat(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number { text, unit } => match unit {
            Some(u) => format!("{text} {}", u.value),
            None => text.clone(),
        },
        ExprKind::Str(s) => quote(s),
        ExprKind::Bool(b) => b.to_string(),
        ExprKind::Ref(segs) => {
            let mut s = String::new();
            for (i, seg) in segs.iter().enumerate() {
                match seg {
                    RefSeg::Name(n) => {
                        if i > 0 {
                            s.push('.');
                        }
                        s.push_str(&n.value);
                    }
                    RefSeg::Index(ix) => {
                        s.push('[');
                        s.push_str(&flat(ix));
                        s.push(']');
                    }
                }
            }
            s
        }
        ExprKind::Call { name, args } => format!(
            "{}({})",
            name.value,
            args.iter().map(flat).collect::<Vec<_>>().join(", ")
        ),
        ExprKind::List(items) => format!(
            "[{}]",
            items.iter().map(flat).collect::<Vec<_>>().join(", ")
        ),
        ExprKind::Paren(inner) => format!("({})", flat(inner)),
        ExprKind::Neg(inner) => format!("-{}", flat(inner)),
        ExprKind::Chain { first, rest } => {
            let mut s = flat(first);
            for (op, r) in rest {
                s.push(' ');
                s.push_str(op.symbol());
                s.push(' ');
                s.push_str(&flat(r));
            }
            s
        }
        ExprKind::Range { lo, hi } => format!("{}..{}", flat(lo), flat(hi)),
    }
}

/// An expression starting at column `col` of a line at indentation `level`.
fn expr(e: &Expr, level: usize, col: usize) -> String {
    let one = flat(e);
    match &e.kind {
        ExprKind::List(items) if col + one.len() > MAX_WIDTH && !items.is_empty() => {
            let inner = level + 1;
            let mut s = String::from("[\n");
            for it in items {
                s.push_str(&INDENT.repeat(inner));
                s.push_str(&expr(it, inner, inner * INDENT.len()));
                s.push_str(",\n");
            }
            s.push_str(&INDENT.repeat(level));
            s.push(']');
            s
        }
        _ => one,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(s: &str) -> String {
        format_source(s).unwrap_or_else(|d| panic!("{d:#?}"))
    }

    #[test]
    fn canonical_style() {
        let src = "// head\n\n\nrobot r{mass=2  kg   // trailing\n// own line\nk = 1.5 N*m/rad\n\n\n  inner x [ 2 ]{ }\n  r = 0 deg .. -90 deg\n  l = [1,2 ,3,]\n  e = -(1+2)*3}\n";
        let want = "// head\n\nrobot r {\n  mass = 2 kg // trailing\n  // own line\n  k = 1.5 N*m/rad\n\n  inner x[2] {}\n  r = 0 deg..-90 deg\n  l = [1, 2, 3]\n  e = -(1 + 2) * 3\n}\n";
        assert_eq!(fmt(src), want);
        assert_eq!(fmt(want), want);
    }

    #[test]
    fn keeps_comments_in_odd_places() {
        let src = "a { // header\n  x = [1, // inside\n  2]\n  // last\n}\n// end\n";
        let out = fmt(src);
        for c in ["// header", "// inside", "// last", "// end"] {
            assert!(out.contains(c), "{c} lost:\n{out}");
        }
        assert_eq!(fmt(&out), out);
    }

    #[test]
    fn long_lists_break() {
        let items: Vec<String> = (0..30).map(|i| format!("[{i} m, {i} m, 0 m]")).collect();
        let src = format!("p = [{}]\n", items.join(", "));
        let out = fmt(&src);
        assert!(out.starts_with("p = [\n  [0 m, 0 m, 0 m],\n"), "{out}");
        assert_eq!(fmt(&out), out);
    }

    #[test]
    fn refuses_files_with_syntax_errors() {
        assert!(format_source("a {\n x = = 2\n}\n").is_err());
    }
}
