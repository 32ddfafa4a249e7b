//! The task language: grammar, typed AST with spans, structural checks, diagnostics, formatter.
