//! The watch event loop: file events, planner progress, planner results and (with
//! [`WatchOptions::track`]) tracking runs arrive on one channel; the [`Session`] decides; this
//! module does the IO (compiling, starting and cancelling the planner thread, tracking each
//! new plan on its own thread, logging to the viewer) and tells an [`Observer`].
//!
//! A tracking run belongs to the plan it tracks: an edit that gives a new problem (a replan
//! starts or is queued) cancels it, through the tracker's cancellation flag checked every
//! controller step, so an outdated run never holds a core while the new plan is searched.

use locoman_compiler::ir::ProblemIr;
use locoman_model::RobotModel;
use locoman_planner::search::{CancelToken, Progress, SearchControl};
use locoman_planner::task::{PlanOptions, TaskOutcome, plan_task, replan_task};
use locoman_tracker::log::TrackingLog;
use locoman_tracker::playback::{TrackError, TrackOptions, track_cancellable};
use rerun::RecordingStream;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};

use super::fswatch::{DirWatcher, relevant};
use super::incremental::Incremental;
use super::loader::Compilation;
use super::session::{Action, Session};
use crate::viz::progress::{Level, TreeLog, log_diagnostics, log_message, log_progress};
use crate::viz::{Viewer, plan as vplan, scene, tracking};
// The browser panel's hook (issue 8): commands polled each turn, overridden task text.
use crate::panel::steer::{Steer, Steering};

/// What to watch and how to plan.
#[derive(Clone, Debug)]
pub struct WatchOptions {
    /// The task file (made absolute by [`run`]).
    pub file: PathBuf,
    pub variant: Option<String>,
    /// Replaces the task's planner seed.
    pub seed: Option<u64>,
    /// Replaces the task's time budget, s.
    pub time_budget: Option<f64>,
    /// Planner threads (0: one per core).
    pub threads: usize,
    /// Quiet time after the last change of a burst before compiling.
    pub debounce: Duration,
    /// Plan after each successful compilation (the benchmark of compile latency turns it off).
    pub plan: bool,
    /// Track each new plan in the physics plant once it is found, and log the run beside it.
    pub track: bool,
}

/// What happened, for the terminal or a probe.
#[derive(Clone, Copy, Debug)]
pub enum Report<'a> {
    /// The directories watched changed.
    Watching {
        files: usize,
        dirs: &'a BTreeSet<PathBuf>,
    },
    /// A check-and-compile finished (with or without errors); `keeping` is the plan shown.
    Compiled {
        compilation: &'a Compilation,
        keeping: Option<u64>,
    },
    /// The compiled problem equals the one planned last.
    Unchanged { planned: u64 },
    /// Planning run `id` started.
    Planning { id: u64 },
    /// Planner progress of run `id`.
    Progress { id: u64, progress: &'a Progress },
    /// Run `id` was asked to stop (the task changed).
    Cancelled { id: u64 },
    /// Run `id` returned after being cancelled.
    Dropped { id: u64 },
    /// Run `id` finished.
    Planned {
        id: u64,
        outcome: &'a Result<TaskOutcome, String>,
    },
    /// The tracking run of plan `id` finished (a log, possibly of a failed run) or could not
    /// start.
    Tracked {
        id: u64,
        result: &'a Result<TrackingLog, String>,
    },
    /// The tracking run of plan `id` started, was asked to stop, or stopped early.
    Tracking { id: u64, stage: TrackingStage },
    /// A problem of the session itself (watching, viewer); never fatal.
    Problem(&'a str),
}

/// Where a tracking run is (see [`Report::Tracking`]); a run that completes is
/// [`Report::Tracked`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackingStage {
    Started,
    /// Asked to stop: the task changed, so the plan it tracks is out of date.
    Cancelling,
    /// Returned early after being asked to stop; it leaves no log.
    Stopped,
}

/// Receives every [`Report`].
pub trait Observer {
    fn report(&mut self, report: Report<'_>);
}

enum Event {
    Fs(notify::Result<notify::Event>),
    Progress(u64, Progress),
    Planned(u64, Box<Result<TaskOutcome, String>>),
    Tracked(u64, Box<TrackEnd>),
}

/// How a tracking thread returned. Sent boxed ([`Event::Tracked`]), so the size difference of
/// its variants costs nothing on the channel.
#[allow(clippy::large_enum_variant)]
enum TrackEnd {
    Done(Result<TrackingLog, String>),
    Cancelled,
}

/// The recording of one planning run.
struct RunLog {
    id: u64,
    rec: RecordingStream,
    ir: ProblemIr,
    model: RobotModel,
    /// The search tree as the progress reports rebuilt it so far.
    tree: TreeLog,
}

struct Loop<'a> {
    options: PlanOptions,
    tx: Sender<Event>,
    viewer: Option<Viewer>,
    observer: &'a mut dyn Observer,
    cancel: Option<(u64, CancelToken)>,
    log: Option<RunLog>,
    /// A recording for diagnostics before any run started.
    errors_rec: Option<RecordingStream>,
    /// The diagnostics of the compilation that produced the problem being planned.
    last: Option<Compilation>,
    /// The robot model with mesh paths resolved, by URDF path and text: a replan of a task
    /// whose URDF did not change draws with the same model instead of loading it again.
    display: Option<(String, String, RobotModel)>,
    /// Track each new plan (see [`WatchOptions::track`]).
    track: bool,
    /// The tracking run in progress: the plan it tracks and its cancellation flag.
    tracking: Option<(u64, Arc<AtomicBool>)>,
    /// The problem of the run being planned, for its tracking run: kept apart from the viewer's
    /// [`RunLog`] so that `--track` also works without a viewer.
    planned_ir: Option<(u64, ProblemIr)>,
    /// The run being planned and what it plans for (see [`PriorKey`]).
    planning: Option<(u64, PriorKey)>,
    /// The last solved plan, replayed by the next replan of the same robot and variant.
    prior: Option<(PriorKey, Arc<TaskOutcome>)>,
}

/// What a previous plan must share with a new problem to be replayed as its warm start: the
/// robot (the state's dimensions), the variant and the sizes of the contact catalog (actions
/// name end effectors and contacts by index). Anything else may change: the replay re-checks
/// every step against the new rules and re-solves it in the new problem.
#[derive(Clone, Debug, PartialEq)]
struct PriorKey {
    urdf: String,
    variant: Option<String>,
    end_effectors: usize,
    contacts: usize,
    objects: usize,
}

impl PriorKey {
    fn of(ir: &ProblemIr) -> Self {
        let d = ir.data();
        Self {
            urdf: d.robot.urdf_text.clone(),
            variant: d.variant.clone(),
            end_effectors: d.n_end_effectors(),
            contacts: d.n_contacts(),
            objects: d.objects.len(),
        }
    }
}

impl Loop<'_> {
    /// The robot to draw for `ir` (see [`Loop::display`]).
    fn display_model(&mut self, ir: &ProblemIr) -> RobotModel {
        let r = &ir.data().robot;
        if let Some((p, t, m)) = &self.display
            && *p == r.urdf_path
            && *t == r.urdf_text
        {
            return m.clone();
        }
        let m = scene::robot_for_display(ir);
        self.display = Some((r.urdf_path.clone(), r.urdf_text.clone(), m.clone()));
        m
    }

    fn problem(&mut self, text: &str) {
        self.observer.report(Report::Problem(text));
    }

    fn viewer_result(&mut self, r: Result<(), rerun::RecordingStreamError>) {
        if let Err(e) = r {
            self.problem(&format!("viewer: {e}"));
        }
    }

    fn flush(&mut self) {
        if let Some(v) = self.viewer.as_mut()
            && let Err(e) = v.flush()
        {
            self.problem(&format!("viewer: {e}"));
        }
    }

    /// The recording diagnostics go to: the latest run's (so the last plan stays on screen).
    fn diagnostics_recording(&mut self) -> Option<RecordingStream> {
        if let Some(l) = &self.log {
            return Some(l.rec.clone());
        }
        if self.errors_rec.is_none() {
            let v = self.viewer.as_mut()?;
            match v.recording(&format!("{} (no plan yet)", self.options.task)) {
                Ok(r) => self.errors_rec = Some(r),
                Err(e) => {
                    self.problem(&e);
                    return None;
                }
            }
        }
        self.errors_rec.clone()
    }

    fn log_compilation(&mut self, c: &Compilation) {
        let Some(rec) = self.diagnostics_recording() else {
            return;
        };
        let mut r = log_diagnostics(&rec, &c.sources, &c.diagnostics);
        if r.is_ok()
            && let Some(f) = &c.failure
        {
            r = log_message(&rec, Level::Error, f);
        }
        if r.is_ok() && c.ir.is_none() {
            r = log_message(
                &rec,
                Level::Warn,
                &format!(
                    "{} error(s): the plan shown is the last good one",
                    c.errors().max(1)
                ),
            );
        }
        self.viewer_result(r);
        self.flush();
    }

    fn start(&mut self, id: u64, ir: ProblemIr) {
        self.observer.report(Report::Planning { id });
        if self.track {
            self.planned_ir = Some((id, ir.clone()));
        }
        if let Some(v) = self.viewer.as_mut() {
            match v.recording(&format!("{} #{id}", self.options.task)) {
                Ok(rec) => {
                    let model = self.display_model(&ir);
                    let log = RunLog {
                        id,
                        rec,
                        ir: ir.clone(),
                        model,
                        tree: TreeLog::new(),
                    };
                    let r = log_start(&log, self.last.as_ref());
                    self.log = Some(log);
                    match r {
                        Ok(warnings) => {
                            for w in warnings {
                                self.problem(&format!("viewer: {w}"));
                            }
                        }
                        Err(e) => self.problem(&format!("viewer: {e}")),
                    }
                    self.flush();
                }
                Err(e) => self.problem(&e),
            }
        }
        let token = CancelToken::new();
        self.cancel = Some((id, token.clone()));
        let key = PriorKey::of(&ir);
        let prior = self
            .prior
            .as_ref()
            .filter(|(k, _)| *k == key)
            .map(|(_, o)| Arc::clone(o));
        self.planning = Some((id, key));
        spawn_planner(id, ir, self.options.clone(), self.tx.clone(), token, prior);
    }

    fn act(
        &mut self,
        actions: Vec<Action<ProblemIr>>,
        outcome: Option<&Result<TaskOutcome, String>>,
    ) {
        for a in actions {
            match a {
                Action::Plan { id, problem } => {
                    self.cancel_tracking();
                    self.start(id, problem)
                }
                Action::Cancel(id) => {
                    self.cancel_tracking();
                    if let Some((r, t)) = &self.cancel
                        && *r == id
                    {
                        t.cancel();
                    }
                    self.observer.report(Report::Cancelled { id });
                }
                Action::Dropped { id } => {
                    if let Some(l) = &self.log {
                        let r = log_message(&l.rec, Level::Warn, "cancelled: the task changed");
                        self.viewer_result(r);
                    }
                    self.observer.report(Report::Dropped { id });
                }
                Action::Finished { id } => {
                    if let Some(outcome) = outcome {
                        self.remember(id, outcome);
                        self.log_outcome(id, outcome);
                        self.observer.report(Report::Planned { id, outcome });
                        self.start_tracking(id, outcome);
                    }
                }
                Action::Unchanged { planned } => {
                    self.observer.report(Report::Unchanged { planned })
                }
                Action::Errors { .. } => {}
            }
        }
    }

    /// Keeps run `id`'s outcome as the prior of the next replan when it holds a solved plan;
    /// an unsolved run leaves the last solved one in place.
    fn remember(&mut self, id: u64, outcome: &Result<TaskOutcome, String>) {
        let Some((_, key)) = self.planning.take().filter(|(r, _)| *r == id) else {
            return;
        };
        if let Ok(o) = outcome
            && o.plan.as_ref().is_some_and(|p| p.solved)
        {
            self.prior = Some((key, Arc::new(o.clone())));
        }
    }

    /// Asks the tracking run in progress, if any, to stop (see the module docs).
    fn cancel_tracking(&mut self) {
        if let Some((id, flag)) = self.tracking.take() {
            flag.store(true, Ordering::Relaxed);
            self.observer.report(Report::Tracking {
                id,
                stage: TrackingStage::Cancelling,
            });
        }
    }

    /// Tracks a solved plan of run `id` on its own thread (when asked to), so file events and
    /// replans are not held up; its result arrives as an event.
    fn start_tracking(&mut self, id: u64, outcome: &Result<TaskOutcome, String>) {
        if !self.track {
            return;
        }
        let Some(plan) = outcome.as_ref().ok().and_then(|o| o.plan.clone()) else {
            return;
        };
        if !plan.solved {
            return;
        }
        let Some((_, ir)) = self.planned_ir.as_ref().filter(|(i, _)| *i == id) else {
            return;
        };
        // The IR's model (the URDF text alone): what the planner planned for.
        let model = ir.robot_model().clone();
        let objects = crate::commands::track::plan_objects(&plan, ir);
        let tx = self.tx.clone();
        self.cancel_tracking();
        let flag = Arc::new(AtomicBool::new(false));
        self.tracking = Some((id, Arc::clone(&flag)));
        self.observer.report(Report::Tracking {
            id,
            stage: TrackingStage::Started,
        });
        std::thread::spawn(move || {
            let end = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let objects = match objects {
                    Ok(o) => o,
                    Err(e) => return TrackEnd::Done(Err(e)),
                };
                let options = TrackOptions {
                    objects,
                    ..TrackOptions::default()
                };
                match track_cancellable(&plan, &model, &options, &flag) {
                    Err(TrackError::Cancelled) => TrackEnd::Cancelled,
                    r => TrackEnd::Done(r.map_err(|e| e.to_string())),
                }
            }))
            .unwrap_or_else(|_| TrackEnd::Done(Err("the tracker panicked".into())));
            let _ = tx.send(Event::Tracked(id, Box::new(end)));
        });
    }

    /// A tracking run of plan `id` returned: logged in that plan's recording (still the one
    /// shown, or an older one the viewer keeps), reported either way.
    fn tracked(&mut self, id: u64, end: &TrackEnd) {
        if self.tracking.as_ref().is_some_and(|(t, _)| *t == id) {
            self.tracking = None;
        }
        let result = match end {
            TrackEnd::Done(r) => r,
            TrackEnd::Cancelled => {
                self.observer.report(Report::Tracking {
                    id,
                    stage: TrackingStage::Stopped,
                });
                if let Some(l) = self.log.as_ref().filter(|l| l.id == id) {
                    let r =
                        log_message(&l.rec, Level::Warn, "tracking cancelled: the task changed");
                    self.viewer_result(r);
                    self.flush();
                }
                return;
            }
        };
        self.observer.report(Report::Tracked { id, result });
        let Some(l) = self.log.as_ref().filter(|l| l.id == id) else {
            return;
        };
        let r = match result {
            Ok(log) => tracking::log_tracking(&l.rec, &l.model, log).map(|_| ()),
            Err(e) => log_message(&l.rec, Level::Error, &format!("cannot track: {e}")),
        };
        self.viewer_result(r);
        self.flush();
    }

    fn log_outcome(&mut self, id: u64, outcome: &Result<TaskOutcome, String>) {
        let Some(l) = self.log.as_ref().filter(|l| l.id == id) else {
            return;
        };
        let r = match outcome {
            Ok(o) => match &o.plan {
                Some(plan) => vplan::log_plan(&l.rec, &l.ir, &l.model, plan).and_then(|_| {
                    log_message(
                        &l.rec,
                        if plan.solved {
                            Level::Info
                        } else {
                            Level::Warn
                        },
                        &format!(
                            "plan #{id}: {}, {} segments, cost {:.3}",
                            if plan.solved { "solved" } else { "not solved" },
                            plan.segments.len(),
                            plan.stats.cost_before_polish
                        ),
                    )
                }),
                None => log_message(
                    &l.rec,
                    Level::Error,
                    &format!(
                        "no plan: {}",
                        o.failure.as_deref().unwrap_or("the search found none")
                    ),
                ),
            },
            Err(e) => log_message(&l.rec, Level::Error, &format!("cannot plan: {e}")),
        };
        self.viewer_result(r);
        self.flush();
    }
}

/// Static scene, the robot and objects at the start, and the compilation's warnings.
fn log_start(
    l: &RunLog,
    c: Option<&Compilation>,
) -> Result<Vec<String>, rerun::RecordingStreamError> {
    let mut warnings = scene::log_world(&l.rec, &l.ir)?;
    warnings.extend(scene::log_robot(&l.rec, &l.model)?);
    let d = l.ir.data();
    let mut data = locoman_model::KinematicsData::new(&l.model);
    l.rec.set_duration_secs(crate::viz::PLAN_TIME, 0.0);
    if d.start.q.len() == l.model.nq() {
        vplan::log_robot_pose(&l.rec, &l.model, &mut data, &d.start.q)?;
    }
    let coords: Vec<f64> = d.start.objects.iter().flatten().copied().collect();
    vplan::log_objects_at(&l.rec, &l.ir, &coords)?;
    l.rec.disable_timeline(crate::viz::PLAN_TIME);
    if let Some(c) = c {
        log_diagnostics(&l.rec, &c.sources, &c.diagnostics)?;
    }
    log_message(&l.rec, Level::Info, "planning…")?;
    Ok(warnings)
}

fn spawn_planner(
    id: u64,
    ir: ProblemIr,
    options: PlanOptions,
    tx: Sender<Event>,
    token: CancelToken,
    prior: Option<Arc<TaskOutcome>>,
) {
    std::thread::spawn(move || {
        let ptx = tx.clone();
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let control = SearchControl::new()
                .with_cancel(token)
                .with_progress(move |p| {
                    // A gone receiver means the session ended.
                    let _ = ptx.send(Event::Progress(id, p.clone()));
                });
            match &prior {
                Some(p) => replan_task(&ir, &options, control, p),
                None => plan_task(&ir, &options, control),
            }
            .map_err(|e| e.to_string())
        }))
        .unwrap_or_else(|_| Err("the planner panicked".into()));
        let _ = tx.send(Event::Planned(id, Box::new(result)));
    });
}

/// Runs the session until `stop` is set (polled at least every 100 ms). Never returns early on
/// bad input; returns an error only when file watching cannot start at all.
pub fn run(
    opts: &WatchOptions,
    viewer: Option<Viewer>,
    observer: &mut dyn Observer,
    stop: &AtomicBool,
) -> Result<(), String> {
    run_steered(opts, viewer, observer, stop, None)
}

/// [`run`], steered by a controller (the browser panel, `crate::panel`): its commands are
/// polled every turn, and it may stand in for the task file's text (its overrides).
pub fn run_steered(
    opts: &WatchOptions,
    viewer: Option<Viewer>,
    observer: &mut dyn Observer,
    stop: &AtomicBool,
    mut steering: Option<&mut dyn Steering>,
) -> Result<(), String> {
    let file =
        std::path::absolute(&opts.file).map_err(|e| format!("`{}`: {e}", opts.file.display()))?;
    let (tx, rx) = mpsc::channel::<Event>();
    let fs_tx = tx.clone();
    let mut watcher = DirWatcher::new(move |e| {
        let _ = fs_tx.send(Event::Fs(e));
    })
    .map_err(|e| format!("cannot start watching files: {e}"))?;
    let task = file
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let mut lp = Loop {
        options: PlanOptions {
            task,
            seed: opts.seed,
            time_budget: opts.time_budget,
            threads: opts.threads,
            ..PlanOptions::default()
        },
        tx,
        viewer,
        observer,
        cancel: None,
        log: None,
        errors_rec: None,
        last: None,
        planning: None,
        prior: None,
        display: None,
        track: opts.track,
        tracking: None,
        planned_ir: None,
    };
    let mut session: Session<ProblemIr> = Session::new(opts.debounce);
    let mut compiler = Incremental::new();
    let mut dependencies: BTreeSet<PathBuf> = BTreeSet::new();
    let mut compile_now = true;
    let mut variant = opts.variant.clone();
    while !stop.load(Ordering::Relaxed) {
        if let Some(s) = steering.as_deref_mut() {
            for cmd in s.poll() {
                match cmd {
                    Steer::Recompile { variant: v } => {
                        variant = v;
                        compile_now = true;
                    }
                    Steer::Replan => {
                        session.forget_latest();
                        compile_now = true;
                    }
                    Steer::Cancel => {
                        if let Some((_, t)) = &lp.cancel {
                            t.cancel();
                        }
                    }
                }
            }
        }
        if compile_now {
            compile_now = false;
            let overlay = steering.as_deref_mut().and_then(|s| s.overlay(&file));
            let c = compiler.compile(&file, variant.as_deref(), overlay.as_deref());
            if c.dependencies != dependencies || watcher.watched().is_empty() {
                dependencies = c.dependencies.clone();
                for p in watcher.update(&dependencies) {
                    lp.problem(&p);
                }
                lp.observer.report(Report::Watching {
                    files: dependencies.len(),
                    dirs: watcher.watched(),
                });
            }
            let ir = c.ir.clone();
            let actions = if opts.plan {
                session.compiled(ir)
            } else {
                vec![]
            };
            lp.observer.report(Report::Compiled {
                compilation: &c,
                keeping: session.shown(),
            });
            lp.log_compilation(&c);
            if c.ir.is_some() {
                lp.last = Some(c);
            }
            lp.act(actions, None);
        }
        let timeout = session.deadline().map_or(Duration::from_millis(100), |d| {
            d.saturating_duration_since(Instant::now())
                .min(Duration::from_millis(100))
        });
        match rx.recv_timeout(timeout) {
            Ok(Event::Fs(Ok(e))) => {
                if relevant(&e, &dependencies) {
                    session.changed(Instant::now());
                }
            }
            Ok(Event::Fs(Err(e))) => lp.problem(&format!("file watching: {e}")),
            Ok(Event::Progress(id, p)) => {
                lp.observer.report(Report::Progress { id, progress: &p });
                if let Some(l) = lp.log.as_mut().filter(|l| l.id == id) {
                    let r = log_progress(&l.rec, &p, &mut l.tree);
                    lp.viewer_result(r);
                }
            }
            Ok(Event::Planned(id, outcome)) => {
                let actions = session.finished(id);
                lp.act(actions, Some(&outcome));
            }
            Ok(Event::Tracked(id, end)) => lp.tracked(id, &end),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return Ok(()),
        }
        if session.due(Instant::now()) {
            compile_now = true;
        }
    }
    if let Some((_, t)) = &lp.cancel {
        t.cancel();
    }
    if let Some((_, flag)) = &lp.tracking {
        flag.store(true, Ordering::Relaxed);
    }
    Ok(())
}
