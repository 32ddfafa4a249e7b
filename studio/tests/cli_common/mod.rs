//! What the `locoman` command-line tests share: running the binary, its exit code, a scratch
//! directory per test, the examples' door.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the built `locoman` in `dir` without colours.
pub fn locoman(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_locoman"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .output()
        .expect("locoman runs")
}

pub fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code")
}

/// A fresh, empty directory named after the test binary, its process and `name`.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "locoman-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// The examples' door task, as an absolute path.
pub fn door() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/door.loco")
        .canonicalize()
        .expect("the examples' door")
        .to_string_lossy()
        .into_owned()
}
