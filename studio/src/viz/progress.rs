//! The planner's progress while it searches and the task file's diagnostics and session
//! messages as text logs.
//!
//! Progress counts and the best cost sit on two timelines at the search's elapsed seconds:
//! [`super::PLANNER_TIME`], and [`super::PLAN_TIME`] too, because a time-series view plots
//! against the time panel's timeline and a Rerun 0.36 blueprint cannot give one view a
//! timeline of its own: on the plan's timeline, which the viewer opens on, the "planner" plot
//! shows data without the user switching timelines (its x axis is then search time, in the
//! same unit, seconds; the view's name says so).
//!
//! The search tree (`planner/search_tree/{nodes,edges}`) is drawn in the reference space:
//! a node at (base x, base y, z) with z = the first object coordinate when the problem has
//! objects (what manipulation moves, e.g. the door angle), else the base yaw (rad). Nodes are
//! coloured by contact state (a fixed palette indexed by the state), goal nodes gold and
//! larger; each edge is a line parent → child in the child's colour. [`TreeLog`] rebuilds the
//! tree from the reports' new nodes and logs it whole (latest-at then shows the tree as it was
//! at the time cursor), but only when it grew by a quarter since the last snapshot or on a
//! solution or the final report, so the logged data stays linear in the tree size. The
//! snapshots also sit at `plan_time` 0, so the view, which follows the plan's timeline, shows
//! the final tree.

use locoman_dsl::{Diagnostic, Severity, SourceMap};
use locoman_planner::search::{Progress, ProgressEvent, ProgressNode};
use rerun::RecordingStream;

use super::{PLAN_TIME, PLANNER_TIME};

/// The search tree's entity (nodes under `/nodes`, edges under `/edges`).
pub const SEARCH_TREE: &str = "planner/search_tree";

/// Contact-state colours (state index modulo the palette).
const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [23, 190, 207],
    [227, 119, 194],
    [140, 86, 75],
    [127, 127, 127],
];
const GOAL: [u8; 3] = [255, 190, 0];

/// The search tree of one run, rebuilt from the progress reports.
#[derive(Default)]
pub struct TreeLog {
    points: Vec<[f32; 3]>,
    colors: Vec<rerun::Color>,
    radii: Vec<f32>,
    edges: Vec<[[f32; 3]; 2]>,
    edge_colors: Vec<rerun::Color>,
    logged: usize,
}

impl TreeLog {
    /// An empty tree.
    pub fn new() -> Self {
        TreeLog::default()
    }

    /// Nodes received so far.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether no node was received.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Adds a report's new nodes (a parent unknown to the tree, which the planner never
    /// sends, only loses that edge).
    fn add(&mut self, nodes: &[ProgressNode]) {
        for n in nodes {
            if n.id == 0 && !self.is_empty() {
                // A new search reports from its root again: start a new tree.
                *self = TreeLog::default();
            }
            let z = n.point.objects.first().copied().unwrap_or(n.point.base[2]);
            let at = [n.point.base[0] as f32, n.point.base[1] as f32, z as f32];
            let rgb = if n.in_goal {
                GOAL
            } else {
                PALETTE[n.contacts.0 as usize % PALETTE.len()]
            };
            let color = rerun::Color::from_rgb(rgb[0], rgb[1], rgb[2]);
            self.points.push(at);
            self.colors.push(color);
            self.radii.push(if n.in_goal || n.parent.is_none() {
                0.03
            } else {
                0.015
            });
            if let Some(from) = n.parent.and_then(|p| self.points.get(p)) {
                self.edges.push([*from, at]);
                self.edge_colors.push(color);
            }
        }
    }

    /// Adds `p`'s nodes and logs the tree if it is due (see the module doc).
    fn log(
        &mut self,
        rec: &RecordingStream,
        p: &Progress,
    ) -> Result<(), rerun::RecordingStreamError> {
        self.add(&p.new_nodes);
        let grown = self.len() - self.logged;
        let due = match p.event {
            ProgressEvent::Extension => grown > 0 && 4 * grown >= self.logged,
            ProgressEvent::Solution | ProgressEvent::Finished => grown > 0 || self.logged == 0,
        };
        if !due || self.is_empty() {
            return Ok(());
        }
        self.logged = self.len();
        rec.set_duration_secs(PLAN_TIME, 0.0);
        rec.log(
            format!("{SEARCH_TREE}/nodes"),
            &rerun::Points3D::new(self.points.iter().copied())
                .with_colors(self.colors.iter().copied())
                .with_radii(self.radii.iter().copied()),
        )?;
        rec.log(
            format!("{SEARCH_TREE}/edges"),
            &rerun::LineStrips3D::new(self.edges.iter().copied())
                .with_colors(self.edge_colors.iter().copied())
                .with_radii([0.004]),
        )?;
        rec.disable_timeline(PLAN_TIME);
        Ok(())
    }
}

/// Logs one progress report: tree nodes, edges, open nodes, solutions, best cost, and the
/// search tree itself (`tree` holds it across the run's reports).
pub fn log_progress(
    rec: &RecordingStream,
    p: &Progress,
    tree: &mut TreeLog,
) -> Result<(), rerun::RecordingStreamError> {
    rec.set_duration_secs(PLANNER_TIME, p.elapsed.as_secs_f64());
    let r = tree.log(rec, p);
    if r.is_err() {
        rec.disable_timeline(PLANNER_TIME);
        return r;
    }
    let t = p.elapsed.as_secs_f64();
    rec.set_duration_secs(PLAN_TIME, t);
    let counts = [
        ("nodes", p.nodes as f64),
        ("edges", p.edges as f64),
        ("open", p.open as f64),
        ("solutions", p.solutions as f64),
    ];
    let mut r = Ok(());
    for (name, v) in counts {
        r = r.and_then(|_| rec.log(format!("planner/tree/{name}"), &rerun::Scalars::single(v)));
    }
    if p.best_cost.is_finite() {
        r = r.and_then(|_| rec.log("planner/best_cost", &rerun::Scalars::single(p.best_cost)));
    }
    rec.disable_timeline(PLAN_TIME);
    rec.disable_timeline(PLANNER_TIME);
    r
}

/// The level of a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    Info,
    Warn,
    Error,
}

/// Logs a session message (`diagnostics` entity). Messages are about the task, not a moment of
/// the plan: they sit at plan time 0 so the text view (which follows the plan's timeline) shows
/// them wherever the time cursor is.
pub fn log_message(
    rec: &RecordingStream,
    level: Level,
    text: &str,
) -> Result<(), rerun::RecordingStreamError> {
    let level = match level {
        Level::Info => rerun::TextLogLevel::INFO,
        Level::Warn => rerun::TextLogLevel::WARN,
        Level::Error => rerun::TextLogLevel::ERROR,
    };
    rec.set_duration_secs(PLAN_TIME, 0.0);
    let r = rec.log("diagnostics", &rerun::TextLog::new(text).with_level(level));
    rec.disable_timeline(PLAN_TIME);
    r
}

/// One line per diagnostic: `file:line:col: code: message`.
pub fn diagnostic_line(sources: &SourceMap, d: &Diagnostic) -> String {
    format!("{}: {}: {}", sources.location(d.span), d.code, d.message)
}

/// Logs every diagnostic as a text log entry.
pub fn log_diagnostics(
    rec: &RecordingStream,
    sources: &SourceMap,
    diags: &[Diagnostic],
) -> Result<(), rerun::RecordingStreamError> {
    for d in diags {
        let level = match d.severity {
            Severity::Error => Level::Error,
            Severity::Warning => Level::Warn,
        };
        log_message(rec, level, &diagnostic_line(sources, d))?;
    }
    Ok(())
}
