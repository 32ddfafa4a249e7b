//! `locoman compile FILE -o NAME.lpk`: check and lower every variant of a task file and write a
//! self-contained task pack (docs/packs.md). The file is written atomically: to a temporary file
//! in the target's directory, synced, then linked (or, with `--force`, renamed) into place, so a
//! reader never sees a partial pack and an existing file is never replaced unless asked.

use clap::Args;
use locoman_compiler::ir::compile_document;
use locoman_compiler::pack::Pack;
use locoman_dsl::Document;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::check::{FsLoader, render};

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman compile examples/door.loco -o door.lpk\n  locoman pack inspect door.lpk"
)]
pub struct CompileArgs {
    /// The task file (`*.loco`).
    pub file: PathBuf,
    /// The pack to write (`NAME.lpk`).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: CompileArgs) -> ExitCode {
    let path = args.file.to_string_lossy().into_owned();
    let doc = match Document::load(&path, &FsLoader) {
        Ok(d) => d,
        Err(why) => {
            eprintln!("error: cannot read `{path}`: {why}");
            return ExitCode::from(2);
        }
    };
    let compiled = compile_document(&doc, &FsLoader);
    if !compiled.diagnostics.is_empty() {
        eprint!("{}", render(&doc.sources, &compiled.diagnostics));
    }
    if compiled.has_errors() {
        eprintln!("error: `{path}` has errors; no pack written");
        return ExitCode::from(1);
    }
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let pack = match Pack::build(&compiled, &files) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let bytes = pack.to_bytes();
    if let Err(e) = write_atomic(&args.output, &bytes, args.force) {
        eprintln!("error: cannot write `{}`: {e}", args.output.display());
        return ExitCode::from(2);
    }
    eprintln!(
        "wrote {} ({} variants, {} bytes)",
        args.output.display(),
        pack.variants.len(),
        bytes.len()
    );
    ExitCode::SUCCESS
}

/// Writes `bytes` to `target` atomically. Without `force` an existing `target` is an error
/// (`AlreadyExists`), also when it appears while writing (the final step is a hard link, which
/// never replaces a file); with `force` the final step is a rename over it.
pub fn write_atomic(target: &Path, bytes: &[u8], force: bool) -> std::io::Result<()> {
    if !force && target.exists() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            "the file exists (use --force to replace it)",
        ));
    }
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        if force {
            std::fs::rename(&tmp, target)
        } else {
            std::fs::hard_link(&tmp, target).map_err(|e| match e.kind() {
                std::io::ErrorKind::AlreadyExists => {
                    std::io::Error::new(e.kind(), "the file exists (use --force to replace it)")
                }
                _ => e,
            })?;
            std::fs::remove_file(&tmp)
        }
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "locoman-compile-test-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn never_overwrites_without_force_and_leaves_no_temp_files() {
        let d = scratch("noclobber");
        let t = d.join("a.lpk");
        write_atomic(&t, b"one", false).unwrap();
        let e = write_atomic(&t, b"two", false).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&t).unwrap(), b"one");
        write_atomic(&t, b"three", true).unwrap();
        assert_eq!(std::fs::read(&t).unwrap(), b"three");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.lpk")]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failed_write_leaves_the_target_untouched() {
        let d = scratch("missingdir");
        let t = d.join("no/such/dir/a.lpk");
        assert!(write_atomic(&t, b"x", true).is_err());
        assert!(!t.exists());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
