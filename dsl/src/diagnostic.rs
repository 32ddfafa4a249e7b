//! Diagnostics as plain data. The dsl and the compiler both report through [`Diagnostic`];
//! only studio renders them (miette, JSON). Every diagnostic has a stable [`Code`], a
//! primary span and optionally more labels, a help line and a machine-applicable suggestion.

use crate::span::Span;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
}

macro_rules! codes {
    ($($name:ident = $code:literal, $summary:literal;)*) => {
        /// Stable diagnostic codes. `E00xx` input, `E01xx` syntax, `E02xx` `use`,
        /// `E03xx` values and units, `E04xx` structure, `E05xx` variants and generators.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Code { $($name,)* }

        impl Code {
            /// All codes, in order (for the documentation table).
            pub const ALL: &'static [Code] = &[$(Code::$name,)*];

            /// `"E0101"` etc.
            pub fn as_str(self) -> &'static str {
                match self { $(Code::$name => $code,)* }
            }

            /// One line on what the code means.
            pub fn summary(self) -> &'static str {
                match self { $(Code::$name => $summary,)* }
            }
        }
    };
}

codes! {
    InvalidUtf8 = "E0001", "the file is not valid UTF-8";
    TooDeep = "E0002", "brackets or blocks nested deeper than the limit";
    EmptyFile = "E0003", "the file contains no entries";
    TooLarge = "E0004", "the file is larger than the limit";
    Syntax = "E0101", "a line that is not a valid entry";
    Unclosed = "E0102", "a block or generator without its closing `}`";
    StrayClose = "E0103", "a `}` that closes nothing";
    UseNotFound = "E0201", "a `use` target that cannot be read";
    UseCycle = "E0202", "files that `use` each other in a cycle";
    UseMisplaced = "E0203", "`use` somewhere other than the top level of a file";
    UnknownUnit = "E0301", "a unit that does not exist";
    UnitMismatch = "E0302", "a quantity with the wrong physical dimension";
    TypeMismatch = "E0303", "a value of the wrong kind (number, text, name, list ...)";
    UnknownConstant = "E0304", "a name that is neither a constant nor a generator variable";
    Arithmetic = "E0305", "arithmetic that has no finite result (e.g. division by zero)";
    DuplicateConstant = "E0306", "a constant defined twice";
    UnknownKey = "E0401", "a property or block that does not belong here";
    Duplicate = "E0402", "a property, block or name given twice";
    Missing = "E0403", "a required property or block is missing";
    OutOfRange = "E0404", "a value outside its allowed range (e.g. negative mass)";
    InvalidChoice = "E0405", "a word that is not one of the allowed choices";
    Misplaced = "E0406", "a statement that is not allowed at this place";
    UnknownReference = "E0407", "a reference to an end effector, affordance, shape, gait, posture or object that does not exist";
    Inconsistent = "E0408", "values that contradict each other";
    VariantPath = "E0501", "a variant path that matches nothing";
    DuplicateVariant = "E0502", "two variants with the same name";
    UnknownVariant = "E0503", "a requested variant that does not exist";
    BadGenerator = "E0504", "a `repeat` whose range is not a finite integer range";
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// A secondary location with a short note.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// A replacement the user (or an editor) can apply.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Suggestion {
    pub span: Span,
    pub replacement: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    pub message: String,
    /// Where the problem is.
    pub span: Span,
    /// A note shown at `span` (may be empty).
    pub span_label: String,
    pub labels: Vec<Label>,
    pub help: Option<String>,
    pub suggestion: Option<Suggestion>,
}

impl Diagnostic {
    pub fn error(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Error,
            message: message.into(),
            span,
            span_label: String::new(),
            labels: Vec::new(),
            help: None,
            suggestion: None,
        }
    }

    pub fn warning(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }

    /// The note shown under the primary span.
    pub fn with_span_label(mut self, text: impl Into<String>) -> Self {
        self.span_label = text.into();
        self
    }

    pub fn with_label(mut self, span: Span, text: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: text.into(),
        });
        self
    }

    pub fn with_help(mut self, text: impl Into<String>) -> Self {
        self.help = Some(text.into());
        self
    }

    pub fn with_suggestion(mut self, span: Span, replacement: impl Into<String>) -> Self {
        self.suggestion = Some(Suggestion {
            span,
            replacement: replacement.into(),
        });
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Diagnostics collected by one pass.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    list: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn push(&mut self, d: Diagnostic) {
        self.list.push(d);
    }

    pub fn extend(&mut self, ds: impl IntoIterator<Item = Diagnostic>) {
        self.list.extend(ds);
    }

    pub fn has_errors(&self) -> bool {
        self.list.iter().any(Diagnostic::is_error)
    }

    pub fn into_vec(self) -> Vec<Diagnostic> {
        self.list
    }

    pub fn as_slice(&self) -> &[Diagnostic] {
        &self.list
    }
}

/// Sort by location and drop exact repeats (the same error found again in another variant).
pub fn dedup(mut ds: Vec<Diagnostic>) -> Vec<Diagnostic> {
    ds.sort_by(|a, b| {
        (a.span, a.code)
            .cmp(&(b.span, b.code))
            .then_with(|| a.message.cmp(&b.message))
    });
    ds.dedup_by(|a, b| a.span == b.span && a.code == b.code && a.message == b.message);
    ds
}
