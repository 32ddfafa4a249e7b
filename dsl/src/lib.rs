//! The task language: grammar, typed AST with spans, structural checks, diagnostics, formatter.
//!
//! Pipeline: [`Document::load`] reads a file and everything it `use`s through a
//! [`SourceLoader`] (the dsl does no IO) and parses each file into a [`syntax`] tree;
//! [`Document::lower`] applies a variant, evaluates constants and units and checks the
//! structure, giving an [`ast::Problem`]; [`Document::check`] does that for the base task and
//! all variants. Nothing here returns `Err` for bad input: every pass returns what it built
//! plus [`Diagnostic`]s. [`format`] prints a syntax tree back in canonical style.

pub mod ast;
pub mod diagnostic;
pub mod document;
pub mod eval;
pub mod format;
mod lower;
pub mod parser;
mod patch;
mod reader;
pub mod source;
pub mod span;
pub mod suggest;
pub mod syntax;
pub mod units;

pub use diagnostic::{Code, Diagnostic, Label, Severity, Suggestion};
pub use document::{Document, Lowered};
pub use source::{MemoryLoader, SourceFile, SourceLoader, SourceMap};
pub use span::{FileId, Span, Spanned};
