//! `locoman check FILE…`: load each task file with everything it `use`s, check the base task
//! and every variant — the language's structural checks and the compiler's semantic ones
//! (names bound to the URDF, affordances on their shapes, a collision-free start, …) — and print
//! the diagnostics (miette, or JSON for editors). Exit 0 when
//! no errors (warnings allowed), 1 when any file has errors, 2 when a file cannot be read.

use clap::{Args, ValueEnum};
use locoman_compiler::ir::compile_document;
use locoman_dsl::{Diagnostic, Document, Severity, SourceLoader, SourceMap};
use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman check examples/door.loco\n  locoman check examples/*.loco --format json"
)]
pub struct CheckArgs {
    /// Task files (`*.loco`) to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output format of the diagnostics.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Rendered with source excerpts, on stderr.
    Human,
    /// One JSON document on stdout.
    Json,
}

/// Reads task files from the filesystem for the dsl (which does no IO itself).
pub struct FsLoader;

impl SourceLoader for FsLoader {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            _ => e.to_string(),
        })
    }
}

pub fn run(args: CheckArgs) -> ExitCode {
    let mut errors = 0usize;
    let mut warnings = 0usize;
    let mut io_failed = false;
    let mut json_files = Vec::new();
    for file in &args.files {
        let path = file.to_string_lossy().into_owned();
        let doc = match Document::load(&path, &FsLoader) {
            Ok(d) => d,
            Err(why) => {
                eprintln!("error: cannot read `{path}`: {why}");
                io_failed = true;
                continue;
            }
        };
        let diags = compile_document(&doc, &FsLoader).diagnostics;
        errors += diags
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        warnings += diags
            .iter()
            .filter(|d| d.severity == Severity::Warning)
            .count();
        match args.format {
            Format::Human => eprint!("{}", render(&doc.sources, &diags)),
            Format::Json => json_files.push(serde_json::json!({
                "file": path,
                "variants": doc.variants().iter().map(|v| v.value.clone()).collect::<Vec<_>>(),
                "diagnostics": diags.iter().map(|d| to_json(&doc.sources, d)).collect::<Vec<_>>(),
            })),
        }
    }
    match args.format {
        Format::Human => {
            if errors + warnings > 0 {
                eprintln!(
                    "{errors} error(s), {warnings} warning(s) in {} file(s)",
                    args.files.len()
                );
            }
        }
        Format::Json => {
            let doc =
                serde_json::json!({ "files": json_files, "errors": errors, "warnings": warnings });
            println!(
                "{}",
                serde_json::to_string_pretty(&doc).expect("JSON values serialise")
            );
        }
    }
    if io_failed {
        ExitCode::from(2)
    } else if errors > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// A dsl diagnostic with the source it points into, in the shape miette renders.
#[derive(Debug)]
struct Rendered {
    diag: Diagnostic,
    source: NamedSource<String>,
    labels: Vec<LabeledSpan>,
    help: Option<String>,
}

impl std::fmt::Display for Rendered {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.diag.message)
    }
}

impl std::error::Error for Rendered {}

impl miette::Diagnostic for Rendered {
    fn code<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        Some(Box::new(self.diag.code.as_str()))
    }
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.diag.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.source)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(self.labels.iter().cloned()))
    }
}

fn rendered(sources: &SourceMap, d: &Diagnostic) -> Rendered {
    let file = sources.get(d.span.file);
    let primary_text = if d.span_label.is_empty() {
        None
    } else {
        Some(d.span_label.clone())
    };
    let mut labels = vec![LabeledSpan::new_primary_with_span(
        primary_text,
        (d.span.start as usize, d.span.len()),
    )];
    let mut notes = Vec::new();
    for l in &d.labels {
        if l.span.file == d.span.file {
            labels.push(LabeledSpan::new_with_span(
                Some(l.message.clone()),
                (l.span.start as usize, l.span.len()),
            ));
        } else {
            notes.push(format!("{}: {}", sources.location(l.span), l.message));
        }
    }
    let mut help = d.help.clone();
    if let Some(s) = &d.suggestion
        && help.is_none()
    {
        help = Some(format!("replace with `{}`", s.replacement));
    }
    if !notes.is_empty() {
        let n = notes.join("\n");
        help = Some(match help {
            Some(h) => format!("{h}\n{n}"),
            None => n,
        });
    }
    Rendered {
        diag: d.clone(),
        source: NamedSource::new(file.path.clone(), file.text.clone()),
        labels,
        help,
    }
}

/// Render diagnostics for a terminal (colour only when stderr is one and `NO_COLOR` is unset).
pub fn render(sources: &SourceMap, diags: &[Diagnostic]) -> String {
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let theme = if color {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    };
    let handler = GraphicalReportHandler::new_themed(theme).with_width(100);
    let mut out = String::new();
    for d in diags {
        let r = rendered(sources, d);
        if handler.render_report(&mut out, &r).is_err() {
            out.push_str(&format!(
                "{}: {}[{}]: {}\n",
                sources.location(d.span),
                if d.is_error() { "error" } else { "warning" },
                d.code,
                d.message
            ));
        }
        out.push('\n');
    }
    out
}

fn position(sources: &SourceMap, span: locoman_dsl::Span) -> serde_json::Value {
    let f = sources.get(span.file);
    let (line, column) = f.line_col(span.start);
    let (end_line, end_column) = f.line_col(span.end);
    serde_json::json!({
        "file": f.path, "start": span.start, "end": span.end,
        "line": line, "column": column, "end_line": end_line, "end_column": end_column,
    })
}

fn to_json(sources: &SourceMap, d: &Diagnostic) -> serde_json::Value {
    serde_json::json!({
        "code": d.code.as_str(),
        "severity": match d.severity { Severity::Error => "error", Severity::Warning => "warning" },
        "message": d.message,
        "span": position(sources, d.span),
        "span_label": d.span_label,
        "labels": d.labels.iter().map(|l| serde_json::json!({ "span": position(sources, l.span), "message": l.message })).collect::<Vec<_>>(),
        "help": d.help,
        "suggestion": d.suggestion.as_ref().map(|s| serde_json::json!({ "span": position(sources, s.span), "replacement": s.replacement })),
    })
}
