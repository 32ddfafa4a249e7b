//! Errors and warnings of model loading.
//!
//! Every problem names the file, the line when known, and the URDF/SRDF element it concerns, so a
//! user can go straight to it. Loading never panics on bad input: it returns a [`ModelError`].
//! Recoverable problems (a missing mesh, a singular inertia on a dummy link) are [`Warning`]s kept
//! on the model.

use std::fmt;
use std::path::PathBuf;

/// What went wrong, for callers (and tests) that branch on the kind rather than the text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelErrorKind {
    /// The file could not be read.
    Io,
    /// The text is not well-formed XML, or not a `<robot>` document.
    MalformedXml,
    /// A `<joint type="...">` this library does not model (floating, planar, spherical, or unknown).
    UnknownJointType,
    /// A joint names a parent or child link that does not exist.
    MissingLink,
    /// Two links or two joints share a name.
    DuplicateName,
    /// A link has two parent joints, or a cycle of joints has no root.
    KinematicLoop,
    /// More than one link has no parent joint (or there are no links).
    MultipleRoots,
    /// Negative mass, or zero mass with non-zero inertia, or a massless robot.
    InvalidMass,
    /// An inertia tensor with a negative principal moment.
    InvalidInertia,
    /// A NaN or infinite number.
    NonFinite,
    /// Any other value out of its domain (zero joint axis, negative size, ...).
    InvalidValue,
}

/// A loading error: kind, location and a message naming the element.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    pub kind: ModelErrorKind,
    /// The file being loaded, when there is one.
    pub file: Option<PathBuf>,
    /// 1-based line of the offending element, when known.
    pub line: Option<usize>,
    /// The element, e.g. `joint "LF_HAA"` or `link "base" <inertial>`.
    pub element: String,
    pub message: String,
}

impl ModelError {
    pub(crate) fn new(
        kind: ModelErrorKind,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        ModelError {
            kind,
            file: None,
            line: None,
            element: element.into(),
            message: message.into(),
        }
    }

    pub(crate) fn at_line(mut self, line: Option<usize>) -> Self {
        if self.line.is_none() {
            self.line = line;
        }
        self
    }

    pub(crate) fn in_file(mut self, file: Option<PathBuf>) -> Self {
        if self.file.is_none() {
            self.file = file;
        }
        self
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(p), Some(l)) => write!(f, "{}:{}: ", p.display(), l)?,
            (Some(p), None) => write!(f, "{}: ", p.display())?,
            (None, Some(l)) => write!(f, "line {l}: ")?,
            (None, None) => {}
        }
        if self.element.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.element, self.message)
        }
    }
}

impl std::error::Error for ModelError {}

/// A problem that did not stop loading.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    pub line: Option<usize>,
    pub element: String,
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(l) = self.line {
            write!(f, "line {l}: ")?;
        }
        write!(f, "{}: {}", self.element, self.message)
    }
}
