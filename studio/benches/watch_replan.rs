//! Edit → first new plan in a real watch session (issue 7's third speed target: "edit → first
//! new plan for push door without recoil within its planning time in the benchmark").
//!
//! The session runs in-process with its real `notify` watcher, 20 ms debounce (the CLI
//! default), incremental compilation and planner thread, on a copy of an example in a
//! temporary directory. It first plans the task as written (run #1, a search from scratch:
//! the reference time), then edits the goal `--edits` times; each edit is written once the
//! previous run has returned, and timed from the write to the session's report of the new
//! run's result. Each new run starts from the last solved plan's schedule when there is one
//! (the watch loop's warm start), as in `locoman watch`.
//!
//! Target: the new plan is solved and edit → new plan ≤ run #1's planning time (the same
//! task planned from scratch in the same session, so both are measured side by side, under
//! the same load). A run that finds no plan within the time budget is reported as such —
//! with the planner's reason — and never counted as met.
//!
//! Run: `cargo bench -p locoman-studio --bench watch_replan -- [--scenario walk|door|all]
//! [--edits N] [--time-budget S] [--threads N]` (defaults: all, 3 edits, the 40 s budget of
//! `locoman bench`'s short run, threads 0 = one per core). Criterion-free: a planning run
//! takes seconds to a budget's worth, so this prints each sample and a summary line instead
//! of sampling statistics. Without any argument (`cargo test --benches`) it runs one edit of
//! the walk as a quick check.

use locoman_studio::watch::{Observer, Report, WatchOptions, run};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// A planning run's result as the probe saw it.
#[derive(Clone, Debug)]
struct Planned {
    id: u64,
    at: Instant,
    solved: bool,
    /// The planner's own time (search and polishing), s.
    planning: f64,
    /// Why there is no solved plan (`None` when solved).
    why: Option<String>,
}

enum Seen {
    Compiled { ok: bool },
    Planning(u64),
    Planned(Planned),
}

struct Probe(Sender<Seen>);

impl Observer for Probe {
    fn report(&mut self, r: Report<'_>) {
        let seen = match r {
            Report::Compiled { compilation, .. } => Seen::Compiled {
                ok: compilation.ir.is_some(),
            },
            Report::Planning { id } => Seen::Planning(id),
            Report::Planned { id, outcome } => {
                let at = Instant::now();
                Seen::Planned(match outcome {
                    Ok(o) => {
                        let solved = o.plan.as_ref().is_some_and(|p| p.solved);
                        Planned {
                            id,
                            at,
                            solved,
                            // Search and polishing, as `locoman bench` times a plan.
                            planning: (o.stats.elapsed
                                + o.polish.as_ref().map_or(Duration::ZERO, |p| p.time))
                            .as_secs_f64(),
                            why: (!solved).then(|| {
                                format!(
                                    "{:?}: {}",
                                    o.stop,
                                    o.failure.as_deref().unwrap_or("the plan is not solved")
                                )
                            }),
                        }
                    }
                    Err(e) => Planned {
                        id,
                        at,
                        solved: false,
                        planning: 0.0,
                        why: Some(format!("cannot plan: {e}")),
                    },
                })
            }
            _ => return,
        };
        let _ = self.0.send(seen);
    }
}

/// One example to edit: the file, the variant, and the goal text replaced by each edit.
struct Scenario {
    name: &'static str,
    file: &'static str,
    variant: Option<&'static str>,
    /// The goal as written in the example.
    goal: &'static str,
    /// The `k`-th edit's goal (k ≥ 1), always different from the previous one.
    edit: fn(u64) -> String,
}

fn scenarios() -> Vec<Scenario> {
    vec![
        Scenario {
            name: "walk",
            file: "walk.loco",
            variant: None,
            goal: "let goal_x = tunable(1 m, 0.3 m..2 m)",
            edit: |k| {
                format!(
                    "let goal_x = tunable({} m, 0.3 m..2 m)",
                    [1.1, 0.9, 1.2, 0.8][(k as usize - 1) % 4]
                )
            },
        },
        Scenario {
            name: "door.push_no_recoil",
            file: "door.loco",
            variant: Some("push_no_recoil"),
            goal: "x = around(door_x + 1.0 m, 0.2 m)",
            edit: |k| {
                format!(
                    "x = around(door_x + {} m, 0.2 m)",
                    [1.1, 0.9, 1.2, 0.8][(k as usize - 1) % 4]
                )
            },
        },
    ]
}

struct Args {
    /// No arguments: the quick check of `cargo test --benches`, which fails without a plan.
    smoke: bool,
    scenario: String,
    edits: u64,
    time_budget: f64,
    threads: usize,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        smoke: false,
        scenario: "all".into(),
        edits: 3,
        time_budget: 40.0,
        threads: 0,
    };
    let given: Vec<String> = std::env::args().skip(1).collect();
    if given.is_empty() {
        // `cargo test --benches` runs this without `--bench` (criterion's benches then run
        // once as tests): one edit of the walk, the quick end-to-end check.
        a.smoke = true;
        a.scenario = "walk".into();
        a.edits = 1;
    }
    let mut it = given.into_iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match arg.as_str() {
            // Passed by `cargo bench`.
            "--bench" => {}
            "--scenario" => a.scenario = value("--scenario")?,
            "--edits" => {
                a.edits = value("--edits")?
                    .parse()
                    .map_err(|e| format!("--edits: {e}"))?
            }
            "--time-budget" => {
                a.time_budget = value("--time-budget")?
                    .parse()
                    .map_err(|e| format!("--time-budget: {e}"))?
            }
            "--threads" => {
                a.threads = value("--threads")?
                    .parse()
                    .map_err(|e| format!("--threads: {e}"))?
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    if !(a.time_budget.is_finite() && a.time_budget > 0.0) {
        return Err(format!(
            "--time-budget must be positive, got {}",
            a.time_budget
        ));
    }
    if a.edits == 0 {
        return Err("--edits must be at least 1".into());
    }
    if !["all", "walk", "door"].contains(&a.scenario.as_str()) {
        return Err(format!(
            "--scenario is walk, door or all, got `{}`",
            a.scenario
        ));
    }
    Ok(a)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create the copy");
    for e in std::fs::read_dir(from).expect("read examples") {
        let e = e.expect("a directory entry");
        let target = to.join(e.file_name());
        if e.file_type().expect("a file type").is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).expect("copy a file");
        }
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_owned))
        .unwrap_or_else(|| "?".into())
}

/// A running session and what it reports.
struct Session {
    rx: Receiver<Seen>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    dir: PathBuf,
}

impl Session {
    /// Waits (up to `timeout`) for run `id`'s result; `None` when it did not come.
    fn planned(&self, id: u64, timeout: Duration) -> Option<Planned> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(Seen::Planned(p)) if p.id == id => return Some(p),
                Ok(Seen::Compiled { ok: false }) => {
                    panic!("the benchmark's edit does not compile")
                }
                Ok(_) => {}
                Err(_) => return None,
            }
        }
    }

    /// Waits for the session to start run `id` (the edit was compiled into a new problem).
    fn planning(&self, id: u64, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(Seen::Planning(i)) if i == id => return true,
                Ok(_) => {}
                Err(_) => return false,
            }
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n.is_multiple_of(2) {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    } else {
        v[n / 2]
    }
}

/// Runs one scenario and prints its samples and summary; true when every edit gave a solved
/// plan.
fn bench(s: &Scenario, args: &Args) -> bool {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let dir = std::env::temp_dir().join(format!(
        "locoman-watch-replan-{}-{}",
        s.name,
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&examples.join("robots"), &dir.join("robots"));
    let text = std::fs::read_to_string(examples.join(s.file)).expect("the example");
    assert!(
        text.contains(s.goal),
        "{} has `{}` for the edits to replace",
        s.file,
        s.goal
    );
    let file = dir.join(s.file);
    std::fs::write(&file, &text).expect("write the copy");
    let (tx, rx) = channel();
    let stop = Arc::new(AtomicBool::new(false));
    let options = WatchOptions {
        file: file.clone(),
        variant: s.variant.map(str::to_owned),
        seed: None,
        time_budget: Some(args.time_budget),
        threads: args.threads,
        debounce: Duration::from_millis(20),
        plan: true,
        track: false,
    };
    let flag = stop.clone();
    let thread = std::thread::spawn(move || {
        if let Err(e) = run(&options, None, &mut Probe(tx), &flag) {
            eprintln!("watch_replan: the session failed: {e}");
        }
    });
    let session = Session {
        rx,
        stop,
        thread: Some(thread),
        dir,
    };
    // A run returns by its budget plus polishing and the last segment solves in flight.
    let wait = Duration::from_secs_f64(args.time_budget * 2.0 + 60.0);
    let load_before = load_average();
    let name = s.name;
    let Some(first) = session.planned(1, wait) else {
        println!("{name}: run #1 did not return within {wait:?}");
        return false;
    };
    let reference = if first.solved {
        println!(
            "{name}: run #1 (the task as written, from scratch): solved, planned in {:.2} s",
            first.planning
        );
        Some(first.planning)
    } else {
        println!(
            "{name}: run #1 (the task as written, from scratch): no plan after {:.2} s ({})",
            first.planning,
            first.why.as_deref().unwrap_or("")
        );
        None
    };
    let (mut latencies, mut plannings) = (Vec::new(), Vec::new());
    let mut solved = 0;
    for k in 1..=args.edits {
        let id = k + 1;
        let edited = text.replace(s.goal, &(s.edit)(k));
        let t0 = Instant::now();
        std::fs::write(&file, &edited).expect("write the edit");
        if !session.planning(id, Duration::from_secs(10)) {
            println!("{name}: edit {k}: the session did not start run #{id} within 10 s");
            return false;
        }
        let Some(p) = session.planned(id, wait) else {
            println!("{name}: edit {k}: run #{id} did not return within {wait:?}");
            return false;
        };
        let latency = (p.at - t0).as_secs_f64();
        match &p.why {
            None => {
                solved += 1;
                latencies.push(latency);
                plannings.push(p.planning);
                println!(
                    "{name}: edit {k} → plan #{id} solved in {latency:.2} s (planner {:.2} s with \
                     polishing, the rest {:.0} ms: debounce, compilation, start and report)",
                    p.planning,
                    (latency - p.planning) * 1e3
                );
            }
            Some(why) => println!(
                "{name}: edit {k} → run #{id}: NO PLAN after {latency:.2} s (budget {} s): {why}",
                args.time_budget
            ),
        }
    }
    let load_after = load_average();
    let summary = if latencies.is_empty() {
        format!(
            "no new plan within the {} s budget in {} edit(s): target not met",
            args.time_budget, args.edits
        )
    } else {
        let worst = latencies.iter().copied().fold(0.0, f64::max);
        let m = median(&mut latencies);
        let mp = median(&mut plannings);
        let verdict = match reference {
            Some(r) if solved == args.edits && worst <= r => {
                format!(
                    "met (every edit ≤ run #1's {r:.2} s; median ratio {:.2})",
                    m / r
                )
            }
            Some(r) => format!(
                "not met (run #1 from scratch {r:.2} s; worst edit {worst:.2} s, median ratio {:.2}; \
                 {solved}/{} solved)",
                m / r,
                args.edits
            ),
            None => "not met (run #1 found no plan to compare with)".into(),
        };
        format!(
            "{solved}/{} edits solved; edit → new plan median {m:.2} s (planner {mp:.2} s); {verdict}",
            args.edits
        )
    };
    println!("{name}: SUMMARY: {summary}; load average {load_before} before / {load_after} after");
    solved == args.edits
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("watch_replan: {e}");
            std::process::exit(2);
        }
    };
    println!(
        "watch_replan: time budget {} s, threads {}, {} edit(s) per scenario",
        args.time_budget, args.threads, args.edits
    );
    for s in scenarios() {
        let wanted = match args.scenario.as_str() {
            "all" => true,
            "walk" => s.name == "walk",
            _ => s.name.starts_with("door"),
        };
        if wanted && !bench(&s, &args) && args.smoke {
            eprintln!("watch_replan: the walk's edit gave no plan");
            std::process::exit(1);
        }
    }
}
