//! [`OcpProblem`]: everything a task variant's segment OCPs share — grid, gait, the mode map,
//! the always-on terms, cost weights and references, the swing profile, the variable layouts —
//! and the assembly of one [`OcpStructure`] for a mode and the search's reference `r̃`.
//!
//! Choices: the nominal joint posture is the task's start posture, the nominal base height its
//! base height above the ground minus the smallest foot radius (the OCP measures the foot
//! frame); stance friction is the task's ground friction; joint limits are the task's (scaled)
//! limits, imposed when the task enables them; weights and the swing profile are the
//! documented defaults (the language has no block for them); the reference `r̃` (base pose and
//! object coordinates at the segment's end) comes from the search at run time, and the stage
//! reference interpolates linearly to it from the segment's initial state.
//!
//! Structures are made lazily, per mode, for planning ([`OcpProblem::mode`]); a pack stores
//! them for every admitted pair ([`StructureTable`](super::StructureTable)).

use serde::{Deserialize, Serialize};

use super::OcpBuildError;
use super::always_on::AlwaysOn;
use super::gait::GridGait;
use super::grid::TimeGrid;
use super::layout::VariableLayout;
use super::mode::{ContactSite, Limb, ModeError, ModeMap, ModeStructure};
use super::structure::{OcpStructure, Scheme, Se2};
use super::swing::SwingProfile;
use super::weights::Weights;
use crate::contact::{ContactState, ContactType, LimbCategory};
use crate::ir::{AffordanceKindIr, ProblemIr};

/// Gain `k` of the swing normal-velocity tracking `v_z = ż_ref + k (z_ref − p_z)`, 1/s.
pub const SWING_GAIN: f64 = 10.0;

/// The regularisation references.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct References {
    /// Nominal joint posture, model joint order.
    pub nominal_joints: Vec<f64>,
    /// Nominal base height above the ground (of the foot frames), m.
    pub nominal_height: f64,
}

/// The OCP data of one task variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OcpProblem {
    /// The mode → contact phases mapping (grid, gait, limbs, contact sites).
    pub modes: ModeMap,
    /// Terms active in every mode.
    pub always_on: AlwaysOn,
    /// Cost weights.
    pub weights: Weights,
    /// Regularisation references.
    pub references: References,
    /// Swing-height profile.
    pub swing: SwingProfile,
    /// Swing tracking gain, 1/s.
    pub swing_gain: f64,
    /// Integration scheme.
    pub scheme: Scheme,
    /// Variable layout without an object (`[0]`) and carrying object `i` (`[i + 1]`).
    pub layouts: Vec<VariableLayout>,
}

impl OcpProblem {
    /// The OCP data of a problem.
    pub fn new(ir: &ProblemIr) -> Result<OcpProblem, OcpBuildError> {
        let data = ir.data();
        let grid = TimeGrid::new(&data.planner)?;
        let ees = &data.robot.end_effectors;
        let ground = data.environment.ground_height;
        let limbs: Vec<Limb> = ees
            .iter()
            .map(|e| Limb {
                name: e.name.clone(),
                category: e.category,
                contact: e.contact,
                stance_height: ground + e.radius,
                max_force: e.max_force,
                max_torque: e.max_torque,
            })
            .collect();
        let gait = GridGait::new(&data.robot.gaits[data.gait].kind, grid.dt, limbs.len());
        let sites = data
            .objects
            .iter()
            .enumerate()
            .flat_map(|(i, o)| {
                o.affordances
                    .iter()
                    .enumerate()
                    .map(move |(k, a)| ContactSite {
                        object: i,
                        local: k,
                        prehensile: matches!(a.kind, AffordanceKindIr::PrehensilePoint { .. }),
                        mu: a.friction,
                    })
            })
            .collect();
        let foot_radius = ees
            .iter()
            .filter(|e| e.category == LimbCategory::Foot)
            .map(|e| e.radius)
            .fold(f64::INFINITY, f64::min);
        let foot_radius = if foot_radius.is_finite() {
            foot_radius
        } else {
            0.0
        };
        let posture = &data.robot.postures[data.start.posture];
        let torques: Vec<bool> = ees
            .iter()
            .map(|e| e.contact == ContactType::Prehensile)
            .collect();
        let nj = data.robot.joint_limits.position.len();
        let mut layouts = vec![VariableLayout::new(nj, &torques, 0)];
        layouts.extend(
            ir.object_models()
                .iter()
                .map(|om| VariableLayout::new(nj, &torques, om.nq())),
        );
        Ok(OcpProblem {
            modes: ModeMap {
                grid,
                gait,
                limbs,
                sites,
                ground_mu: data.environment.ground_friction,
            },
            always_on: AlwaysOn::new(data, ir.robot_model())?,
            weights: Weights::default(),
            references: References {
                nominal_joints: posture.joints.clone(),
                nominal_height: posture.base_height - foot_radius,
            },
            swing: SwingProfile::default(),
            swing_gain: SWING_GAIN,
            scheme: Scheme::default(),
            layouts,
        })
    }

    /// The segment grid.
    pub fn grid(&self) -> &TimeGrid {
        &self.modes.grid
    }

    /// The contact part of mode `from → to` for a segment from global grid step `start`.
    pub fn mode(
        &self,
        start: usize,
        from: &ContactState,
        to: &ContactState,
    ) -> Result<ModeStructure, ModeError> {
        self.modes.mode(start, from, to)
    }

    /// The variable layout of a segment carrying `object`.
    pub fn layout(&self, object: Option<usize>) -> &VariableLayout {
        &self.layouts[object.map_or(0, |i| i + 1)]
    }

    /// The segment OCP of `mode` carrying `object` (the mode's own object, or one still
    /// moving), towards the reference `target` (base) and `object_target` (the carried
    /// object's coordinates; empty without an object).
    pub fn structure(
        &self,
        mode: &ModeStructure,
        target: Se2,
        object_target: Vec<f64>,
    ) -> OcpStructure {
        let mut s = OcpStructure::new(
            self.grid().horizon(),
            self.grid().dt,
            mode.contacts.clone(),
            self.references.nominal_joints.clone(),
            self.references.nominal_height,
            target,
        );
        s.weights = self.weights.clone();
        s.scheme = self.scheme;
        s.swing = self.swing;
        s.swing_gain = self.swing_gain;
        s.joint_limits = self.always_on.joint_limits.is_some();
        s.object_target = object_target;
        s.workspace = self.always_on.workspace.clone();
        s
    }
}
