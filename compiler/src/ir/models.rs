//! Building the model crate's types from IR data: the robot from its embedded URDF/SRDF text
//! (no IO), objects from their parameters, and collision bodies for objects and obstacles.
//! The same functions serve lowering and pack loading, so a loaded pack has the same models.

use locoman_model::collision::{BodyKind, CollisionBody, CollisionShape, Geometry};
use locoman_model::nalgebra::{
    Isometry3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector2, Vector3,
};
use locoman_model::object::{
    Affordance, ArticulatedJoint, GravityLoad, ObjectError, ObjectKind, ObjectModel, PlanarBody,
    SmoothFriction, Spring,
};
use locoman_model::{LoadOptions, RobotModel, Warning, load_urdf_str, srdf};

use super::data::*;

/// m/s², the model crate's default for articulated objects (not re-exported there).
const STANDARD_GRAVITY: f64 = 9.81;

/// Loads the robot from URDF text and applies the SRDF's disabled collision pairs (pairs that
/// name unknown links become warnings, as in the model crate's file loader).
pub(crate) fn robot_model(urdf: &str, srdf_text: Option<&str>) -> Result<RobotModel, String> {
    let options = LoadOptions {
        no_srdf: true,
        ..LoadOptions::default()
    };
    let mut model = load_urdf_str(urdf, None, &options).map_err(|e| e.to_string())?;
    if let Some(text) = srdf_text {
        let pairs = srdf::parse_disabled_collisions(text).map_err(|e| format!("SRDF: {e}"))?;
        for p in pairs {
            let known = |n: &str| model.links.iter().any(|l| l.name == n);
            if !known(&p.link1) || !known(&p.link2) {
                model.warnings.push(Warning {
                    line: Some(p.line),
                    element: "SRDF <disable_collisions>".into(),
                    message: format!(
                        "unknown link in pair (\"{}\", \"{}\"); ignored",
                        p.link1, p.link2
                    ),
                });
                continue;
            }
            let pair = if p.link1 <= p.link2 {
                (p.link1, p.link2)
            } else {
                (p.link2, p.link1)
            };
            if !model.disabled_collisions.contains(&pair) {
                model.disabled_collisions.push(pair);
            }
        }
    }
    Ok(model)
}

/// The limb root of `frame`: the frame of the body just below the base on the path from the
/// base to `frame`'s body. `None` when the frame is on the base itself.
pub(crate) fn limb_root_frame(model: &RobotModel, frame: usize) -> Option<usize> {
    let mut b = model.frames.get(frame)?.body;
    if b == 0 {
        return None;
    }
    while let Some(p) = model.bodies[b].parent {
        if p == 0 {
            break;
        }
        b = p;
    }
    model.frame_id(&model.bodies[b].link)
}

/// Checks that the data agrees with the model it embeds (a loaded pack is not trusted).
pub(crate) fn check_robot_data(data: &IrData, model: &RobotModel) -> Result<(), String> {
    let r = &data.robot;
    let nj = model.joints.len();
    if model.bodies[0].link != r.base_link {
        return Err(format!(
            "base link `{}` is not the URDF root `{}`",
            r.base_link, model.bodies[0].link
        ));
    }
    for e in &r.end_effectors {
        if model.frame_id(&e.frame) != Some(e.frame_id) {
            return Err(format!(
                "end effector `{}`: frame `{}` is not frame {}",
                e.name, e.frame, e.frame_id
            ));
        }
        if limb_root_frame(model, e.frame_id) != Some(e.limb_root_frame) {
            return Err(format!("end effector `{}`: wrong limb root", e.name));
        }
    }
    if r.end_effectors.len() != data.rules.catalog.n_end_effectors() {
        return Err("end effectors and rule catalog differ".into());
    }
    for p in &r.postures {
        if p.joints.len() != nj {
            return Err(format!(
                "posture `{}` has {} joints, the robot {nj}",
                p.name,
                p.joints.len()
            ));
        }
    }
    let l = &r.joint_limits;
    if l.position.len() != nj || l.velocity.len() != nj || l.effort.len() != nj {
        return Err("joint limits do not match the robot's joints".into());
    }
    if data.start.q.len() != model.nq() {
        return Err(format!(
            "start configuration has {} entries, the robot {}",
            data.start.q.len(),
            model.nq()
        ));
    }
    if data.start.posture >= r.postures.len() || data.gait >= r.gaits.len() {
        return Err("start posture or gait index out of range".into());
    }
    if data.start.objects.len() != data.objects.len()
        || data
            .start
            .objects
            .iter()
            .zip(&data.objects)
            .any(|(q, o)| q.len() != o.coordinates().len())
    {
        return Err("start object coordinates do not match the objects".into());
    }
    if data.start.contacts.len() != r.end_effectors.len() {
        return Err("start contact state does not match the end effectors".into());
    }
    Ok(())
}

/// Rotation from roll-pitch-yaw (extrinsic X, Y, Z).
pub(crate) fn rpy_rotation(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]))
}

/// The pose of a shape in its frame.
pub(crate) fn shape_pose(s: &ShapeIr) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(s.position[0], s.position[1], s.position[2]),
        rpy_rotation(s.rpy),
    )
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Builds the model crate's object (validating its parameters): the planner's object
/// dynamics, and the tracker's plant where it needs the same law.
pub fn object_model(o: &ObjectIr) -> Result<ObjectModel, ObjectError> {
    let d = &o.dynamics;
    let kind = match &o.kind {
        ObjectKindIr::Articulated {
            prismatic,
            anchor,
            axis,
            range,
            ..
        } => {
            let frame =
                Isometry3::from_parts(Translation3::from(v3(*anchor)), UnitQuaternion::identity());
            let axis = Unit::try_new(v3(*axis), 1e-12).ok_or_else(|| ObjectError::Invalid {
                item: o.name.clone(),
                field: "axis".into(),
                reason: "must be non-zero".into(),
            })?;
            let mut j = if *prismatic {
                ArticulatedJoint::prismatic(frame, axis, o.mass)
            } else {
                ArticulatedJoint::revolute(frame, axis, o.inertia)
            };
            j.range = Some(*range);
            j.damping = d.damping;
            j.friction = SmoothFriction {
                kinetic: d.coulomb,
                stiction: d.stiction,
                epsilon: d.smoothing,
            };
            j.spring = (d.stiffness != 0.0).then_some(Spring {
                stiffness: d.stiffness,
                rest: d.rest,
            });
            j.gravity_load = Some(GravityLoad {
                mass: o.mass,
                com: Point3::from(v3(o.com)),
            });
            ObjectKind::Articulated(j)
        }
        ObjectKindIr::Planar {
            ground_friction,
            support_points,
        } => ObjectKind::Planar(PlanarBody {
            mass: o.mass,
            yaw_inertia: o.inertia,
            // The task language's planar body frame lies on the ground under the body's (x, y).
            height: 0.0,
            support_points: support_points
                .iter()
                .map(|p| Vector2::new(p[0], p[1]))
                .collect(),
            friction: SmoothFriction {
                kinetic: *ground_friction,
                stiction: 0.0,
                epsilon: d.smoothing,
            },
            damping: d.damping,
            gravity: STANDARD_GRAVITY,
        }),
    };
    let affordances = o
        .affordances
        .iter()
        .map(affordance_model)
        .collect::<Result<Vec<_>, _>>()?;
    ObjectModel::new(&o.name, kind, affordances)
}

/// The model affordance: prehensile frames have z = −approach (the outward normal of the
/// grasped part), completed deterministically as the model crate does for normals.
fn affordance_model(a: &AffordanceIr) -> Result<Affordance, ObjectError> {
    match &a.kind {
        AffordanceKindIr::PrehensilePoint { position, approach } => {
            let local = match approach {
                Some(ap) => {
                    let p = Affordance::nonprehensile_point(
                        &a.name,
                        Point3::from(v3(*position)),
                        -v3(*ap),
                    )?;
                    p.local
                }
                None => Isometry3::from_parts(
                    Translation3::from(v3(*position)),
                    UnitQuaternion::identity(),
                ),
            };
            Affordance::prehensile_point(&a.name, local)
        }
        AffordanceKindIr::NonprehensilePoint { position, normal } => {
            Affordance::nonprehensile_point(&a.name, Point3::from(v3(*position)), v3(*normal))
        }
        AffordanceKindIr::NonprehensileSurface {
            centre,
            normal,
            first_side,
            half_extents,
        } => Affordance::nonprehensile_surface(
            &a.name,
            Point3::from(v3(*centre)),
            v3(*normal),
            v3(*first_side),
            *half_extents,
        ),
    }
}

/// A collision geometry for a shape; `None` for meshes (the compiler reads no mesh files).
pub(crate) fn collision_geometry(g: &GeometryIr) -> Option<Geometry> {
    Some(match g {
        GeometryIr::Box { size } => Geometry::cuboid(*size),
        GeometryIr::Cylinder { radius, length } => Geometry::cylinder(*radius, *length),
        GeometryIr::Sphere { radius } => Geometry::Sphere { radius: *radius },
        GeometryIr::Capsule { radius, length } => Geometry::capsule(*radius, *length),
        GeometryIr::Mesh { .. } => return None,
    })
}

/// A collision body from shapes in its frame (meshes left out); errors name the shape.
pub(crate) fn collision_body(
    name: &str,
    kind: BodyKind,
    shapes: &[ShapeIr],
) -> Result<CollisionBody, String> {
    let mut out = Vec::new();
    for s in shapes {
        let Some(g) = collision_geometry(&s.geometry) else {
            continue;
        };
        out.push(
            CollisionShape::new(g, shape_pose(s))
                .map_err(|e| format!("shape `{}`: {e}", s.name))?,
        );
    }
    Ok(CollisionBody {
        name: name.to_owned(),
        kind,
        shapes: out,
    })
}
