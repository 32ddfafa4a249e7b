//! Plan playback: a plan executed in the rapier plant by the whole-body controller at the
//! controller rate, logged against its references.
//!
//! Each controller period: the plant's state is read (state estimation = simulator state), the
//! plan reference at that time becomes a [`WbcReference`] (base pose, free end effectors'
//! positions, joint posture, the schedule's stance set and force references), the WBC command
//! plus the joint-drive PD actuates the plant, and the plant steps. The plant's contact frames
//! are the end effectors the plan ever puts on the ground.
//!
//! Objects: a plan that moves objects runs against the task's objects in the plant
//! ([`TrackOptions::objects`], built from the compiled task by
//! [`crate::task_objects::task_objects`], with [`TrackOptions::mismatch`] applied); without
//! them it is refused ([`TrackError::Objects`]). An end effector in an object contact tracks
//! the plan's motion and, once its contact ball touches the object, the plan's contact force
//! as a known force on the robot ([`WholeBodyController::set_external_forces`]), so the arm
//! exerts it; the object moves only by what the plant's contacts transmit. The objects'
//! contact pads touch only while the plan is in contact with their affordance
//! ([`RobotPlant::set_contact_surfaces`]). Object coordinates and their references are logged
//! per sample.
//! With [`TrackOptions::mpc`] set, the centroidal MPC ([`crate::mpc`]) runs every
//! `rate / mpc_rate` controller steps (synchronously in simulated time, so runs are
//! reproducible) and its forces replace the plan's as the WBC's force references; without it
//! the WBC tracks the plan directly.
//!
//! Contacts: a foot is in stance for the controller when the schedule says so. With
//! [`TrackOptions::adapt_contacts`] it is in stance only once the plant also reports it on the
//! ground; a stance that begins before touchdown then keeps the foot reaching down at its
//! planned spot, and swings are shifted to start and end at the measured ground height.
//!
//! End-effector error: 3-D distance to the plan's position, except for a foot in stance, whose
//! height is set by the ground, not by the plan (the planner's stance feet can sit a few cm
//! above or below it): its error is horizontal. The plain 3-D figure is logged as well.
//!
//! Success: no controller failure, the base never more than `fall_distance` from its
//! reference, the final base position within `final_tolerance` of the plan's, and (with
//! objects) every object coordinate within `object_tolerance` of the plan's final one when
//! the plan ends (the task's effect on the object reached). The plan's end, not the end of the
//! hold: a plan may leave an object moving (a door pushed open swings on), and what it does
//! after the plan is the object's dynamics, not the plan; the coordinates after the hold are
//! logged too (`final_object_errors`). A run stopped early by `until` is judged against the
//! reference where it stopped.

use crate::hqp::HqpSettings;
use crate::log::{
    PushRecord, Rms, TRACKING_LOG_VERSION, TrackingErrors, TrackingLog, TrackingSample,
};
use crate::mpc::{CentroidalMpc, MpcConfig};
use crate::objects::ObjectMismatch;
use crate::plant::{PlantConfig, PlantError, Push, RobotPlant};
use crate::reference::{
    ContactKind, PlanReference, ReferenceError, ReferencePoint, rotation_matrix,
};
use crate::standing::{ClosedLoop, DriveGains};
use crate::task_objects::{TaskObject, TaskObjectId};
use crate::wbc::{Contact, FrameReference, WbcConfig, WbcReference, WholeBodyController};
use locoman_model::nalgebra::{DVector, Matrix3, Quaternion, UnitQuaternion, Vector3};
use locoman_model::{KinematicsData, RobotModel};
use locoman_planner::plan::Plan;
use std::sync::atomic::{AtomicBool, Ordering};

/// How to run a plan.
#[derive(Debug, Clone)]
pub struct TrackOptions {
    /// Controller rate, Hz (default 400).
    pub rate: f64,
    /// Rate of the logged samples, Hz (default 100; errors use every controller step).
    pub log_rate: f64,
    /// Time the final reference is held after the plan ends, s (default 0.5).
    pub hold: f64,
    pub pushes: Vec<Push>,
    /// Plant settings; `dt` and `contact_frames` are set from the rate and the plan.
    pub plant: PlantConfig,
    /// Controller settings; `dt` is set from the rate.
    pub wbc: WbcConfig,
    /// The controller's cascade solver settings (level QP solver, tolerances).
    pub hqp: HqpSettings,
    pub drive: DriveGains,
    /// A base farther than this from its reference counts as a fall and stops the run (m).
    pub fall_distance: f64,
    /// Final base position error allowed for success (m, default 0.05).
    pub final_tolerance: f64,
    /// The MPC layer: when set, a centroidal MPC solved at `mpc_rate` supplies the WBC's
    /// contact-force references instead of the plan's forces.
    pub mpc: Option<MpcConfig>,
    /// MPC rate, Hz (default 100; a divisor of `rate`).
    pub mpc_rate: f64,
    /// Whether the MPC's forces also correct the base's acceleration feed-forward (by the
    /// difference of the CoM accelerations they and the plan's forces give; default true).
    pub mpc_base_feedforward: bool,
    /// Contact adaptation: stance only once the plant reports contact (late feet reach down),
    /// swing heights shifted to the measured ground. Default false: measured on the walk plan
    /// it falls earlier than plain schedule following (docs/tracker.md).
    pub adapt_contacts: bool,
    /// Stop after this much simulated time, s (default: the plan's end plus `hold`).
    pub until: Option<f64>,
    /// Foothold feedback for swing feet (default `None`: every foot lands where planned).
    /// Measured on the walk plan (docs/tracker.md): it shrinks the drift after a 50 N lateral
    /// push (final error 0.20 → 0.08 m) but doubles the end-effector error and does not
    /// rescue the full walk, so it is off by default.
    pub footholds: Option<FootholdFeedback>,
    /// The task's objects, in the plan's object order (from
    /// [`crate::task_objects::task_objects`]); required for plans with object coordinates.
    pub objects: Vec<TaskObject>,
    /// Object model mismatch: the simulated objects' parameters scaled (default none).
    pub mismatch: Option<ObjectMismatch>,
    /// Final object coordinate error allowed for success, in the coordinate's unit (rad for a
    /// hinge, m or rad for a planar body; default 0.05, about 3°).
    pub object_tolerance: f64,
    /// Whether the plan's object contact forces are fed to the WBC as known forces on the
    /// robot (default true; false leaves the object to the end effector's position PD).
    pub object_force_feedforward: bool,
}

/// Swing-foot targets shifted by the base's tracking error, as legged controllers do
/// (Raibert's heuristic, the capture point): under diagonal or two-foot support the base's
/// horizontal motion is only partly controllable through contact forces, so a base that is off
/// its reference, or moving off it, is caught by placing the next footholds off the plan by
/// the same amount. The shift is `position_gain · e_p + velocity_gain · e_v` (horizontal base
/// position and velocity errors, actual minus reference), capped at `max_shift`, and blended in
/// over the swing (zero at lift-off, full at touchdown) so the foot reference stays continuous.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootholdFeedback {
    pub position_gain: f64,
    /// s; about √(h/g) for a base at height h (0.2 s for locobot's 0.5 m).
    pub velocity_gain: f64,
    /// m.
    pub max_shift: f64,
}

impl Default for FootholdFeedback {
    fn default() -> Self {
        FootholdFeedback {
            position_gain: 1.0,
            velocity_gain: 0.2,
            max_shift: 0.1,
        }
    }
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            rate: 400.0,
            log_rate: 100.0,
            hold: 0.5,
            pushes: Vec::new(),
            plant: PlantConfig::default(),
            wbc: WbcConfig::default(),
            hqp: HqpSettings::default(),
            drive: DriveGains::default(),
            fall_distance: 0.3,
            final_tolerance: 0.05,
            mpc: None,
            mpc_rate: 100.0,
            mpc_base_feedforward: true,
            adapt_contacts: false,
            until: None,
            footholds: None,
            objects: Vec::new(),
            mismatch: None,
            object_tolerance: 0.05,
            object_force_feedforward: true,
        }
    }
}

/// Why a plan could not be run at all (a run that fails midway is a log with `success` false).
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TrackError {
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    #[error(transparent)]
    Plant(#[from] PlantError),
    #[error(
        "the plan moves an object ({0}) but no objects were given to simulate it \
         (TrackOptions::objects, from the compiled task)"
    )]
    Objects(String),
    #[error("invalid tracking option: {0}")]
    Option(String),
    /// [`track_cancellable`]'s flag was set: the caller no longer wants the run.
    #[error("the tracking run was cancelled")]
    Cancelled,
}

fn arr3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn quat_xyzw(q: &UnitQuaternion<f64>) -> [f64; 4] {
    let c = q.coords;
    [c[0], c[1], c[2], c[3]]
}

/// Orientation references of the end effectors that never touch the ground (a gripper): the
/// plan gives their positions only, but its configuration fixes their orientation too, so it
/// is read from the forward kinematics of the reference configuration (angular velocity by a
/// 1 ms finite difference). Without it the arm's redundant wrist is held by posture alone.
struct Orientations {
    kin: KinematicsData,
    q: Vec<f64>,
}

impl Orientations {
    fn configuration(&mut self, plan_ref: &PlanReference, t: f64) {
        let r = plan_ref.at(t);
        self.q.clear();
        self.q.extend_from_slice(r.base_position.as_slice());
        let c = r.base_rotation.coords;
        self.q.extend_from_slice(&[c[0], c[1], c[2], c[3]]);
        self.q.extend_from_slice(&r.joints);
    }

    /// Rotation and angular velocity of `frame` in the reference at `t`.
    fn of(
        &mut self,
        model: &RobotModel,
        plan_ref: &PlanReference,
        frame: usize,
        t: f64,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        const H: f64 = 1e-3;
        self.configuration(plan_ref, t + H);
        model.forward_kinematics(&mut self.kin, &self.q);
        let ahead = *self.kin.frame_rotation(frame);
        self.configuration(plan_ref, t);
        model.forward_kinematics(&mut self.kin, &self.q);
        let now = *self.kin.frame_rotation(frame);
        let omega = UnitQuaternion::from_matrix(&(ahead * now.transpose())).scaled_axis() / H;
        (now, omega)
    }
}

/// How far below its planned position a foot whose stance has begun without contact reaches.
const LATE_CONTACT_REACH: f64 = 0.03;
/// Normal force above which a contact frame counts as on the ground, N.
const CONTACT_FORCE: f64 = 1.0;

/// The controller's reference at one instant of the plan.
#[allow(clippy::too_many_arguments)]
fn wbc_reference(
    r: &ReferencePoint,
    plan_ref: &PlanReference,
    base_frame: usize,
    stance_of: &[Option<usize>],
    n_contacts: usize,
    model: &RobotModel,
    orientations: &mut Orientations,
    touching: &[bool],
    ground: &[f64],
    adapt: bool,
    foothold_shift: &Vector3<f64>,
) -> WbcReference {
    let base = FrameReference {
        frame: base_frame,
        position: r.base_position,
        rotation: Some(rotation_matrix(&r.base_rotation)),
        linear_velocity: r.base_velocity,
        angular_velocity: r.base_angular_velocity,
        linear_acceleration: r.base_acceleration,
        angular_acceleration: r.base_angular_acceleration,
    };
    let mut frames = Vec::new();
    let mut stance = vec![false; n_contacts];
    let mut forces = vec![Vector3::zeros(); n_contacts];
    for (e, &contact) in stance_of.iter().enumerate() {
        let planned = r.contacts[e] == ContactKind::Ground;
        let in_stance = planned && contact.is_some_and(|c| touching[c] || !adapt);
        match contact {
            Some(c) if in_stance => {
                stance[c] = true;
                forces[c] = r.ee_forces[e];
            }
            _ => {
                let frame = plan_ref.ee_frames[e];
                let (rotation, angular_velocity) = if contact.is_none() {
                    let (rot, w) = orientations.of(model, plan_ref, frame, r.t);
                    (Some(rot), w)
                } else {
                    (None, Vector3::zeros())
                };
                // Planned stance but not yet on the ground: keep reaching down at the planned
                // spot until the contact is made. In swing: the plan's foot heights at lift-off
                // and touchdown need not be the ground's (a few cm off), so the swing is
                // shifted to start and end at the ground height measured at lift-off.
                let mut late = Vector3::zeros();
                let mut late_v = Vector3::zeros();
                if let (Some(_), Some(sw)) = (contact, plan_ref.swing_phase(e, r.t)) {
                    // Foothold feedback, blended in by a smoothstep of the swing phase.
                    let span = (sw.touchdown - sw.lift_off).max(1e-9);
                    let phi = ((r.t - sw.lift_off) / span).clamp(0.0, 1.0);
                    let blend = phi * phi * (3.0 - 2.0 * phi);
                    let rate = 6.0 * phi * (1.0 - phi) / span;
                    late += foothold_shift * blend;
                    late_v += foothold_shift * rate;
                }
                if !adapt {
                } else if planned {
                    late.z = -LATE_CONTACT_REACH;
                } else if let (Some(c), Some(sw)) = (contact, plan_ref.swing_phase(e, r.t)) {
                    let span = (sw.touchdown - sw.lift_off).max(1e-9);
                    let phi = ((r.t - sw.lift_off) / span).clamp(0.0, 1.0);
                    let (at_lo, at_td) = (
                        ground[c] - sw.lift_off_height,
                        ground[c] - sw.touchdown_height,
                    );
                    late.z = at_lo * (1.0 - phi) + at_td * phi;
                    late_v.z = (at_td - at_lo) / span;
                }
                frames.push(FrameReference {
                    frame,
                    position: r.ee_positions[e] + late,
                    rotation,
                    linear_velocity: r.ee_velocities[e] + late_v,
                    angular_velocity,
                    linear_acceleration: r.ee_accelerations[e],
                    angular_acceleration: Vector3::zeros(),
                });
            }
        }
    }
    WbcReference {
        base,
        frames,
        joints: r.joints.clone(),
        joint_velocities: r.joint_velocities.clone(),
        stance,
        forces,
    }
}

fn contact_label(plan: &Plan, c: ContactKind) -> String {
    match c {
        ContactKind::Free => "none".into(),
        ContactKind::Ground => "ground".into(),
        ContactKind::Object(i) => plan.object_contacts[i].clone(),
    }
}

/// Runs `plan` on `model` in the plant and returns the tracking log.
pub fn track(
    plan: &Plan,
    model: &RobotModel,
    options: &TrackOptions,
) -> Result<TrackingLog, TrackError> {
    track_cancellable(plan, model, options, &AtomicBool::new(false))
}

/// [`track`], stopped with [`TrackError::Cancelled`] once `cancel` is set (checked every
/// controller step): a caller whose plan went out of date (the watch loop after an edit) gets
/// its thread back within one step instead of after the whole run.
pub fn track_cancellable(
    plan: &Plan,
    model: &RobotModel,
    options: &TrackOptions,
    cancel: &AtomicBool,
) -> Result<TrackingLog, TrackError> {
    if !plan.object_coordinates.is_empty() && options.objects.is_empty() {
        return Err(TrackError::Objects(plan.object_coordinates.join(", ")));
    }
    if options.object_tolerance.is_nan() || options.object_tolerance <= 0.0 {
        return Err(TrackError::Option(format!(
            "the object tolerance must be positive, got {}",
            options.object_tolerance
        )));
    }
    if !(options.rate > 0.0 && options.log_rate > 0.0 && options.log_rate <= options.rate) {
        return Err(TrackError::Option(format!(
            "rates must satisfy 0 < log rate ({}) ≤ control rate ({})",
            options.log_rate, options.rate
        )));
    }
    let plan_ref = PlanReference::new(plan, model)?;
    let ne = plan_ref.end_effectors();
    let dt = 1.0 / options.rate;
    // Plant contact frames: the end effectors the plan ever puts on the ground.
    let mut stance_of = vec![None; ne];
    let mut contact_frames = Vec::new();
    let mut contacts = Vec::new();
    for (e, slot) in stance_of.iter_mut().enumerate() {
        if plan_ref.touches_ground(e) {
            *slot = Some(contact_frames.len());
            contact_frames.push(plan_ref.ee_names[e].clone());
            contacts.push(Contact {
                frame: plan_ref.ee_frames[e],
                normal: Vector3::z(),
            });
        }
    }
    // Object contacts are made by a ball at the frame, where the plan puts the contact point
    // (only when objects are simulated).
    let object_contact_frames = if options.objects.is_empty() {
        Vec::new()
    } else {
        (0..ne)
            .filter(|&e| plan_ref.touches_objects(e))
            .map(|e| plan_ref.ee_names[e].clone())
            .collect()
    };
    // End effector → index among the object contact frames.
    let object_contact_of: Vec<Option<usize>> = (0..ne)
        .map(|e| {
            object_contact_frames
                .iter()
                .position(|n| *n == plan_ref.ee_names[e])
        })
        .collect();
    let q0 = plan_ref.initial_configuration();
    let plant = RobotPlant::new(
        model,
        &q0,
        PlantConfig {
            dt,
            contact_frames,
            object_contact_frames,
            ..options.plant.clone()
        },
    )?;
    let controller = WholeBodyController::new(
        model,
        contacts.clone(),
        WbcConfig {
            dt,
            ..options.wbc.clone()
        },
    );
    let mut controller = controller;
    controller.hqp = options.hqp;
    let base_frame = controller.base_frame();
    let mut sim = ClosedLoop::new(plant, controller, model.nq(), model.nv());
    sim.drive = options.drive;
    for p in &options.pushes {
        sim.plant.add_push(*p);
    }
    let object_ids = add_objects(&mut sim.plant, plan, &plan_ref, options)?;
    let n_obj = plan.object_coordinates.len();
    let mut object_rms = vec![Rms::default(); if object_ids.is_empty() { 0 } else { n_obj }];
    let mut final_object_errors = vec![0.0; object_rms.len()];
    // Against the plan's final object coordinates when the plan ends (∞ until then).
    let object_goal = plan_ref.at(plan_ref.duration()).object_positions;
    let mut plan_end_errors = vec![0.0; object_rms.len()];
    let mut plan_end_seen = false;

    let mut mpc = match &options.mpc {
        Some(cfg) => Some(
            CentroidalMpc::new(&plan_ref, model.mass(), options.plant.gravity, cfg.clone())
                .map_err(|e| TrackError::Option(e.to_string()))?,
        ),
        None => None,
    };
    let mpc_every = (options.rate / options.mpc_rate).round().max(1.0) as usize;
    let mut mpc_solves = 0usize;
    let mut kin = KinematicsData::new(model);
    let mut orientations = Orientations {
        kin: KinematicsData::new(model),
        q: Vec::with_capacity(model.nq()),
    };
    let end = options
        .until
        .unwrap_or(f64::INFINITY)
        .min(plan_ref.duration() + options.hold);
    let steps = (end * options.rate).round() as usize;
    let log_every = (options.rate / options.log_rate).round().max(1.0) as usize;
    let (mut base_rms, mut rot_rms, mut joint_rms, mut all_ee) = (
        Rms::default(),
        Rms::default(),
        Rms::default(),
        Rms::default(),
    );
    let mut ee_rms = vec![Rms::default(); ne];
    let mut raw_ee = Rms::default();
    let mut samples = Vec::new();
    let mut failure = None;
    let mut qp_solves = 0;
    let mut qp_fallbacks = 0;
    let mut final_base_error = 0.0;
    let mut last_cmd_forces = vec![Vector3::zeros(); contacts.len()];
    let mut t_end = 0.0;
    // Feet on the ground at the start: those the first sample puts there.
    let first = plan_ref.at(0.0);
    let mut touching: Vec<bool> = (0..contacts.len()).map(|_| false).collect();
    // Height of each contact frame when last on the ground (start: where the plan puts it).
    let mut ground = vec![0.0; contacts.len()];
    for (e, c) in stance_of.iter().enumerate() {
        if let Some(c) = *c {
            touching[c] = first.contacts[e] == ContactKind::Ground;
            ground[c] = first.ee_positions[e].z;
        }
    }
    for k in 0..=steps {
        if cancel.load(Ordering::Relaxed) {
            return Err(TrackError::Cancelled);
        }
        let t = k as f64 * dt;
        t_end = t;
        // Read the state the controller will act on (the loop reads it again, identically).
        sim.plant.state(&mut sim.q, &mut sim.v);
        let q = &sim.q;
        model.forward_kinematics(&mut kin, q);
        let r = plan_ref.at(t);
        let base = Vector3::new(q[0], q[1], q[2]);
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
        let base_err = (base - r.base_position).norm();
        base_rms.add(base_err);
        rot_rms.add(rot.angle_to(&r.base_rotation));
        final_base_error = base_err;
        let nj = model.joints.len();
        let jsq: f64 = (0..nj).map(|j| (q[7 + j] - r.joints[j]).powi(2)).sum();
        joint_rms.add((jsq / nj.max(1) as f64).sqrt());
        let ee_actual: Vec<Vector3<f64>> = plan_ref
            .ee_frames
            .iter()
            .map(|&f| *kin.frame_position(f))
            .collect();
        for e in 0..ne {
            let d = ee_actual[e] - r.ee_positions[e];
            // A foot in stance sits on the ground whatever height the plan gives it, so its
            // error is horizontal; the full 3-D error is kept as the raw figure.
            let err = if r.contacts[e] == ContactKind::Ground {
                d.xy().norm()
            } else {
                d.norm()
            };
            ee_rms[e].add(err);
            all_ee.add(err);
            raw_ee.add(d.norm());
        }
        let object_actual: Vec<f64> = object_ids
            .iter()
            .flat_map(|&id| sim.plant.task_object_coordinates(id))
            .collect();
        for (i, (a, b)) in object_actual.iter().zip(&r.object_positions).enumerate() {
            object_rms[i].add((a - b).abs());
            final_object_errors[i] = (a - b).abs();
        }
        if !plan_end_seen && t >= plan_ref.duration() - 0.5 * dt {
            plan_end_seen = true;
            for (e, (a, g)) in plan_end_errors
                .iter_mut()
                .zip(object_actual.iter().zip(&object_goal))
            {
                *e = (a - g).abs();
            }
        }
        if k % log_every == 0 {
            let per_ee = |f: &dyn Fn(usize) -> Vector3<f64>| -> Vec<[f64; 3]> {
                (0..ne)
                    .map(|e| match stance_of[e] {
                        Some(c) => arr3(&f(c)),
                        None => [0.0; 3],
                    })
                    .collect()
            };
            let measured = sim.plant.contact_forces().to_vec();
            let friction = sim.plant.friction_forces().to_vec();
            samples.push(TrackingSample {
                t,
                base_position_ref: arr3(&r.base_position),
                base_position: arr3(&base),
                base_quaternion_ref: quat_xyzw(&r.base_rotation),
                base_quaternion: quat_xyzw(&rot),
                joints_ref: r.joints.clone(),
                joints: q[7..].to_vec(),
                ee_positions_ref: r.ee_positions.iter().map(arr3).collect(),
                ee_positions: ee_actual.iter().map(arr3).collect(),
                contacts_ref: r.contacts.iter().map(|&c| contact_label(plan, c)).collect(),
                forces_ref: r.ee_forces.iter().map(arr3).collect(),
                forces_cmd: per_ee(&|c| last_cmd_forces[c]),
                forces: per_ee(&|c| measured[c]),
                friction_forces: per_ee(&|c| friction[c]),
                object_positions_ref: r.object_positions.clone(),
                object_positions: object_actual.clone(),
                torques: sim.plant.joint_torques().to_vec(),
            });
        }
        if base_err > options.fall_distance || !base_err.is_finite() {
            failure = Some(format!(
                "fell at t = {t:.3} s: base {base_err:.3} m from its reference"
            ));
            break;
        }
        if k == steps {
            break;
        }
        let mut wref = wbc_reference(
            &r,
            &plan_ref,
            base_frame,
            &stance_of,
            contacts.len(),
            model,
            &mut orientations,
            &touching,
            &ground,
            options.adapt_contacts,
            &foothold_shift(options.footholds.as_ref(), &base, &rot, &sim.v, &r),
        );
        if let Some(mpc) = mpc.as_mut() {
            if k % mpc_every == 0 {
                model.centroidal_momentum_matrix(&mut kin);
                let h = kin.centroidal_momentum_matrix() * DVector::from_column_slice(&sim.v);
                let c = kin.com();
                let x0 = [c.x, c.y, c.z, h[0], h[1], h[2], h[3], h[4], h[5]];
                if let Err(e) = mpc.solve(t, &x0, &plan_ref) {
                    failure = Some(format!("MPC failed at t = {t:.3} s: {e}"));
                    break;
                }
                mpc_solves += 1;
            }
            if let Some(f) = mpc.forces_at(t) {
                // The MPC's centroidal plan as a base acceleration correction: the CoM
                // acceleration its forces give minus the one the plan's forces give.
                let mut delta = Vector3::zeros();
                for (j, &e) in mpc.end_effectors().iter().enumerate() {
                    if let Some(c) = stance_of[e] {
                        wref.forces[c] = f[j];
                    }
                    let planned = if r.contacts[e] == ContactKind::Ground {
                        r.ee_forces[e]
                    } else {
                        Vector3::zeros()
                    };
                    delta += f[j] - planned;
                }
                if options.mpc_base_feedforward {
                    wref.base.linear_acceleration += delta / model.mass();
                }
            }
        }
        // The affordances' pads touch while the plan is in contact with them.
        let active: Vec<&str> = r
            .contacts
            .iter()
            .filter_map(|c| match c {
                ContactKind::Object(i) => plan.object_contacts.get(*i).map(String::as_str),
                _ => None,
            })
            .collect();
        sim.plant.set_contact_surfaces(&active);
        if options.object_force_feedforward {
            sim.controller.set_external_forces(&object_contact_forces(
                &r,
                &plan_ref,
                &object_contact_of,
                &sim.plant,
            ));
        }
        if let Err(e) = sim.step(&wref) {
            failure = Some(format!("controller failed at t = {t:.3} s: {e}"));
            break;
        }
        // The command just applied (forces of the step); kept for the next log sample.
        // Contact detection from the plant's normal forces (the state estimate); a stance
        // stays established until the schedule lifts the foot.
        for (e, c) in stance_of.iter().enumerate() {
            if let Some(c) = *c {
                let planned = r.contacts[e] == ContactKind::Ground;
                let now = sim.plant.contact_forces()[c].z > CONTACT_FORCE;
                touching[c] = planned && (touching[c] || now);
                if touching[c] {
                    ground[c] = ee_actual[e].z;
                }
            }
        }
        let (solves, fallbacks) = last_command_solves(&sim, &mut last_cmd_forces);
        qp_solves += solves;
        qp_fallbacks += fallbacks;
    }
    if failure.is_none() && final_base_error > options.final_tolerance {
        failure = Some(format!(
            "ended {final_base_error:.3} m from the plan's final base position (tolerance {} m)",
            options.final_tolerance
        ));
    }
    if !plan_end_seen {
        // Stopped early (`until`): judged against the reference where the run ended.
        plan_end_errors = final_object_errors.clone();
    }
    if failure.is_none()
        && let Some(i) =
            (0..plan_end_errors.len()).find(|&i| plan_end_errors[i] > options.object_tolerance)
    {
        failure = Some(format!(
            "object coordinate `{}` was {:.3} from the plan's final value at the plan's end \
             (tolerance {})",
            plan.object_coordinates[i], plan_end_errors[i], options.object_tolerance
        ));
    }
    Ok(TrackingLog {
        format_version: TRACKING_LOG_VERSION,
        task: plan.task.clone(),
        variant: plan.variant.clone(),
        robot: model.name.clone(),
        joints: model.joints.iter().map(|j| j.name.clone()).collect(),
        end_effectors: plan_ref.ee_names.clone(),
        object_coordinates: plan.object_coordinates.clone(),
        object_simulated: !object_ids.is_empty(),
        control_rate: options.rate,
        log_rate: options.rate / log_every as f64,
        duration: t_end,
        pushes: options
            .pushes
            .iter()
            .map(|p| PushRecord {
                start: p.start,
                duration: p.duration,
                force: arr3(&p.force),
            })
            .collect(),
        samples,
        errors: TrackingErrors {
            base_position_rms: base_rms.value(),
            base_position_max: base_rms.max,
            base_orientation_rms: rot_rms.value(),
            ee_position_rms: ee_rms.iter().map(Rms::value).collect(),
            ee_position_rms_all: all_ee.value(),
            ee_position_max: all_ee.max,
            ee_position_rms_raw: raw_ee.value(),
            joint_rms: joint_rms.value(),
            final_base_error,
            object_rms: object_rms.iter().map(Rms::value).collect(),
            final_object_errors,
            plan_end_object_errors: plan_end_errors,
        },
        success: failure.is_none(),
        failure,
        qp_solves,
        qp_fallbacks,
        mpc_solves,
    })
}

/// Adds the task's objects (mismatch applied) at the plan's initial object coordinates.
fn add_objects(
    plant: &mut RobotPlant,
    plan: &Plan,
    plan_ref: &PlanReference,
    options: &TrackOptions,
) -> Result<Vec<TaskObjectId>, TrackError> {
    let initial = plan_ref.at(0.0).object_positions;
    let mut ids = Vec::with_capacity(options.objects.len());
    let mut next = 0;
    for o in &options.objects {
        let o = match &options.mismatch {
            Some(m) => o.with_mismatch(m)?,
            None => o.clone(),
        };
        let n = match o.kind {
            crate::task_objects::TaskObjectKind::Revolute { .. } => 1,
            crate::task_objects::TaskObjectKind::Planar { .. } => 3,
        };
        let Some(q0) = initial.get(next..next + n) else {
            return Err(TrackError::Option(format!(
                "{} objects given with {} or more coordinates, the plan has {} ({})",
                options.objects.len(),
                next + n,
                initial.len(),
                plan.object_coordinates.join(", ")
            )));
        };
        ids.push(plant.add_task_object(&o, q0)?);
        next += n;
    }
    if next != initial.len() {
        return Err(TrackError::Option(format!(
            "the objects given have {next} coordinates, the plan {} ({})",
            initial.len(),
            plan.object_coordinates.join(", ")
        )));
    }
    Ok(ids)
}

/// The plan's forces on the robot at end effectors in object contacts (known external forces
/// for the controller), for those whose contact the plant has made: fed forward before the
/// end effector touches, the planned force drives the arm through the air (on the valve the
/// gripper ran 5 cm past the spoke before it reached it); until then it is position-tracked
/// onto the contact point. An end effector without an object contact ball (also a ground
/// contact frame) gets the force whenever the plan is in contact.
fn object_contact_forces(
    r: &ReferencePoint,
    plan_ref: &PlanReference,
    object_contact_of: &[Option<usize>],
    plant: &RobotPlant,
) -> Vec<(usize, Vector3<f64>)> {
    r.contacts
        .iter()
        .enumerate()
        .filter(|(e, c)| {
            matches!(c, ContactKind::Object(_))
                && object_contact_of[*e].is_none_or(|i| plant.object_contact(i))
        })
        .map(|(e, _)| (plan_ref.ee_frames[e], r.ee_forces[e]))
        .collect()
}

/// The horizontal foothold shift of [`FootholdFeedback`] for the current base state.
fn foothold_shift(
    feedback: Option<&FootholdFeedback>,
    base: &Vector3<f64>,
    rot: &UnitQuaternion<f64>,
    v: &[f64],
    r: &ReferencePoint,
) -> Vector3<f64> {
    let Some(fb) = feedback else {
        return Vector3::zeros();
    };
    // The model's base velocity is in the base frame (free-flyer convention).
    let v_world = rot * Vector3::new(v[0], v[1], v[2]);
    let mut shift = (base - r.base_position) * fb.position_gain
        + (v_world - r.base_velocity) * fb.velocity_gain;
    shift.z = 0.0;
    let n = shift.norm();
    if n > fb.max_shift {
        shift *= fb.max_shift / n;
    }
    shift
}

fn last_command_solves(sim: &ClosedLoop, forces: &mut [Vector3<f64>]) -> (usize, usize) {
    let cmd = sim.controller.last_command();
    forces.copy_from_slice(&cmd.forces);
    (cmd.qp_solves, cmd.qp_fallbacks)
}
