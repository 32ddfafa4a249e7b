//! A tracking run (`locoman_tracker::log::TrackingLog`) beside the plan it executed, on the
//! plan's timeline (the log's `t` is the plan's time): reference vs actual.
//!
//! Entities:
//! - `world/tracked/<link>`: the simulated robot, posed at every logged sample, its shapes
//!   static and green beside the plan's robot (`world/robot`);
//! - `world/tracking/base/{reference,actual}`: the base paths (static line strips);
//! - `world/tracking/end_effectors`: the simulated end-effector positions at each sample;
//! - `tracking/base/{reference,actual}`: base position (x, y, z) as time series;
//! - `tracking/errors/{base,<end effector>}`: position errors (m);
//! - `tracking/forces/<end effector>/{reference,actual}`: plan force vs the contact force the
//!   plant measured (N);
//! - `tracking/objects/<coordinate>/{reference,actual}`: object coordinates;
//! - the outcome (success, RMS errors) as a `diagnostics` text log.
//!
//! Invariant: only what the log holds is drawn; nothing is recomputed except forward kinematics
//! of the simulated configuration.

use locoman_model::{KinematicsData, RobotModel};
use locoman_tracker::log::{TrackingLog, TrackingSample};
use rerun::RecordingStream;

use super::PLAN_TIME;
use super::plan::log_robot_pose_under;
use super::progress::{Level, log_message};
use super::scene::{log_robot_under, path};

/// The simulated robot's colour (RGBA), apart from the plan's grey-blue.
const TRACKED: [u8; 4] = [90, 200, 120, 170];
/// The entity root of the simulated robot.
pub const TRACKED_ROBOT: [&str; 2] = ["world", "tracked"];

/// The configuration of `model` at `s` (log joints matched to model joints by name).
fn configuration(model: &RobotModel, log: &TrackingLog, s: &TrackingSample) -> Vec<f64> {
    let mut q = model.neutral();
    q[..3].copy_from_slice(&s.base_position);
    q[3..7].copy_from_slice(&s.base_quaternion);
    for (name, v) in log.joints.iter().zip(&s.joints) {
        if let Some(j) = model.joint_id(name) {
            q[7 + j] = *v;
        }
    }
    q
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// The one-line outcome of a run.
pub fn summary(log: &TrackingLog) -> String {
    let e = &log.errors;
    format!(
        "tracking: {} after {:.2} s; base RMS {:.1} mm (max {:.1}), end-effector RMS {:.1} mm (max {:.1}), final base error {:.1} mm",
        match &log.failure {
            None => "task achieved".to_string(),
            Some(why) => format!("not achieved ({why})"),
        },
        log.duration,
        e.base_position_rms * 1e3,
        e.base_position_max * 1e3,
        e.ee_position_rms_all * 1e3,
        e.ee_position_max * 1e3,
        e.final_base_error * 1e3
    )
}

/// Logs `log` (see the module docs) for `model`, the robot the plan was made for. Returns
/// warnings (shapes that cannot be drawn).
pub fn log_tracking(
    rec: &RecordingStream,
    model: &RobotModel,
    log: &TrackingLog,
) -> Result<Vec<String>, rerun::RecordingStreamError> {
    let warnings = log_robot_under(rec, model, &TRACKED_ROBOT, TRACKED)?;
    let xyz = || rerun::SeriesLines::new().with_names(["x", "y", "z"]);
    for which in ["reference", "actual"] {
        rec.log_static(path(&["tracking", "base", which]), &xyz())?;
        for ee in &log.end_effectors {
            rec.log_static(path(&["tracking", "forces", ee, which]), &xyz())?;
        }
    }
    let r = log_samples(rec, model, log);
    rec.disable_timeline(PLAN_TIME);
    r?;
    let strip = |f: &dyn Fn(&TrackingSample) -> [f64; 3]| -> Vec<[f32; 3]> {
        log.samples.iter().map(|s| f(s).map(|x| x as f32)).collect()
    };
    rec.log_static(
        path(&["world", "tracking", "base", "reference"]),
        &rerun::LineStrips3D::new([strip(&|s| s.base_position_ref)])
            .with_colors([rerun::Color::from_rgb(80, 160, 255)]),
    )?;
    rec.log_static(
        path(&["world", "tracking", "base", "actual"]),
        &rerun::LineStrips3D::new([strip(&|s| s.base_position)])
            .with_colors([rerun::Color::from_rgb(TRACKED[0], TRACKED[1], TRACKED[2])]),
    )?;
    log_message(
        rec,
        if log.failure.is_none() {
            Level::Info
        } else {
            Level::Warn
        },
        &summary(log),
    )?;
    Ok(warnings)
}

fn log_samples(
    rec: &RecordingStream,
    model: &RobotModel,
    log: &TrackingLog,
) -> Result<(), rerun::RecordingStreamError> {
    let mut data = KinematicsData::new(model);
    let scalars3 = |v: &[f64; 3]| rerun::Scalars::new(v.iter().copied());
    for s in &log.samples {
        rec.set_duration_secs(PLAN_TIME, s.t);
        log_robot_pose_under(
            rec,
            model,
            &mut data,
            &configuration(model, log, s),
            &TRACKED_ROBOT,
        )?;
        rec.log(
            path(&["tracking", "base", "reference"]),
            &scalars3(&s.base_position_ref),
        )?;
        rec.log(
            path(&["tracking", "base", "actual"]),
            &scalars3(&s.base_position),
        )?;
        rec.log(
            path(&["tracking", "errors", "base"]),
            &rerun::Scalars::single(distance(&s.base_position, &s.base_position_ref)),
        )?;
        for (e, ee) in log.end_effectors.iter().enumerate() {
            if let (Some(a), Some(r)) = (s.ee_positions.get(e), s.ee_positions_ref.get(e)) {
                rec.log(
                    path(&["tracking", "errors", ee]),
                    &rerun::Scalars::single(distance(a, r)),
                )?;
            }
            if let (Some(a), Some(r)) = (s.forces.get(e), s.forces_ref.get(e)) {
                rec.log(path(&["tracking", "forces", ee, "reference"]), &scalars3(r))?;
                rec.log(path(&["tracking", "forces", ee, "actual"]), &scalars3(a))?;
            }
        }
        for (k, name) in log.object_coordinates.iter().enumerate() {
            if let Some(r) = s.object_positions_ref.get(k) {
                rec.log(
                    path(&["tracking", "objects", name, "reference"]),
                    &rerun::Scalars::single(*r),
                )?;
            }
            if let Some(a) = s.object_positions.get(k) {
                rec.log(
                    path(&["tracking", "objects", name, "actual"]),
                    &rerun::Scalars::single(*a),
                )?;
            }
        }
        rec.log(
            path(&["world", "tracking", "end_effectors"]),
            &rerun::Points3D::new(s.ee_positions.iter().map(|p| p.map(|x| x as f32)))
                .with_labels(log.end_effectors.iter().map(String::as_str))
                .with_colors([rerun::Color::from_rgb(TRACKED[0], TRACKED[1], TRACKED[2])])
                .with_radii([0.02]),
        )?;
    }
    Ok(())
}
