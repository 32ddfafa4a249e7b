//! A plan as a continuous-time reference for the controller.
//!
//! A plan holds samples at a fixed rate (20 Hz for the planner's 0.05 s steps); the controller
//! runs at 400 Hz and needs positions, velocities and accelerations in between. Positions
//! (base, joints, end effectors) and force references are interpolated by cubic Hermite
//! splines with Catmull–Rom tangents (C¹, through every sample, no overshoot beyond what the
//! samples imply), whose derivatives give the velocity and acceleration feed-forwards. The base
//! orientation is slerped between samples; its angular velocity is the central-difference rate
//! of the sampled rotations, interpolated linearly (its derivative is the acceleration
//! feed-forward).
//!
//! The contact schedule follows the planner's discretisation: an end effector is in contact on
//! `[t_k, t_{k+1})` when sample `k` names a contact (`ground` or an object contact); it is
//! free when it says `none`.
//!
//! Invariants: joint references are in the model's joint order (mapped by name, every model
//! joint must be in the plan); the robot's end effectors are frames of the model.

use locoman_model::RobotModel;
use locoman_model::nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use locoman_planner::plan::Plan;

/// Why a plan cannot drive this robot.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ReferenceError {
    #[error("the plan is for robot \"{plan}\" but the model is \"{model}\"")]
    Robot { plan: String, model: String },
    #[error("model joint \"{0}\" is not among the plan's joints")]
    MissingJoint(String),
    #[error("plan joint \"{0}\" is not a joint of the model")]
    UnknownJoint(String),
    #[error("plan end effector \"{0}\" is not a frame of the model")]
    UnknownEndEffector(String),
    #[error("the plan has {0} samples; tracking needs at least 2")]
    TooShort(usize),
    #[error("the plan is inconsistent: {0}")]
    Invalid(String),
}

/// Where an end effector is at one instant of the schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    Free,
    Ground,
    /// Object contact, 0-based index into the plan's `object_contacts`.
    Object(usize),
}

/// The reference at one instant (world axes, SI).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferencePoint {
    pub t: f64,
    pub base_position: Vector3<f64>,
    pub base_velocity: Vector3<f64>,
    pub base_acceleration: Vector3<f64>,
    pub base_rotation: UnitQuaternion<f64>,
    pub base_angular_velocity: Vector3<f64>,
    pub base_angular_acceleration: Vector3<f64>,
    /// Model joint order.
    pub joints: Vec<f64>,
    pub joint_velocities: Vec<f64>,
    /// Per plan end effector.
    pub ee_positions: Vec<Vector3<f64>>,
    pub ee_velocities: Vec<Vector3<f64>>,
    pub ee_accelerations: Vec<Vector3<f64>>,
    pub ee_forces: Vec<Vector3<f64>>,
    pub contacts: Vec<ContactKind>,
    pub object_positions: Vec<f64>,
    /// Centre of mass and centroidal momentum (linear, then angular about the CoM).
    pub com: Vector3<f64>,
    pub linear_momentum: Vector3<f64>,
    pub angular_momentum: Vector3<f64>,
}

/// One swing of a foot in the schedule (see [`PlanReference::swing_phase`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingPhase {
    pub lift_off: f64,
    pub touchdown: f64,
    pub lift_off_height: f64,
    pub touchdown_height: f64,
}

/// The interpolated plan.
#[derive(Debug, Clone)]
pub struct PlanReference {
    /// Sample times.
    times: Vec<f64>,
    /// Per sample: [base position 3 | joints (model order) | EE positions 3·ne | EE forces 3·ne |
    /// CoM 3 | centroidal momentum 6 | object positions].
    values: Vec<Vec<f64>>,
    rotations: Vec<UnitQuaternion<f64>>,
    angular_velocities: Vec<Vector3<f64>>,
    contacts: Vec<Vec<ContactKind>>,
    nj: usize,
    ne: usize,
    /// Model frame of each plan end effector.
    pub ee_frames: Vec<usize>,
    pub ee_names: Vec<String>,
}

fn parse_contact(plan: &Plan, name: &str) -> Result<ContactKind, ReferenceError> {
    match name {
        "none" => Ok(ContactKind::Free),
        "ground" => Ok(ContactKind::Ground),
        other => plan
            .object_contacts
            .iter()
            .position(|c| c == other)
            .map(ContactKind::Object)
            .ok_or_else(|| ReferenceError::Invalid(format!("unknown contact \"{other}\""))),
    }
}

impl PlanReference {
    /// Builds the reference of `plan` for `model` (validates the plan first).
    pub fn new(plan: &Plan, model: &RobotModel) -> Result<Self, ReferenceError> {
        plan.validate()
            .map_err(|e| ReferenceError::Invalid(e.to_string()))?;
        if plan.robot.name != model.name {
            return Err(ReferenceError::Robot {
                plan: plan.robot.name.clone(),
                model: model.name.clone(),
            });
        }
        if plan.samples.len() < 2 {
            return Err(ReferenceError::TooShort(plan.samples.len()));
        }
        // Plan joint index of each model joint.
        let mut column = Vec::with_capacity(model.joints.len());
        for j in &model.joints {
            let k = plan
                .robot
                .joints
                .iter()
                .position(|n| *n == j.name)
                .ok_or_else(|| ReferenceError::MissingJoint(j.name.clone()))?;
            column.push(k);
        }
        if let Some(extra) = plan
            .robot
            .joints
            .iter()
            .find(|n| model.joint_id(n).is_none())
        {
            return Err(ReferenceError::UnknownJoint(extra.clone()));
        }
        let ee_frames = plan
            .robot
            .end_effectors
            .iter()
            .map(|n| {
                model
                    .frame_id(n)
                    .ok_or_else(|| ReferenceError::UnknownEndEffector(n.clone()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let nj = model.joints.len();
        let ne = ee_frames.len();
        let mut times = Vec::new();
        let mut values = Vec::new();
        let mut rotations: Vec<UnitQuaternion<f64>> = Vec::new();
        let mut contacts = Vec::new();
        for s in &plan.samples {
            let mut v = Vec::with_capacity(3 + nj + 6 * ne + s.object_positions.len());
            v.extend_from_slice(&s.base_position);
            v.extend(column.iter().map(|&k| s.joint_positions[k]));
            for e in &s.end_effectors {
                v.extend_from_slice(&e.position);
            }
            for e in &s.end_effectors {
                v.extend_from_slice(&e.force);
            }
            v.extend_from_slice(&s.com);
            v.extend_from_slice(&s.centroidal_momentum);
            v.extend_from_slice(&s.object_positions);
            times.push(s.t);
            values.push(v);
            let [x, y, z, w] = s.base_quaternion;
            let mut q = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
            // Keep the quaternions in one hemisphere so slerp takes the short way.
            if let Some(prev) = rotations.last()
                && prev.coords.dot(&q.coords) < 0.0
            {
                q = UnitQuaternion::new_unchecked(-q.into_inner());
            }
            rotations.push(q);
            contacts.push(
                s.end_effectors
                    .iter()
                    .map(|e| parse_contact(plan, &e.contact))
                    .collect::<Result<Vec<_>, _>>()?,
            );
        }
        let n = times.len();
        let angular_velocities = (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
                let d = rotations[b] * rotations[a].inverse();
                d.scaled_axis() / (times[b] - times[a])
            })
            .collect();
        Ok(PlanReference {
            times,
            values,
            rotations,
            angular_velocities,
            contacts,
            nj,
            ne,
            ee_frames,
            ee_names: plan.robot.end_effectors.clone(),
        })
    }

    /// The swing phase of end effector `e` around time `t`, if it is in one: lift-off time (its
    /// first free sample), touchdown time (the next contact sample), and the planned heights of
    /// the foot at both. `None` in contact or for a swing that never lands.
    pub fn swing_phase(&self, e: usize, t: f64) -> Option<SwingPhase> {
        let k = self.interval(t).min(self.times.len() - 1);
        if self.contacts[k][e] != ContactKind::Free {
            return None;
        }
        let z = |i: usize| self.values[i][3 + self.nj + 3 * e + 2];
        let lo = (0..=k)
            .rev()
            .find(|&i| self.contacts[i][e] != ContactKind::Free)
            .map_or(0, |i| i + 1);
        let td = (k..self.times.len()).find(|&i| self.contacts[i][e] != ContactKind::Free)?;
        Some(SwingPhase {
            lift_off: self.times[lo],
            touchdown: self.times[td],
            lift_off_height: z(lo),
            touchdown_height: z(td),
        })
    }

    /// Time of the last sample.
    pub fn duration(&self) -> f64 {
        *self.times.last().expect("at least two samples")
    }

    /// Number of plan end effectors.
    pub fn end_effectors(&self) -> usize {
        self.ne
    }

    /// Whether end effector `e` is ever in contact with the ground.
    pub fn touches_ground(&self, e: usize) -> bool {
        self.contacts.iter().any(|c| c[e] == ContactKind::Ground)
    }

    /// Whether end effector `e` is ever in an object contact.
    pub fn touches_objects(&self, e: usize) -> bool {
        self.contacts
            .iter()
            .any(|c| matches!(c[e], ContactKind::Object(_)))
    }

    /// The interval index `k` with `t_k ≤ t < t_{k+1}` (clamped to the plan).
    fn interval(&self, t: f64) -> usize {
        let n = self.times.len();
        match self.times.partition_point(|&x| x <= t) {
            0 => 0,
            i => (i - 1).min(n - 2),
        }
    }

    /// Catmull–Rom tangent of channel values at sample `k`.
    fn tangent(&self, k: usize, i: usize) -> f64 {
        let n = self.times.len();
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        (self.values[b][i] - self.values[a][i]) / (self.times[b] - self.times[a])
    }

    /// The reference at time `t` (held at the ends outside the plan, with zero rates and zero
    /// centroidal momentum: a held pose is at rest. The plan's own final momentum need not be
    /// zero — the walk plan ends moving at 0.42 m/s — and held as a reference it had the MPC
    /// push the robot on through the hold while the WBC held the base: the walk ended 22 mm
    /// from its final pose with the MPC, 0.1 mm without).
    pub fn at(&self, t: f64) -> ReferencePoint {
        let k = self.interval(t);
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let h = t1 - t0;
        let outside = t < self.times[0] || t > self.duration();
        let tc = t.clamp(self.times[0], self.duration());
        let s = ((tc - t0) / h).clamp(0.0, 1.0);
        // Cubic Hermite basis and its derivatives in s.
        let (s2, s3) = (s * s, s * s * s);
        let basis = [
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        ];
        let d1 = [
            6.0 * s2 - 6.0 * s,
            3.0 * s2 - 4.0 * s + 1.0,
            -6.0 * s2 + 6.0 * s,
            3.0 * s2 - 2.0 * s,
        ];
        let d2 = [
            12.0 * s - 6.0,
            6.0 * s - 4.0,
            -12.0 * s + 6.0,
            6.0 * s - 2.0,
        ];
        let width = self.values[k].len();
        let mut val = vec![0.0; width];
        let mut vel = vec![0.0; width];
        let mut acc = vec![0.0; width];
        for i in 0..width {
            let p = [
                self.values[k][i],
                self.tangent(k, i) * h,
                self.values[k + 1][i],
                self.tangent(k + 1, i) * h,
            ];
            val[i] = (0..4).map(|j| basis[j] * p[j]).sum();
            if !outside {
                vel[i] = (0..4).map(|j| d1[j] * p[j]).sum::<f64>() / h;
                acc[i] = (0..4).map(|j| d2[j] * p[j]).sum::<f64>() / (h * h);
            }
        }
        let v3 = |x: &[f64], i: usize| Vector3::new(x[i], x[i + 1], x[i + 2]);
        let (nj, ne) = (self.nj, self.ne);
        let ee = 3 + nj;
        let force = ee + 3 * ne;
        let com = force + 3 * ne;
        let object = com + 9;
        let rot = self.rotations[k].slerp(&self.rotations[k + 1], s);
        let (w0, w1) = (self.angular_velocities[k], self.angular_velocities[k + 1]);
        let (omega, alpha) = if outside {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (w0 + (w1 - w0) * s, (w1 - w0) / h)
        };
        // The contact schedule: sample k's labels on [t_k, t_{k+1}); the last sample's after it.
        let label = if tc >= self.duration() {
            self.times.len() - 1
        } else {
            k
        };
        ReferencePoint {
            t,
            base_position: v3(&val, 0),
            base_velocity: v3(&vel, 0),
            base_acceleration: v3(&acc, 0),
            base_rotation: rot,
            base_angular_velocity: omega,
            base_angular_acceleration: alpha,
            joints: val[3..3 + nj].to_vec(),
            joint_velocities: vel[3..3 + nj].to_vec(),
            ee_positions: (0..ne).map(|e| v3(&val, ee + 3 * e)).collect(),
            ee_velocities: (0..ne).map(|e| v3(&vel, ee + 3 * e)).collect(),
            ee_accelerations: (0..ne).map(|e| v3(&acc, ee + 3 * e)).collect(),
            ee_forces: (0..ne).map(|e| v3(&val, force + 3 * e)).collect(),
            contacts: self.contacts[label].clone(),
            object_positions: val[object..].to_vec(),
            com: v3(&val, com),
            linear_momentum: if outside {
                Vector3::zeros()
            } else {
                v3(&val, com + 3)
            },
            angular_momentum: if outside {
                Vector3::zeros()
            } else {
                v3(&val, com + 6)
            },
        }
    }

    /// The base pose at the first sample as a model configuration q (joints from the plan).
    pub fn initial_configuration(&self) -> Vec<f64> {
        let r = self.at(self.times[0]);
        let mut q = Vec::with_capacity(7 + self.nj);
        q.extend_from_slice(r.base_position.as_slice());
        let c = r.base_rotation.coords;
        q.extend_from_slice(&[c[0], c[1], c[2], c[3]]);
        q.extend_from_slice(&r.joints);
        q
    }
}

/// The rotation matrix of a unit quaternion (for frame references).
pub fn rotation_matrix(q: &UnitQuaternion<f64>) -> Matrix3<f64> {
    *q.to_rotation_matrix().matrix()
}
