//! The peer side of the Pinocchio conformance tests: the virtual environment with
//! `pin==4.0.0 libpinocchio==4.0.0` (the versions crocoddyl 3.2.1 is built against) under the
//! target directory, built on first use, and comparison helpers. Building it fails loudly —
//! the tests never skip.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The workspace's target directory (honours `CARGO_TARGET_DIR`).
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| super::common::workspace().join("target"))
}

/// Runs a command, returning its output streams in the error when it fails.
pub fn run(cmd: &mut Command) -> Result<(), String> {
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{cmd:?} failed ({}):\n{}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

/// The venv's python, built once per test process.
pub fn python() -> &'static Path {
    static PY: OnceLock<PathBuf> = OnceLock::new();
    PY.get_or_init(|| {
        let venv = target_dir().join("peer-venv");
        let py = venv.join("bin").join("python");
        let check = || {
            Command::new(&py)
                .args([
                    "-c",
                    "import pinocchio, numpy; assert pinocchio.__version__ == '4.0.0', pinocchio.__version__",
                ])
                .output()
                .is_ok_and(|o| o.status.success())
        };
        if !check() {
            let build = run(Command::new("python3").arg("-m").arg("venv").arg(&venv))
                .and_then(|_| {
                    run(Command::new(&py).args([
                        "-m",
                        "pip",
                        "install",
                        "--quiet",
                        "pin==4.0.0",
                        "libpinocchio==4.0.0",
                        "numpy",
                    ]))
                });
            if let Err(e) = build {
                panic!(
                    "cannot build the Pinocchio virtual environment at {}: {e}",
                    venv.display()
                );
            }
            assert!(
                check(),
                "Pinocchio 4.0.0 still not importable from {}",
                py.display()
            );
        }
        py
    })
}

/// A JSON array of numbers as a vector.
pub fn flat(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// max |a − b| / max(1, max |b|).
pub fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    ours.iter()
        .zip(theirs)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}
