//! The browser panel of `locoman watch --panel ADDR` (issue 8): a viser-style page, served by
//! the process itself, whose controls are bound to the task.
//!
//! - [`protocol`]: the versioned JSON messages (docs/panel-protocol.md);
//! - [`server`]: the HTTP page and the tungstenite websocket, the hub every client shares;
//! - [`tunables`]: the `tunable(…)` values of the task file and their spans;
//! - [`writeback`]: "Save", atomically, only into the watched file;
//! - [`summary`]: plans and diagnostics as the page draws them;
//! - [`steer`]: the commands the watch loop polls and the overridden task text it compiles;
//! - [`Panel`]: ties them together — an [`Observer`] of the watch loop that publishes its
//!   reports, and a [`Steering`] that turns browser commands into loop commands.
//!
//! Invariants: overrides live in memory (the file changes only on an explicit save); every
//! browser command is checked before it acts (unknown names, out-of-range values, unknown
//! variants are refused with a notice).

pub mod protocol;
pub mod server;
pub mod steer;
pub mod summary;
pub mod tunables;
pub mod writeback;

use crate::watch::{Observer, Report};
use locoman_compiler::ir::compile_document;
use locoman_compiler::pack::Pack;
use locoman_dsl::syntax::Entry;
use locoman_dsl::{Document, FileId, SourceMap, parser};
use protocol::{ClientMessage, Level, ServerMessage, State};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use server::Server;
pub use steer::{Steer, Steering};

/// Progress messages are sent at most this often (the planner reports far more often).
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

/// The panel of one watch session.
pub struct Panel {
    server: Server,
    file: PathBuf,
    variant: Option<String>,
    /// Values set from the browser, by tunable name, in written units.
    overrides: Vec<(String, f64)>,
    /// The tunables of the file on disk, as last read.
    found: Vec<tunables::Found>,
    variants: Vec<String>,
    last_progress: Option<Instant>,
    /// The latest progress held back by the throttle (sent when the run ends).
    held_progress: Option<ServerMessage>,
}

impl Panel {
    /// Serves the panel on `addr` for the task `file` (absolute), planning `variant`.
    pub fn start(
        addr: SocketAddr,
        file: &Path,
        variant: Option<String>,
        rerun_url: Option<String>,
    ) -> Result<Panel, String> {
        let file = std::path::absolute(file).map_err(|e| format!("`{}`: {e}", file.display()))?;
        let server = Server::start(addr)?;
        let task = file
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        server.hub().publish(&ServerMessage::Hello {
            file: file.display().to_string(),
            task,
            rerun_url,
            can_save: true,
        });
        server.hub().publish(&ServerMessage::Status {
            state: State::Compiling,
            run: None,
            message: "compiling".into(),
        });
        let mut p = Panel {
            server,
            file,
            variant,
            overrides: Vec::new(),
            found: Vec::new(),
            variants: Vec::new(),
            last_progress: None,
            held_progress: None,
        };
        p.refresh_tunables();
        Ok(p)
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        self.server.url()
    }

    fn publish(&self, m: ServerMessage) {
        self.server.hub().publish(&m);
    }

    fn notice(&self, level: Level, message: impl Into<String>) {
        let message = message.into();
        eprintln!("panel: {message}");
        self.publish(ServerMessage::Notice { level, message });
    }

    fn status(&self, state: State, run: Option<u64>, message: impl Into<String>) {
        self.publish(ServerMessage::Status {
            state,
            run,
            message: message.into(),
        });
    }

    /// Re-reads the file's tunables and publishes them (with the overrides applied).
    fn refresh_tunables(&mut self) {
        let text = std::fs::read_to_string(&self.file).unwrap_or_default();
        self.found = tunables::find(&text, &SourceMap::default());
        // An override of a tunable that no longer exists is forgotten.
        let names: Vec<&str> = self.found.iter().map(|f| f.name.as_str()).collect();
        self.overrides.retain(|(n, _)| names.contains(&n.as_str()));
        let parameters = self
            .found
            .iter()
            .map(|f| protocol::Tunable {
                name: f.name.clone(),
                value: self.value_of(&f.name).unwrap_or(finite(f.value)),
                file_value: finite(f.value),
                unit: f.unit.clone(),
                lo: finite(f.lo),
                hi: finite(f.hi),
                location: format!("{}:{}:{}", self.file.display(), f.line, f.column),
                span: [f.start as u32, f.end as u32],
                fixed: f.fixed.clone(),
            })
            .collect();
        self.publish(ServerMessage::Tunables { parameters });
    }

    fn value_of(&self, name: &str) -> Option<f64> {
        self.overrides
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Option<Steer> {
        let Some(f) = self.found.iter().find(|f| f.name == name) else {
            self.notice(Level::Error, format!("there is no tunable `{name}`"));
            return None;
        };
        if let Some(why) = &f.fixed {
            self.notice(Level::Error, format!("`{name}` cannot be changed: {why}"));
            return None;
        }
        let v = value.clamp(f.lo, f.hi);
        self.overrides.retain(|(n, _)| n != name);
        self.overrides.push((name.to_string(), v));
        self.refresh_tunables();
        Some(Steer::Recompile {
            variant: self.variant.clone(),
        })
    }

    fn save_parameter(&mut self, name: &str) {
        let Some(value) = self
            .value_of(name)
            .or_else(|| self.found.iter().find(|f| f.name == name).map(|f| f.value))
        else {
            self.notice(Level::Error, format!("there is no tunable `{name}`"));
            return;
        };
        match writeback::save(&self.file, &self.file, name, value) {
            Ok(s) => {
                // The file holds the value now; the watcher sees the change and recompiles.
                self.overrides.retain(|(n, _)| n != name);
                self.notice(
                    Level::Info,
                    format!(
                        "saved `{name}` = {} in {}:{}",
                        s.text,
                        self.file.display(),
                        s.line
                    ),
                );
                self.refresh_tunables();
            }
            Err(e) => self.notice(Level::Error, e),
        }
    }

    /// Writes `<task>.lpk` beside the task file from the file on disk.
    fn compile_pack(&self) {
        match write_pack(&self.file) {
            Ok(out) => {
                let note = if self.overrides.is_empty() {
                    ""
                } else {
                    " (from the file: unsaved slider values are not in it)"
                };
                self.notice(Level::Info, format!("wrote {}{note}", out.display()));
            }
            Err(e) => self.notice(Level::Error, format!("no pack written: {e}")),
        }
    }

    fn choose_variant(&mut self, variant: Option<String>) -> Option<Steer> {
        if let Some(v) = &variant
            && !self.variants.contains(v)
        {
            self.notice(Level::Error, format!("there is no variant `{v}`"));
            return None;
        }
        self.variant = variant;
        self.publish_variants();
        Some(Steer::Recompile {
            variant: self.variant.clone(),
        })
    }

    /// Planner progress of run `id` (throttled to [`PROGRESS_EVERY`]).
    pub fn progress(&mut self, id: u64, p: &locoman_planner::search::Progress) {
        let m = ServerMessage::Progress {
            run: id,
            nodes: p.nodes,
            edges: p.edges,
            extensions: p.extensions,
            solutions: p.solutions,
            best_cost: p.best_cost.is_finite().then_some(p.best_cost),
            elapsed_s: p.elapsed.as_secs_f64(),
        };
        let now = Instant::now();
        if self
            .last_progress
            .is_some_and(|t| now.duration_since(t) < PROGRESS_EVERY)
        {
            self.held_progress = Some(m);
            return;
        }
        self.last_progress = Some(now);
        self.held_progress = None;
        self.publish(m);
    }

    /// Sends the progress the throttle held back (a run ended: its last counts matter).
    fn flush_progress(&mut self) {
        if let Some(m) = self.held_progress.take() {
            self.publish(m);
        }
    }

    fn publish_variants(&self) {
        self.publish(ServerMessage::Variants {
            current: self.variant.clone(),
            variants: self.variants.clone(),
        });
    }
}

/// Builds the pack of `file` (every variant, from disk) and writes it beside it as `.lpk`.
fn write_pack(file: &Path) -> Result<PathBuf, String> {
    let loader = crate::commands::check::FsLoader;
    let path = file.to_string_lossy().into_owned();
    let doc = Document::load(&path, &loader)?;
    let compiled = compile_document(&doc, &loader);
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let pack = Pack::build(&compiled, &files).map_err(|e| e.to_string())?;
    let out = file.with_extension("lpk");
    writeback::write_atomic(&out, &pack.to_bytes())?;
    Ok(out)
}

fn finite(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// The variant names defined in any of `sources`, in order, without repeats.
fn variants_of(sources: &SourceMap) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (_, f) in sources.files() {
        for e in parser::parse(FileId(0), &f.text).0.entries {
            if let Entry::Block(b) = e
                && b.kind.value == "variant"
                && let Some(l) = b.label
                && !out.contains(&l.name.value)
            {
                out.push(l.name.value);
            }
        }
    }
    out
}

impl Steering for Panel {
    fn poll(&mut self) -> Vec<Steer> {
        let mut out = Vec::new();
        while let Ok(m) = self.server.commands().try_recv() {
            let s = match m {
                ClientMessage::SetParameter { name, value } => self.set_parameter(&name, value),
                ClientMessage::ChooseVariant { variant } => self.choose_variant(variant),
                ClientMessage::Replan {} => Some(Steer::Replan),
                ClientMessage::Cancel {} => Some(Steer::Cancel),
                ClientMessage::CompilePack {} => {
                    self.compile_pack();
                    None
                }
                ClientMessage::SaveParameter { name } => {
                    self.save_parameter(&name);
                    None
                }
                // Handled by the server (a shared cursor, nothing to plan).
                ClientMessage::Seek { .. } => None,
            };
            out.extend(s);
        }
        out
    }

    fn overlay(&mut self, file: &Path) -> Option<String> {
        if self.overrides.is_empty() || file != self.file {
            return None;
        }
        let text = std::fs::read_to_string(file).ok()?;
        let found = tunables::find(&text, &SourceMap::default());
        Some(tunables::patched(&text, &found, &self.overrides))
    }
}

impl Observer for Panel {
    fn report(&mut self, report: Report<'_>) {
        match report {
            Report::Watching { .. } => {}
            Report::Compiled {
                compilation: c,
                keeping,
            } => {
                self.publish(ServerMessage::Diagnostics {
                    items: summary::diagnostics(&c.sources, &c.diagnostics),
                    failure: c.failure.clone(),
                });
                let v = variants_of(&c.sources);
                if !v.is_empty() || c.failure.is_none() {
                    self.variants = v;
                }
                self.publish_variants();
                self.refresh_tunables();
                if c.ir.is_none() {
                    let keeping =
                        keeping.map_or("no plan yet".into(), |k| format!("plan #{k} stays"));
                    self.status(
                        State::Errors,
                        None,
                        format!("{} error(s); {keeping}", c.errors().max(1)),
                    );
                }
            }
            Report::Unchanged { planned } => self.status(
                State::Planned,
                Some(planned),
                format!("the problem is unchanged; plan #{planned} stays"),
            ),
            Report::Planning { id } => {
                self.last_progress = None;
                self.status(State::Planning, Some(id), format!("planning #{id}"))
            }
            Report::Progress { id, progress } => self.progress(id, progress),
            Report::Cancelled { id } => {
                self.status(State::Cancelled, Some(id), format!("cancelling #{id}"))
            }
            Report::Dropped { id } => {
                self.flush_progress();
                self.status(State::Cancelled, Some(id), format!("#{id} stopped"))
            }
            Report::Planned { id, outcome } => {
                self.flush_progress();
                let s = summary::plan_summary(id, outcome);
                let message = match &s.failure {
                    Some(f) => format!("plan #{id}: {f}"),
                    None => format!(
                        "plan #{id}: {}, {:.2} s of motion, planned in {:.2} s",
                        if s.solved { "solved" } else { "not solved" },
                        s.duration,
                        s.planned_in_s
                    ),
                };
                self.publish(ServerMessage::Plan(s));
                self.status(State::Planned, Some(id), message);
            }
            Report::Tracked { id, result } => match result {
                Ok(log) => self.notice(
                    if log.failure.is_none() {
                        Level::Info
                    } else {
                        Level::Warning
                    },
                    format!("plan #{id}: {}", crate::viz::tracking::summary(log)),
                ),
                Err(e) => self.notice(Level::Error, format!("plan #{id}: cannot track: {e}")),
            },
            Report::Tracking { id, stage } => {
                if stage == crate::watch::TrackingStage::Stopped {
                    self.notice(Level::Info, format!("plan #{id}: tracking cancelled"))
                }
            }
            Report::Problem(p) => self.notice(Level::Warning, p),
        }
    }
}

/// The panel shared by the watch loop's two roles, observer and steering (the loop never
/// calls one from inside the other, so the borrows never overlap).
#[derive(Clone)]
pub struct PanelHandle(std::rc::Rc<std::cell::RefCell<Panel>>);

impl PanelHandle {
    pub fn new(panel: Panel) -> Self {
        PanelHandle(std::rc::Rc::new(std::cell::RefCell::new(panel)))
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        self.0.borrow().url()
    }
}

impl Observer for PanelHandle {
    fn report(&mut self, report: Report<'_>) {
        self.0.borrow_mut().report(report);
    }
}

impl Steering for PanelHandle {
    fn poll(&mut self) -> Vec<Steer> {
        self.0.borrow_mut().poll()
    }

    fn overlay(&mut self, file: &Path) -> Option<String> {
        self.0.borrow_mut().overlay(file)
    }
}

/// Reports to two observers (the terminal and the panel).
pub struct Tee<'a>(pub &'a mut dyn Observer, pub &'a mut dyn Observer);

impl Observer for Tee<'_> {
    fn report(&mut self, report: Report<'_>) {
        self.0.report(report);
        self.1.report(report);
    }
}
