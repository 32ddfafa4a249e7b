//! One-degree-of-freedom articulated objects: doors, dishwasher doors, valves,
//! drawers, sliding doors.
//!
//! The moving part turns about (revolute) or slides along (prismatic) a fixed axis.
//! Its generalised passive force is the door-hinge model of Drake
//! (`multibody/tree/door_hinge.h`) plus gravity on the moving part:
//!
//! ```text
//! τ = −k (θ − θ₀) − b θ̇ − f(θ̇) + J_comᵀ (m g),   f(θ̇) = τ_d s + τ_s 2 s (1 − s²),  s = tanh(θ̇/ε)
//! ```
//!
//! (spring recoil, viscous damping, smooth Coulomb + stiction; see
//! [`super::SmoothFriction`]). Drake's dishwasher values are k = 1.5 N·m/rad,
//! θ₀ = −1.5 rad, τ_d = 3 N·m, τ_s = 2 N·m, b = 1 N·m·s/rad, ε = 1e-3 rad/s; use
//! ε ≈ 0.05–0.1 in an SQP. A valve is the same without spring or gravity load.
//!
//! Frames: `joint_frame` is the world pose of the joint frame; its origin lies on the
//! axis (the anchor). At θ = 0 the body frame coincides with it; at θ the body
//! frame is `joint_frame · Rot(axis, θ)` (or `· Trans(axis θ)` for prismatic).
//!
//! `range` is carried for the planner's joint-limit constraint; the dynamics here
//! do not enforce it.

use nalgebra::{Isometry3, Matrix3, Point3, Unit, Vector3};

use super::{ObjectError, SmoothFriction};

/// Standard gravity (m/s²) used by the default constructors.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Revolute or prismatic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the axis; coordinate in radians, inertia in kg·m².
    Revolute,
    /// Translation along the axis; coordinate in metres, inertia is the mass in kg.
    Prismatic,
}

/// A linear spring pulling the joint towards its rest position (recoil).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    /// Stiffness k ≥ 0 (N·m/rad or N/m).
    pub stiffness: f64,
    /// Rest position θ₀.
    pub rest: f64,
}

/// Mass and centre of mass of the moving part, for the gravity torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GravityLoad {
    /// Mass of the moving part (kg, ≥ 0).
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: Point3<f64>,
}

/// Parameters of a one-DoF articulated object. Build with [`Self::revolute`] or
/// [`Self::prismatic`] and adjust the public fields; validated by
/// [`super::ObjectModel::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct ArticulatedJoint {
    /// Revolute or prismatic.
    pub joint_type: JointType,
    /// World pose of the joint frame (origin on the axis, = body frame at θ = 0).
    pub joint_frame: Isometry3<f64>,
    /// Joint axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Joint range `[lower, upper]` for the planner, if limited. Default none.
    pub range: Option<[f64; 2]>,
    /// Inertia about the axis (revolute) or moving mass (prismatic), > 0.
    pub inertia: f64,
    /// Viscous damping b ≥ 0. Default 0.
    pub damping: f64,
    /// Smooth Coulomb + stiction friction. Default none, ε = 0.05.
    pub friction: SmoothFriction,
    /// Recoil spring. Default none.
    pub spring: Option<Spring>,
    /// Gravity acting on the moving part. Default none (e.g. a vertical-axis door).
    pub gravity_load: Option<GravityLoad>,
    /// Gravity vector in world axes. Default (0, 0, −9.81).
    pub gravity: Vector3<f64>,
}

impl ArticulatedJoint {
    /// A revolute joint with the given inertia about the axis and no passive forces.
    pub fn revolute(joint_frame: Isometry3<f64>, axis: Unit<Vector3<f64>>, inertia: f64) -> Self {
        Self::new(JointType::Revolute, joint_frame, axis, inertia)
    }

    /// A joint given the task language's way: a world point on the axis and a world
    /// axis. The joint frame is then world-aligned at `anchor`, so a point that is
    /// at world position `p` when the coordinate is 0 has body coordinates
    /// `p − anchor`.
    pub fn about_world_axis(
        joint_type: JointType,
        anchor: Point3<f64>,
        axis: Unit<Vector3<f64>>,
        inertia: f64,
    ) -> Self {
        Self::new(
            joint_type,
            Isometry3::translation(anchor.x, anchor.y, anchor.z),
            axis,
            inertia,
        )
    }

    /// A prismatic joint with the given moving mass and no passive forces.
    pub fn prismatic(joint_frame: Isometry3<f64>, axis: Unit<Vector3<f64>>, mass: f64) -> Self {
        Self::new(JointType::Prismatic, joint_frame, axis, mass)
    }

    fn new(
        joint_type: JointType,
        joint_frame: Isometry3<f64>,
        axis: Unit<Vector3<f64>>,
        inertia: f64,
    ) -> Self {
        Self {
            joint_type,
            joint_frame,
            axis,
            range: None,
            inertia,
            damping: 0.0,
            friction: SmoothFriction {
                kinetic: 0.0,
                stiction: 0.0,
                epsilon: 0.05,
            },
            spring: None,
            gravity_load: None,
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        }
    }

    /// Moment of inertia about an axis through the joint origin, from a rigid body's
    /// mass, centre of mass and rotational inertia about its CoM (all in the body
    /// frame): `aᵀ I_c a + m ‖c − (c·a) a‖²` (parallel-axis theorem).
    pub fn inertia_about_axis(
        mass: f64,
        com: &Point3<f64>,
        inertia_at_com: &Matrix3<f64>,
        axis: &Unit<Vector3<f64>>,
    ) -> f64 {
        let a = axis.into_inner();
        let perp = com.coords - com.coords.dot(&a) * a;
        a.dot(&(inertia_at_com * a)) + mass * perp.norm_squared()
    }

    /// Joint-space passive force `−k(θ−θ₀) − bθ̇ − f(θ̇)` (without gravity) and its
    /// derivatives with respect to θ and θ̇.
    pub(super) fn joint_passive(&self, theta: f64, theta_dot: f64) -> (f64, f64, f64) {
        let (fric, dfric) = self.friction.scalar(theta_dot);
        let (k, rest) = self.spring.map_or((0.0, 0.0), |s| (s.stiffness, s.rest));
        let tau = -k * (theta - rest) - self.damping * theta_dot - fric;
        (tau, -k, -self.damping - dfric)
    }

    pub(super) fn validate(&self, object: &str) -> Result<(), ObjectError> {
        let bad = |field: &str, reason: &str| Err(ObjectError::invalid(object, field, reason));
        let frame_finite = self
            .joint_frame
            .translation
            .vector
            .iter()
            .chain(self.joint_frame.rotation.coords.iter())
            .all(|v| v.is_finite());
        if !frame_finite {
            return bad("joint_frame", "must be finite");
        }
        if !self.axis.iter().all(|v| v.is_finite()) || (self.axis.norm() - 1.0).abs() > 1e-9 {
            return bad("axis", "must be a finite unit vector");
        }
        if !(self.inertia.is_finite() && self.inertia > 0.0) {
            return bad("inertia", "must be finite and > 0");
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return bad("damping", "must be finite and >= 0");
        }
        validate_friction(object, &self.friction)?;
        if let Some([lo, hi]) = self.range
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return bad("range", "must be finite with lower < upper");
        }
        if let Some(s) = self.spring {
            if !(s.stiffness.is_finite() && s.stiffness >= 0.0) {
                return bad("spring.stiffness", "must be finite and >= 0");
            }
            if !s.rest.is_finite() {
                return bad("spring.rest", "must be finite");
            }
        }
        if let Some(g) = self.gravity_load {
            if !(g.mass.is_finite() && g.mass >= 0.0) {
                return bad("gravity_load.mass", "must be finite and >= 0");
            }
            if !g.com.iter().all(|v| v.is_finite()) {
                return bad("gravity_load.com", "must be finite");
            }
        }
        if !self.gravity.iter().all(|v| v.is_finite()) {
            return bad("gravity", "must be finite");
        }
        Ok(())
    }
}

/// Checks `ε > 0` and non-negative, finite magnitudes.
pub(super) fn validate_friction(object: &str, f: &SmoothFriction) -> Result<(), ObjectError> {
    let bad = |field: &str, reason: &str| Err(ObjectError::invalid(object, field, reason));
    if !(f.kinetic.is_finite() && f.kinetic >= 0.0) {
        return bad("friction.kinetic", "must be finite and >= 0");
    }
    if !(f.stiction.is_finite() && f.stiction >= 0.0) {
        return bad("friction.stiction", "must be finite and >= 0");
    }
    if !(f.epsilon.is_finite() && f.epsilon > 0.0) {
        return bad("friction.epsilon", "must be finite and > 0");
    }
    Ok(())
}
