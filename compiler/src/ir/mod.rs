//! The problem IR: one typed, validated planning problem per task variant, in SI units with
//! every name resolved (paper: the inputs of the bilevel search and of its OCPs).
//!
//! [`lower`](lower::lower) turns a dsl [`Problem`](locoman_dsl::ast::Problem) plus its URDF
//! (read through the dsl's [`SourceLoader`](locoman_dsl::SourceLoader): the compiler does no IO)
//! into a [`ProblemIr`], reporting semantic errors as dsl [`Diagnostic`](locoman_dsl::Diagnostic)s
//! that point into the task file.
//!
//! A [`ProblemIr`] is two things kept consistent: [`IrData`], plain serialisable data (the URDF
//! and SRDF *text* included, so a pack needs no sources), and the models built from it — the
//! [`RobotModel`], one [`ObjectModel`] per object and the resolved [`RuleSet`]. Invariant: the
//! models are exactly what [`ProblemIr::from_data`] builds from the data; deserialising goes
//! through it, so a loaded IR is re-validated (frames, joint counts, object parameters, rules).
//!
//! Frames: robot configuration `q` follows the model crate (base position, quaternion x y z w,
//! joints in model order). Object shapes and affordances are stored in the object's *body
//! frame*: for an articulated object the world-aligned frame at its joint anchor at q = 0, for a
//! planar body the frame at its `(x, y)` on the ground (z = 0), yawing with it.

pub mod data;
mod geometry;
pub mod lower;
mod models;
mod robot;
mod start;

pub use data::*;
pub use lower::{
    CompiledDocument, Lowering, VariantLowering, compile_document, lower, lower_with_cache,
};
pub use models::object_model;
pub use robot::RobotCache;

use locoman_model::RobotModel;
use locoman_model::object::ObjectModel;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::contact::StateIndex;
use crate::rules::{GatePositions, RuleSet};

/// Why IR data does not make a valid problem (a corrupted or hand-edited pack).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IrError {
    /// The embedded URDF does not load.
    #[error("the embedded URDF does not load: {0}")]
    Urdf(String),
    /// The data contradicts the robot model it embeds.
    #[error("inconsistent robot data: {0}")]
    Robot(String),
    /// An object's parameters are invalid.
    #[error("invalid object: {0}")]
    Object(String),
    /// The contact catalog or rule configuration is invalid.
    #[error("invalid rules: {0}")]
    Rules(String),
    /// The workspace limits are not finite ranges of positive width holding the start base.
    #[error("invalid workspace: {0}")]
    Workspace(String),
}

/// A validated planning problem: [`IrData`] plus the models built from it.
#[derive(Clone, Debug)]
pub struct ProblemIr {
    data: IrData,
    robot: RobotModel,
    objects: Vec<ObjectModel>,
    rules: RuleSet,
}

impl ProblemIr {
    /// Builds and cross-checks the models of `data` (no IO: the URDF is embedded).
    pub fn from_data(data: IrData) -> Result<Self, IrError> {
        let robot = models::robot_model(&data.robot.urdf_text, data.robot.srdf_text.as_deref())
            .map_err(IrError::Urdf)?;
        Self::with_robot(data, robot)
    }

    /// [`Self::from_data`] with the robot model already built from the data's URDF text
    /// (lowering loads each URDF once per document).
    pub(crate) fn with_robot(data: IrData, robot: RobotModel) -> Result<Self, IrError> {
        models::check_robot_data(&data, &robot).map_err(IrError::Robot)?;
        let objects = data
            .objects
            .iter()
            .map(models::object_model)
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| IrError::Object(e.to_string()))?;
        let rules = RuleSet::new(data.rules.catalog.clone(), data.rules.config.clone())
            .map_err(|e| IrError::Rules(e.to_string()))?;
        check_workspace(&data).map_err(IrError::Workspace)?;
        let n = rules.space().n_states();
        if data.start.state >= n {
            return Err(IrError::Rules(format!(
                "start state index {} is outside the {n} states",
                data.start.state
            )));
        }
        Ok(ProblemIr {
            data,
            robot,
            objects,
            rules,
        })
    }

    /// The plain data.
    pub fn data(&self) -> &IrData {
        &self.data
    }

    /// The robot model built from the embedded URDF (and SRDF).
    pub fn robot_model(&self) -> &RobotModel {
        &self.robot
    }

    /// One object model per [`IrData::objects`] entry, same order.
    pub fn object_models(&self) -> &[ObjectModel] {
        &self.objects
    }

    /// The resolved rules (catalog, state space, rule list).
    pub fn rules(&self) -> &RuleSet {
        &self.rules
    }

    /// The start contact state's index.
    pub fn start_state(&self) -> StateIndex {
        StateIndex(self.data.start.state)
    }

    /// Positions for the reach gate at the start state x₀ (limb roots from forward kinematics
    /// at the start configuration, affordances at the objects' start coordinates).
    pub fn start_gate(&self) -> GatePositions {
        start::gate_at_start(self)
    }
}

/// The [`WorkspaceIr`] invariant (lowering reports these as diagnostics; a pack is re-checked).
fn check_workspace(data: &IrData) -> Result<(), String> {
    let w = &data.workspace;
    for (name, b) in [("x", w.x), ("y", w.y)] {
        if let Some([lo, hi]) = b
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(format!(
                "the {name} range [{lo}, {hi}] is not a finite interval"
            ));
        }
    }
    let [x, y, _] = data.start.base;
    if !w.contains(x, y) {
        return Err(format!("the start base ({x}, {y}) lies outside"));
    }
    Ok(())
}

impl PartialEq for ProblemIr {
    /// The models are functions of the data, so comparing the data compares everything.
    fn eq(&self, other: &Self) -> bool {
        self.data == other.data
    }
}

impl Serialize for ProblemIr {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.data.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for ProblemIr {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let data = IrData::deserialize(deserializer)?;
        ProblemIr::from_data(data).map_err(serde::de::Error::custom)
    }
}
