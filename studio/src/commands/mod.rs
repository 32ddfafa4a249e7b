//! One module per subcommand. Exit codes: 0 success, 1 diagnostics / failed check,
//! 2 usage or I/O errors.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Plan multicontact loco-manipulation behaviours from declarative task files.
#[derive(Debug, Parser)]
#[command(name = "locoman", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    // Subcommands are added here, one module each (check, fmt, model, ...).
}

pub fn run(cli: Cli) -> ExitCode {
    match cli.command {}
}
