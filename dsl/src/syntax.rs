//! The syntax tree: what the permissive grammar accepted, before any checking. Blocks are
//! generic (`kind label { entries }`); which kinds and keys exist is decided by the checker
//! (`lower/`). Expressions keep their written form (number text, units, parentheses) so the
//! formatter can print them back. Invariant: sums and products are flat chains, never deep
//! trees, so long arithmetic cannot overflow the stack; only brackets nest, and their depth
//! is bounded by [`crate::parser::MAX_NESTING`].

use crate::span::{Span, Spanned};
use std::sync::Arc;

/// A parsed file.
#[derive(Clone, Debug, Default)]
pub struct SyntaxFile {
    pub entries: Vec<Entry>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Entry {
    Use(UseStmt),
    Let(LetStmt),
    Remove(RemoveStmt),
    Forbid(ForbidStmt),
    Repeat(Repeat),
    Property(Property),
    Block(Block),
    /// A line that did not parse; `message` explains what was expected.
    Bad(Bad),
}

impl Entry {
    pub fn span(&self) -> Span {
        match self {
            Entry::Use(x) => x.span,
            Entry::Let(x) => x.span,
            Entry::Remove(x) => x.span,
            Entry::Forbid(x) => x.span,
            Entry::Repeat(x) => x.span,
            Entry::Property(x) => x.span,
            Entry::Block(x) => x.span,
            Entry::Bad(x) => x.span,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct UseStmt {
    pub path: Spanned<String>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LetStmt {
    pub name: Spanned<String>,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RemoveStmt {
    pub path: Path,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ForbidStmt {
    pub end_effector: Expr,
    pub affordance: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Repeat {
    pub var: Spanned<String>,
    pub range: Expr,
    /// Shared so that variants copy a block only when they change it (`Arc::make_mut`).
    pub entries: Arc<Vec<Entry>>,
    /// False when the closing `}` is missing.
    pub closed: bool,
    pub open_brace: Span,
    pub span: Span,
}

/// A dotted key: `mass`, or in variants `object.door.hinge.range`.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub segments: Vec<Spanned<String>>,
    pub span: Span,
}

impl Path {
    pub fn text(&self) -> String {
        self.segments
            .iter()
            .map(|s| s.value.as_str())
            .collect::<Vec<_>>()
            .join(".")
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    pub key: Path,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub kind: Spanned<String>,
    pub label: Option<Label>,
    /// Shared so that variants copy a block only when they change it (`Arc::make_mut`).
    pub entries: Arc<Vec<Entry>>,
    pub closed: bool,
    pub open_brace: Span,
    pub span: Span,
}

/// A block's name: `handle`, or `rim[i]` inside a generator.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub name: Spanned<String>,
    pub index: Option<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Bad {
    pub text: String,
    pub message: String,
    /// Where inside the line the strict parse failed.
    pub error_at: Span,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum RefSeg {
    Name(Spanned<String>),
    Index(Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number as written, with its unit text (`1.5`, `N*m/rad`).
    Number {
        text: String,
        unit: Option<Spanned<String>>,
    },
    Str(String),
    Bool(bool),
    /// A name or dotted name: a constant, a choice (`revolute`), or a reference (`door.handle`).
    Ref(Vec<RefSeg>),
    Call {
        name: Spanned<String>,
        args: Vec<Expr>,
    },
    List(Vec<Expr>),
    Paren(Box<Expr>),
    Neg(Box<Expr>),
    /// `first op e1 op e2 ...`, all of one precedence level.
    Chain {
        first: Box<Expr>,
        rest: Vec<(BinOp, Expr)>,
    },
    Range {
        lo: Box<Expr>,
        hi: Box<Expr>,
    },
}

impl Expr {
    /// The single name of a plain reference (`revolute`, `LF_FOOT`).
    pub fn as_name(&self) -> Option<&Spanned<String>> {
        match &self.kind {
            ExprKind::Ref(segs) if segs.len() == 1 => match &segs[0] {
                RefSeg::Name(n) => Some(n),
                RefSeg::Index(_) => None,
            },
            _ => None,
        }
    }
}
