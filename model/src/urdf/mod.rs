//! URDF loading: text → validated [`RobotModel`] with fixed joints merged.
//!
//! Steps: a positional first pass ([`scan`]), parsing by urdf-rs, validation of every number and of
//! the tree (names, parents, loops, a single root), then a depth-first walk from the root that
//! creates one body per actuated joint, lumps the inertia of fixed-attached links into their body,
//! and keeps a frame for every link and fixed joint. The root link becomes the floating base.

pub(crate) mod scan;
mod tree;

use crate::error::{ModelError, ModelErrorKind, Warning};
use crate::robot::RobotModel;
use crate::srdf;
use std::path::{Path, PathBuf};

/// How to find the files a URDF refers to.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Directories searched for `package://NAME/...`: `DIR/NAME/...` is tried, and `DIR/...` when
    /// `DIR` itself is named `NAME`. Ancestors of the URDF named `NAME` and the entries of
    /// `ROS_PACKAGE_PATH` are tried after these.
    pub package_paths: Vec<PathBuf>,
    /// An SRDF to read. When `None`, one beside the URDF is used if it exists
    /// (see [`srdf::find_beside`]).
    pub srdf: Option<PathBuf>,
    /// Do not look for an SRDF beside the URDF.
    pub no_srdf: bool,
}

/// Loads a URDF file (and its SRDF, see [`LoadOptions`]).
pub fn load_urdf(path: &Path, options: &LoadOptions) -> Result<RobotModel, ModelError> {
    let file = Some(path.to_path_buf());
    let text = std::fs::read_to_string(path).map_err(|e| {
        ModelError::new(ModelErrorKind::Io, "", format!("cannot read: {e}")).in_file(file.clone())
    })?;
    let mut model =
        load_urdf_str(&text, path.parent(), options).map_err(|e| e.in_file(file.clone()))?;
    let srdf_path = match (&options.srdf, options.no_srdf) {
        (Some(p), _) => Some(p.clone()),
        (None, false) => srdf::find_beside(path),
        (None, true) => None,
    };
    if let Some(p) = srdf_path {
        apply_srdf(&mut model, &p)?;
    }
    Ok(model)
}

/// Loads a URDF from text; relative mesh paths resolve against `base_dir`. An SRDF is read only
/// when `options.srdf` names one.
pub fn load_urdf_str(
    text: &str,
    base_dir: Option<&Path>,
    options: &LoadOptions,
) -> Result<RobotModel, ModelError> {
    let mut model = build_model(text, base_dir, options)?;
    if let Some(p) = &options.srdf {
        apply_srdf(&mut model, p)?;
    }
    Ok(model)
}

fn build_model(
    text: &str,
    base_dir: Option<&Path>,
    options: &LoadOptions,
) -> Result<RobotModel, ModelError> {
    let scan = scan::scan(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        ModelError::new(
            ModelErrorKind::MalformedXml,
            "<robot>",
            format!("not a valid URDF: {e}"),
        )
    })?;
    tree::build(&robot, &scan, base_dir, options)
}

/// Reads an SRDF and records its disabled collision pairs on the model. Pairs naming unknown
/// links are kept out and reported as warnings.
pub fn apply_srdf(model: &mut RobotModel, path: &Path) -> Result<(), ModelError> {
    let file = Some(path.to_path_buf());
    let text = std::fs::read_to_string(path).map_err(|e| {
        ModelError::new(ModelErrorKind::Io, "SRDF", format!("cannot read: {e}"))
            .in_file(file.clone())
    })?;
    let pairs = srdf::parse_disabled_collisions(&text).map_err(|e| e.in_file(file.clone()))?;
    for p in pairs {
        let known = |n: &str| model.links.iter().any(|l| l.name == n);
        if !known(&p.link1) || !known(&p.link2) {
            model.warnings.push(Warning {
                line: Some(p.line),
                element: format!("SRDF {} <disable_collisions>", path.display()),
                message: format!(
                    "unknown link in pair (\"{}\", \"{}\"); ignored",
                    p.link1, p.link2
                ),
            });
            continue;
        }
        let pair = if p.link1 <= p.link2 {
            (p.link1, p.link2)
        } else {
            (p.link2, p.link1)
        };
        if !model.disabled_collisions.contains(&pair) {
            model.disabled_collisions.push(pair);
        }
    }
    Ok(())
}
