//! A check that a segment's motion does not pass through the task's obstacles or objects:
//! robot links against obstacles and objects at every grid node (model crate collision).
//!
//! Why here: a final guard on converged segments, behind the OCP's own collision rows
//! ([`super::avoidance`]): a segment that still penetrates an obstacle or object (deeper than
//! [`PENETRATION_TOLERANCE`]) is rejected instead of planned through. Robot self-collision and
//! object–obstacle contact are not checked (neither is imposed by the rows either). Mesh shapes
//! of objects and obstacles are left out, as in the compiler's start check.

use locoman_compiler::ir::{GeometryIr, ProblemIr, ShapeIr};
use locoman_model::collision::{
    BodyKind, CollisionBody, CollisionModel, CollisionShape, Geometry, PairFilter, robot_collision,
};
use locoman_model::nalgebra::{DVector, Isometry3, Rotation3, Translation3, UnitQuaternion};
use locoman_model::{KinematicsData, RobotModel};

/// Penetration depth (m) beyond which a node is in collision (GJK's touching tolerance).
pub const PENETRATION_TOLERANCE: f64 = 1e-3;

/// The robot, the objects and the obstacles as collision bodies.
#[derive(Clone, Debug)]
pub struct SceneCheck {
    model: CollisionModel,
    robot_frames: Vec<usize>,
    names: Vec<String>,
    objects: Vec<locoman_model::object::ObjectModel>,
    n_robot: usize,
}

fn shape(s: &ShapeIr) -> Result<Option<CollisionShape>, String> {
    let g = match s.geometry {
        GeometryIr::Box { size } => Geometry::cuboid(size),
        GeometryIr::Cylinder { radius, length } => Geometry::cylinder(radius, length),
        GeometryIr::Sphere { radius } => Geometry::Sphere { radius },
        GeometryIr::Capsule { radius, length } => Geometry::capsule(radius, length),
        GeometryIr::Mesh { .. } => return Ok(None),
    };
    let pose = Isometry3::from_parts(
        Translation3::new(s.position[0], s.position[1], s.position[2]),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(
            s.rpy[0], s.rpy[1], s.rpy[2],
        )),
    );
    CollisionShape::new(g, pose)
        .map(Some)
        .map_err(|e| format!("shape `{}`: {e}", s.name))
}

pub(crate) fn body(
    name: String,
    kind: BodyKind,
    shapes: &[ShapeIr],
) -> Result<CollisionBody, String> {
    let mut out = Vec::new();
    for s in shapes {
        out.extend(shape(s)?);
    }
    Ok(CollisionBody {
        name,
        kind,
        shapes: out,
    })
}

impl SceneCheck {
    /// Builds the bodies of a problem (robot links from its URDF; the task's shapes).
    pub fn new(ir: &ProblemIr, robot: &RobotModel) -> Result<Self, String> {
        let data = ir.data();
        let rc = robot_collision(robot, &|_| None).map_err(|e| e.to_string())?;
        let n_robot = rc.bodies.len();
        let mut names: Vec<String> = rc
            .bodies
            .iter()
            .map(|b| format!("link `{}`", b.name))
            .collect();
        let mut bodies = rc.bodies;
        for o in &data.objects {
            bodies.push(body(
                format!("object:{}", o.name),
                BodyKind::Object,
                &o.shapes,
            )?);
            names.push(format!("object `{}`", o.name));
        }
        for s in &data.environment.obstacles {
            bodies.push(body(
                format!("obstacle:{}", s.name),
                BodyKind::Environment,
                std::slice::from_ref(s),
            )?);
            names.push(format!("obstacle `{}`", s.name));
        }
        let filter = PairFilter {
            robot_self: false,
            object_environment: false,
            activation_distance: 0.0,
            ..PairFilter::default()
        };
        let model = CollisionModel::new(bodies, &filter).map_err(|e| e.to_string())?;
        Ok(SceneCheck {
            model,
            robot_frames: rc.frames,
            names,
            objects: ir.object_models().to_vec(),
            n_robot,
        })
    }

    /// Whether the scene has anything the robot could hit.
    pub fn is_empty(&self) -> bool {
        self.model.pairs().is_empty()
    }

    /// The deepest penetration at configuration `q` with object coordinates `objects`, as
    /// "link `X` and obstacle `Y` overlap"; pairs with object `skip_object` are not checked.
    pub fn penetration(
        &self,
        robot: &RobotModel,
        kin: &mut KinematicsData,
        q: &[f64],
        objects: &[f64],
        skip_object: Option<usize>,
    ) -> Option<String> {
        if self.is_empty() {
            return None;
        }
        robot.forward_kinematics(kin, q);
        let mut poses: Vec<Isometry3<f64>> = self
            .robot_frames
            .iter()
            .map(|&f| {
                let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                    *kin.frame_rotation(f),
                ));
                Isometry3::from_parts(Translation3::from(*kin.frame_position(f)), r)
            })
            .collect();
        debug_assert_eq!(poses.len(), self.n_robot);
        let mut k0 = 0;
        for om in &self.objects {
            let qo = DVector::from_column_slice(&objects[k0..k0 + om.nq()]);
            k0 += om.nq();
            poses.push(om.body_pose(&qo));
        }
        poses.extend(std::iter::repeat_n(
            Isometry3::identity(),
            self.names.len() - poses.len(),
        ));
        let results = match self.model.evaluate(&poses) {
            Ok(r) => r,
            Err(e) => return Some(format!("collision check failed: {e}")),
        };
        results
            .iter()
            .filter(|r| r.distance.distance < -PENETRATION_TOLERANCE)
            .filter(|r| {
                let p = self.model.pairs()[r.pair];
                skip_object.is_none_or(|i| {
                    let b = self.n_robot + i;
                    p.body_a != b && p.body_b != b
                })
            })
            .min_by(|a, b| a.distance.distance.total_cmp(&b.distance.distance))
            .map(|r| {
                let p = self.model.pairs()[r.pair];
                format!(
                    "{} and {} overlap",
                    self.names[p.body_a], self.names[p.body_b]
                )
            })
    }
}
