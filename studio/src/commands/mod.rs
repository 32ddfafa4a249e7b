//! One module per subcommand. Exit codes: 0 success, 1 diagnostics / failed check,
//! 2 usage or I/O errors.

pub mod bench;
pub mod check;
pub mod compile;
pub mod explain;
pub mod fmt;
pub mod model;
pub mod pack;
pub mod plan;
pub mod solve;
pub mod track;
pub mod watch;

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
    /// Inspect robot models (URDF).
    #[command(subcommand)]
    Model(model::ModelCommand),
    /// Check task files: syntax, units, names, structure (exit 0 clean, 1 errors, 2 I/O).
    Check(check::CheckArgs),
    /// Format task files in the canonical style (`--check`: exit 1 if any would change).
    Fmt(fmt::FmtArgs),
    /// Compile a task file into a self-contained task pack (`-o NAME.lpk`), or print its OCP
    /// problem structures (`--dump-ocp`).
    Compile(compile::CompileArgs),
    /// Say which rule admits or prunes a contact switch, or list a state's admitted actions.
    Explain(explain::ExplainArgs),
    /// Inspect task packs.
    #[command(subcommand)]
    Pack(pack::PackCommand),
    /// Plan a task: contact schedule and whole-body motion (exit 0 solved, 1 not solved, 2 I/O).
    Plan(plan::PlanArgs),
    /// Solve one segment OCP for a mode and reference from the task's start (plan format).
    Solve(solve::SolveArgs),
    /// Execute a plan in the physics plant with the whole-body controller; write a tracking log.
    Track(track::TrackArgs),
    /// Watch a task file: re-check, recompile and replan on every edit, optionally shown in Rerun.
    Watch(watch::WatchArgs),
    /// Benchmark the planner over the examples (the paper's Table 1), optionally into the docs.
    Bench(bench::BenchArgs),
}

pub fn run(cli: Cli) -> ExitCode {
    match cli.command {
        Command::Model(cmd) => model::run(cmd),
        Command::Check(args) => check::run(args),
        Command::Fmt(args) => fmt::run(args),
        Command::Compile(args) => compile::run(args),
        Command::Explain(args) => explain::run(args),
        Command::Pack(cmd) => pack::run(cmd),
        Command::Plan(args) => plan::run(args),
        Command::Solve(args) => solve::run(args),
        Command::Track(args) => track::run(args),
        Command::Watch(args) => watch::run_command(args),
        Command::Bench(args) => bench::run(args),
    }
}
