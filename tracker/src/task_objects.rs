//! A task's objects as plant bodies: the compiled task's object descriptions (kind, joint axis
//! and anchor, spring, damping, Coulomb friction, mass, inertia, shapes) turned into rapier
//! bodies, so a plan that moves an object is executed against that object, not against a
//! hand-written stand-in.
//!
//! Frames follow the compiler's IR: an articulated object's shapes are in the world-aligned
//! frame at its joint anchor at q = 0; a planar body's in the frame on the ground under its
//! `(x, y)`, yawing with it. A revolute object becomes a one-link multibody on a fixed hinge
//! frame whose z axis is the joint axis (the plant's door joint, [`crate::objects`]); its mass
//! properties are set so the inertia about the axis is the task's. A planar object becomes a
//! body that slides and yaws on the ground under the task's smooth friction law
//! ([`PlanarGroundLaw`]). Shapes the engine cannot represent (meshes) are
//! left out; an object with no shape left, or on a prismatic joint (not simulated yet), is
//! refused with a clear error.
//!
//! Contact surfaces: a task's nonprehensile affordance is a surface the planner pushes on
//! (a point with its outward normal, or a rectangle), which the object's shapes need not
//! contain — the valve's spoke is an affordance 1.5 cm in front of a plain wheel. Each becomes
//! a thin pad on the object ([`ContactSurface`]) whose face lies the plant's object contact
//! radius inside the affordance, so the robot's contact ball, centred at the end-effector
//! frame ([`crate::plant::PlantConfig::object_contact_frames`]), touches it where the plan
//! puts the frame.

use crate::objects::{HingedDoorSpec, ObjectId, ObjectMismatch};
use crate::plant::{PlantError, RobotPlant};
use locoman_compiler::ir::{AffordanceKindIr, GeometryIr, IrData, ObjectIr, ObjectKindIr, ShapeIr};
use locoman_model::nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use locoman_model::object::ObjectKind;
use rapier3d_f64::prelude::*;

/// How a task object moves in the plant.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskObjectKind {
    /// About the z axis of `hinge` (world pose), with a torsional spring towards `rest`,
    /// viscous damping and Coulomb friction (joint units: N·m/rad, N·m·s/rad, N·m).
    Revolute {
        hinge: Isometry3<f64>,
        stiffness: f64,
        rest: f64,
        damping: f64,
        friction: f64,
    },
    /// Sliding and yawing on the ground with Coulomb friction `ground_friction`.
    Planar { ground_friction: f64 },
}

/// A nonprehensile affordance as a contact surface, in the body frame (revolute: the hinge
/// frame): a rectangle centred at `centre` with outward unit `normal`, unit `first_side`
/// (orthogonal to it) and half extents along the first and second side (a surface
/// affordance's plus a margin, a point's a few cm: see the constants below).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSurface {
    /// The affordance's catalog name (a plan's `object_contacts` entry).
    pub affordance: String,
    pub centre: Vector3<f64>,
    pub normal: Vector3<f64>,
    pub first_side: Vector3<f64>,
    pub half_extents: [f64; 2],
}

/// Half extent of the pad of a point affordance along each side, m: room for the contact to
/// roll a few cm on it as the object turns under a tracked end effector.
const POINT_PAD_HALF_EXTENT: f64 = 0.05;
/// How far a surface affordance's pad extends past its rectangle on every side, m. The
/// planner may put the contact on the rectangle's edge (the searched obstacle plan pushes the
/// 0.4 m box at 0.400 m, its top edge); a contact ball there would meet the pad's edge, whose
/// normal points away from the face, and the one-sided pad would let it through.
const SURFACE_PAD_MARGIN: f64 = 0.03;
/// Thickness of a contact pad behind its face, m.
const PAD_DEPTH: f64 = 0.02;

/// One task object ready for the plant.
#[derive(Debug, Clone)]
pub struct TaskObject {
    pub name: String,
    pub kind: TaskObjectKind,
    /// Shapes in the body frame (revolute: the hinge frame).
    pub shapes: Vec<(Isometry3<f64>, SharedShape)>,
    pub mass: f64,
    /// About the joint axis (revolute) or the vertical (planar), kg·m².
    pub inertia: f64,
    /// Centre of mass in the body frame.
    pub com: Vector3<f64>,
    /// Friction of the object's surfaces against the robot (mean of its affordances').
    pub surface_friction: f64,
    /// The nonprehensile affordances, as pads added to the shapes in the plant.
    pub contact_surfaces: Vec<ContactSurface>,
    /// A planar object's ground friction as the task models it (`None` for revolute objects).
    pub ground_law: Option<PlanarGroundLaw>,
}

/// A planar object's ground friction as the task models it and the planner plans with: the
/// smooth isotropic Coulomb law at each support point, `F_k = −μ N_k tanh(‖u_k‖/ε) u_k/‖u_k‖`
/// for the point's sliding velocity `u_k`, with the weight split over the points as the model
/// splits it ([`locoman_model::object::PlanarBody`]), plus viscous damping on the translation.
///
/// Why the plant applies this law instead of the engine's Coulomb friction: with the task's
/// smoothing (ε = 0.05 m/s by default) the planned box creeps under pushes well below μ m g
/// (the searched obstacle plan moves its 2 kg box 1.4 cm at 1–4 N, where Coulomb friction
/// needs 7.8 N to move it at all), so against exact Coulomb friction the box lagged the plan
/// and the robot's swing foot, planned 5 cm clear of it, hit it. The ground's coefficient
/// scales with [`ObjectMismatch::friction`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarGroundLaw {
    /// Support points, body-frame (x, y), with the normal force each carries, N.
    pub support: Vec<([f64; 2], f64)>,
    /// Smoothing velocity ε, m/s.
    pub smoothing: f64,
    /// Viscous damping on the translation, N·s/m.
    pub damping: f64,
}

/// A task object in a plant: the plant's index of its body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskObjectId {
    Revolute(ObjectId),
    Planar(ObjectId),
}

/// Why a task's objects cannot be simulated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TaskObjectError {
    #[error("object `{0}`: prismatic joints are not simulated in the plant yet")]
    Prismatic(String),
    #[error("object `{0}` has no shape the physics engine can represent (meshes are skipped)")]
    NoShape(String),
    #[error("object `{0}`: its joint axis has zero length")]
    Axis(String),
    #[error("object `{0}`: its ground support cannot be simulated: {1}")]
    Support(String, String),
}

/// Surface friction used when an object names no affordance.
const DEFAULT_SURFACE_FRICTION: f64 = 0.5;

/// Every object of a compiled task, in the task's (= the plan's) order.
pub fn task_objects(data: &IrData) -> Result<Vec<TaskObject>, TaskObjectError> {
    data.objects.iter().map(task_object).collect()
}

fn shape_pose(s: &ShapeIr) -> Isometry3<f64> {
    let [x, y, z] = s.position;
    let [r, p, yw] = s.rpy;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yw),
    )
}

/// The engine shape of one IR shape (its local z axis for cylinders and capsules).
fn shape(s: &ShapeIr) -> Option<(Isometry3<f64>, SharedShape)> {
    let pose = shape_pose(s);
    let along_z = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    match s.geometry {
        GeometryIr::Box { size } => Some((
            pose,
            SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
        )),
        // rapier's cylinder axis is local y: turn it onto z.
        GeometryIr::Cylinder { radius, length } => {
            Some((pose * along_z, SharedShape::cylinder(length / 2.0, radius)))
        }
        GeometryIr::Sphere { radius } => Some((pose, SharedShape::ball(radius))),
        GeometryIr::Capsule { radius, length } => {
            Some((pose, SharedShape::capsule_z(length / 2.0, radius)))
        }
        GeometryIr::Mesh { .. } => None,
    }
}

/// The object's nonprehensile affordances as contact surfaces, in its IR body frame.
fn contact_surfaces(o: &ObjectIr) -> Vec<ContactSurface> {
    o.affordances
        .iter()
        .filter_map(|a| {
            let (centre, normal, first_side, half_extents) = match &a.kind {
                AffordanceKindIr::NonprehensilePoint { position, normal } => {
                    let n = Vector3::from(*normal).try_normalize(1e-9)?;
                    // Any side orthogonal to the normal: a point's pad is square.
                    let helper = if n.x.abs() < 0.9 {
                        Vector3::x()
                    } else {
                        Vector3::y()
                    };
                    let side = n.cross(&helper).normalize();
                    (
                        Vector3::from(*position),
                        n,
                        side,
                        [POINT_PAD_HALF_EXTENT; 2],
                    )
                }
                AffordanceKindIr::NonprehensileSurface {
                    centre,
                    normal,
                    first_side,
                    half_extents,
                } => {
                    let n = Vector3::from(*normal).try_normalize(1e-9)?;
                    let side = Vector3::from(*first_side);
                    let side = (side - n * n.dot(&side)).try_normalize(1e-9)?;
                    let half_extents = half_extents.map(|h| h + SURFACE_PAD_MARGIN);
                    (Vector3::from(*centre), n, side, half_extents)
                }
                AffordanceKindIr::PrehensilePoint { .. } => return None,
            };
            Some(ContactSurface {
                affordance: a.catalog_name.clone(),
                centre,
                normal,
                first_side,
                half_extents,
            })
        })
        .collect()
}

fn task_object(o: &ObjectIr) -> Result<TaskObject, TaskObjectError> {
    let mut contact_surfaces = contact_surfaces(o);
    let mut shapes: Vec<_> = o.shapes.iter().filter_map(shape).collect();
    if shapes.is_empty() {
        return Err(TaskObjectError::NoShape(o.name.clone()));
    }
    let surface_friction = if o.affordances.is_empty() {
        DEFAULT_SURFACE_FRICTION
    } else {
        o.affordances.iter().map(|a| a.friction).sum::<f64>() / o.affordances.len() as f64
    };
    let com = Vector3::from(o.com);
    let d = &o.dynamics;
    let (kind, com) = match &o.kind {
        ObjectKindIr::Articulated {
            prismatic: true, ..
        } => {
            return Err(TaskObjectError::Prismatic(o.name.clone()));
        }
        ObjectKindIr::Articulated { anchor, axis, .. } => {
            let axis = Vector3::from(*axis)
                .try_normalize(1e-9)
                .ok_or_else(|| TaskObjectError::Axis(o.name.clone()))?;
            // Hinge frame: at the anchor, z along the axis; body-frame shapes re-expressed in it.
            let rot = UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
            let to_hinge = Isometry3::from_parts(Translation3::identity(), rot.inverse());
            for (pose, _) in &mut shapes {
                *pose = to_hinge * *pose;
            }
            for c in &mut contact_surfaces {
                c.centre = rot.inverse() * c.centre;
                c.normal = rot.inverse() * c.normal;
                c.first_side = rot.inverse() * c.first_side;
            }
            let hinge = Isometry3::from_parts(Translation3::from(Vector3::from(*anchor)), rot);
            (
                TaskObjectKind::Revolute {
                    hinge,
                    stiffness: d.stiffness,
                    rest: d.rest,
                    damping: d.damping,
                    friction: d.coulomb,
                },
                rot.inverse() * com,
            )
        }
        ObjectKindIr::Planar {
            ground_friction, ..
        } => (
            TaskObjectKind::Planar {
                ground_friction: *ground_friction,
            },
            com,
        ),
    };
    let ground_law = match &o.kind {
        // No support points: nothing to split the weight over; the engine's Coulomb friction.
        ObjectKindIr::Planar { support_points, .. } if support_points.is_empty() => None,
        ObjectKindIr::Planar { support_points, .. } => {
            // The task's own planar model (the planner's), for its weight split.
            let model = locoman_compiler::ir::object_model(o)
                .map_err(|e| TaskObjectError::Support(o.name.clone(), e.to_string()))?;
            let ObjectKind::Planar(body) = model.kind() else {
                return Err(TaskObjectError::Support(
                    o.name.clone(),
                    "its model is not a planar body".into(),
                ));
            };
            let normals = body
                .normal_forces(&o.name)
                .map_err(|e| TaskObjectError::Support(o.name.clone(), e.to_string()))?;
            if !(d.smoothing > 0.0 && d.smoothing.is_finite()) {
                return Err(TaskObjectError::Support(
                    o.name.clone(),
                    format!("friction smoothing must be positive (got {})", d.smoothing),
                ));
            }
            Some(PlanarGroundLaw {
                support: support_points.iter().copied().zip(normals).collect(),
                smoothing: d.smoothing,
                damping: d.damping,
            })
        }
        ObjectKindIr::Articulated { .. } => None,
    };
    Ok(TaskObject {
        name: o.name.clone(),
        kind,
        shapes,
        mass: o.mass,
        inertia: o.inertia,
        com,
        surface_friction,
        contact_surfaces,
        ground_law,
    })
}

impl TaskObject {
    /// The object as simulated under `mismatch`: mass (and inertia and a planar object's
    /// weight on its support points with it), spring, damping, joint and ground friction
    /// scaled.
    pub fn with_mismatch(&self, mismatch: &ObjectMismatch) -> Result<TaskObject, PlantError> {
        // Validates the factors (the door spec is only a carrier here).
        let m = mismatch.door(&HingedDoorSpec {
            hinge: Isometry3::identity(),
            size: [1.0; 3],
            mass: 1.0,
            stiffness: 1.0,
            damping: 1.0,
            friction: 1.0,
            rest_angle: 0.0,
            initial_angle: 0.0,
        })?;
        let kind = match self.kind.clone() {
            TaskObjectKind::Revolute {
                hinge,
                stiffness,
                rest,
                damping,
                friction,
            } => TaskObjectKind::Revolute {
                hinge,
                stiffness: stiffness * m.stiffness,
                rest,
                damping: damping * m.damping,
                friction: friction * m.friction,
            },
            TaskObjectKind::Planar { ground_friction } => TaskObjectKind::Planar {
                ground_friction: ground_friction * m.friction,
            },
        };
        // The weight on the support points scales with the mass.
        let ground_law = self.ground_law.clone().map(|mut law| {
            for (_, n) in &mut law.support {
                *n *= m.mass;
            }
            law
        });
        Ok(TaskObject {
            kind,
            mass: self.mass * m.mass,
            inertia: self.inertia * m.mass,
            ground_law,
            ..self.clone()
        })
    }

    /// Mass properties with the task's mass, centre of mass and inertia about the joint axis
    /// (revolute: z of the hinge frame, by the parallel-axis theorem) or the vertical (planar,
    /// about the centre of mass); isotropic, as only that axis turns.
    fn mass_properties(&self) -> MassProperties {
        let offset = match self.kind {
            TaskObjectKind::Revolute { .. } => self.mass * self.com.xy().norm_squared(),
            TaskObjectKind::Planar { .. } => 0.0,
        };
        let at_com = (self.inertia - offset).max(1e-6 * self.mass.max(1e-9));
        MassProperties::new(Point3::from(self.com), self.mass, Vector3::repeat(at_com))
    }
}

impl RobotPlant {
    /// Adds a task object at its initial coordinates (revolute: the angle; planar: x, y, yaw).
    pub fn add_task_object(
        &mut self,
        object: &TaskObject,
        initial: &[f64],
    ) -> Result<TaskObjectId, PlantError> {
        let want = match object.kind {
            TaskObjectKind::Revolute { .. } => 1,
            TaskObjectKind::Planar { .. } => 3,
        };
        let ok = initial.len() == want
            && initial.iter().all(|x| x.is_finite())
            && object.mass > 0.0
            && object.inertia >= 0.0
            && object.surface_friction >= 0.0;
        if !ok {
            return Err(PlantError::Setting(format!(
                "object `{}`: {want} finite initial coordinate(s), positive mass and non-negative \
                 inertia and friction expected (got {initial:?}, mass {}, inertia {})",
                object.name, object.mass, object.inertia
            )));
        }
        let mut shapes = object.shapes.clone();
        let first_pad = shapes.len() as u32;
        let r = self.config().object_contact_radius;
        for c in &object.contact_surfaces {
            // The pad's face r inside the affordance, its body behind the face.
            let second = c.normal.cross(&c.first_side);
            let axes = Matrix3::from_columns(&[c.first_side, second, c.normal]);
            let rotation =
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
            let centre = c.centre - c.normal * (r + PAD_DEPTH / 2.0);
            shapes.push((
                Isometry3::from_parts(Translation3::from(centre), rotation),
                SharedShape::cuboid(c.half_extents[0], c.half_extents[1], PAD_DEPTH / 2.0),
            ));
        }
        let collider = ColliderBuilder::compound(shapes)
            .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
            .mass_properties(object.mass_properties())
            .friction(object.surface_friction);
        match object.kind {
            TaskObjectKind::Revolute {
                hinge,
                stiffness,
                rest,
                damping,
                friction,
            } => {
                let spec = HingedDoorSpec {
                    hinge,
                    size: [0.0; 3],
                    mass: object.mass,
                    stiffness,
                    damping,
                    friction,
                    rest_angle: rest,
                    initial_angle: initial[0],
                };
                let ok = [stiffness, damping, friction]
                    .iter()
                    .all(|x| *x >= 0.0 && x.is_finite());
                if !ok {
                    return Err(PlantError::Setting(format!(
                        "object `{}`: stiffness, damping and friction must be non-negative",
                        object.name
                    )));
                }
                let id = self.add_revolute(spec, collider, 0.0)?;
                let body = self.revolute_body(id);
                self.register_pads(body, first_pad, object);
                Ok(TaskObjectId::Revolute(id))
            }
            TaskObjectKind::Planar { ground_friction } => {
                let id = self.add_planar_body(collider, initial, ground_friction)?;
                let body = self.boxes[id.0];
                self.register_pads(body, first_pad, object);
                if let (Some(law), Some(&collider)) =
                    (&object.ground_law, self.bodies[body].colliders().first())
                {
                    self.smooth_grounds.push(crate::objects::SmoothGround {
                        body,
                        collider,
                        mu: ground_friction,
                        law: law.clone(),
                    });
                }
                Ok(TaskObjectId::Planar(id))
            }
        }
    }

    /// Makes the object's pads one-sided (the plant's contact hook).
    fn register_pads(&mut self, body: RigidBodyHandle, first_pad: u32, object: &TaskObject) {
        if object.contact_surfaces.is_empty() {
            return;
        }
        if let Some(&collider) = self.bodies[body].colliders().first() {
            let names: Vec<String> = object
                .contact_surfaces
                .iter()
                .map(|c| c.affordance.clone())
                .collect();
            // Enabled until told otherwise (a plant used without playback).
            let enabled = vec![true; names.len()];
            self.pads.push(crate::plant::PadSet {
                collider,
                first: first_pad,
                names,
                enabled,
            });
        }
    }

    /// A task object's coordinates (revolute: angle; planar: x, y, yaw).
    pub fn task_object_coordinates(&self, id: TaskObjectId) -> Vec<f64> {
        match id {
            TaskObjectId::Revolute(i) => vec![self.door_angle(i).0],
            TaskObjectId::Planar(i) => self.box_state(i).0.to_vec(),
        }
    }
}
