//! `locoman pack inspect PACK [--json]`: what a task pack holds, per variant, and its plans
//! (docs/packs.md). A truncated, corrupted or newer-format pack is refused with the reason
//! (exit 1). Also the pack side of `locoman plan --pack` (a pack's provenance against the task
//! planned, storing the plan) and of `locoman track PACK` (the stored plan of a variant).

use clap::{Args, Subcommand};
use locoman_compiler::ir::compile_document;
use locoman_compiler::pack::{MAGIC, Pack, StoredPlan, variant_label};
use locoman_dsl::Document;
use locoman_planner::plan::{PLAN_FORMAT_VERSION, Plan};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::check::FsLoader;
use super::compile::write_atomic;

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

/// The content hashes of `file`'s sources (a task file with its `use`s, URDF and SRDF, or a
/// pack's recorded ones), sorted: two sets of sources are the same when these are, wherever
/// the files were loaded from.
fn source_contents(file: &Path) -> Result<Vec<String>, String> {
    let bytes =
        std::fs::read(file).map_err(|e| format!("cannot read `{}`: {e}", file.display()))?;
    let sources = if bytes.starts_with(&MAGIC) {
        Pack::from_bytes(&bytes)
            .map_err(|e| format!("`{}`: {e}", file.display()))?
            .sources
    } else {
        let path = file.to_string_lossy().into_owned();
        let doc = Document::load(&path, &FsLoader)
            .map_err(|why| format!("cannot read `{path}`: {why}"))?;
        let compiled = compile_document(&doc, &FsLoader);
        let files: Vec<(String, Vec<u8>)> = doc
            .sources
            .files()
            .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
            .collect();
        Pack::source_hash_of(&compiled, &files)
            .map_err(|e| format!("`{path}`: {e}"))?
            .1
    };
    let mut hashes: Vec<String> = sources.into_iter().map(|s| s.sha256).collect();
    hashes.sort();
    hashes.dedup();
    Ok(hashes)
}

/// Checks, before planning, that `pack` can take a plan of `task`'s `variant`: it reads, it was
/// compiled from the same sources (by content), it has the variant, and it holds no plan for
/// it unless `replace`. The error is printable (exit 1, or 2 for I/O).
pub fn check_plan_target(
    pack_file: &Path,
    task: &Path,
    variant: Option<&str>,
    replace: bool,
) -> Result<(), (ExitCode, String)> {
    let pack = read_pack(pack_file)?;
    let mine: Vec<String> = {
        let mut h: Vec<String> = pack.sources.iter().map(|s| s.sha256.clone()).collect();
        h.sort();
        h.dedup();
        h
    };
    let theirs = source_contents(task).map_err(|e| (ExitCode::from(2), e))?;
    if mine != theirs {
        return Err((
            ExitCode::from(1),
            format!(
                "`{}` was compiled from other sources than `{}` (a task file, `use`d file, URDF                  or SRDF differs); compile it again (`locoman compile {} -o {} --force`) or                  give the pack of this task",
                pack_file.display(),
                task.display(),
                task.display(),
                pack_file.display()
            ),
        ));
    }
    if pack.variant(variant).is_none() {
        return Err((
            ExitCode::from(1),
            format!(
                "`{}` has no variant {}",
                pack_file.display(),
                variant_label(variant)
            ),
        ));
    }
    if pack.plan(variant).is_some() && !replace {
        return Err((
            ExitCode::from(1),
            format!(
                "`{}` holds a plan for {} already (replace it with --force)",
                pack_file.display(),
                variant_label(variant)
            ),
        ));
    }
    Ok(())
}

/// Stores `plan` for `variant` in the pack file, atomically: the pack is read again (so a
/// change since [`check_plan_target`] is not lost), the plan set, the file replaced.
pub fn store_plan(
    pack_file: &Path,
    variant: Option<&str>,
    plan: &Plan,
    replace: bool,
) -> Result<(), (ExitCode, String)> {
    let mut pack = read_pack(pack_file)?;
    let stored = StoredPlan::new(variant, PLAN_FORMAT_VERSION, plan.to_binary());
    pack.set_plan(stored, replace)
        .map_err(|e| (ExitCode::from(1), format!("`{}`: {e}", pack_file.display())))?;
    write_atomic(pack_file, &pack.to_bytes(), true).map_err(|e| {
        (
            ExitCode::from(2),
            format!("cannot write `{}`: {e}", pack_file.display()),
        )
    })
}

/// The plan a pack stores for `variant`; without a variant, the base task's, or the only one.
/// Returns the variant the plan is for, and the plan.
pub fn stored_plan(
    pack: &Pack,
    pack_file: &Path,
    variant: Option<&str>,
) -> Result<(Option<String>, Plan), String> {
    let stored = match variant {
        Some(v) => pack.plan(Some(v)),
        None => pack
            .plan(None)
            .or_else(|| pack.plans.first().filter(|_| pack.plans.len() == 1)),
    };
    let Some(stored) = stored else {
        let held: Vec<String> = pack
            .plans
            .iter()
            .map(|p| variant_label(p.variant.as_deref()))
            .collect();
        return Err(if held.is_empty() {
            format!(
                "`{}` holds no plan; add one with `locoman plan TASK --pack {0}` (TASK: the                  task file it was compiled from)",
                pack_file.display()
            )
        } else {
            format!(
                "`{}` holds no plan for {}; it holds plans for {} (choose with --variant)",
                pack_file.display(),
                variant_label(variant),
                held.join(", ")
            )
        });
    };
    let plan = Plan::from_binary(&stored.bytes).map_err(|e| {
        format!(
            "`{}`: the plan for {}: {e}",
            pack_file.display(),
            variant_label(stored.variant.as_deref())
        )
    })?;
    Ok((stored.variant.clone(), plan))
}
