//! `locoman watch FILE [--variant V] [--seed N] [--rerun spawn|connect URL|save FILE|web]
//! [--track]`:
//! re-check, recompile and replan the task whenever it, a file it `use`s or its URDF changes
//! (see `crate::watch`). Diagnostics are rendered here (miette) and, with `--rerun`, logged to
//! the viewer beside the plans. Runs until interrupted; bad input never stops it.

use clap::Args;
use locoman_planner::task::TaskOutcome;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use super::check::render;
use super::plan::fail;
use crate::panel::{Panel, PanelHandle, Tee};
use crate::viz::{Target, Viewer, tracking};
use crate::watch::run::run_steered;
use crate::watch::{Observer, Report, Reuse, TrackingStage, WatchOptions, run};

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  locoman watch examples/door.loco --variant push_no_recoil --rerun spawn\n  locoman watch walk.loco --rerun web        (then open the printed URL)\n  locoman watch walk.loco --rerun save walk.rrd\n\n`--rerun spawn` needs the `rerun` viewer on PATH: pip install rerun-sdk==0.36.3"
)]
pub struct WatchArgs {
    /// The task file (`*.loco`).
    pub file: PathBuf,
    /// The variant (default: the base task).
    #[arg(long)]
    pub variant: Option<String>,
    /// The planner's seed (default: the task's `planner.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Wall-clock budget of each search, s (default: the task's `planner.time_budget`).
    #[arg(long, value_name = "S")]
    pub time_budget: Option<f64>,
    /// Threads that solve a node's successors (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Where to show plans: `spawn`, `connect URL`, `save FILE.rrd` or `web`.
    #[arg(long, num_args = 1..=2, value_names = ["TARGET", "ARG"])]
    pub rerun: Option<Vec<String>>,
    /// HTTP port of `--rerun web`.
    #[arg(long, default_value_t = 9090)]
    pub web_port: u16,
    /// gRPC port of `--rerun web`.
    #[arg(long, default_value_t = 9876)]
    pub grpc_port: u16,
    /// Replace an existing `--rerun save` file.
    #[arg(long)]
    pub force: bool,
    /// Quiet time after the last change before recompiling, ms.
    #[arg(long, default_value_t = 20)]
    pub debounce_ms: u64,
    /// Track each new plan in the physics plant once it is found (`locoman track`'s defaults)
    /// and show the run beside the plan in the viewer.
    #[arg(long)]
    pub track: bool,
    /// Serve the browser panel on ADDR, e.g. 127.0.0.1:8080 (docs/panel-protocol.md).
    #[arg(long, value_name = "ADDR")]
    pub panel: Option<std::net::SocketAddr>,
}

/// Prints reports on stderr: one `watch:` line per event, diagnostics rendered by miette.
pub struct Terminal;

/// How many steps of the previous plan a replan replayed (empty for a fresh search).
fn replayed(steps: u64) -> String {
    match steps {
        0 => String::new(),
        1 => " (1 step of the last plan replayed)".into(),
        n => format!(" ({n} steps of the last plan replayed)"),
    }
}

fn summary(id: u64, o: &TaskOutcome) -> String {
    match &o.plan {
        Some(p) => {
            let end = p.samples.last().map_or([0.0; 3], |s| s.base_position);
            let modes: Vec<String> = o
                .actions
                .iter()
                .map(|(e, c)| format!("({e},{c})"))
                .collect();
            format!(
                "plan #{id}: {}, {} segments, {:.2} s of motion, cost {:.3}, base ends at ({:.3}, {:.3}, {:.3}), planned in {:.2} s{}, modes {}",
                if p.solved { "solved" } else { "not solved" },
                p.segments.len(),
                p.segments.last().map_or(0.0, |s| s.t1),
                p.stats.cost_before_polish,
                end[0],
                end[1],
                end[2],
                o.stats.elapsed.as_secs_f64(),
                replayed(o.stats.replayed),
                modes.join(" ")
            )
        }
        None => format!(
            "plan #{id}: no plan ({:?} after {:.2} s): {}",
            o.stop,
            o.stats.elapsed.as_secs_f64(),
            o.failure.as_deref().unwrap_or("no plan reaches the goal")
        ),
    }
}

impl Observer for Terminal {
    fn report(&mut self, report: Report<'_>) {
        match report {
            Report::Watching { files, dirs } => eprintln!(
                "watch: watching {files} file(s) in {} director{}",
                dirs.len(),
                if dirs.len() == 1 { "y" } else { "ies" }
            ),
            Report::Compiled {
                compilation: c,
                keeping,
            } => {
                if !c.diagnostics.is_empty() {
                    eprint!("{}", render(&c.sources, &c.diagnostics));
                }
                if let Some(f) = &c.failure {
                    eprintln!("error: {f}");
                }
                let ms = c.elapsed.as_secs_f64() * 1e3;
                if c.ir.is_some() {
                    let reuse = match c.reuse {
                        Reuse::Nothing => "",
                        Reuse::RobotModel => ", robot model reused",
                        Reuse::Everything => ", no input changed",
                    };
                    eprintln!(
                        "watch: compiled in {ms:.1} ms ({} warning(s){reuse})",
                        c.diagnostics.len()
                    );
                } else {
                    let keeping =
                        keeping.map_or("no plan yet".to_string(), |k| format!("keeping plan #{k}"));
                    eprintln!(
                        "watch: {} error(s) after {ms:.1} ms; {keeping}",
                        c.errors().max(1)
                    );
                }
            }
            Report::Unchanged { planned } => {
                eprintln!("watch: the problem is unchanged; plan #{planned} stays")
            }
            Report::Planning { id } => eprintln!("watch: planning #{id}"),
            Report::Progress { .. } => {}
            Report::Cancelled { id } => eprintln!("watch: cancelling #{id} (the task changed)"),
            Report::Dropped { id } => eprintln!("watch: #{id} stopped"),
            Report::Planned { id, outcome } => match outcome {
                Ok(o) => eprintln!("watch: {}", summary(id, o)),
                Err(e) => eprintln!("watch: plan #{id}: cannot plan: {e}"),
            },
            Report::Tracked { id, result } => match result {
                Ok(log) => eprintln!("watch: tracked #{id}: {}", tracking::summary(log)),
                Err(e) => eprintln!("watch: tracked #{id}: cannot track: {e}"),
            },
            Report::Tracking { id, stage } => match stage {
                TrackingStage::Started => eprintln!("watch: tracking #{id}"),
                TrackingStage::Cancelling => {
                    eprintln!("watch: cancelling the tracking of #{id} (the task changed)")
                }
                TrackingStage::Stopped => eprintln!("watch: tracking of #{id} stopped"),
            },
            Report::Problem(p) => eprintln!("watch: warning: {p}"),
        }
    }
}

pub fn run_command(args: WatchArgs) -> ExitCode {
    if let Some(b) = args.time_budget
        && !(b.is_finite() && b > 0.0)
    {
        return fail(
            2,
            format!("--time-budget must be a positive number of seconds, got {b}"),
        );
    }
    let viewer = match &args.rerun {
        None => None,
        Some(words) => {
            let target = match Target::parse(words, args.web_port, args.grpc_port) {
                Ok(t) => t,
                Err(e) => return fail(2, e),
            };
            match Viewer::open(target, args.force) {
                Ok(v) => {
                    if let Some(url) = v.web_url() {
                        eprintln!("watch: web viewer at {url}");
                    }
                    Some(v)
                }
                Err(e) => return fail(2, e),
            }
        }
    };
    let options = WatchOptions {
        file: args.file,
        variant: args.variant,
        seed: args.seed,
        time_budget: args.time_budget,
        threads: args.threads,
        debounce: Duration::from_millis(args.debounce_ms),
        plan: true,
        track: args.track,
    };
    let stop = AtomicBool::new(false);
    let result = match args.panel {
        None => run(&options, viewer, &mut Terminal, &stop),
        Some(addr) => {
            let rerun_url = viewer
                .as_ref()
                .and_then(|v| v.web_url())
                .map(|u| u.to_string());
            let panel = match Panel::start(addr, &options.file, options.variant.clone(), rerun_url)
            {
                Ok(p) => PanelHandle::new(p),
                Err(e) => return fail(2, e),
            };
            eprintln!("watch: panel at {}", panel.url());
            let (mut observer, mut steering) = (panel.clone(), panel);
            let mut both = Tee(&mut Terminal, &mut observer);
            run_steered(&options, viewer, &mut both, &stop, Some(&mut steering))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(2, e),
    }
}
