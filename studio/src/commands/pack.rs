//! `locoman pack inspect PACK [--json]`: what a task pack holds, per variant (docs/packs.md).
//! A truncated, corrupted or newer-format pack is refused with the reason (exit 1).

use clap::{Args, Subcommand};
use locoman_compiler::pack::Pack;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Subcommand)]
pub enum PackCommand {
    /// Show the variants of a pack: end effectors, contacts, states, admitted pairs, sizes.
    Inspect(InspectArgs),
}

#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The pack (`*.lpk`).
    pub pack: PathBuf,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Reads and validates a pack file; the error is printable.
pub fn read_pack(path: &std::path::Path) -> Result<Pack, (ExitCode, String)> {
    let bytes = std::fs::read(path).map_err(|e| {
        (
            ExitCode::from(2),
            format!("cannot read `{}`: {e}", path.display()),
        )
    })?;
    Pack::from_bytes(&bytes).map_err(|e| (ExitCode::from(1), format!("`{}`: {e}", path.display())))
}

pub fn run(cmd: PackCommand) -> ExitCode {
    match cmd {
        PackCommand::Inspect(args) => {
            let pack = match read_pack(&args.pack) {
                Ok(p) => p,
                Err((code, msg)) => {
                    eprintln!("error: {msg}");
                    return code;
                }
            };
            let summary = pack.summary();
            let text = if args.json {
                let json = serde_json::to_string_pretty(&summary).expect("summaries serialise");
                format!("{json}\n")
            } else {
                summary.to_string()
            };
            // A closed pipe (`| head`) is not an error worth a panic.
            let _ = std::io::stdout().lock().write_all(text.as_bytes());
            ExitCode::SUCCESS
        }
    }
}
