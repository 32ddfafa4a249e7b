//! Signed distance between two posed convex shapes, and its gradient.
//!
//! The distance is positive when the shapes are apart and minus the penetration
//! depth when they overlap. It comes from parry's `contact` query with the pair's
//! activation distance as the prediction: exact for balls, GJK when apart and EPA
//! when overlapping. Both give witness points `p_a`, `p_b` (world) and a unit
//! normal `n` from a to b with `d = nᵀ (p_b − p_a)`.
//!
//! Gradient: for a twist `(v, ω)` of a body, world-aligned at its frame origin `o`
//! (Pinocchio's LOCAL_WORLD_ALIGNED, the convention of the robot's frame
//! Jacobians), the witness point moves with `v + ω × (p − o)`; by the envelope
//! theorem `ḋ = nᵀ (ṗ_b − ṗ_a)`, so
//!
//! ```text
//! ∂d/∂ξ_b = [ n; (p_b − o_b) × n ],   ∂d/∂ξ_a = −[ n; (p_a − o_a) × n ]
//! ```
//!
//! and `∂d/∂q = (∂d/∂ξ_a)ᵀ J_a(q) + (∂d/∂ξ_b)ᵀ J_b(q)` = `nᵀ (J_{p,b} − J_{p,a})`.
//!
//! Robustness (the known NaN of OCS2's collision gradient): the normal is never
//! computed from `p_b − p_a`, so touching shapes with coincident witness points
//! keep parry's normal. If parry reports a non-finite result, or EPA fails on a deep
//! overlap, a fallback takes the axis between the shape centres (world z if they
//! coincide) and measures the separation of the shapes' support points along it;
//! that value is an upper bound of the true signed distance, with its own exact
//! gradient by the same formula. Results are therefore always finite.

use nalgebra::{Isometry3, Point3, Unit, Vector3, Vector6};
use parry3d_f64::query;

use super::CollisionShape;

/// The signed distance between two shapes with its witness points and normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedDistance {
    /// Signed distance (negative: penetration depth).
    pub distance: f64,
    /// Witness point on shape a (world).
    pub point_a: Point3<f64>,
    /// Witness point on shape b (world).
    pub point_b: Point3<f64>,
    /// Unit normal from a towards b (world): moving b along it increases `distance`.
    pub normal: Unit<Vector3<f64>>,
    /// Whether the result came from the centre-axis fallback rather than parry.
    pub fallback: bool,
}

/// The gradient of a signed distance with respect to the twists of the two bodies
/// (linear then angular, world-aligned at each body's frame origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceGradient {
    /// `∂d/∂ξ_a`.
    pub body_a: Vector6<f64>,
    /// `∂d/∂ξ_b`.
    pub body_b: Vector6<f64>,
}

impl SignedDistance {
    /// The gradient with respect to the twists of body a (frame origin at
    /// `pose_a.translation`) and body b.
    pub fn gradient(&self, pose_a: &Isometry3<f64>, pose_b: &Isometry3<f64>) -> DistanceGradient {
        let n = self.normal.into_inner();
        let ra = self.point_a.coords - pose_a.translation.vector;
        let rb = self.point_b.coords - pose_b.translation.vector;
        let ta = ra.cross(&n);
        let tb = rb.cross(&n);
        DistanceGradient {
            body_a: -Vector6::new(n.x, n.y, n.z, ta.x, ta.y, ta.z),
            body_b: Vector6::new(n.x, n.y, n.z, tb.x, tb.y, tb.z),
        }
    }
}

/// Signed distance between shape `a` on a body at `pose_a` and shape `b` on a
/// body at `pose_b`, or `None` when it certainly exceeds `max_distance` (pass
/// `f64::INFINITY` to always get a value).
pub fn signed_distance(
    a: &CollisionShape,
    pose_a: &Isometry3<f64>,
    b: &CollisionShape,
    pose_b: &Isometry3<f64>,
    max_distance: f64,
) -> Option<SignedDistance> {
    let (ca, cb) = (a.centre(pose_a), b.centre(pose_b));
    if max_distance.is_finite() && (cb - ca).norm() - a.bounding_radius() - b.bounding_radius() > max_distance {
        return None;
    }
    let pa = a.parry_pose(pose_a);
    let pb = b.parry_pose(pose_b);
    let prediction = if max_distance.is_finite() { max_distance.max(0.0) } else { f64::MAX };
    match query::contact(&pa, a.parry().as_ref(), &pb, b.parry().as_ref(), prediction) {
        Ok(Some(c)) => {
            let normal_ok = c.normal1.iter().all(|v| v.is_finite()) && (c.normal1.norm() - 1.0).abs() < 1e-6;
            let finite = c.dist.is_finite() && c.point1.iter().chain(c.point2.iter()).all(|v| v.is_finite());
            if normal_ok && finite {
                return Some(SignedDistance { distance: c.dist, point_a: c.point1, point_b: c.point2, normal: c.normal1, fallback: false });
            }
        }
        Ok(None) => {
            // Either farther than the prediction, or EPA gave up on an overlap.
            let overlapping = query::intersection_test(&pa, a.parry().as_ref(), &pb, b.parry().as_ref()).unwrap_or(true);
            if !overlapping && max_distance.is_finite() {
                return None;
            }
        }
        Err(_) => {}
    }
    let fallback = axis_separation(a, &pa, b, &pb, &(cb - ca));
    (fallback.distance <= max_distance).then_some(fallback)
}

/// Separation of the two shapes along the centre axis, from their support points.
fn axis_separation(a: &CollisionShape, pa: &Isometry3<f64>, b: &CollisionShape, pb: &Isometry3<f64>, axis: &Vector3<f64>) -> SignedDistance {
    let normal = Unit::try_new(*axis, 1e-12).unwrap_or_else(Vector3::z_axis);
    let support = |s: &CollisionShape, pose: &Isometry3<f64>, dir: &Vector3<f64>| {
        s.parry()
            .as_support_map()
            .map(|m| m.support_point(pose, dir))
            .unwrap_or_else(|| Point3::from(pose.translation.vector))
    };
    let point_a = support(a, pa, &normal.into_inner());
    let point_b = support(b, pb, &(-normal.into_inner()));
    SignedDistance { distance: normal.dot(&(point_b - point_a)), point_a, point_b, normal, fallback: true }
}
