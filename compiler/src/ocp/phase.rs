//! What one end effector does in one time phase of a segment: the contact-driven terms of the
//! paper's OCP (stance, swing, free, closed nonprehensile and prehensile contacts, and the
//! establishing and breaking switches), and which object dynamics an active contact drives.
//!
//! Plain data (serde). Invariant (checked by [`OcpStructure::validate`](super::OcpStructure::validate)):
//! an establishing contact phase follows a [`PhaseKind::Free`] phase, a [`PhaseKind::Release`]
//! follows an object-contact phase.

/// What an end effector does during a phase.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum PhaseKind {
    /// On flat ground at `ground_height` (normal +z): zero velocity, force in the friction
    /// cone `‖f_t‖ ≤ μ f_n`.
    Stance {
        /// Ground height under the foot, m.
        ground_height: f64,
        /// Friction coefficient.
        mu: f64,
    },
    /// In the air: zero force, normal velocity tracking the swing-height profile of the whole
    /// swing `[start, end]` (which may extend beyond the horizon).
    Swing {
        /// Ground height at liftoff.
        liftoff_height: f64,
        /// Ground height at touchdown.
        touchdown_height: f64,
        /// Liftoff time of the whole swing.
        start: f64,
        /// Touchdown time of the whole swing.
        end: f64,
    },
    /// No contact and no motion constraint (an arm moving freely): zero wrench.
    Free,
    /// A closed nonprehensile contact on affordance `affordance` of the object (a point or a
    /// surface): sticking (the end effector keeps its place in the affordance frame), force
    /// in the exact friction cone about the affordance's outward normal (so unilateral), zero
    /// torque; on a surface the contact point stays inside the rectangle. The end effector's
    /// wrench drives the object's dynamics (reaction `−w`).
    ///
    /// `establish = true` makes this phase the second half of an establishing action: at its
    /// first node the end effector must be on the affordance (`p_e = a_c(q_o)` for a point,
    /// on the plane and inside the rectangle for a surface); the phase before it is `Free`.
    /// Breaking a contact is this phase followed by [`PhaseKind::Release`].
    Nonprehensile {
        /// Affordance index in the object model.
        affordance: usize,
        /// Friction coefficient.
        mu: f64,
        /// Whether the contact is made at this phase's start (see above).
        #[serde(default)]
        establish: bool,
    },
    /// A closed prehensile contact (grasp) of a wrench end effector on a prehensile affordance:
    /// zero relative twist — the position held in the affordance frame over each interval
    /// (as [`PhaseKind::Nonprehensile`]) and zero relative angular velocity — and each wrench
    /// component within `±max_force` / `±max_torque`. `establish` as for nonprehensile
    /// contacts, with the gripper frame also aligned with the grasp frame at the switch.
    Prehensile {
        /// Affordance index in the object model.
        affordance: usize,
        /// Bound on each force component, N.
        max_force: f64,
        /// Bound on each torque component, N·m.
        max_torque: f64,
        /// Whether the grasp is made at this phase's start.
        #[serde(default)]
        establish: bool,
    },
    /// After breaking the contact with `affordance`: zero wrench, free motion, and at the
    /// phase's last node the end effector at least `clearance` off the affordance plane.
    Release {
        /// Affordance index in the object model.
        affordance: usize,
        /// Distance along the outward normal at the end of the phase, m.
        clearance: f64,
    },
}

impl PhaseKind {
    /// The affordance this phase's end effector presses on, if it drives the object.
    pub fn object_contact(&self) -> Option<usize> {
        match *self {
            PhaseKind::Nonprehensile { affordance, .. } => Some(affordance),
            PhaseKind::Prehensile { affordance, .. } => Some(affordance),
            _ => None,
        }
    }
}

/// One phase `[t0, t1)` of an end effector.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Phase {
    /// Start, s (segment time, 0 at the segment start).
    pub t0: f64,
    /// End, s.
    pub t1: f64,
    /// What the end effector does.
    pub kind: PhaseKind,
}

/// An active object contact of a mode: end effector `ee` presses on (or holds) affordance
/// `affordance` of the carried object, so their wrenches couple the two dynamics (the object
/// gets the reaction `−w_e`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ObjectLoad {
    /// End-effector index (input order).
    pub ee: usize,
    /// Affordance index in the object model.
    pub affordance: usize,
}
