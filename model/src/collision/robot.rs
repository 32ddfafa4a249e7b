//! Collision bodies of a loaded robot ([`crate::RobotModel`]).
//!
//! One collision body per rigid body of the merged kinematic tree: a link fixed to
//! its parent contributes its `<collision>` elements to the body it was merged
//! into (their origins composed with the link's fixed placement), so rigidly
//! attached links are never checked against each other. The body's parent is the
//! tree parent, so adjacency filtering follows the actuated joints.
//!
//! Each body's pose is the pose of its defining link frame ([`RobotCollision::frames`]),
//! which the kinematics' forward kinematics and frame Jacobians provide.
//!
//! Meshes: the loader resolves mesh files but does not read them; the caller
//! supplies `mesh_vertices` (file → vertices in the mesh's own units). A mesh whose
//! file is missing or unreadable is skipped and listed in
//! [`RobotCollision::skipped`], and the link keeps its other shapes (the loader
//! has already warned about missing files).
//!
//! A degenerate element (a zero size, a flat mesh) is skipped and listed the same
//! way: the loader accepts zero sizes, but a shape without volume has no
//! well-defined signed distance.
//!
//! SRDF pairs name URDF links; they are mapped onto the bodies those links were
//! merged into, and pairs that fall inside one body are dropped.

use std::path::Path;

use nalgebra::{Isometry3, Point3};

use super::{BodyKind, CollisionBody, CollisionError, CollisionShape, Geometry};
use crate::RobotModel;
use crate::geometry::Shape;

/// A robot's collision bodies, ready for [`super::CollisionModel::new`].
#[derive(Debug, Clone)]
pub struct RobotCollision {
    /// One body per robot body, in the robot's body order.
    pub bodies: Vec<CollisionBody>,
    /// For each body, the index of its defining link's frame in `RobotModel::frames`.
    pub frames: Vec<usize>,
    /// The SRDF's disabled pairs mapped onto body names (for `PairFilter::disabled`).
    pub disabled: Vec<(String, String)>,
    /// Mesh elements left out, as `link: uri (reason)`.
    pub skipped: Vec<String>,
}

/// Builds the collision bodies of `model`.
pub fn robot_collision(
    model: &RobotModel,
    mesh_vertices: &dyn Fn(&Path) -> Option<Vec<Point3<f64>>>,
) -> Result<RobotCollision, CollisionError> {
    let nb = model.bodies.len();
    let mut bodies: Vec<CollisionBody> = model
        .bodies
        .iter()
        .map(|b| CollisionBody {
            name: b.link.clone(),
            kind: BodyKind::RobotLink { parent: b.parent },
            shapes: Vec::new(),
        })
        .collect();
    let mut frames = vec![usize::MAX; nb];
    let mut skipped = Vec::new();
    for link in &model.links {
        let frame = &model.frames[link.frame];
        if model.bodies[frame.body].link == link.name {
            frames[frame.body] = link.frame;
        }
        for element in &link.collisions {
            let origin: Isometry3<f64> = frame.placement * element.origin;
            let geometry = match &element.shape {
                Shape::Box { size } => Geometry::cuboid(*size),
                Shape::Cylinder { radius, length } => Geometry::cylinder(*radius, *length),
                Shape::Capsule { radius, length } => Geometry::capsule(*radius, *length),
                Shape::Sphere { radius } => Geometry::Sphere { radius: *radius },
                Shape::Mesh { uri, path, scale } => {
                    let Some(path) = path else {
                        skipped.push(format!("{}: {uri} (file not found)", link.name));
                        continue;
                    };
                    let Some(vertices) = mesh_vertices(path) else {
                        skipped.push(format!("{}: {uri} (could not read vertices)", link.name));
                        continue;
                    };
                    let vertices = vertices
                        .iter()
                        .map(|p| Point3::new(p.x * scale[0], p.y * scale[1], p.z * scale[2]))
                        .collect();
                    Geometry::ConvexMesh { vertices }
                }
            };
            let shape = match CollisionShape::new(geometry, origin) {
                Ok(shape) => shape,
                Err(e) => {
                    skipped.push(format!("{}: {} ({e})", link.name, element.shape.kind()));
                    continue;
                }
            };
            bodies[frame.body].shapes.push(shape);
        }
    }
    if let Some(b) = frames.iter().position(|f| *f == usize::MAX) {
        return Err(CollisionError::UnknownBody {
            name: model.bodies[b].link.clone(),
            context: "robot body without a link frame",
        });
    }
    let body_of = |name: &str| model.frame_id(name).map(|f| model.frames[f].body);
    let mut disabled: Vec<(String, String)> = Vec::new();
    for (x, y) in &model.disabled_collisions {
        let (Some(bx), Some(by)) = (body_of(x), body_of(y)) else {
            skipped.push(format!(
                "disable_collisions {x}–{y} (link not in the model)"
            ));
            continue;
        };
        if bx == by {
            continue;
        }
        let pair = (model.bodies[bx].link.clone(), model.bodies[by].link.clone());
        let dup = disabled
            .iter()
            .any(|(a, b)| (*a == pair.0 && *b == pair.1) || (*a == pair.1 && *b == pair.0));
        if !dup {
            disabled.push(pair);
        }
    }
    Ok(RobotCollision {
        bodies,
        frames,
        disabled,
        skipped,
    })
}
