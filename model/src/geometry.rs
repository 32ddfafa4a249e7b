//! Link geometry as written in the URDF (`<collision>` and `<visual>`), with mesh URIs resolved.
//!
//! Kept as plain data so the collision module can build its own shapes from it. Invariant: every
//! size is finite and non-negative; a mesh whose file could not be found has `path: None` (and the
//! loader recorded a warning) so users fall back to the link's other shapes.

use nalgebra::Isometry3;
use std::path::PathBuf;

/// A geometric primitive or mesh, in the element's own frame (URDF conventions: boxes, cylinders
/// and capsules are centred on the origin; cylinders and capsules lie along z).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Full edge lengths along x, y, z.
    Box {
        size: [f64; 3],
    },
    /// Radius and full length along z.
    Cylinder {
        radius: f64,
        length: f64,
    },
    /// Radius and length of the cylindrical part along z (URDF 1.1 / urdf-rs convention).
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    /// A mesh: the URI as written, the resolved file when it exists, and the scale.
    Mesh {
        uri: String,
        path: Option<PathBuf>,
        scale: [f64; 3],
    },
}

impl Shape {
    /// A short lower-case name of the kind ("box", "cylinder", ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Capsule { .. } => "capsule",
            Shape::Sphere { .. } => "sphere",
            Shape::Mesh { .. } => "mesh",
        }
    }
}

/// One `<collision>` or `<visual>` element of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkGeometry {
    /// The element's `name` attribute, if any.
    pub name: Option<String>,
    /// Pose of the shape in the link frame (the element's `<origin>`).
    pub origin: Isometry3<f64>,
    pub shape: Shape,
}
