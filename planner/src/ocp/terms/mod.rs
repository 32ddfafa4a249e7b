//! Constraint terms of the OCP, one module per kind. Each term writes its value `g(x, u)` and,
//! when asked, its Jacobians `∂g/∂x`, `∂g/∂u` into caller-provided rows; the SQP linearises
//! `g + Gx δx + Gu δu = 0` (equalities) or passes the map into a cone.
//!
//! Invariant: terms read the model only through a [`NodeEval`](super::NodeEval) evaluated at
//! the same `(x, u)`, so one model evaluation per node serves every term.

pub mod collision;
pub mod friction_cone;
pub mod grasp;
pub mod joint_limits;
pub mod object_contact;
pub mod stance;
pub mod swing;
pub mod workspace;

use nalgebra::DMatrixViewMut;

/// Jacobian output rows of a term: `(∂g/∂x, ∂g/∂u)`.
pub type JacobianRows<'a> = (DMatrixViewMut<'a, f64>, DMatrixViewMut<'a, f64>);

/// The constraint kinds, for reporting violations per kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TermKind {
    /// Multiple-shooting defects `F(x_k, u_k) − x_{k+1}`.
    Dynamics,
    /// Stance foot world velocity.
    StanceVelocity,
    /// Friction cone of stance forces.
    FrictionCone,
    /// Zero wrench of swinging or free end effectors.
    ZeroWrench,
    /// Swing-height velocity tracking.
    SwingHeight,
    /// Touchdown: a swing foot lands exactly at the ground height.
    Touchdown,
    /// Joint position limits.
    JointPosition,
    /// Joint velocity limits.
    JointVelocity,
    /// Sticking of an end effector on an object affordance.
    ContactSticking,
    /// Friction cone of an object contact force (affordance normal frame).
    ContactCone,
    /// Being on the affordance when a contact is established.
    ContactEstablish,
    /// Arriving at rest on the affordance: over the last interval before a contact is
    /// established, the end effector moves with the affordance (no impact at the switch).
    ContactArrival,
    /// Contact point inside a surface affordance's rectangle.
    SurfaceBounds,
    /// Clearance off the affordance after breaking a contact.
    ReleaseClearance,
    /// Object coordinate range limits.
    ObjectRange,
    /// Workspace limits on the base position.
    Workspace,
    /// Relative rotation of a grasp over each interval.
    GraspRotation,
    /// Gripper–grasp-frame alignment when a grasp is established.
    GraspOrientation,
    /// Wrench component limits of a grasp.
    WrenchLimits,
    /// Collision avoidance `d − margin ≥ 0`.
    Collision,
}

impl TermKind {
    /// Every kind, in reporting order.
    pub const ALL: [TermKind; 20] = [
        TermKind::Dynamics,
        TermKind::StanceVelocity,
        TermKind::FrictionCone,
        TermKind::ZeroWrench,
        TermKind::SwingHeight,
        TermKind::Touchdown,
        TermKind::JointPosition,
        TermKind::JointVelocity,
        TermKind::ContactSticking,
        TermKind::ContactCone,
        TermKind::ContactEstablish,
        TermKind::ContactArrival,
        TermKind::SurfaceBounds,
        TermKind::ReleaseClearance,
        TermKind::ObjectRange,
        TermKind::Workspace,
        TermKind::GraspRotation,
        TermKind::GraspOrientation,
        TermKind::WrenchLimits,
        TermKind::Collision,
    ];

    /// A short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            TermKind::Dynamics => "dynamics",
            TermKind::StanceVelocity => "stance_velocity",
            TermKind::FrictionCone => "friction_cone",
            TermKind::ZeroWrench => "zero_wrench",
            TermKind::SwingHeight => "swing_height",
            TermKind::Touchdown => "touchdown",
            TermKind::JointPosition => "joint_position",
            TermKind::JointVelocity => "joint_velocity",
            TermKind::ContactSticking => "contact_sticking",
            TermKind::ContactCone => "contact_cone",
            TermKind::ContactEstablish => "contact_establish",
            TermKind::ContactArrival => "contact_arrival",
            TermKind::SurfaceBounds => "surface_bounds",
            TermKind::ReleaseClearance => "release_clearance",
            TermKind::ObjectRange => "object_range",
            TermKind::Workspace => "workspace",
            TermKind::GraspRotation => "grasp_rotation",
            TermKind::GraspOrientation => "grasp_orientation",
            TermKind::WrenchLimits => "wrench_limits",
            TermKind::Collision => "collision",
        }
    }
}
