//! `locoman plan FILE [--variant V] [--seed N] [-o plan.json] [--time-budget S]`: compile a task
//! (file or pack), run the bilevel planner over the real segment OCP and write the plan
//! (docs/plan-format.md). A progress bar on stderr shows tree size, best cost and elapsed time,
//! fed by the search's progress channel.
//!
//! Exit codes: 0 a solved plan was written; 1 the task has errors, or no plan solves it (the
//! reason is printed; a plan that reaches the goal but fails its consistency check is still
//! written, with `solved: false`); 2 usage or I/O errors. The plan is written atomically and an
//! existing file is never replaced without `--force`. With `--pack PACK` the plan is stored in
//! the pack (checked before planning: same sources, the variant present, no plan for it unless
//! `--force`), which is rewritten atomically; other variants' plans are kept.

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use locoman_compiler::ir::{ProblemIr, compile_document};
use locoman_compiler::pack::{MAGIC, Pack};
use locoman_dsl::Document;
use locoman_planner::search::{Progress, ProgressEvent, SearchControl};
use locoman_planner::task::{PlanOptions, TaskOutcome, plan_task};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::mpsc;
use std::time::Duration;

use super::check::{FsLoader, render};
use super::compile::write_atomic;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman plan examples/door.loco --variant push_no_recoil -o door.plan.json\n  locoman plan door.lpk --seed 3 --time-budget 30 -o door.plan.msgpack"
)]
pub struct PlanArgs {
    /// A task file (`*.loco`) or a task pack (`*.lpk`).
    pub file: PathBuf,
    /// The variant (default: the base task).
    #[arg(long)]
    pub variant: Option<String>,
    /// The planner's seed (default: the task's `planner.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The plan to write: JSON, or MessagePack when the name ends in `.msgpack`
    /// (default: `STEM[.VARIANT].plan.json` in the current directory).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Wall-clock budget of the search, s (default: the task's `planner.time_budget`).
    #[arg(long, value_name = "S")]
    pub time_budget: Option<f64>,
    /// Threads that solve a node's successors (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Skip long-horizon polishing: the searched segments chained, on the search's grid
    /// (`planner.search_time_step`).
    #[arg(long)]
    pub no_polish: bool,
    /// Also record the plan, the scene and the planner's progress for Rerun (`.rrd`).
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Store the plan in this task pack, compiled from the same sources (docs/packs.md); its
    /// plan for the variant is replaced only with --force. Without -o, no plan file is written.
    #[arg(long, value_name = "PACK")]
    pub pack: Option<PathBuf>,
}

pub(crate) fn fail(code: u8, msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

/// A usage error (exit 2) when `path` exists and `--force` was not given: nothing of the
/// user's is replaced without being asked.
pub(crate) fn refuse_existing(path: &Path, force: bool) -> Result<(), ExitCode> {
    if path.exists() && !force {
        return Err(fail(
            2,
            format!("`{}` exists (use --force to replace it)", path.display()),
        ));
    }
    Ok(())
}

/// `STEM[.VARIANT].KIND.json` in the current directory, for a task file's outputs.
pub(crate) fn task_output(file: &Path, variant: Option<&str>, kind: &str) -> PathBuf {
    let stem = file
        .file_stem()
        .map_or(kind.into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(match variant {
        Some(v) => format!("{stem}.{v}.{kind}.json"),
        None => format!("{stem}.{kind}.json"),
    })
}

/// The IR of one variant, from a pack or a task file.
pub(crate) fn problem(file: &Path, variant: Option<&str>) -> Result<ProblemIr, ExitCode> {
    let bytes = std::fs::read(file)
        .map_err(|e| fail(2, format!("cannot read `{}`: {e}", file.display())))?;
    if bytes.starts_with(&MAGIC) {
        let pack =
            Pack::from_bytes(&bytes).map_err(|e| fail(1, format!("`{}`: {e}", file.display())))?;
        let v = pack.variant(variant).ok_or_else(|| {
            fail(
                1,
                format!("the pack has no variant {}", variant.unwrap_or("(base)")),
            )
        })?;
        return Ok(v.ir.clone());
    }
    let path = file.to_string_lossy().into_owned();
    let doc = Document::load(&path, &FsLoader)
        .map_err(|why| fail(2, format!("cannot read `{path}`: {why}")))?;
    let compiled = compile_document(&doc, &FsLoader);
    let Some(v) = compiled.variant(variant) else {
        let known: Vec<String> = doc.variants().into_iter().map(|v| v.value).collect();
        return Err(fail(
            1,
            format!(
                "there is no variant `{}` (variants: {})",
                variant.unwrap_or(""),
                known.join(", ")
            ),
        ));
    };
    if !v.diagnostics.is_empty() {
        eprint!("{}", render(&doc.sources, &v.diagnostics));
    }
    v.ir.clone()
        .ok_or_else(|| fail(1, format!("`{path}` has errors; nothing planned")))
}

fn bar_message(p: &Progress) -> String {
    let best = if p.best_cost.is_finite() {
        format!("{:.3}", p.best_cost)
    } else {
        "none".into()
    };
    format!(
        "tree {} nodes, {} ext | best {best} | {:.0} ms/ext",
        p.nodes,
        p.extensions,
        p.mean_extension.as_secs_f64() * 1e3
    )
}

/// Runs the planner on another thread while this one draws its progress.
fn plan_with_progress(
    ir: &ProblemIr,
    options: &PlanOptions,
    history: &mut Vec<Progress>,
) -> Result<TaskOutcome, String> {
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
            .expect("a valid template"),
    );
    bar.set_message("setting up the segment OCP");
    bar.enable_steady_tick(Duration::from_millis(200));
    let (tx, rx) = mpsc::channel::<Progress>();
    let outcome = std::thread::scope(|scope| {
        let worker =
            scope.spawn(move || plan_task(ir, options, SearchControl::new().with_channel(tx)));
        // The sender drops when the planner returns, which ends this loop.
        for p in rx {
            bar.set_message(bar_message(&p));
            history.push(p.clone());
            if p.event == ProgressEvent::Finished {
                break;
            }
        }
        worker.join()
    });
    bar.finish_and_clear();
    match outcome {
        Ok(r) => r.map_err(|e| e.to_string()),
        Err(_) => Err("the planner thread panicked".into()),
    }
}

pub fn run(args: PlanArgs) -> ExitCode {
    if let Some(b) = args.time_budget
        && !(b.is_finite() && b > 0.0)
    {
        return fail(
            2,
            format!("--time-budget must be a positive number of seconds, got {b}"),
        );
    }
    let variant = args.variant.as_deref();
    // With --pack the plan goes into the pack, and to a file only when -o names one.
    let output = match (&args.output, &args.pack) {
        (Some(o), _) => Some(o.clone()),
        (None, Some(_)) => None,
        (None, None) => Some(task_output(&args.file, variant, "plan")),
    };
    if let Some(output) = &output
        && let Err(code) = refuse_existing(output, args.force)
    {
        return code;
    }
    if let Some(pack) = &args.pack
        && let Err((code, msg)) =
            super::pack::check_plan_target(pack, &args.file, variant, args.force)
    {
        eprintln!("error: {msg}");
        return code;
    }
    let ir = match problem(&args.file, variant) {
        Ok(ir) => ir,
        Err(code) => return code,
    };
    let options = PlanOptions {
        task: args
            .file
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
        seed: args.seed,
        time_budget: args.time_budget,
        threads: args.threads,
        skip_polish: args.no_polish,
        ..PlanOptions::default()
    };
    if let Some(rrd) = &args.rrd
        && let Err(code) = refuse_existing(rrd, args.force)
    {
        return code;
    }
    let mut history = Vec::new();
    let outcome = match plan_with_progress(&ir, &options, &mut history) {
        Ok(o) => o,
        Err(e) => return fail(1, format!("cannot plan: {e}")),
    };
    let s = &outcome.stats;
    eprintln!(
        "search stopped ({:?}) after {:.2} s: {} extensions, {} tree nodes, {} of {} segment solves failed",
        outcome.stop,
        s.elapsed.as_secs_f64(),
        s.extensions,
        outcome.tree_nodes,
        s.failed_solves,
        s.segment_solves
    );
    let Some(plan) = outcome.plan else {
        return fail(
            1,
            outcome
                .failure
                .unwrap_or_else(|| "no plan reaches the goal".into()),
        );
    };
    let binary = output
        .as_ref()
        .is_some_and(|o| o.extension().is_some_and(|e| e == "msgpack"));
    let bytes = if binary {
        plan.to_binary()
    } else {
        plan.to_json().into_bytes()
    };
    if let Some(output) = &output
        && let Err(e) = write_atomic(output, &bytes, args.force)
    {
        return fail(2, format!("cannot write `{}`: {e}", output.display()));
    }
    if let Some(pack) = &args.pack {
        if !plan.solved {
            return fail(
                1,
                format!(
                    "the plan reaches the goal but fails the consistency check; `{}` keeps what it held",
                    pack.display()
                ),
            );
        }
        if let Err((code, msg)) = super::pack::store_plan(pack, variant, &plan, args.force) {
            eprintln!("error: {msg}");
            return code;
        }
    }
    if let Some(rrd) = &args.rrd {
        match crate::viz::record::save_plan(&ir, &plan, &history, rrd, args.force) {
            Ok(warnings) => warnings.iter().for_each(|w| eprintln!("warning: {w}")),
            Err(e) => return fail(2, e),
        }
        eprintln!("wrote {}", rrd.display());
    }
    let modes: Vec<String> = outcome
        .actions
        .iter()
        .map(|(e, c)| format!("({e},{c})"))
        .collect();
    let written = [output.as_deref(), args.pack.as_deref()]
        .into_iter()
        .flatten()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(" and ");
    eprintln!(
        "wrote {written}: {} segments, {:.2} s of motion, cost {:.3}, modes {}",
        plan.segments.len(),
        plan.segments.last().map_or(0.0, |seg| seg.t1),
        plan.stats.cost_before_polish,
        modes.join(" ")
    );
    if plan.solved {
        ExitCode::SUCCESS
    } else {
        fail(
            1,
            "the plan reaches the goal but fails the consistency check (written with solved: false)",
        )
    }
}
