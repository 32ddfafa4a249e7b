//! One finished planning run as one recording, for `locoman plan --rrd FILE`: the scene, the
//! planner's progress as it was reported, and the plan; and for `locoman track --rrd FILE`,
//! the scene, the plan and its tracking run beside it.

use locoman_compiler::ir::ProblemIr;
use locoman_planner::plan::Plan;
use locoman_planner::search::Progress;
use locoman_tracker::log::TrackingLog;
use std::path::Path;

use super::progress::{Level, TreeLog, log_message, log_progress};
use super::sink::{Target, Viewer};
use super::{plan, scene, tracking};

/// Writes `file` (atomically; an existing file only with `force`). Returns viewer warnings
/// (shapes that could not be drawn).
pub fn save_plan(
    ir: &ProblemIr,
    plan_: &Plan,
    progress: &[Progress],
    file: &Path,
    force: bool,
) -> Result<Vec<String>, String> {
    let mut viewer = Viewer::open(Target::Save(file.to_path_buf()), force)?;
    let rec = viewer.recording(&plan_.task)?;
    let model = scene::robot_for_display(ir);
    let e = |e: rerun::RecordingStreamError| e.to_string();
    let mut warnings = scene::log_world(&rec, ir).map_err(e)?;
    warnings.extend(scene::log_robot(&rec, &model).map_err(e)?);
    let mut tree = TreeLog::new();
    for p in progress {
        log_progress(&rec, p, &mut tree).map_err(e)?;
    }
    plan::log_plan(&rec, ir, &model, plan_).map_err(e)?;
    log_message(
        &rec,
        if plan_.solved {
            Level::Info
        } else {
            Level::Warn
        },
        &format!(
            "{}: {} segments, cost {:.3}",
            if plan_.solved { "solved" } else { "not solved" },
            plan_.segments.len(),
            plan_.stats.cost_before_polish
        ),
    )
    .map_err(e)?;
    viewer.flush()?;
    Ok(warnings)
}

/// Writes `file` (atomically; an existing file only with `force`): the scene, `plan_` and the
/// tracking run `log` of it. Returns viewer warnings.
pub fn save_tracking(
    ir: &ProblemIr,
    plan_: &Plan,
    log: &TrackingLog,
    file: &Path,
    force: bool,
) -> Result<Vec<String>, String> {
    let mut viewer = Viewer::open(Target::Save(file.to_path_buf()), force)?;
    let rec = viewer.recording(&format!("{} (tracked)", plan_.task))?;
    let model = scene::robot_for_display(ir);
    let e = |e: rerun::RecordingStreamError| e.to_string();
    let mut warnings = scene::log_world(&rec, ir).map_err(e)?;
    warnings.extend(scene::log_robot(&rec, &model).map_err(e)?);
    plan::log_plan(&rec, ir, &model, plan_).map_err(e)?;
    // The tracked robot shares the plan's links: its warnings would repeat the plan's.
    tracking::log_tracking(&rec, &model, log).map_err(e)?;
    viewer.flush()?;
    Ok(warnings)
}
