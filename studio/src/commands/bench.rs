//! `locoman bench [--seeds 5] [--scenario NAME] [--write-docs [FILE]]`: the paper's Table 1
//! over the examples (runner: `locoman_planner::bench`). Each (scenario, seed) is planned in
//! its own child process (`locoman bench --child ...`), so that each run's peak memory
//! (`VmHWM`) is its own; the child prints its record as one JSON line. The table goes to
//! stdout; with `--write-docs` it also replaces the generated section of `docs/benchmarks.md`
//! (atomically; the rest of the file is kept).
//!
//! Exit codes: 0 the benchmark ran (whatever the success rates), 2 usage or I/O errors.

use clap::Args;
use locoman_planner::bench::{
    RunRecord, SCENARIOS, Scenario, peak_memory_bytes, replace_section, run_once, summarize, table,
};
use locoman_planner::task::PlanOptions;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use super::compile::write_atomic;
use super::plan::{fail, problem};

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman bench --seeds 5\n  locoman bench --scenario door.push_no_recoil --seeds 2 --time-budget 60\n  locoman bench --write-docs"
)]
pub struct BenchArgs {
    /// Seeds per scenario (0, 1, …).
    #[arg(long, default_value_t = 5)]
    pub seeds: u64,
    /// Only this scenario (`file stem[.variant]`, e.g. `door.push_no_recoil`); repeatable.
    #[arg(long)]
    pub scenario: Vec<String>,
    /// The directory holding the example task files.
    #[arg(long, default_value = "examples")]
    pub examples: PathBuf,
    /// Wall-clock budget of each search, s (default: each task's `planner.time_budget`).
    #[arg(long, value_name = "S")]
    pub time_budget: Option<f64>,
    /// Threads that solve a node's successors (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Write the table into the generated section of this file (default docs/benchmarks.md).
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "docs/benchmarks.md")]
    pub write_docs: Option<PathBuf>,
    /// Internal: plan one seed of this task file in this process and print its record.
    #[arg(long, hide = true, value_name = "FILE")]
    pub child: Option<PathBuf>,
    /// Internal (with --child): the variant.
    #[arg(long, hide = true)]
    pub variant: Option<String>,
    /// Internal (with --child): the seed.
    #[arg(long, hide = true, default_value_t = 0)]
    pub seed: u64,
}

fn options(args: &BenchArgs) -> PlanOptions {
    PlanOptions {
        task: String::new(),
        time_budget: args.time_budget,
        threads: args.threads,
        ..PlanOptions::default()
    }
}

/// The child: one run, its record on stdout.
fn child(args: &BenchArgs, file: &Path) -> ExitCode {
    let ir = match problem(file, args.variant.as_deref()) {
        Ok(ir) => ir,
        Err(code) => return code,
    };
    let mut record = match run_once(&ir, args.seed, &options(args)) {
        Ok(r) => r,
        Err(e) => return fail(1, e),
    };
    record.peak_memory_bytes = peak_memory_bytes();
    match serde_json::to_string(&record) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => fail(2, e),
    }
}

/// Runs one seed of `s` in a child process.
fn spawn(args: &BenchArgs, s: &Scenario, seed: u64) -> Result<RunRecord, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this binary: {e}"))?;
    let mut cmd = Command::new(exe);
    cmd.arg("bench")
        .arg("--child")
        .arg(args.examples.join(s.file))
        .arg("--seed")
        .arg(seed.to_string())
        .arg("--threads")
        .arg(args.threads.to_string());
    if let Some(v) = s.variant {
        cmd.arg("--variant").arg(v);
    }
    if let Some(b) = args.time_budget {
        cmd.arg("--time-budget").arg(b.to_string());
    }
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run the planning process: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    match stdout.lines().last().map(serde_json::from_str::<RunRecord>) {
        Some(Ok(r)) if out.status.success() => Ok(r),
        _ => {
            let err = String::from_utf8_lossy(&out.stderr);
            let tail = err.lines().last().unwrap_or("no output").trim().to_string();
            Err(format!(
                "the planning process failed ({}): {tail}",
                out.status
            ))
        }
    }
}

/// A failed child as an unsolved run.
fn failed_run(seed: u64, why: String) -> RunRecord {
    RunRecord {
        seed,
        solved: false,
        planning_time_s: 0.0,
        extensions: 0,
        mean_extension_ms: 0.0,
        segment_solves: 0,
        failed_solves: 0,
        tree_nodes: 0,
        behaviour_s: 0.0,
        modes: Vec::new(),
        polish_costs: None,
        polish_kept: None,
        failure: Some(why),
        peak_memory_bytes: None,
    }
}

/// `YYYY-MM-DD HH:MM UTC` of now.
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() as i64);
    utc(secs)
}

/// `YYYY-MM-DD HH:MM UTC` of `secs` since the Unix epoch (civil date from the day count,
/// proleptic Gregorian calendar).
fn utc(secs: i64) -> String {
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60
    )
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "unknown".into())
}

pub fn run(args: BenchArgs) -> ExitCode {
    if let Some(b) = args.time_budget
        && !(b.is_finite() && b > 0.0)
    {
        return fail(
            2,
            format!("--time-budget must be a positive number of seconds, got {b}"),
        );
    }
    if let Some(file) = &args.child {
        return child(&args, file);
    }
    if args.seeds == 0 {
        return fail(2, "--seeds must be at least 1");
    }
    if !args.examples.is_dir() {
        return fail(
            2,
            format!(
                "no examples directory at `{}`: run from the repository root or pass --examples DIR",
                args.examples.display()
            ),
        );
    }
    let chosen: Vec<&Scenario> = if args.scenario.is_empty() {
        SCENARIOS.iter().collect()
    } else {
        let mut out = Vec::new();
        for name in &args.scenario {
            match SCENARIOS.iter().find(|s| s.name == name) {
                Some(s) => out.push(s),
                None => {
                    let known: Vec<&str> = SCENARIOS.iter().map(|s| s.name).collect();
                    return fail(
                        2,
                        format!(
                            "unknown scenario `{name}` (scenarios: {})",
                            known.join(", ")
                        ),
                    );
                }
            }
        }
        out
    };
    let load_before = load_average();
    let mut rows = Vec::new();
    for s in chosen {
        let mut runs = Vec::new();
        for seed in 0..args.seeds {
            eprintln!("bench: {} seed {seed} …", s.name);
            let r = spawn(&args, s, seed).unwrap_or_else(|why| failed_run(seed, why));
            eprintln!(
                "bench: {} seed {seed}: {} in {:.1} s, {} extensions",
                s.name,
                if r.solved { "solved" } else { "not solved" },
                r.planning_time_s,
                r.extensions
            );
            runs.push(r);
        }
        rows.push(summarize(*s, runs));
    }
    let body = format!(
        "Run of {}, {} seed(s) per scenario{}, threads {}, load average {} before / {} after \
         (2 cores shared). Time: search and polishing, solved runs only.\n\n{}",
        utc_now(),
        args.seeds,
        args.time_budget
            .map_or(String::new(), |b| format!(", time budget {b} s")),
        args.threads,
        load_before,
        load_average(),
        table(&rows)
    );
    println!("{body}");
    if let Some(doc) = &args.write_docs {
        let old = match std::fs::read_to_string(doc) {
            Ok(s) => s,
            Err(e) => return fail(2, format!("cannot read `{}`: {e}", doc.display())),
        };
        let new = match replace_section(&old, &body) {
            Ok(s) => s,
            Err(why) => return fail(2, format!("`{}`: {why}", doc.display())),
        };
        if let Err(e) = write_atomic(doc, new.as_bytes(), true) {
            return fail(2, format!("cannot write `{}`: {e}", doc.display()));
        }
        eprintln!("bench: wrote the table into `{}`", doc.display());
    }
    ExitCode::SUCCESS
}

#[cfg(test)]
mod tests {
    use super::utc;

    #[test]
    fn civil_dates_from_epoch_seconds() {
        assert_eq!(utc(0), "1970-01-01 00:00 UTC");
        assert_eq!(utc(951_782_400), "2000-02-29 00:00 UTC");
        assert_eq!(utc(1_798_115_400), "2026-12-24 12:30 UTC");
        assert_eq!(utc(-86_400), "1969-12-31 00:00 UTC");
    }
}
