//! SRDF reading: only `<disable_collisions link1=".." link2=".."/>` matters to this crate.
//!
//! [`find_beside`] looks for the SRDF of a URDF where ROS packages put it: `name.srdf` next to the
//! URDF, or `../srdf/name.srdf` (the example-robot-data layout).

use crate::error::{ModelError, ModelErrorKind};
use crate::urdf::scan::line_of;
use quick_xml::Reader;
use quick_xml::events::Event;
use std::path::{Path, PathBuf};

/// A disabled pair and the line it was declared on.
#[derive(Debug, Clone, PartialEq)]
pub struct DisabledPair {
    pub link1: String,
    pub link2: String,
    pub line: usize,
}

/// Parses the `disable_collisions` entries of an SRDF document.
pub fn parse_disabled_collisions(text: &str) -> Result<Vec<DisabledPair>, ModelError> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut out = Vec::new();
    loop {
        let pos = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let at = reader.error_position() as usize;
            ModelError::new(
                ModelErrorKind::MalformedXml,
                "SRDF",
                format!("malformed XML: {e}"),
            )
            .at_line(Some(line_of(text, at)))
        })?;
        match event {
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"disable_collisions" => {
                let line = line_of(text, pos);
                let get = |k: &str| {
                    e.try_get_attribute(k)
                        .ok()
                        .flatten()
                        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
                };
                match (get("link1"), get("link2")) {
                    (Some(link1), Some(link2)) => out.push(DisabledPair { link1, link2, line }),
                    _ => {
                        return Err(ModelError::new(
                            ModelErrorKind::InvalidValue,
                            "SRDF <disable_collisions>",
                            "needs both link1 and link2 attributes",
                        )
                        .at_line(Some(line)));
                    }
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

/// The SRDF that belongs to a URDF, if one exists beside it.
pub fn find_beside(urdf: &Path) -> Option<PathBuf> {
    let stem = urdf.file_stem()?;
    let dir = urdf.parent().unwrap_or(Path::new("."));
    let mut name = stem.to_os_string();
    name.push(".srdf");
    [dir.join(&name), dir.join("..").join("srdf").join(&name)]
        .into_iter()
        .find(|p| p.is_file())
}
