//! Collision shapes: convex primitives and convex meshes posed in a link frame.
//!
//! Axis conventions follow URDF (and the task language), not parry: cylinders and
//! capsules are aligned with their local **z** axis. parry's cylinder is aligned
//! with y, so each shape keeps the fixed offset from its own frame to parry's
//! (`parry_offset`), applied once per query.
//!
//! Only convex shapes are admitted: every query then runs GJK/EPA (or parry's exact
//! ball routines), which give a unique witness-point pair and a normal, which the
//! gradient needs. A mesh is replaced by the convex hull of its vertices; the
//! vertices are given by the caller (the URDF loader reads mesh files).
//!
//! Rounded shapes: a capsule is also kept as its core segment and radius. GJK on
//! two polytopes (segments, boxes, hulls) terminates with the exact answer, while
//! on curved shapes it stops at a relative gap of about 5e-8; so queries on
//! capsules run on the core and subtract the radius (see [`super::distance`]).
//! Spheres use parry's exact ball routines. Cylinders are curved: separated
//! results are polished by exact projections, overlaps keep EPA's accuracy.
//!
//! Invariant: dimensions are finite and positive and a mesh hull is
//! three-dimensional (checked by [`CollisionShape::new`]).

use std::f64::consts::FRAC_PI_2;
use std::fmt;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;

use super::CollisionError;

/// The geometry of a shape in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A sphere centred at the origin.
    Sphere {
        /// Radius (> 0).
        radius: f64,
    },
    /// A box centred at the origin, axis-aligned in its frame.
    Box {
        /// Half side lengths along x, y, z (> 0).
        half_extents: Vector3<f64>,
    },
    /// A cylinder centred at the origin with its axis along z.
    Cylinder {
        /// Radius (> 0).
        radius: f64,
        /// Half the length along z (> 0).
        half_length: f64,
    },
    /// A capsule: the segment from `(0, 0, −half_length)` to `(0, 0, half_length)`
    /// dilated by `radius`.
    Capsule {
        /// Radius (> 0).
        radius: f64,
        /// Half the length of the core segment (≥ 0; 0 gives a sphere).
        half_length: f64,
    },
    /// The convex hull of a vertex set (e.g. a mesh file's vertices, already scaled).
    ConvexMesh {
        /// Vertices in the shape frame (at least 4, not coplanar).
        vertices: Vec<Point3<f64>>,
    },
}

impl Geometry {
    /// A box from its full side lengths (URDF `<box size>`).
    pub fn cuboid(size: [f64; 3]) -> Self {
        Self::Box {
            half_extents: Vector3::new(size[0], size[1], size[2]) * 0.5,
        }
    }

    /// A cylinder from its radius and full length (URDF `<cylinder>`).
    pub fn cylinder(radius: f64, length: f64) -> Self {
        Self::Cylinder {
            radius,
            half_length: 0.5 * length,
        }
    }

    /// A capsule from its radius and full core length (URDF-style `<capsule>`).
    pub fn capsule(radius: f64, length: f64) -> Self {
        Self::Capsule {
            radius,
            half_length: 0.5 * length,
        }
    }

    fn kind_name(&self) -> &'static str {
        match self {
            Self::Sphere { .. } => "sphere",
            Self::Box { .. } => "box",
            Self::Cylinder { .. } => "cylinder",
            Self::Capsule { .. } => "capsule",
            Self::ConvexMesh { .. } => "convex mesh",
        }
    }
}

/// A geometry posed in a link (or object, or environment body) frame, with its
/// parry counterpart built once.
#[derive(Clone)]
pub struct CollisionShape {
    geometry: Geometry,
    origin: Isometry3<f64>,
    parry: SharedShape,
    /// The shape minus its rounding: a capsule's segment (or the capsule itself when
    /// it has no segment); `None` for shapes without rounding.
    core: Option<SharedShape>,
    /// The rounding radius that dilates `core` back to `parry` (0 without a core).
    dilation: f64,
    /// `origin · (shape frame → parry frame)`.
    parry_origin: Isometry3<f64>,
    /// Radius of a sphere about `origin`'s translation that contains the shape.
    bounding_radius: f64,
    /// Curved without being a dilated core (a cylinder): GJK is inexact on it, so
    /// separated results are polished by exact projections.
    curved: bool,
}

impl fmt::Debug for CollisionShape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CollisionShape")
            .field("geometry", &self.geometry)
            .field("origin", &self.origin)
            .finish()
    }
}

impl CollisionShape {
    /// Checks the geometry and builds the shape at `origin` in its body frame.
    pub fn new(geometry: Geometry, origin: Isometry3<f64>) -> Result<Self, CollisionError> {
        let bad = |reason: String| {
            Err(CollisionError::InvalidShape {
                shape: geometry.kind_name(),
                reason,
            })
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let origin_finite = origin
            .translation
            .vector
            .iter()
            .chain(origin.rotation.coords.iter())
            .all(|v| v.is_finite());
        if !origin_finite {
            return bad("origin must be finite".into());
        }
        let identity = Isometry3::identity();
        let mut core = None;
        let (parry, offset, bounding_radius) = match &geometry {
            Geometry::Sphere { radius } => {
                if !positive(*radius) {
                    return bad(format!("radius must be finite and > 0, got {radius}"));
                }
                (SharedShape::ball(*radius), identity, *radius)
            }
            Geometry::Box { half_extents: h } => {
                if !h.iter().all(|x| positive(*x)) {
                    return bad(format!("half extents must be finite and > 0, got {h:?}"));
                }
                (SharedShape::cuboid(h.x, h.y, h.z), identity, h.norm())
            }
            Geometry::Cylinder {
                radius,
                half_length,
            } => {
                if !positive(*radius) || !positive(*half_length) {
                    return bad(format!(
                        "radius and half length must be finite and > 0, got {radius}, {half_length}"
                    ));
                }
                // parry's cylinder axis is y; rotating by +90° about x maps y onto z.
                let to_parry = Isometry3::from_parts(
                    Default::default(),
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
                );
                (
                    SharedShape::cylinder(*half_length, *radius),
                    to_parry,
                    radius.hypot(*half_length),
                )
            }
            Geometry::Capsule {
                radius,
                half_length,
            } => {
                let length_ok = half_length.is_finite() && *half_length >= 0.0;
                if !positive(*radius) || !length_ok {
                    return bad(format!(
                        "radius must be > 0 and half length >= 0 (finite), got {radius}, {half_length}"
                    ));
                }
                let full = if *half_length > 0.0 {
                    let tip = Point3::new(0.0, 0.0, *half_length);
                    core = Some((SharedShape::segment(-tip, tip), *radius));
                    SharedShape::capsule_z(*half_length, *radius)
                } else {
                    SharedShape::ball(*radius)
                };
                (full, identity, radius + half_length)
            }
            Geometry::ConvexMesh { vertices } => {
                if vertices.len() < 4 {
                    return bad(format!("needs at least 4 vertices, got {}", vertices.len()));
                }
                if !vertices.iter().all(|p| p.iter().all(|v| v.is_finite())) {
                    return bad("vertices must be finite".into());
                }
                if !spans_three_dimensions(vertices) {
                    return bad(
                        "the vertices' convex hull is degenerate (coplanar or collinear points)"
                            .into(),
                    );
                }
                let Some(hull) = SharedShape::convex_hull(vertices) else {
                    return bad(
                        "the vertices' convex hull is degenerate (coplanar or collinear points)"
                            .into(),
                    );
                };
                let r = vertices.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
                (hull, identity, r)
            }
        };
        let (core, dilation) = core.map_or((None, 0.0), |(c, r)| (Some(c), r));
        let curved = matches!(geometry, Geometry::Cylinder { .. });
        Ok(Self {
            curved,
            parry_origin: origin * offset,
            geometry,
            origin,
            parry,
            core,
            dilation,
            bounding_radius,
        })
    }

    /// The geometry in the shape frame.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// The shape frame in its body frame.
    pub fn origin(&self) -> &Isometry3<f64> {
        &self.origin
    }

    /// Radius of a sphere centred at the shape frame's origin that contains it.
    pub fn bounding_radius(&self) -> f64 {
        self.bounding_radius
    }

    pub(super) fn parry(&self) -> &SharedShape {
        &self.parry
    }

    /// The core shape and its rounding radius, for shapes that are a dilated core.
    pub(super) fn core(&self) -> Option<(&SharedShape, f64)> {
        self.core.as_ref().map(|c| (c, self.dilation))
    }

    /// Whether separated results need polishing (see the `curved` field).
    pub(super) fn is_curved(&self) -> bool {
        self.curved
    }

    /// The pose parry needs for this shape when its body is at `body_pose`.
    pub(super) fn parry_pose(&self, body_pose: &Isometry3<f64>) -> Isometry3<f64> {
        body_pose * self.parry_origin
    }

    /// World centre of the shape frame when its body is at `body_pose`.
    pub(super) fn centre(&self, body_pose: &Isometry3<f64>) -> Point3<f64> {
        body_pose * Point3::from(self.origin.translation.vector)
    }
}

/// Whether the points span three dimensions (their hull has a volume), judged by
/// the singular values of the centred point cloud relative to its extent.
fn spans_three_dimensions(points: &[Point3<f64>]) -> bool {
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold(Vector3::zeros(), |acc, p| acc + p.coords)
        / n;
    let mut scatter = nalgebra::Matrix3::zeros();
    for p in points {
        let d = p.coords - mean;
        scatter += d * d.transpose();
    }
    let sv = scatter.symmetric_eigenvalues();
    let (lo, hi) = (sv.min(), sv.max());
    hi > 0.0 && lo > 1e-12 * hi
}
