//! The task language: grammar, typed AST with spans, structural checks, diagnostics, formatter.

pub mod diagnostic;
pub mod parser;
pub mod source;
pub mod span;
pub mod suggest;
pub mod syntax;

pub use diagnostic::{Code, Diagnostic, Label, Severity, Suggestion};
pub use source::{MemoryLoader, SourceFile, SourceLoader, SourceMap};
pub use span::{FileId, Span, Spanned};
