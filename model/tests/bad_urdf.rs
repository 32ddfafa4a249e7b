//! The bad-URDF corpus: each file in tests/bad_urdf/ states in a leading comment the error kind,
//! the line (0 = none) and a fragment of the message it must produce. Loading must return that
//! error — never panic, never succeed.

use locoman_model::{LoadOptions, ModelErrorKind, load_urdf};
use std::path::PathBuf;

fn expectation(text: &str, key: &str) -> String {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{key}: ")))
        .unwrap_or_else(|| panic!("missing `{key}:` header"))
        .to_string()
}

fn kind(name: &str) -> ModelErrorKind {
    use ModelErrorKind::*;
    match name {
        "MalformedXml" => MalformedXml,
        "UnknownJointType" => UnknownJointType,
        "MissingLink" => MissingLink,
        "DuplicateName" => DuplicateName,
        "KinematicLoop" => KinematicLoop,
        "MultipleRoots" => MultipleRoots,
        "InvalidMass" => InvalidMass,
        "InvalidInertia" => InvalidInertia,
        "NonFinite" => NonFinite,
        "InvalidValue" => InvalidValue,
        other => panic!("unknown kind {other}"),
    }
}

#[test]
fn every_bad_urdf_gives_its_stated_error() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad_urdf");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 15, "corpus too small");
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let want_kind = kind(&expectation(&text, "kind"));
        let want_line: usize = expectation(&text, "line").parse().unwrap();
        let want_text = expectation(&text, "contains");
        match load_urdf(f, &LoadOptions::default()) {
            Ok(_) => failures.push(format!("{}: loaded without error", f.display())),
            Err(e) => {
                let shown = e.to_string();
                let line_ok = if want_line == 0 {
                    e.line.is_none()
                } else {
                    e.line == Some(want_line)
                };
                if e.kind != want_kind
                    || !line_ok
                    || !shown.contains(&want_text)
                    || !shown.starts_with(&f.display().to_string())
                {
                    failures.push(format!(
                        "{}: got {:?} line {:?} \"{shown}\"; want {want_kind:?} line {want_line} containing \"{want_text}\"",
                        f.display(),
                        e.kind,
                        e.line
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn missing_file_is_an_io_error() {
    let e = load_urdf(
        std::path::Path::new("/nonexistent/robot.urdf"),
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.kind, ModelErrorKind::Io);
    assert!(
        e.to_string()
            .starts_with("/nonexistent/robot.urdf: cannot read")
    );
}
