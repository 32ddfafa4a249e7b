//! `locoman`: the command-line front end. Only this crate talks to the outside world
//! (files, terminal rendering, viewers); the libraries return plain data.

use clap::Parser;
use locoman_studio::commands;

fn main() -> std::process::ExitCode {
    let cli = commands::Cli::parse();
    commands::run(cli)
}
