//! The tracking log: references and actuals over time, tracking errors and task success, as
//! plain serde data (`tracking.json`).
//!
//! Invariants: every per-sample vector has the length its header names (`joints`,
//! `end_effectors`, `object_coordinates`); errors are computed over every controller step,
//! samples are recorded at `log_rate`. Nothing in it depends on wall-clock time, so the same
//! plan and options give the same log.

use serde::{Deserialize, Serialize};

/// Version of the log format this build writes.
pub const TRACKING_LOG_VERSION: u32 = 1;

/// A whole tracking run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingLog {
    pub format_version: u32,
    pub task: String,
    pub variant: String,
    pub robot: String,
    /// Model joint order of `joints` / `joints_ref`.
    pub joints: Vec<String>,
    /// Order of the per-end-effector vectors.
    pub end_effectors: Vec<String>,
    pub object_coordinates: Vec<String>,
    /// Whether the object was simulated (false: object coordinates are references only).
    pub object_simulated: bool,
    /// Controller rate (Hz) and the rate samples are logged at.
    pub control_rate: f64,
    pub log_rate: f64,
    /// Simulated time, s.
    pub duration: f64,
    pub pushes: Vec<PushRecord>,
    pub samples: Vec<TrackingSample>,
    pub errors: TrackingErrors,
    /// The run finished without a controller failure or fall and ended at the plan's final pose
    /// (see `docs/tracker.md`).
    pub success: bool,
    /// Why the run is not a success, when it is not.
    pub failure: Option<String>,
    /// WBC QP solves summed over the run (levels not on the fast path).
    pub qp_solves: usize,
    /// WBC levels whose QP stalled and were skipped for that step.
    pub qp_fallbacks: usize,
    /// MPC solves over the run (0 without the MPC layer).
    pub mpc_solves: usize,
}

/// A push applied during the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushRecord {
    pub start: f64,
    pub duration: f64,
    pub force: [f64; 3],
}

/// References and actuals at one instant (world axes, SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingSample {
    pub t: f64,
    pub base_position_ref: [f64; 3],
    pub base_position: [f64; 3],
    /// `[x, y, z, w]`.
    pub base_quaternion_ref: [f64; 4],
    pub base_quaternion: [f64; 4],
    pub joints_ref: Vec<f64>,
    pub joints: Vec<f64>,
    pub ee_positions_ref: Vec<[f64; 3]>,
    pub ee_positions: Vec<[f64; 3]>,
    /// The plan's contact label per end effector at this instant (`ground`, `none`, an object
    /// contact).
    pub contacts_ref: Vec<String>,
    /// Plan force per end effector (on the robot).
    pub forces_ref: Vec<[f64; 3]>,
    /// Force the controller commanded per end effector.
    pub forces_cmd: Vec<[f64; 3]>,
    /// Ground reaction measured in the plant (normal + friction) and its friction part.
    pub forces: Vec<[f64; 3]>,
    pub friction_forces: Vec<[f64; 3]>,
    pub object_positions_ref: Vec<f64>,
    pub object_positions: Vec<f64>,
    /// Joint torques applied in the plant over the last controller period (feed-forward plus
    /// drive PD, after the actuator limits), model joint order. Absent in older logs.
    #[serde(default)]
    pub torques: Vec<f64>,
}

/// Tracking errors over every controller step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TrackingErrors {
    pub base_position_rms: f64,
    pub base_position_max: f64,
    /// Geodesic angle, rad.
    pub base_orientation_rms: f64,
    /// Per end effector, and over all end effectors together (feet in stance: horizontal
    /// distance, their height being the ground's).
    pub ee_position_rms: Vec<f64>,
    pub ee_position_rms_all: f64,
    pub ee_position_max: f64,
    /// Over all end effectors, 3-D distance also for feet in stance.
    pub ee_position_rms_raw: f64,
    pub joint_rms: f64,
    /// Final base position error at the end of the run.
    pub final_base_error: f64,
    /// Per object coordinate (`object_coordinates` order): RMS error against the plan's
    /// coordinate over the run, and the error at its end (empty when no object is simulated).
    #[serde(default)]
    pub object_rms: Vec<f64>,
    #[serde(default)]
    pub final_object_errors: Vec<f64>,
    /// Per object coordinate: error against the plan's final coordinate at the plan's end
    /// (before the hold; the success criterion, see `docs/tracker.md`).
    #[serde(default)]
    pub plan_end_object_errors: Vec<f64>,
}

impl TrackingLog {
    /// Pretty JSON (field order fixed).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a tracking log serialises")
    }

    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }
}

/// Running sums for root-mean-square errors.
#[derive(Debug, Clone, Default)]
pub(crate) struct Rms {
    sum: f64,
    n: usize,
    pub max: f64,
}

impl Rms {
    pub fn add(&mut self, e: f64) {
        self.sum += e * e;
        self.n += 1;
        self.max = self.max.max(e);
    }

    pub fn value(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.sum / self.n as f64).sqrt()
        }
    }
}
