//! From text to the syntax tree. pest types never leave this module. Parsing never fails:
//! it returns the entries it built plus diagnostics. Before pest runs, a linear pre-scan
//! rejects bracket nesting deeper than [`MAX_NESTING`], so neither pest's recursive descent
//! nor the later passes can overflow the stack.

use crate::diagnostic::{Code, Diagnostic};
use crate::span::{FileId, Span, Spanned};
use crate::syntax::*;
use pest::Parser as _;
use pest::iterators::Pair;

#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct LocoParser;

/// Deepest allowed nesting of `(`, `[` and `{` together.
pub const MAX_NESTING: usize = 64;

/// Largest accepted file (spans are `u32` byte offsets; real task files are a few kB).
pub const MAX_FILE_BYTES: usize = 64 * 1024 * 1024;

/// Parse one file's text. `file` is the id the spans will carry.
pub fn parse(file: FileId, text: &str) -> (SyntaxFile, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    if text.len() > MAX_FILE_BYTES {
        diags.push(Diagnostic::error(
            Code::TooLarge,
            Span::new(file, 0, 0),
            format!(
                "file is {} bytes; the limit is {MAX_FILE_BYTES} bytes",
                text.len()
            ),
        ));
        return (SyntaxFile::default(), diags);
    }
    if let Some(at) = too_deep(text) {
        diags.push(
            Diagnostic::error(
                Code::TooDeep,
                Span::new(file, at, at + 1),
                format!("nesting deeper than {MAX_NESTING} levels"),
            )
            .with_span_label("this bracket exceeds the limit")
            .with_help("flatten the expression with `let` constants"),
        );
        return (SyntaxFile::default(), diags);
    }
    let pairs = match LocoParser::parse(Rule::file, text) {
        Ok(p) => p,
        Err(e) => {
            // The grammar accepts every valid UTF-8 input; this is a safety net, not a path.
            let at = match e.location {
                pest::error::InputLocation::Pos(p) => p,
                pest::error::InputLocation::Span((s, _)) => s,
            };
            diags.push(Diagnostic::error(
                Code::Syntax,
                Span::new(file, at, at),
                "the file could not be parsed",
            ));
            return (SyntaxFile::default(), diags);
        }
    };
    let mut b = Builder {
        file,
        len: text.len(),
        diags,
    };
    let mut entries = Vec::new();
    for p in pairs
        .into_iter()
        .next()
        .into_iter()
        .flat_map(|f| f.into_inner())
    {
        match p.as_rule() {
            Rule::stray_close => {
                let span = b.span(&p);
                b.diags.push(
                    Diagnostic::error(Code::StrayClose, span, "this `}` closes nothing")
                        .with_span_label("unmatched `}`"),
                );
            }
            Rule::EOI => {}
            _ => entries.push(b.entry(p)),
        }
    }
    (SyntaxFile { entries }, b.diags)
}

/// Offset of the first bracket that nests deeper than [`MAX_NESTING`], skipping strings and
/// comments.
fn too_deep(text: &str) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(i);
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}

struct Builder {
    file: FileId,
    /// Length of the whole text.
    len: usize,
    diags: Vec<Diagnostic>,
}

impl Builder {
    /// The pair's span without the whitespace and comments pest's implicit skipping leaves
    /// at the end of rules with optional or repeated tails.
    fn span(&self, p: &Pair<Rule>) -> Span {
        let s = p.as_span();
        let text = p.as_str();
        // Skipped trivia always ends in whitespace (a comment's newline) unless it runs to the
        // end of the file, so most pairs need no scan.
        let clean = text
            .as_bytes()
            .last()
            .is_none_or(|b| !b.is_ascii_whitespace())
            && s.end() < self.len;
        let len = if clean { text.len() } else { trimmed_len(text) };
        Span::new(self.file, s.start(), s.start() + len)
    }

    fn spanned(&self, p: &Pair<Rule>) -> Spanned<String> {
        Spanned::new(p.as_str().to_string(), self.span(p))
    }

    fn entry(&mut self, p: Pair<Rule>) -> Entry {
        let span = self.span(&p);
        match p.as_rule() {
            Rule::use_stmt => {
                let s = p.into_inner().nth(1).expect("use has a string");
                Entry::Use(UseStmt {
                    path: Spanned::new(string_value(&s), self.span(&s)),
                    span,
                })
            }
            Rule::let_stmt => {
                let mut it = p.into_inner().skip(1);
                let name = self.spanned(&it.next().expect("let name"));
                let value = self.assign(it.next().expect("let value"));
                Entry::Let(LetStmt { name, value, span })
            }
            Rule::remove_stmt => {
                let path = self.path(p.into_inner().nth(1).expect("remove path"));
                Entry::Remove(RemoveStmt { path, span })
            }
            Rule::forbid_stmt => {
                let mut it = p.into_inner();
                let ee = self.expr_from_reference(it.nth(1).expect("forbid ee"));
                let aff = self.expr_from_reference(it.nth(1).expect("forbid affordance"));
                Entry::Forbid(ForbidStmt {
                    end_effector: ee,
                    affordance: aff,
                    span,
                })
            }
            Rule::repeat_stmt => {
                let mut it = p.into_inner().skip(1);
                let var = self.spanned(&it.next().expect("repeat var"));
                let range = self.expr(it.nth(1).expect("repeat range"));
                let open_brace = self.span(&it.next().expect("repeat brace"));
                let (entries, closed) = self.body(it);
                let entries = std::sync::Arc::new(entries);
                if !closed {
                    self.unclosed(open_brace, "generator");
                }
                Entry::Repeat(Repeat {
                    var,
                    range,
                    entries,
                    closed,
                    open_brace,
                    span,
                })
            }
            Rule::property => {
                let mut it = p.into_inner();
                let key = self.path(it.next().expect("key"));
                let value = self.assign(it.next().expect("value"));
                Entry::Property(Property { key, value, span })
            }
            Rule::block => {
                let mut it = p.into_inner().peekable();
                let kind = self.spanned(&it.next().expect("kind"));
                let label = if it.peek().map(|p| p.as_rule()) == Some(Rule::label) {
                    Some(self.label(it.next().expect("label")))
                } else {
                    None
                };
                let open_brace = self.span(&it.next().expect("brace"));
                let (entries, closed) = self.body(it);
                let entries = std::sync::Arc::new(entries);
                if !closed {
                    self.unclosed(open_brace, &format!("`{}` block", kind.value));
                }
                Entry::Block(Block {
                    kind,
                    label,
                    entries,
                    closed,
                    open_brace,
                    span,
                })
            }
            Rule::bad => {
                let bad = self.bad(&p);
                self.diags.push(
                    Diagnostic::error(Code::Syntax, bad.error_at, bad.message.clone())
                        .with_label(span, "this entry was skipped"),
                );
                Entry::Bad(bad)
            }
            r => unreachable!("entry rule {r:?}"),
        }
    }

    fn body<'a>(&mut self, it: impl Iterator<Item = Pair<'a, Rule>>) -> (Vec<Entry>, bool) {
        let mut entries = Vec::new();
        let mut closed = false;
        for p in it {
            if p.as_rule() == Rule::rbrace {
                closed = true;
            } else {
                entries.push(self.entry(p));
            }
        }
        (entries, closed)
    }

    fn unclosed(&mut self, open: Span, what: &str) {
        self.diags.push(
            Diagnostic::error(Code::Unclosed, open, format!("this {what} is never closed"))
                .with_span_label("opened here")
                .with_help("add the missing `}`"),
        );
    }

    fn label(&mut self, p: Pair<Rule>) -> Label {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let name = self.spanned(&it.next().expect("label name"));
        let index = it
            .next()
            .map(|i| self.expr(i.into_inner().next().expect("index expr")));
        Label { name, index, span }
    }

    fn path(&mut self, p: Pair<Rule>) -> Path {
        let span = self.span(&p);
        let segments = p.into_inner().map(|s| self.spanned(&s)).collect();
        Path { segments, span }
    }

    /// Explain a `bad` line by re-parsing it strictly and reporting where that fails.
    fn bad(&mut self, p: &Pair<Rule>) -> Bad {
        let text = p.as_str();
        let start = p.as_span().start();
        let (offset, message) = match LocoParser::parse(Rule::strict_entry, text) {
            Ok(_) => (0, "this entry could not be read".to_string()),
            Err(e) => {
                let at = match e.location {
                    pest::error::InputLocation::Pos(p) => p,
                    pest::error::InputLocation::Span((s, _)) => s,
                };
                let expected = match &e.variant {
                    pest::error::ErrorVariant::ParsingError { positives, .. } => {
                        describe_expected(positives)
                    }
                    pest::error::ErrorVariant::CustomError { message } => message.clone(),
                };
                let found = text[at..].chars().next();
                if found == Some('"') && !text[at + 1..].contains('"') {
                    return self.bad_at(
                        text,
                        start,
                        at,
                        "this quoted text is missing its closing `\"`".to_string(),
                    );
                }
                let found = match found {
                    Some(c) if !c.is_whitespace() => {
                        format!("found `{}`", first_token(&text[at..]))
                    }
                    _ => "found the end of the line".to_string(),
                };
                (at, format!("expected {expected}, {found}"))
            }
        };
        self.bad_at(text, start, offset, message)
    }

    fn bad_at(&self, text: &str, start: usize, offset: usize, message: String) -> Bad {
        let span = Span::new(self.file, start, start + trimmed_len(text).max(1));
        let tok = first_token(&text[offset..]).len().max(1);
        let end = (start + offset + tok)
            .min(start + text.len())
            .max(start + offset);
        Bad {
            text: text.to_string(),
            message,
            error_at: Span::new(self.file, start + offset, end),
            span,
        }
    }

    /// `= value`: the expression inside.
    fn assign(&mut self, p: Pair<Rule>) -> Expr {
        let value = p
            .into_inner()
            .find(|q| q.as_rule() == Rule::value)
            .expect("assign value");
        self.expr(value.into_inner().next().expect("value expr"))
    }

    fn expr_from_reference(&mut self, p: Pair<Rule>) -> Expr {
        let span = self.span(&p);
        Expr {
            kind: self.reference(p),
            span,
        }
    }

    fn reference(&mut self, p: Pair<Rule>) -> ExprKind {
        let segs = p
            .into_inner()
            .map(|s| match s.as_rule() {
                Rule::ident => RefSeg::Name(self.spanned(&s)),
                Rule::index => RefSeg::Index(self.expr(s.into_inner().next().expect("index expr"))),
                r => unreachable!("reference part {r:?}"),
            })
            .collect();
        ExprKind::Ref(segs)
    }

    fn expr(&mut self, p: Pair<Rule>) -> Expr {
        let span = self.span(&p);
        match p.as_rule() {
            Rule::expr => {
                let mut it = p.into_inner();
                let lo = self.expr(it.next().expect("sum"));
                match it.nth(1) {
                    Some(hi) => {
                        let hi = self.expr(hi);
                        Expr {
                            kind: ExprKind::Range {
                                lo: Box::new(lo),
                                hi: Box::new(hi),
                            },
                            span,
                        }
                    }
                    None => lo,
                }
            }
            Rule::sum | Rule::product => {
                let mut it = p.into_inner();
                let first = self.expr(it.next().expect("operand"));
                let mut rest = Vec::new();
                while let (Some(op), Some(rhs)) = (it.next(), it.next()) {
                    let op = match op.as_str() {
                        "+" => BinOp::Add,
                        "-" => BinOp::Sub,
                        "*" => BinOp::Mul,
                        _ => BinOp::Div,
                    };
                    rest.push((op, self.expr(rhs)));
                }
                if rest.is_empty() {
                    first
                } else {
                    Expr {
                        kind: ExprKind::Chain {
                            first: Box::new(first),
                            rest,
                        },
                        span,
                    }
                }
            }
            Rule::unary => {
                let mut negs = 0usize;
                let mut atom = None;
                for q in p.into_inner() {
                    if q.as_rule() == Rule::neg {
                        negs += 1;
                    } else {
                        atom = Some(self.expr(q));
                    }
                }
                let atom = atom.expect("unary atom");
                // Repeated minus signs collapse to their parity: no deep trees.
                if negs % 2 == 1 {
                    Expr {
                        kind: ExprKind::Neg(Box::new(atom)),
                        span,
                    }
                } else {
                    atom
                }
            }
            Rule::quantity => {
                let mut it = p.into_inner();
                let text = it.next().expect("number").as_str().to_string();
                let unit = it.next().map(|u| self.spanned(&u));
                Expr {
                    kind: ExprKind::Number { text, unit },
                    span,
                }
            }
            Rule::string => Expr {
                kind: ExprKind::Str(string_value(&p)),
                span,
            },
            Rule::boolean => Expr {
                kind: ExprKind::Bool(p.as_str() == "true"),
                span,
            },
            Rule::reference => Expr {
                kind: self.reference(p),
                span,
            },
            Rule::call_or_reference => {
                let mut it = p.clone().into_inner();
                let name = self.spanned(&it.next().expect("name"));
                match it.next() {
                    Some(args) if args.as_rule() == Rule::call_args => {
                        let args = args
                            .into_inner()
                            .filter(|q| q.as_rule() == Rule::expr)
                            .map(|q| self.expr(q))
                            .collect();
                        Expr {
                            kind: ExprKind::Call { name, args },
                            span,
                        }
                    }
                    _ => Expr {
                        kind: self.reference(p),
                        span,
                    },
                }
            }
            Rule::list => {
                let items = p
                    .into_inner()
                    .filter(|q| q.as_rule() == Rule::expr)
                    .map(|q| self.expr(q))
                    .collect();
                Expr {
                    kind: ExprKind::List(items),
                    span,
                }
            }
            Rule::paren => {
                let inner = self.expr(p.into_inner().next().expect("paren expr"));
                Expr {
                    kind: ExprKind::Paren(Box::new(inner)),
                    span,
                }
            }
            r => unreachable!("expression rule {r:?}"),
        }
    }
}

/// Length of `text` without trailing whitespace and line comments. Strings never span lines,
/// so scanning the last line from its start finds comments reliably.
fn trimmed_len(text: &str) -> usize {
    let mut end = text.len();
    loop {
        end = text[..end].trim_end().len();
        let line_start = text[..end].rfind('\n').map_or(0, |i| i + 1);
        match comment_start(&text[line_start..end]) {
            Some(c) => end = line_start + c,
            None => return end,
        }
    }
}

/// Offset of a `//` comment in one line, outside string literals.
fn comment_start(line: &str) -> Option<usize> {
    let b = line.as_bytes();
    let mut i = 0;
    let mut in_str = false;
    while i < b.len() {
        match b[i] {
            b'\\' if in_str => i += 1,
            b'"' => in_str = !in_str,
            b'/' if !in_str && b.get(i + 1) == Some(&b'/') => return Some(i),
            _ => {}
        }
        i += 1;
    }
    None
}

/// The contents of a string literal with `\"`, `\\`, `\n` and `\t` unescaped.
fn string_value(p: &Pair<Rule>) -> String {
    let raw = p.as_str();
    let inner = &raw[1..raw.len() - 1];
    let mut out = String::with_capacity(inner.len());
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some(o) => out.push(o),
                None => {}
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The leading token of some text: a word, or a single character.
fn first_token(text: &str) -> &str {
    let end = text
        .char_indices()
        .find(|(_, c)| !(c.is_alphanumeric() || *c == '_' || *c == '.'))
        .map_or(text.len(), |(i, _)| i);
    if end == 0 {
        text.char_indices().nth(1).map_or(text, |(i, _)| &text[..i])
    } else {
        &text[..end]
    }
}

fn describe_expected(rules: &[Rule]) -> String {
    let mut names: Vec<&str> = rules.iter().filter_map(|r| rule_name(*r)).collect();
    names.sort_unstable();
    names.dedup();
    match names.len() {
        0 => "a property (`key = value`) or a block (`kind name { ... }`)".to_string(),
        1 => names[0].to_string(),
        _ => {
            let last = names.pop().expect("non-empty");
            format!("{} or {last}", names.join(", "))
        }
    }
}

fn rule_name(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::ident | Rule::path | Rule::path_seg | Rule::label => "a name",
        Rule::eq | Rule::assign => "`=`",
        Rule::value => "a value on the same line",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::rparen => "`)`",
        Rule::rbracket => "`]`",
        Rule::comma => "`,`",
        Rule::expr
        | Rule::sum
        | Rule::product
        | Rule::unary
        | Rule::quantity
        | Rule::reference
        | Rule::call_or_reference => "a value",
        Rule::string => "a quoted path",
        Rule::kw_with => "`with`",
        Rule::kw_in => "`in`",
        Rule::range_op => "`..`",
        Rule::add_op | Rule::mul_op => "an operator",
        Rule::unit => "a unit",
        Rule::EOI => "the end of the entry",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_ok(src: &str) -> SyntaxFile {
        let (f, d) = parse(FileId(0), src);
        assert!(d.is_empty(), "{d:#?}");
        f
    }

    #[test]
    fn parses_blocks_properties_and_units() {
        let f = parse_ok(
            "robot r {\n  mass = 2 kg // c\n  k = 1.5 N*m/rad\n  inner x[2] { a = [1, 2,] }\n}\n",
        );
        let Entry::Block(b) = &f.entries[0] else {
            panic!()
        };
        assert_eq!(b.kind.value, "robot");
        assert_eq!(b.entries.len(), 3);
        let Entry::Property(p) = &b.entries[1] else {
            panic!()
        };
        let ExprKind::Number { text, unit } = &p.value.kind else {
            panic!()
        };
        assert_eq!(
            (text.as_str(), unit.as_ref().unwrap().value.as_str()),
            ("1.5", "N*m/rad")
        );
    }

    #[test]
    fn spans_exclude_trailing_comments() {
        let src = "a = 1 + 2 // c\nb = \"x//y\" // d\n";
        let f = parse_ok(src);
        let spans: Vec<&str> = f.entries.iter().map(|e| &src[e.span().range()]).collect();
        assert_eq!(spans, ["a = 1 + 2", "b = \"x//y\""]);
    }

    #[test]
    fn unit_does_not_swallow_next_key() {
        let f = parse_ok("base { x = 0 y = 0 }");
        let Entry::Block(b) = &f.entries[0] else {
            panic!()
        };
        assert_eq!(b.entries.len(), 2);
    }

    #[test]
    fn recovers_after_bad_lines() {
        let (f, d) = parse(FileId(0), "a {\n  x = = 1\n  y = 2\n}\nz = 3 }\n");
        assert_eq!(d.len(), 2, "{d:#?}");
        assert_eq!(d[0].code, Code::Syntax);
        assert!(
            d[0].message.contains("expected a value"),
            "{}",
            d[0].message
        );
        assert_eq!(d[1].code, Code::StrayClose);
        assert_eq!(f.entries.len(), 2);
    }

    #[test]
    fn reports_unclosed_blocks() {
        let (_, d) = parse(FileId(0), "a {\n  b {\n  x = 1\n}\n");
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].code, Code::Unclosed);
        assert_eq!(d[0].span.start, 2);
    }

    #[test]
    fn long_chains_and_minus_runs_stay_flat() {
        let src = format!(
            "x = 1{}\ny = {}1\n",
            " + 1".repeat(100_000),
            "-".repeat(100_001)
        );
        let f = parse_ok(&src);
        let Entry::Property(p) = &f.entries[1] else {
            panic!()
        };
        assert!(
            matches!(p.value.kind, ExprKind::Neg(ref e) if matches!(e.kind, ExprKind::Number { .. }))
        );
    }

    #[test]
    fn the_deepest_allowed_nesting_fits_a_small_stack() {
        let t = std::thread::Builder::new().stack_size(1 << 20).spawn(|| {
            let half = MAX_NESTING / 2;
            let src = format!(
                "{}x = {}1{}\n{}",
                "a {\n".repeat(half),
                "(".repeat(half),
                ")".repeat(half),
                "}\n".repeat(half)
            );
            let (f, d) = parse(FileId(0), &src);
            assert!(d.is_empty(), "{d:#?}");
            let doc = crate::Document::from_text("t.loco", &src, &crate::MemoryLoader::new());
            let _ = doc.check(&crate::MemoryLoader::new());
            let _ = crate::format::format_file(&f, &src);
        });
        t.expect("spawn").join().expect("no stack overflow");
    }

    #[test]
    fn deep_nesting_is_rejected_before_parsing() {
        let src = format!("x = {}1{}", "(".repeat(100_000), ")".repeat(100_000));
        let (_, d) = parse(FileId(0), &src);
        assert_eq!(d[0].code, Code::TooDeep);
        assert_eq!(d[0].span.start as usize, MAX_NESTING + 4);
    }
}
