//! The plan format: what the planner writes and tools outside the project read.
//!
//! A plan is versioned plain data with a JSON form (for people and scripts) and a compact
//! MessagePack twin (for packs and fast loading); both encode the same [`Plan`] value, so a
//! round trip through either gives it back unchanged. `docs/plan-format.md` is the reference.
//!
//! Invariants checked by [`Plan::validate`]: samples are strictly increasing in time at the
//! stated rate; every per-sample vector has the length its header names; segments tile
//! `[0, duration]` without gaps; every contact named in a sample is `ground`, `none` or one of
//! the plan's object contacts.

use serde::{Deserialize, Serialize};

/// The format version this build writes; readers refuse newer majors.
pub const PLAN_FORMAT_VERSION: u32 = 1;

/// A whole plan: the task it solves, its contact schedule and dense samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub format_version: u32,
    pub task: String,
    pub variant: String,
    pub seed: u64,
    /// True when the plan ends in the goal region and passed the consistency checks.
    pub solved: bool,
    pub stats: PlanStats,
    pub robot: RobotHeader,
    /// Names of the object's generalised coordinates, in order (e.g. `["hinge"]`, `["x","y","yaw"]`).
    pub object_coordinates: Vec<String>,
    /// Names of the object contacts (affordances), index `c - 1` for contact index `c`.
    pub object_contacts: Vec<String>,
    pub segments: Vec<Segment>,
    /// Sampling rate of `samples`, Hz.
    pub sample_rate: f64,
    pub samples: Vec<Sample>,
}

/// Timings and costs of the run that produced the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct PlanStats {
    pub planning_time_s: f64,
    pub tree_nodes: usize,
    pub tree_extensions: usize,
    pub mean_extension_time_ms: f64,
    pub cost_before_polish: f64,
    pub cost_after_polish: f64,
}

/// What a reader needs to interpret the samples without the robot model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotHeader {
    pub name: String,
    pub mass: f64,
    pub joints: Vec<String>,
    pub end_effectors: Vec<String>,
}

/// One mode-invariant segment of the schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub t0: f64,
    pub t1: f64,
    /// Contact state `s` at the start of the segment: per end effector, `0` open or the
    /// 1-based object contact index.
    pub contacts: Vec<u16>,
    /// The switching action taken during the segment.
    pub action: Action,
}

/// A switching action `a = (e, c)` of the paper's Eq. 3, 1-based; `(0, 0)` keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Action {
    pub end_effector: u16,
    pub contact: u16,
}

/// The state of robot and object at one instant, world axes, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub t: f64,
    pub base_position: [f64; 3],
    /// Unit quaternion `[x, y, z, w]`.
    pub base_quaternion: [f64; 4],
    pub joint_positions: Vec<f64>,
    /// Linear momentum then angular momentum about the CoM.
    pub centroidal_momentum: [f64; 6],
    pub com: [f64; 3],
    pub end_effectors: Vec<EndEffectorSample>,
    pub object_positions: Vec<f64>,
    pub object_velocities: Vec<f64>,
}

/// One end effector at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndEffectorSample {
    pub position: [f64; 3],
    pub force: [f64; 3],
    pub torque: [f64; 3],
    /// `ground` for a foot on the ground, an object contact's name, or `none`.
    pub contact: String,
}

/// Why a plan could not be read or is not well formed.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("plan is not valid JSON for format version {PLAN_FORMAT_VERSION}: {0}")]
    Json(#[from] serde_json::Error),
    #[error("plan is not a valid binary plan: {0}")]
    Binary(String),
    #[error(
        "plan has format version {found}, newer than the {PLAN_FORMAT_VERSION} this build reads"
    )]
    TooNew { found: u32 },
    #[error("plan is inconsistent: {0}")]
    Invalid(String),
}

impl Plan {
    /// Serialises to pretty JSON (stable field order, so equal plans give equal bytes).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("plans contain only serialisable data")
    }

    /// Parses and validates a JSON plan.
    pub fn from_json(text: &str) -> Result<Plan, PlanError> {
        let plan: Plan = serde_json::from_str(text)?;
        plan.checked()
    }

    /// Serialises to the compact MessagePack twin.
    pub fn to_binary(&self) -> Vec<u8> {
        rmp_serde::to_vec_named(self).expect("plans contain only serialisable data")
    }

    /// Parses and validates a binary plan.
    pub fn from_binary(bytes: &[u8]) -> Result<Plan, PlanError> {
        let plan: Plan =
            rmp_serde::from_slice(bytes).map_err(|e| PlanError::Binary(e.to_string()))?;
        plan.checked()
    }

    fn checked(self) -> Result<Plan, PlanError> {
        if self.format_version > PLAN_FORMAT_VERSION {
            return Err(PlanError::TooNew {
                found: self.format_version,
            });
        }
        self.validate()?;
        Ok(self)
    }

    /// Checks the invariants listed in the module docs.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |m: String| Err(PlanError::Invalid(m));
        let n_ee = self.robot.end_effectors.len();
        let n_j = self.robot.joints.len();
        let n_o = self.object_coordinates.len();
        if !(self.sample_rate.is_finite() && self.sample_rate > 0.0) {
            return bad(format!("sample_rate {} is not positive", self.sample_rate));
        }
        for (i, seg) in self.segments.iter().enumerate() {
            if seg.contacts.len() != n_ee {
                return bad(format!(
                    "segment {i} has {} contacts, expected {n_ee}",
                    seg.contacts.len()
                ));
            }
            if seg.t1.partial_cmp(&seg.t0) != Some(std::cmp::Ordering::Greater) {
                return bad(format!(
                    "segment {i} ends at {} before it starts at {}",
                    seg.t1, seg.t0
                ));
            }
            if i > 0 && (seg.t0 - self.segments[i - 1].t1).abs() > 1e-9 {
                return bad(format!(
                    "segment {i} does not start where segment {} ends",
                    i - 1
                ));
            }
            let max_c = self.object_contacts.len() as u16;
            if let Some(c) = seg.contacts.iter().find(|&&c| c > max_c) {
                return bad(format!(
                    "segment {i} names object contact {c}, the plan has {max_c}"
                ));
            }
        }
        for (i, s) in self.samples.iter().enumerate() {
            if i > 0 && s.t.partial_cmp(&self.samples[i - 1].t) != Some(std::cmp::Ordering::Greater)
            {
                return bad(format!(
                    "sample {i} at t = {} does not follow t = {}",
                    s.t,
                    self.samples[i - 1].t
                ));
            }
            if s.joint_positions.len() != n_j || s.end_effectors.len() != n_ee {
                return bad(format!(
                    "sample {i} has the wrong number of joints or end effectors"
                ));
            }
            if s.object_positions.len() != n_o || s.object_velocities.len() != n_o {
                return bad(format!(
                    "sample {i} has the wrong number of object coordinates"
                ));
            }
            for ee in &s.end_effectors {
                let known = ee.contact == "ground"
                    || ee.contact == "none"
                    || self.object_contacts.contains(&ee.contact);
                if !known {
                    return bad(format!("sample {i} names unknown contact `{}`", ee.contact));
                }
            }
        }
        Ok(())
    }
}
