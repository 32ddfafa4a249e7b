//! The planner's progress while it searches (timeline [`super::PLANNER_TIME`]) and the task
//! file's diagnostics and session messages as text logs.

use locoman_dsl::{Diagnostic, Severity, SourceMap};
use locoman_planner::search::Progress;
use rerun::RecordingStream;

use super::{PLAN_TIME, PLANNER_TIME};

/// Logs one progress report: tree nodes, edges, open nodes, solutions, best cost.
pub fn log_progress(
    rec: &RecordingStream,
    p: &Progress,
) -> Result<(), rerun::RecordingStreamError> {
    rec.set_duration_secs(PLANNER_TIME, p.elapsed.as_secs_f64());
    let counts = [
        ("nodes", p.nodes as f64),
        ("edges", p.edges as f64),
        ("open", p.open as f64),
        ("solutions", p.solutions as f64),
    ];
    for (name, v) in counts {
        rec.log(format!("planner/tree/{name}"), &rerun::Scalars::single(v))?;
    }
    if p.best_cost.is_finite() {
        rec.log("planner/best_cost", &rerun::Scalars::single(p.best_cost))?;
    }
    rec.disable_timeline(PLANNER_TIME);
    Ok(())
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
