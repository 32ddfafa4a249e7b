//! A first pass over the URDF text with quick-xml, before urdf-rs sees it.
//!
//! urdf-rs reports serde errors without positions; this pass checks that the document is
//! well-formed XML with a `<robot>` root, rejects joint types we do not model by name, and records
//! the line of each `<link>` and `<joint>` so later errors can point at them.

use crate::error::{ModelError, ModelErrorKind};
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};
use std::collections::{HashMap, HashSet};

/// What the first pass learnt about the document.
#[derive(Debug, Default)]
pub(crate) struct Scan {
    pub link_lines: HashMap<String, usize>,
    /// Line of the second `<link>` of a name, for duplicate-name errors.
    pub duplicate_link_lines: HashMap<String, usize>,
    pub joint_lines: HashMap<String, usize>,
    /// Links that have an explicit `<inertial>` element.
    pub explicit_inertial: HashSet<String>,
}

/// 1-based line numbers of increasing byte offsets, counting each newline once: the scan asks
/// for the line of every element in document order, and counting from the start each time made
/// loading quadratic in the file's size.
struct LineCounter<'t> {
    text: &'t str,
    offset: usize,
    line: usize,
}

impl<'t> LineCounter<'t> {
    fn new(text: &'t str) -> Self {
        LineCounter {
            text,
            offset: 0,
            line: 1,
        }
    }

    fn line_at(&mut self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        if end < self.offset {
            return line_of(self.text, end);
        }
        self.line += self.text.as_bytes()[self.offset..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.offset = end;
        self.line
    }
}

/// 1-based line number of a byte offset.
pub(crate) fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn attr(e: &BytesStart<'_>, key: &str) -> Option<String> {
    e.try_get_attribute(key)
        .ok()
        .flatten()
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

const JOINT_TYPES: [&str; 4] = ["revolute", "continuous", "prismatic", "fixed"];

/// Numeric attributes of URDF elements and how many numbers each holds.
fn numeric_arity(attribute: &str) -> Option<usize> {
    match attribute {
        "xyz" | "rpy" | "size" | "scale" => Some(3),
        "value" | "ixx" | "ixy" | "ixz" | "iyy" | "iyz" | "izz" | "radius" | "length" | "lower"
        | "upper" | "effort" | "velocity" | "damping" | "friction" => Some(1),
        _ => None,
    }
}

/// The `<link>` or `<joint>` being read, and which sub-elements it has (as paths such as
/// `inertial/mass`).
struct Owner {
    element: String,
    line: usize,
    is_joint: bool,
    seen: HashSet<String>,
}

impl Owner {
    /// Sub-elements urdf-rs requires, checked here so the error names the element.
    fn check_complete(&self) -> Result<(), ModelError> {
        let required: &[&str] = if self.is_joint {
            &["parent", "child"]
        } else if self.seen.contains("inertial") {
            &["inertial/mass", "inertial/inertia"]
        } else {
            &[]
        };
        for r in required {
            if !self.seen.contains(*r) {
                let tag = r.rsplit('/').next().unwrap_or(r);
                return Err(ModelError::new(
                    ModelErrorKind::MalformedXml,
                    &self.element,
                    format!("missing required <{tag}> element"),
                )
                .at_line(Some(self.line)));
            }
        }
        Ok(())
    }
}

/// Checks that every numeric attribute of `e` parses (NaN and inf parse; they are rejected later
/// with the element named).
fn check_numbers(
    e: &BytesStart<'_>,
    tag: &str,
    owner: &str,
    line: usize,
) -> Result<(), ModelError> {
    for a in e.attributes().flatten() {
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let Some(n) = numeric_arity(&key) else {
            continue;
        };
        let value = a
            .unescape_value()
            .map(|v| v.into_owned())
            .unwrap_or_default();
        let parts: Vec<&str> = value.split_whitespace().collect();
        if parts.len() != n || parts.iter().any(|p| p.parse::<f64>().is_err()) {
            let want = if n == 1 {
                "a number".to_string()
            } else {
                format!("{n} numbers")
            };
            return Err(ModelError::new(
                ModelErrorKind::InvalidValue,
                owner,
                format!("<{tag} {key}=\"{value}\">: expected {want}"),
            )
            .at_line(Some(line)));
        }
    }
    Ok(())
}

pub(crate) fn scan(text: &str) -> Result<Scan, ModelError> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut out = Scan::default();
    // Stack of open element names; the link name of the enclosing <link>, if any.
    let mut lines = LineCounter::new(text);
    let mut stack: Vec<String> = Vec::new();
    let mut current_link: Option<String> = None;
    let mut owner: Option<Owner> = None;
    let mut saw_root = false;
    loop {
        let pos = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let at = reader.error_position() as usize;
            ModelError::new(
                ModelErrorKind::MalformedXml,
                "",
                format!("malformed XML: {e}"),
            )
            .at_line(Some(line_of(text, at)))
        })?;
        let (start, empty) = match &event {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            Event::End(_) => {
                stack.pop();
                if stack.len() == 1 {
                    current_link = None;
                    if let Some(o) = owner.take() {
                        o.check_complete()?;
                    }
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let Some(e) = start else { continue };
        let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        let line = lines.line_at(pos);
        if stack.len() >= 2
            && let Some(o) = &mut owner
        {
            let mut path: Vec<&str> = stack[2..].iter().map(String::as_str).collect();
            path.push(&name);
            o.seen.insert(path.join("/"));
            check_numbers(&e, &name, &o.element, line)?;
        }
        if stack.len() == 1 && (name == "link" || name == "joint") && attr(&e, "name").is_none() {
            return Err(ModelError::new(
                ModelErrorKind::MalformedXml,
                format!("<{name}>"),
                "missing the name attribute",
            )
            .at_line(Some(line)));
        }
        if stack.is_empty() {
            if saw_root || name != "robot" {
                return Err(ModelError::new(
                    ModelErrorKind::MalformedXml,
                    format!("<{name}>"),
                    "the document root must be a single <robot> element",
                )
                .at_line(Some(line)));
            }
            saw_root = true;
        } else if stack.len() == 1 && name == "link" {
            let link = attr(&e, "name").unwrap_or_default();
            if out.link_lines.contains_key(&link) {
                out.duplicate_link_lines.entry(link.clone()).or_insert(line);
            } else {
                out.link_lines.insert(link.clone(), line);
            }
            owner = Some(Owner {
                element: format!("link \"{link}\""),
                line,
                is_joint: false,
                seen: HashSet::new(),
            });
            current_link = Some(link);
        } else if stack.len() == 1 && name == "joint" {
            let joint = attr(&e, "name").unwrap_or_default();
            owner = Some(Owner {
                element: format!("joint \"{joint}\""),
                line,
                is_joint: true,
                seen: HashSet::new(),
            });
            out.joint_lines.entry(joint.clone()).or_insert(line);
            let kind = attr(&e, "type").unwrap_or_default();
            if !JOINT_TYPES.contains(&kind.as_str()) {
                let why = match kind.as_str() {
                    "floating" | "planar" | "spherical" => {
                        "is not supported (only the root is floating)"
                    }
                    "" => "is missing",
                    _ => "is unknown",
                };
                return Err(ModelError::new(
                    ModelErrorKind::UnknownJointType,
                    format!("joint \"{joint}\""),
                    format!("joint type \"{kind}\" {why}; expected one of revolute, continuous, prismatic, fixed"),
                )
                .at_line(Some(line)));
            }
        } else if stack.len() == 2
            && name == "inertial"
            && let Some(link) = &current_link
        {
            out.explicit_inertial.insert(link.clone());
        }
        if empty {
            if stack.len() == 1
                && let Some(o) = owner.take()
            {
                current_link = None;
                o.check_complete()?;
            }
        } else {
            stack.push(name);
        }
    }
    if let Some(open) = stack.last() {
        return Err(ModelError::new(
            ModelErrorKind::MalformedXml,
            format!("<{open}>"),
            "malformed XML: element is never closed",
        )
        .at_line(Some(line_of(text, text.len()))));
    }
    if !saw_root {
        return Err(ModelError::new(
            ModelErrorKind::MalformedXml,
            "",
            "no <robot> element in the document",
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod line_counter_tests {
    use super::{LineCounter, line_of};

    #[test]
    fn counts_like_line_of_forwards_and_backwards() {
        let text = "a\nbb\n\nccc\nd";
        let mut lines = LineCounter::new(text);
        for offset in (0..=text.len() + 2).chain([3, 0, 9]) {
            assert_eq!(
                lines.line_at(offset),
                line_of(text, offset),
                "offset {offset}"
            );
        }
    }
}
