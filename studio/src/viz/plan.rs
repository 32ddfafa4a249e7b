//! A plan over time (timeline [`super::PLAN_TIME`]): link poses by forward kinematics of each
//! sample, object body poses, contact forces (arrows at the end effectors and time series),
//! the contact-mode timeline of each end effector, and the whole-plan trajectories of the
//! base, the CoM and the objects.

use locoman_compiler::ir::ProblemIr;
use locoman_model::nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion};
use locoman_model::{KinematicsData, RobotModel};
use locoman_planner::plan::{Plan, Sample};
use rerun::RecordingStream;

use super::PLAN_TIME;
use super::scene::{object_pose, path, transform};

/// Arrow length per newton: the robot's weight is drawn about 0.5 m long.
fn force_scale(plan: &Plan) -> f64 {
    0.5 / (plan.robot.mass.max(1.0) * 9.81)
}

/// The configuration `q` of `model` at `s` (plan joints matched to model joints by name).
fn configuration(model: &RobotModel, plan: &Plan, s: &Sample) -> Vec<f64> {
    let mut q = model.neutral();
    q[..3].copy_from_slice(&s.base_position);
    q[3..7].copy_from_slice(&s.base_quaternion);
    for (name, v) in plan.robot.joints.iter().zip(&s.joint_positions) {
        if let Some(j) = model.joint_id(name) {
            q[7 + j] = *v;
        }
    }
    q
}

/// Links that carry shapes (the only ones worth a pose).
fn drawn_links(model: &RobotModel) -> Vec<(usize, &str)> {
    model
        .links
        .iter()
        .filter(|l| !(l.visuals.is_empty() && l.collisions.is_empty()))
        .map(|l| (l.frame, l.name.as_str()))
        .collect()
}

/// Logs the robot posed at configuration `q` at the current time.
pub fn log_robot_pose(
    rec: &RecordingStream,
    model: &RobotModel,
    data: &mut KinematicsData,
    q: &[f64],
) -> Result<(), rerun::RecordingStreamError> {
    log_robot_pose_under(rec, model, data, q, &["world", "robot"])
}

/// [`log_robot_pose`] for the robot drawn under `root` (see `scene::log_robot_under`).
pub fn log_robot_pose_under(
    rec: &RecordingStream,
    model: &RobotModel,
    data: &mut KinematicsData,
    q: &[f64],
    root: &[&str],
) -> Result<(), rerun::RecordingStreamError> {
    model.forward_kinematics(data, q);
    for (frame, name) in drawn_links(model) {
        let p = data.frame_position(frame);
        let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            *data.frame_rotation(frame),
        ));
        let pose = Isometry3::from_parts(Translation3::new(p.x, p.y, p.z), r);
        let mut parts = root.to_vec();
        parts.push(name);
        rec.log(path(&parts), &transform(&pose))?;
    }
    Ok(())
}

/// Logs the objects at their start coordinates, at the current time.
pub fn log_objects_at(
    rec: &RecordingStream,
    ir: &ProblemIr,
    coordinates: &[f64],
) -> Result<(), rerun::RecordingStreamError> {
    let mut offset = 0;
    for (k, o) in ir.data().objects.iter().enumerate() {
        let n = o.coordinates().len();
        let q = &coordinates[offset..offset + n];
        offset += n;
        rec.log(
            path(&["world", "objects", &o.name]),
            &transform(&object_pose(ir, k, q)),
        )?;
    }
    Ok(())
}

/// Logs the whole plan (see the module docs).
pub fn log_plan(
    rec: &RecordingStream,
    ir: &ProblemIr,
    model: &RobotModel,
    plan: &Plan,
) -> Result<(), rerun::RecordingStreamError> {
    let mut data = KinematicsData::new(model);
    let scale = force_scale(plan);
    let ees = &plan.robot.end_effectors;
    for ee in ees {
        rec.log_static(
            path(&["forces", ee]),
            &rerun::SeriesLines::new().with_names(["x", "y", "z"]),
        )?;
    }
    let mut last_contact: Vec<Option<&str>> = vec![None; ees.len()];
    for s in &plan.samples {
        rec.set_duration_secs(PLAN_TIME, s.t);
        log_robot_pose(rec, model, &mut data, &configuration(model, plan, s))?;
        if !s.object_positions.is_empty() {
            log_objects_at(rec, ir, &s.object_positions)?;
        }
        let mut origins = Vec::new();
        let mut vectors = Vec::new();
        let mut labels = Vec::new();
        for (e, (name, es)) in ees.iter().zip(&s.end_effectors).enumerate() {
            rec.log(
                path(&["forces", name]),
                &rerun::Scalars::new(es.force.iter().copied()),
            )?;
            if last_contact[e] != Some(es.contact.as_str()) {
                rec.log(
                    path(&["modes", name]),
                    &rerun::StateChange::single(es.contact.as_str()),
                )?;
                last_contact[e] = Some(es.contact.as_str());
            }
            if es.contact != "none" {
                origins.push(es.position.map(|x| x as f32));
                vectors.push(es.force.map(|f| (f * scale) as f32));
                labels.push(name.as_str());
            }
        }
        rec.log(
            path(&["world", "forces"]),
            &rerun::Arrows3D::from_vectors(vectors)
                .with_origins(origins)
                .with_labels(labels)
                .with_colors([rerun::Color::from_rgb(230, 60, 60)]),
        )?;
    }
    rec.disable_timeline(PLAN_TIME);
    let strip = |f: &dyn Fn(&Sample) -> [f64; 3]| -> Vec<[f32; 3]> {
        plan.samples
            .iter()
            .map(|s| f(s).map(|x| x as f32))
            .collect()
    };
    rec.log_static(
        path(&["world", "trajectories", "base"]),
        &rerun::LineStrips3D::new([strip(&|s| s.base_position)])
            .with_colors([rerun::Color::from_rgb(80, 160, 255)]),
    )?;
    rec.log_static(
        path(&["world", "trajectories", "com"]),
        &rerun::LineStrips3D::new([strip(&|s| s.com)])
            .with_colors([rerun::Color::from_rgb(255, 220, 80)]),
    )?;
    let mut offset = 0;
    for (k, o) in ir.data().objects.iter().enumerate() {
        let n = o.coordinates().len();
        let points: Vec<[f32; 3]> = plan
            .samples
            .iter()
            .filter(|s| s.object_positions.len() >= offset + n)
            .map(|s| {
                let p = object_pose(ir, k, &s.object_positions[offset..offset + n]).translation;
                [p.x as f32, p.y as f32, p.z as f32]
            })
            .collect();
        offset += n;
        rec.log_static(
            path(&["world", "trajectories", "objects", &o.name]),
            &rerun::LineStrips3D::new([points]).with_colors([rerun::Color::from_rgb(230, 140, 50)]),
        )?;
    }
    Ok(())
}
