//! The collision rows of a task's segment OCPs: robot links against the task's obstacles and
//! objects, kept at the model crate's margins by the solver ([`CollisionTerms`]) rather than
//! checked after the fact.
//!
//! Per segment: the object the OCP carries is the moving collision body; the task's other
//! objects are static bodies at their current coordinates, with the obstacles. The links of a
//! limb in (or establishing, or breaking) a contact with the carried object — the chain from
//! the end effector's body up to its limb root — are not paired with that object: they touch
//! it by design. Robot self-collision is not imposed here (the OCP's nominal posture keeps the
//! legs apart; the compiler checks the task's postures), nor object–environment contact.
//! Mesh shapes of the robot are left out, as in [`SceneCheck`](super::collision::SceneCheck).

use locoman_compiler::ir::ProblemIr;
use locoman_model::RobotModel;
use locoman_model::collision::{
    BodyKind, CollisionBody, CollisionShape, PairFilter, RobotCollision, robot_collision,
};
use locoman_model::nalgebra::DVector;
use locoman_model::object::ObjectModel;

use super::collision::body;
use crate::ocp::{CentroidalModel, CollisionTerms, OcpError};

/// Only pairs closer than this (m) are evaluated in detail (beyond it a row is inactive).
pub const ACTIVATION_DISTANCE: f64 = 0.3;

/// What the collision rows of every segment are built from.
#[derive(Clone, Debug)]
pub struct Avoidance {
    robot: RobotCollision,
    objects: Vec<CollisionBody>,
    object_models: Vec<ObjectModel>,
    object_offsets: Vec<usize>,
    environment: Vec<CollisionBody>,
    /// Per end effector, the robot body names from its body up to its limb root.
    limb_bodies: Vec<Vec<String>>,
}

/// Body names from `frame`'s body up to (and including) `root_frame`'s body.
fn chain(robot: &RobotModel, frame: usize, root_frame: usize) -> Vec<String> {
    let root = robot.frames[root_frame].body;
    let mut b = Some(robot.frames[frame].body);
    let mut out = Vec::new();
    while let Some(i) = b {
        out.push(robot.bodies[i].link.clone());
        if i == root {
            break;
        }
        b = robot.bodies[i].parent;
    }
    out
}

impl Avoidance {
    /// Bodies of a problem.
    pub fn new(ir: &ProblemIr, robot: &RobotModel) -> Result<Self, String> {
        let data = ir.data();
        let rc = robot_collision(robot, &|_| None).map_err(|e| e.to_string())?;
        let objects = data
            .objects
            .iter()
            .map(|o| body(format!("object:{}", o.name), BodyKind::Object, &o.shapes))
            .collect::<Result<Vec<_>, _>>()?;
        let environment = data
            .environment
            .obstacles
            .iter()
            .map(|s| {
                body(
                    format!("obstacle:{}", s.name),
                    BodyKind::Environment,
                    std::slice::from_ref(s),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut object_offsets = Vec::new();
        let mut k = 0;
        for om in ir.object_models() {
            object_offsets.push(k);
            k += om.nq();
        }
        let limb_bodies = data
            .robot
            .end_effectors
            .iter()
            .map(|e| chain(robot, e.frame_id, e.limb_root_frame))
            .collect();
        Ok(Avoidance {
            robot: rc,
            objects,
            object_models: ir.object_models().to_vec(),
            object_offsets,
            environment,
            limb_bodies,
        })
    }

    /// The collision rows of a segment whose OCP `model` carries `object`, with end effectors
    /// `touching` in contact with it and the other objects at `objects` (flat coordinates);
    /// `None` when there is nothing to collide with.
    pub fn terms(
        &self,
        model: &CentroidalModel,
        object: Option<usize>,
        touching: &[usize],
        objects: &[f64],
    ) -> Result<Option<CollisionTerms>, OcpError> {
        let mut environment = self.environment.clone();
        for (j, b) in self.objects.iter().enumerate() {
            if Some(j) == object || b.shapes.is_empty() {
                continue;
            }
            let om = &self.object_models[j];
            let o = self.object_offsets[j];
            let pose = om.body_pose(&DVector::from_column_slice(&objects[o..o + om.nq()]));
            let shapes = b
                .shapes
                .iter()
                .map(|s| CollisionShape::new(s.geometry().clone(), pose * s.origin()))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| OcpError::Structure(format!("object `{}`: {e}", b.name)))?;
            environment.push(CollisionBody {
                name: b.name.clone(),
                kind: BodyKind::Environment,
                shapes,
            });
        }
        let moving = object
            .map(|i| self.objects[i].clone())
            .filter(|b| !b.shapes.is_empty());
        if moving.is_none() && environment.iter().all(|b| b.shapes.is_empty()) {
            return Ok(None);
        }
        let mut filter = PairFilter {
            robot_self: false,
            object_environment: false,
            activation_distance: ACTIVATION_DISTANCE,
            ..PairFilter::default()
        };
        if let Some(b) = &moving {
            for &e in touching {
                for link in &self.limb_bodies[e] {
                    filter.disabled.push((link.clone(), b.name.clone()));
                }
            }
        }
        CollisionTerms::new(model, &self.robot, moving, environment, &filter).map(Some)
    }
}
