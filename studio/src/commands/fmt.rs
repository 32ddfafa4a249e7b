//! `locoman fmt FILE… [--check]`: rewrite task files in the canonical style (comments kept).
//! Files are replaced atomically (a temporary file in the same directory, then a rename) and
//! only when their text changes. `--check` writes nothing and exits 1 when a file would
//! change. Files with syntax errors are left alone and reported (exit 1); unreadable files
//! exit 2.

use super::check::render;
use clap::Args;
use locoman_dsl::SourceMap;
use locoman_dsl::format::format_source;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman fmt examples/*.loco\n  locoman fmt --check examples/*.loco"
)]
pub struct FmtArgs {
    /// Task files (`*.loco`) to format.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Do not write; exit 1 if any file is not formatted.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: FmtArgs) -> ExitCode {
    let mut changed = 0usize;
    let mut failed = false;
    let mut io_failed = false;
    for file in &args.files {
        let bytes = match std::fs::read(file) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("error: cannot read `{}`: {e}", file.display());
                io_failed = true;
                continue;
            }
        };
        let Ok(text) = String::from_utf8(bytes) else {
            eprintln!(
                "error: `{}` is not valid UTF-8; not formatted",
                file.display()
            );
            failed = true;
            continue;
        };
        let formatted = match format_source(&text) {
            Ok(f) => f,
            Err(diags) => {
                let mut sources = SourceMap::default();
                sources.add(file.to_string_lossy().into_owned(), text);
                eprint!("{}", render(&sources, &diags));
                eprintln!(
                    "error: `{}` has syntax errors; not formatted",
                    file.display()
                );
                failed = true;
                continue;
            }
        };
        if formatted == text {
            continue;
        }
        changed += 1;
        if args.check {
            println!("would reformat {}", file.display());
        } else if let Err(e) = write_atomically(file, &formatted) {
            eprintln!("error: cannot write `{}`: {e}", file.display());
            io_failed = true;
        } else {
            println!("formatted {}", file.display());
        }
    }
    if io_failed {
        ExitCode::from(2)
    } else if failed || (args.check && changed > 0) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Replace `path` with `text` so that readers see either the old or the new file, never a
/// partial one; the file's permissions are kept.
fn write_atomically(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.fmt-tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        if let Ok(meta) = std::fs::metadata(path) {
            std::fs::set_permissions(&tmp, meta.permissions())?;
        }
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
