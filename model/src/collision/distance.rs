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
//! Robustness (the known NaN of OCS2's collision gradient): the normal is computed
//! from `p_b − p_a` only by the polishing of pairs more than 1 µm apart, so
//! touching shapes with coincident witness points keep parry's normal. If parry
//! reports a non-finite result, or EPA fails on a deep overlap, a fallback takes
//! the axis between the shape centres (world z if they coincide) and measures the
//! separation of the shapes' support points along it; that value is a lower bound
//! of the true signed distance (it never reports more clearance than there is),
//! with its own exact gradient by the same formula. Results are always finite.

use nalgebra::{Isometry3, Point3, Unit, Vector3, Vector6};
use parry3d_f64::query;
use parry3d_f64::shape::Shape;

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
///
/// # Panics
/// If a pose is not finite (parry's GJK cannot run on NaN);
/// [`super::CollisionModel::evaluate`] checks poses and returns an error instead.
pub fn signed_distance(
    a: &CollisionShape,
    pose_a: &Isometry3<f64>,
    b: &CollisionShape,
    pose_b: &Isometry3<f64>,
    max_distance: f64,
) -> Option<SignedDistance> {
    assert!(
        pose_is_finite(pose_a) && pose_is_finite(pose_b),
        "signed_distance: poses must be finite, got {pose_a:?} and {pose_b:?}"
    );
    let (ca, cb) = (a.centre(pose_a), b.centre(pose_b));
    if max_distance.is_finite()
        && (cb - ca).norm() - a.bounding_radius() - b.bounding_radius() > max_distance
    {
        return None;
    }
    let pa = a.parry_pose(pose_a);
    let pb = b.parry_pose(pose_b);
    if a.core().is_some() || b.core().is_some() {
        match core_distance(a, &pa, b, &pb, max_distance) {
            CoreResult::Found(d) => return Some(d),
            CoreResult::Far => return None,
            CoreResult::CoresOverlap => {}
        }
    }
    let prediction = prediction_for(max_distance, 0.0);
    match query::contact(&pa, a.parry().as_ref(), &pb, b.parry().as_ref(), prediction) {
        Ok(Some(mut c)) => {
            if a.is_curved() || b.is_curved() {
                polish(&pa, a.parry().as_ref(), &pb, b.parry().as_ref(), &mut c);
            }
            if let Some(d) = accept(&c, 0.0, 0.0) {
                return Some(d);
            }
        }
        Ok(None) => {
            // Either farther than the prediction, or EPA gave up on an overlap.
            let overlapping =
                query::intersection_test(&pa, a.parry().as_ref(), &pb, b.parry().as_ref())
                    .unwrap_or(true);
            if !overlapping && max_distance.is_finite() {
                return None;
            }
        }
        Err(_) => {}
    }
    let fallback = axis_separation(a, &pa, b, &pb, &(cb - ca));
    (fallback.distance <= max_distance).then_some(fallback)
}

/// Whether every component of a pose is finite.
pub(super) fn pose_is_finite(pose: &Isometry3<f64>) -> bool {
    pose.translation
        .vector
        .iter()
        .chain(pose.rotation.coords.iter())
        .all(|v| v.is_finite())
}

/// Below this core distance (metres) the normal between two rounded shapes' cores
/// is ill-conditioned, so the query runs on the full shapes (then overlapping by
/// about the sum of the radii, where EPA is well-posed).
const CORE_GAP: f64 = 1e-6;

enum CoreResult {
    Found(SignedDistance),
    Far,
    CoresOverlap,
}

/// The distance between the cores of rounded shapes, minus their radii.
fn core_distance(
    a: &CollisionShape,
    pa: &Isometry3<f64>,
    b: &CollisionShape,
    pb: &Isometry3<f64>,
    max_distance: f64,
) -> CoreResult {
    let (core_a, ra) = a.core().unwrap_or((a.parry(), 0.0));
    let (core_b, rb) = b.core().unwrap_or((b.parry(), 0.0));
    let prediction = prediction_for(max_distance, ra + rb);
    match query::contact(pa, core_a.as_ref(), pb, core_b.as_ref(), prediction) {
        Ok(Some(mut c)) if c.dist > CORE_GAP => {
            if a.is_curved() || b.is_curved() {
                polish(pa, core_a.as_ref(), pb, core_b.as_ref(), &mut c);
            }
            accept(&c, ra, rb).map_or(CoreResult::CoresOverlap, CoreResult::Found)
        }
        Ok(None) if max_distance.is_finite() => {
            let overlapping =
                query::intersection_test(pa, core_a.as_ref(), pb, core_b.as_ref()).unwrap_or(true);
            if overlapping {
                CoreResult::CoresOverlap
            } else {
                CoreResult::Far
            }
        }
        _ => CoreResult::CoresOverlap,
    }
}

/// Separated results closer than this (metres) are not polished: the direction
/// between nearly coincident points is ill-conditioned.
const POLISH_MIN_DISTANCE: f64 = 1e-6;

/// The polishing stops when an iteration shortens the distance by less than this
/// (metres): the remaining error is then a small multiple of it.
const POLISH_TOLERANCE: f64 = 1e-12;

/// Iteration cap of the polishing; each iteration is two exact projections.
const POLISH_ITERATIONS: usize = 32;

/// Refines a separated GJK result on a curved shape by alternating exact point
/// projections (von Neumann): the distance between the iterates never increases
/// and converges to the true distance, with both points on the surfaces. GJK on
/// a cylinder stops with witness points up to ~1e-5 m inside the true surface;
/// the projections bring the distance to ~1e-10 m. They converge linearly with a
/// rate of about d / (d + curvature radius), so the normal of a far pair is less
/// polished (~1e-6 at d = 0.3 m against a 0.2 m rim) than its distance.
fn polish(
    pa: &Isometry3<f64>,
    a: &dyn Shape,
    pb: &Isometry3<f64>,
    b: &dyn Shape,
    c: &mut query::Contact,
) {
    if c.dist.is_nan() || c.dist <= POLISH_MIN_DISTANCE {
        return;
    }
    let mut p1 = c.point1;
    let mut p2 = b.project_point(pb, &p1, true).point;
    let mut best = (p2 - p1).norm();
    for _ in 0..POLISH_ITERATIONS {
        let q1 = a.project_point(pa, &p2, true).point;
        let q2 = b.project_point(pb, &q1, true).point;
        let d = (q2 - q1).norm();
        if d.is_nan() || d >= best {
            break;
        }
        let converged = best - d <= POLISH_TOLERANCE;
        (p1, p2, best) = (q1, q2, d);
        if converged {
            break;
        }
    }
    if best <= POLISH_MIN_DISTANCE || !best.is_finite() {
        return;
    }
    if let Some(n) = Unit::try_new(p2 - p1, 0.0) {
        c.point1 = p1;
        c.point2 = p2;
        c.normal1 = n;
        c.normal2 = -n;
        c.dist = best;
    }
}

fn prediction_for(max_distance: f64, dilation: f64) -> f64 {
    if max_distance.is_finite() {
        max_distance.max(0.0) + dilation
    } else {
        f64::MAX
    }
}

/// A parry contact between (cores of) shapes as a signed distance, with the cores
/// dilated by `ra` and `rb`; `None` if parry's output is not finite.
fn accept(c: &query::Contact, ra: f64, rb: f64) -> Option<SignedDistance> {
    let normal_ok =
        c.normal1.iter().all(|v| v.is_finite()) && (c.normal1.norm() - 1.0).abs() < 1e-6;
    let finite = c.dist.is_finite()
        && c.point1
            .iter()
            .chain(c.point2.iter())
            .all(|v| v.is_finite());
    if !(normal_ok && finite) {
        return None;
    }
    let n = c.normal1.into_inner();
    Some(SignedDistance {
        distance: c.dist - ra - rb,
        point_a: c.point1 + ra * n,
        point_b: c.point2 - rb * n,
        normal: c.normal1,
        fallback: false,
    })
}

/// Separation of the two shapes along the centre axis, from their support points.
fn axis_separation(
    a: &CollisionShape,
    pa: &Isometry3<f64>,
    b: &CollisionShape,
    pb: &Isometry3<f64>,
    axis: &Vector3<f64>,
) -> SignedDistance {
    let normal = Unit::try_new(*axis, 1e-12).unwrap_or_else(Vector3::z_axis);
    let support = |s: &CollisionShape, pose: &Isometry3<f64>, dir: &Vector3<f64>| {
        s.parry()
            .as_support_map()
            .map(|m| m.support_point(pose, dir))
            .unwrap_or_else(|| Point3::from(pose.translation.vector))
    };
    let point_a = support(a, pa, &normal.into_inner());
    let point_b = support(b, pb, &(-normal.into_inner()));
    SignedDistance {
        distance: normal.dot(&(point_b - point_a)),
        point_a,
        point_b,
        normal,
        fallback: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Geometry;

    fn shape(g: Geometry) -> CollisionShape {
        CollisionShape::new(g, Isometry3::identity()).unwrap()
    }

    #[test]
    fn axis_fallback_is_finite_for_coincident_centres() {
        let (a, b) = (
            shape(Geometry::Sphere { radius: 0.3 }),
            shape(Geometry::cuboid([0.2, 0.4, 0.6])),
        );
        let pose = Isometry3::identity();
        let d = axis_separation(
            &a,
            &a.parry_pose(&pose),
            &b,
            &b.parry_pose(&pose),
            &Vector3::zeros(),
        );
        // Centres coincide: world z; overlap along z is 0.3 + 0.3.
        assert!(d.fallback && (d.normal.into_inner() - Vector3::z()).norm() == 0.0);
        assert!((d.distance + 0.6).abs() < 1e-12, "{d:?}");
        let g = d.gradient(&pose, &pose);
        assert!(
            g.body_a
                .iter()
                .chain(g.body_b.iter())
                .all(|v| v.is_finite())
        );
    }

    #[test]
    fn axis_fallback_bounds_the_true_distance_from_below() {
        // Along any axis the support-point separation is at most the signed distance.
        let (a, b) = (
            shape(Geometry::capsule(0.1, 0.5)),
            shape(Geometry::cuboid([0.3, 0.3, 0.3])),
        );
        let pa = Isometry3::translation(0.1, 0.2, 0.0);
        let pb = Isometry3::rotation(Vector3::new(0.3, 0.2, 0.1))
            * Isometry3::translation(0.35, 0.1, 0.05);
        let exact = signed_distance(&a, &pa, &b, &pb, f64::INFINITY).unwrap();
        for axis in [
            Vector3::x(),
            Vector3::new(1.0, 1.0, 0.0),
            pb.translation.vector - pa.translation.vector,
        ] {
            let f = axis_separation(&a, &a.parry_pose(&pa), &b, &b.parry_pose(&pb), &axis);
            assert!(
                f.distance <= exact.distance + 1e-12,
                "{} > {}",
                f.distance,
                exact.distance
            );
        }
    }
}
