//! Collision avoidance: one inequality row `d(x) − margin ≥ 0` per shape pair of a
//! [`CollisionModel`] (robot–object, robot–environment, object–environment and, if the filter
//! keeps them, robot–self pairs), at every node after the first (the initial state is given).
//!
//! The distance gradient of locoman-model is with respect to body twists, world-aligned at
//! each body's origin, so the row's Jacobian is `∇_a d · J_a(x) + ∇_b d · J_b(x)`, with
//! `J` a robot body frame's Jacobian in state coordinates ([`CentroidalModel::frame_poses`]) or
//! the object's body Jacobian on the `q_o` columns; environment bodies do not move.
//! Pairs beyond the filter's activation distance contribute a row with no lower bound.
//!
//! Invariant: the row count is the pair count, fixed when the solver is built.

use nalgebra::{DMatrix, Isometry3};

use locoman_model::collision::{
    BodyKind, CollisionBody, CollisionModel, PairFilter, RobotCollision,
};

use crate::ocp::OcpError;
use crate::ocp::centroidal::{CentroidalModel, ModelWorkspace};

/// What moves a collision body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mover {
    Robot(usize),
    Object,
    Fixed,
}

/// The collision rows of an OCP.
#[derive(Clone, Debug)]
pub struct CollisionTerms {
    model: CollisionModel,
    movers: Vec<Mover>,
    robot_frames: Vec<usize>,
    poses: Vec<Isometry3<f64>>,
    frame_poses: Vec<Isometry3<f64>>,
    frame_jac: Vec<DMatrix<f64>>,
}

impl CollisionTerms {
    /// The pairs of the robot's bodies (from [`locoman_model::collision::robot_collision`]), the
    /// object's body (shapes in its body frame, if any) and static environment bodies (shapes
    /// posed in world), filtered by `filter` (its `disabled` list is extended by the robot's).
    pub fn new(
        model: &CentroidalModel,
        robot: &RobotCollision,
        object: Option<CollisionBody>,
        environment: Vec<CollisionBody>,
        filter: &PairFilter,
    ) -> Result<Self, OcpError> {
        let mut bodies = robot.bodies.clone();
        let mut movers: Vec<Mover> = robot.frames.iter().map(|&f| Mover::Robot(f)).collect();
        if let Some(mut o) = object {
            if model.object().is_none() {
                return Err(OcpError::Structure(
                    "an object collision body was given but the model has no object".into(),
                ));
            }
            o.kind = BodyKind::Object;
            bodies.push(o);
            movers.push(Mover::Object);
        }
        for mut e in environment {
            e.kind = BodyKind::Environment;
            bodies.push(e);
            movers.push(Mover::Fixed);
        }
        if movers
            .iter()
            .any(|m| matches!(m, Mover::Robot(f) if *f >= model.robot().frames.len()))
        {
            return Err(OcpError::Structure(
                "a robot collision body has no frame in the model".into(),
            ));
        }
        let mut filter = filter.clone();
        filter.disabled.extend(robot.disabled.iter().cloned());
        let cm = CollisionModel::new(bodies, &filter)
            .map_err(|e| OcpError::Structure(format!("collision model: {e}")))?;
        let robot_frames: Vec<usize> = movers
            .iter()
            .filter_map(|m| match m {
                Mover::Robot(f) => Some(*f),
                _ => None,
            })
            .collect();
        let nx = model.layout().nx();
        Ok(CollisionTerms {
            poses: vec![Isometry3::identity(); movers.len()],
            frame_poses: vec![Isometry3::identity(); robot_frames.len()],
            frame_jac: vec![DMatrix::zeros(6, nx); robot_frames.len()],
            model: cm,
            movers,
            robot_frames,
        })
    }

    /// Number of rows (= shape pairs).
    pub fn rows(&self) -> usize {
        self.model.pairs().len()
    }

    /// The underlying pair set.
    pub fn collision_model(&self) -> &CollisionModel {
        &self.model
    }

    /// `d − margin` per pair into `value` (`+∞` for pairs beyond the activation distance)
    /// and, if asked, the Jacobian rows (`rows × nx`).
    pub fn evaluate(
        &mut self,
        model: &CentroidalModel,
        ws: &mut ModelWorkspace,
        x: &[f64],
        value: &mut [f64],
        jac: Option<&mut DMatrix<f64>>,
    ) -> Result<(), OcpError> {
        let want = jac.is_some();
        model.frame_poses(
            ws,
            x,
            &self.robot_frames,
            &mut self.frame_poses,
            if want {
                Some(&mut self.frame_jac)
            } else {
                None
            },
        );
        let qo = model.object_coordinates(x);
        let mut r = 0;
        let mut robot_of = vec![usize::MAX; self.movers.len()];
        for (b, m) in self.movers.iter().enumerate() {
            self.poses[b] = match m {
                Mover::Robot(_) => {
                    robot_of[b] = r;
                    r += 1;
                    self.frame_poses[r - 1]
                }
                Mover::Object => model.object().expect("checked in new").body_pose(&qo),
                Mover::Fixed => Isometry3::identity(),
            };
        }
        let found = self
            .model
            .evaluate(&self.poses)
            .map_err(|e| OcpError::Numerical(format!("collision distances: {e}")))?;
        value.fill(f64::INFINITY);
        let lay = model.layout();
        let mut jac = jac;
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        for pd in &found {
            value[pd.pair] = pd.constraint();
            let Some(j) = jac.as_deref_mut() else {
                continue;
            };
            let pair = self.model.pairs()[pd.pair];
            for (body, g) in [(pair.body_a, pd.gradient_a), (pair.body_b, pd.gradient_b)] {
                match self.movers[body] {
                    Mover::Robot(_) => {
                        let jb = &self.frame_jac[robot_of[body]];
                        for c in 0..jb.ncols() {
                            let mut s = 0.0;
                            for k in 0..6 {
                                s += g[k] * jb[(k, c)];
                            }
                            j[(pd.pair, c)] += s;
                        }
                    }
                    Mover::Object => {
                        let jo = model.object().expect("checked in new").body_jacobian(&qo);
                        for c in 0..lay.no {
                            let mut s = 0.0;
                            for k in 0..6 {
                                s += g[k] * jo[(k, c)];
                            }
                            j[(pd.pair, lay.object_q() + c)] += s;
                        }
                    }
                    Mover::Fixed => {}
                }
            }
        }
        Ok(())
    }
}
