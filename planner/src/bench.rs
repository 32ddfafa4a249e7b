//! The planner benchmark behind `locoman bench` (the paper's Table 1): each scenario planned
//! with several seeds; per scenario the success rate, planning time mean / min / max / std,
//! mean tree-extension time, behaviour duration, mode sequence and peak memory, beside the
//! paper's numbers.
//!
//! The library part is here so it is tested without the binary: [`run_once`] plans one seed
//! and records it ([`RunRecord`], serialisable so the binary can run each seed in its own
//! process and read the record back: the peak resident set, `VmHWM`, only grows within a
//! process), [`summarize`] aggregates the seeds, [`table`] renders the Markdown table, and
//! [`replace_section`] puts it between markers in `docs/benchmarks.md`.
//!
//! Planning time is the wall time of [`plan_task`], search and long-horizon polishing
//! together (the paper's planner time covers both stages); a run counts as solved when its
//! plan is `solved` (ends in the goal region, every segment consistent).

use std::time::Instant;

use locoman_compiler::ir::ProblemIr;
use serde::{Deserialize, Serialize};

use crate::search::SearchControl;
use crate::task::{PlanOptions, TaskError, plan_task};

/// One row of the paper's Table 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperRow {
    /// The scenario as the paper names it.
    pub label: &'static str,
    /// Behaviour minimum duration, s.
    pub duration_s: f64,
    /// Planner time mean, min, max, std, s.
    pub mean_s: f64,
    /// Minimum, s.
    pub min_s: f64,
    /// Maximum, s.
    pub max_s: f64,
    /// Standard deviation, s.
    pub std_s: f64,
    /// Tree-extension mean solve time, ms.
    pub extension_ms: f64,
}

/// A benchmark scenario: an example file and variant, with its paper row when it has one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    /// Name used on the command line and in the table (`file stem[.variant]`).
    pub name: &'static str,
    /// The example file, relative to the examples directory.
    pub file: &'static str,
    /// The variant (`None`: the base task).
    pub variant: Option<&'static str>,
    /// The paper's numbers.
    pub paper: Option<PaperRow>,
}

const fn paper(
    label: &'static str,
    duration_s: f64,
    [mean_s, min_s, max_s, std_s]: [f64; 4],
    extension_ms: f64,
) -> Option<PaperRow> {
    Some(PaperRow {
        label,
        duration_s,
        mean_s,
        min_s,
        max_s,
        std_s,
        extension_ms,
    })
}

/// The examples benchmarked, with Table 1 of the paper (five runs per scenario on an Intel
/// i7-10750H). `examples/walk.loco` has no paper row.
pub const SCENARIOS: &[Scenario] = &[
    Scenario {
        name: "dishwasher.open",
        file: "dishwasher.loco",
        variant: Some("open"),
        paper: paper(
            "Heavy dishwasher opening",
            9.8,
            [9.6, 4.6, 25.9, 9.2],
            226.0,
        ),
    },
    Scenario {
        name: "dishwasher.close",
        file: "dishwasher.loco",
        variant: Some("close"),
        paper: paper(
            "Heavy dishwasher closing",
            9.8,
            [13.6, 7.5, 25.8, 7.2],
            277.0,
        ),
    },
    Scenario {
        name: "valve.nonprehensile",
        file: "valve.loco",
        variant: Some("nonprehensile"),
        paper: paper(
            "Valve + 1 nonprehensile contact",
            14.0,
            [6.5, 5.7, 7.2, 0.7],
            296.0,
        ),
    },
    Scenario {
        name: "valve.prehensile_low",
        file: "valve.loco",
        variant: Some("prehensile_low"),
        paper: paper(
            "Valve + 5 prehensile contacts",
            42.0,
            [19.4, 16.5, 21.6, 2.2],
            233.0,
        ),
    },
    Scenario {
        name: "obstacle.arm",
        file: "obstacle.loco",
        variant: Some("arm"),
        paper: paper(
            "Movable obstacle + arm contact",
            14.0,
            [15.2, 13.1, 19.9, 2.7],
            349.0,
        ),
    },
    Scenario {
        name: "obstacle.feet",
        file: "obstacle.loco",
        variant: Some("feet"),
        paper: paper(
            "Movable obstacle + feet contacts",
            30.8,
            [43.2, 38.0, 49.9, 4.7],
            337.0,
        ),
    },
    Scenario {
        name: "door.push_recoil",
        file: "door.loco",
        variant: Some("push_recoil"),
        paper: paper("Push door with recoil", 15.4, [13.9, 5.7, 22.0, 7.1], 256.0),
    },
    Scenario {
        name: "door.pull_recoil",
        file: "door.loco",
        variant: Some("pull_recoil"),
        paper: paper(
            "Pull door with recoil",
            23.8,
            [43.7, 33.8, 53.9, 7.5],
            275.0,
        ),
    },
    Scenario {
        name: "sliding_door.recoil",
        file: "sliding_door.loco",
        variant: Some("recoil"),
        paper: paper(
            "Sliding door with recoil",
            26.6,
            [40.3, 29.3, 51.5, 8.0],
            284.0,
        ),
    },
    Scenario {
        name: "door.push_no_recoil",
        file: "door.loco",
        variant: Some("push_no_recoil"),
        paper: paper(
            "Push door without recoil",
            15.4,
            [8.1, 4.8, 11.9, 3.4],
            252.0,
        ),
    },
    Scenario {
        name: "walk",
        file: "walk.loco",
        variant: None,
        paper: None,
    },
];

/// The scenario named `name` (see [`Scenario::name`]).
pub fn scenario(name: &str) -> Option<&'static Scenario> {
    SCENARIOS.iter().find(|s| s.name == name)
}

/// One seed of one scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The planner's seed.
    pub seed: u64,
    /// A plan was found and is `solved`.
    pub solved: bool,
    /// Wall time of search and polishing, s.
    pub planning_time_s: f64,
    /// Tree extensions.
    pub extensions: u64,
    /// Mean wall time per extension, ms.
    pub mean_extension_ms: f64,
    /// Segment solves, and how many of them failed.
    pub segment_solves: u64,
    /// Failed segment solves.
    pub failed_solves: u64,
    /// Tree nodes at the end.
    pub tree_nodes: usize,
    /// Duration of the planned behaviour, s (0 without a plan).
    pub behaviour_s: f64,
    /// The best solution's mode sequence as (e, c) actions, 1-based, `(0, 0)` keeps.
    pub modes: Vec<(usize, usize)>,
    /// Costs before and after long-horizon polishing (`None` without a plan).
    pub polish_costs: Option<(f64, f64)>,
    /// Why polishing kept the searched path, if it did.
    pub polish_kept: Option<String>,
    /// Why there is no solved plan (`None` when solved).
    pub failure: Option<String>,
    /// Peak resident set of the process that planned, bytes (`None` where unknown).
    pub peak_memory_bytes: Option<u64>,
}

/// Plans `ir` once with `seed` (other options as given) and records the run; the peak
/// memory is left to the caller (see the module docs).
pub fn run_once(ir: &ProblemIr, seed: u64, options: &PlanOptions) -> Result<RunRecord, TaskError> {
    let options = PlanOptions {
        seed: Some(seed),
        ..options.clone()
    };
    let t = Instant::now();
    let out = plan_task(ir, &options, SearchControl::new())?;
    let planning_time_s = t.elapsed().as_secs_f64();
    let solved = out.plan.as_ref().is_some_and(|p| p.solved);
    let behaviour_s =
        out.plan
            .as_ref()
            .map_or(0.0, |p| match (p.segments.first(), p.segments.last()) {
                (Some(a), Some(b)) => b.t1 - a.t0,
                _ => 0.0,
            });
    let failure = if solved {
        None
    } else {
        Some(out.failure.clone().unwrap_or_else(|| {
            "a plan reaches the goal but fails the consistency check".to_string()
        }))
    };
    Ok(RunRecord {
        seed,
        solved,
        planning_time_s,
        extensions: out.stats.extensions,
        mean_extension_ms: out.stats.mean_extension_time().as_secs_f64() * 1e3,
        segment_solves: out.stats.segment_solves,
        failed_solves: out.stats.failed_solves,
        tree_nodes: out.tree_nodes,
        behaviour_s,
        modes: if out.plan.is_some() {
            out.actions.clone()
        } else {
            Vec::new()
        },
        polish_costs: out
            .plan
            .as_ref()
            .map(|p| (p.stats.cost_before_polish, p.stats.cost_after_polish)),
        polish_kept: out.polish.as_ref().and_then(|r| r.kept.clone()),
        failure,
        peak_memory_bytes: None,
    })
}

/// The peak resident set of this process (`VmHWM` of `/proc/self/status`), bytes; `None`
/// where the file does not exist (not Linux) or does not parse.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Mean, min, max and (population) standard deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
    /// Standard deviation.
    pub std: f64,
}

impl Spread {
    /// The spread of `v` (`None` when empty).
    pub fn of(v: &[f64]) -> Option<Spread> {
        if v.is_empty() {
            return None;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        Some(Spread {
            mean,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            std: var.sqrt(),
        })
    }
}

/// One scenario over its seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// The scenario.
    pub scenario: Scenario,
    /// Every seed's record, in seed order.
    pub runs: Vec<RunRecord>,
    /// Solved runs.
    pub solved: usize,
    /// Planning time over the solved runs, s.
    pub time: Option<Spread>,
    /// Mean extension time over all runs, ms.
    pub mean_extension_ms: f64,
    /// Fraction of segment solves that failed, over all runs.
    pub failed_fraction: f64,
    /// Behaviour duration over the solved runs, s.
    pub behaviour: Option<Spread>,
    /// The most frequent mode sequence of the solved runs (ties: the first seen).
    pub modes: Option<Vec<(usize, usize)>>,
    /// Largest peak memory of the runs, bytes.
    pub peak_memory_bytes: Option<u64>,
    /// What stopped the unsolved runs, with counts, in order of first occurrence.
    pub failures: Vec<(String, usize)>,
}

/// Aggregates the runs of one scenario.
pub fn summarize(scenario: Scenario, runs: Vec<RunRecord>) -> Summary {
    let ok: Vec<&RunRecord> = runs.iter().filter(|r| r.solved).collect();
    let times: Vec<f64> = ok.iter().map(|r| r.planning_time_s).collect();
    let durations: Vec<f64> = ok.iter().map(|r| r.behaviour_s).collect();
    let ext: u64 = runs.iter().map(|r| r.extensions).sum();
    let mean_extension_ms = if ext == 0 {
        0.0
    } else {
        runs.iter()
            .map(|r| r.mean_extension_ms * r.extensions as f64)
            .sum::<f64>()
            / ext as f64
    };
    let solves: u64 = runs.iter().map(|r| r.segment_solves).sum();
    let failed: u64 = runs.iter().map(|r| r.failed_solves).sum();
    let mut counts: Vec<(&Vec<(usize, usize)>, usize)> = Vec::new();
    for r in &ok {
        match counts.iter_mut().find(|(m, _)| *m == &r.modes) {
            Some((_, n)) => *n += 1,
            None => counts.push((&r.modes, 1)),
        }
    }
    let modes = counts
        .iter()
        .fold(
            None::<(&Vec<(usize, usize)>, usize)>,
            |best, &(m, n)| match best {
                Some((_, bn)) if bn >= n => best,
                _ => Some((m, n)),
            },
        )
        .map(|(m, _)| m.clone());
    let mut failures: Vec<(String, usize)> = Vec::new();
    for r in runs.iter().filter(|r| !r.solved) {
        let why = r.failure.clone().unwrap_or_default();
        match failures.iter_mut().find(|(w, _)| *w == why) {
            Some((_, n)) => *n += 1,
            None => failures.push((why, 1)),
        }
    }
    Summary {
        scenario,
        solved: ok.len(),
        time: Spread::of(&times),
        mean_extension_ms,
        failed_fraction: if solves == 0 {
            0.0
        } else {
            failed as f64 / solves as f64
        },
        behaviour: Spread::of(&durations),
        modes,
        peak_memory_bytes: runs.iter().filter_map(|r| r.peak_memory_bytes).max(),
        failures,
        runs,
    }
}

/// A mode sequence as text: `(e,c)` per segment, `·` for keep.
pub fn format_modes(modes: &[(usize, usize)]) -> String {
    if modes.is_empty() {
        return "—".into();
    }
    modes
        .iter()
        .map(|&(e, c)| {
            if (e, c) == (0, 0) {
                "·".to_string()
            } else {
                format!("({e},{c})")
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$}"))
}

/// The Markdown table of `rows`: ours, then the paper's columns, then the failure notes.
pub fn table(rows: &[Summary]) -> String {
    let mut out = String::from(
        "| scenario | solved | time mean (s) | min | max | std | ext. mean (ms) | failed solves | behaviour (s) | peak memory (MiB) | mode sequence | paper: duration (s) | paper: mean (min–max, std) (s) | paper: ext. (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for s in rows {
        let t = s.time;
        let (pd, pt, pe) = match s.scenario.paper {
            Some(p) => (
                format!("{:.1}", p.duration_s),
                format!(
                    "{:.1} ({:.1}–{:.1}, {:.1})",
                    p.mean_s, p.min_s, p.max_s, p.std_s
                ),
                format!("{:.0}", p.extension_ms),
            ),
            None => ("—".into(), "—".into(), "—".into()),
        };
        out.push_str(&format!(
            "| {} | {}/{} | {} | {} | {} | {} | {:.0} | {:.0} % | {} | {} | {} | {} | {} | {} |\n",
            s.scenario.name,
            s.solved,
            s.runs.len(),
            opt(t.map(|t| t.mean), 1),
            opt(t.map(|t| t.min), 1),
            opt(t.map(|t| t.max), 1),
            opt(t.map(|t| t.std), 1),
            s.mean_extension_ms,
            100.0 * s.failed_fraction,
            opt(s.behaviour.map(|b| b.mean), 1),
            opt(s.peak_memory_bytes.map(|b| b as f64 / 1048576.0), 0),
            s.modes.as_deref().map_or("—".into(), format_modes),
            pd,
            pt,
            pe,
        ));
    }
    let notes: Vec<String> = rows
        .iter()
        .filter(|s| !s.failures.is_empty())
        .map(|s| {
            let why: Vec<String> = s
                .failures
                .iter()
                .map(|(w, n)| format!("{n}× {w}"))
                .collect();
            format!("- {}: {}", s.scenario.name, why.join("; "))
        })
        .collect();
    if !notes.is_empty() {
        out.push_str("\nUnsolved runs:\n\n");
        out.push_str(&notes.join("\n"));
        out.push('\n');
    }
    out
}

/// Start marker of the generated section in `docs/benchmarks.md`.
pub const SECTION_BEGIN: &str =
    "<!-- locoman bench: begin (generated; edit outside the markers) -->";
/// End marker.
pub const SECTION_END: &str = "<!-- locoman bench: end -->";

/// `doc` with the text between [`SECTION_BEGIN`] and [`SECTION_END`] replaced by `body`;
/// without the markers, a "Planner (Table 1)" section holding them is appended. Everything
/// outside the markers is kept byte for byte. An error when the markers are out of order or
/// repeated (the document was edited by hand in a way this cannot repair safely).
pub fn replace_section(doc: &str, body: &str) -> Result<String, String> {
    let begins = doc.matches(SECTION_BEGIN).count();
    let ends = doc.matches(SECTION_END).count();
    let block = format!("{SECTION_BEGIN}\n{}\n{SECTION_END}", body.trim_end());
    match (begins, ends) {
        (0, 0) => {
            let mut out = doc.trim_end().to_string();
            out.push_str("\n\n## Planner (Table 1)\n\nCommand: `locoman bench --seeds 5 --write-docs` (see `docs/planner.md`).\n\n");
            out.push_str(&block);
            out.push('\n');
            Ok(out)
        }
        (1, 1) => {
            let a = doc.find(SECTION_BEGIN).expect("counted");
            let b = doc.find(SECTION_END).expect("counted");
            if b < a {
                return Err("the end marker comes before the begin marker".into());
            }
            Ok(format!(
                "{}{block}{}",
                &doc[..a],
                &doc[b + SECTION_END.len()..]
            ))
        }
        _ => Err(format!(
            "expected one begin and one end marker, found {begins} and {ends}"
        )),
    }
}
