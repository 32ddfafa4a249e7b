//! The structure of one contact-driven OCP as plain data: time grid, which contact terms are
//! active in which time phase, weights, nominal posture and the base reference.
//!
//! This is what the compiler (issue 4, item 4) hands to the planner for a mode `(s_k, a_k)`;
//! it is serialisable (serde) so it can be written out, cached and diffed.
//! It lives here for now, in the planner crate, because the compiler crate is being written
//! concurrently; it depends on nothing but `std`, so moving it is a rename.
//!
//! Invariants checked by [`OcpStructure::validate`]: `horizon = N · dt` for an integer `N ≥ 1`;
//! one contact plan per end effector of the model, whose phases tile `[0, horizon]` in order
//! with every event on the grid; stance and swing only on point contacts; object-contact phases
//! only with an object in the layout, grasps only on wrench end effectors, an establishing phase
//! right after a free one and a release right after an object contact; an object target per
//! object coordinate; finite, non-negative weights; friction coefficients `> 0`. That each
//! affordance exists and has the phase's kind is checked against the object model when the
//! solver is built.

use super::OcpError;
use super::centroidal::ObjectLoad;
use super::gait::SwingProfile;
use super::integrator::Scheme;
use super::layout::{ContactKind, Layout};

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

/// Cost weights (diagonal). Stage costs are integrated (`dt ·`), the terminal cost is not.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    /// On `h̄ = (v_com, L/m)`, towards zero.
    pub momentum: [f64; 6],
    /// Base height towards the nominal height.
    pub base_height: f64,
    /// Base roll and pitch towards zero.
    pub base_tilt: f64,
    /// Joint positions towards the nominal posture.
    pub joints: f64,
    /// Base `(x, y)` tracking of the interpolated reference.
    pub base_xy: f64,
    /// Base yaw tracking.
    pub base_yaw: f64,
    /// Terminal base `(x, y)` tracking of the target.
    pub terminal_xy: f64,
    /// Terminal yaw tracking.
    pub terminal_yaw: f64,
    /// Terminal momentum towards zero.
    pub terminal_momentum: f64,
    /// Contact forces around the weight-compensating reference.
    pub force: f64,
    /// Contact torques (wrench contacts) towards zero.
    pub torque: f64,
    /// Joint velocities towards zero.
    pub joint_velocity: f64,
    /// Object coordinates tracking the interpolated object reference.
    #[serde(default = "default_object")]
    pub object: f64,
    /// Object velocities towards the reference rate.
    #[serde(default = "default_object_velocity")]
    pub object_velocity: f64,
    /// Terminal object coordinates towards the object target.
    #[serde(default = "default_terminal_object")]
    pub terminal_object: f64,
}

fn default_object() -> f64 {
    100.0
}
fn default_object_velocity() -> f64 {
    1.0
}
fn default_terminal_object() -> f64 {
    500.0
}

impl Default for Weights {
    /// Values scaled from OCS2's ANYmal `task.info` (formulation.md §3) to a cost per second.
    fn default() -> Self {
        Weights {
            momentum: [15.0, 15.0, 30.0, 5.0, 10.0, 10.0],
            base_height: 500.0,
            base_tilt: 200.0,
            joints: 20.0,
            base_xy: 100.0,
            base_yaw: 100.0,
            terminal_xy: 500.0,
            terminal_yaw: 200.0,
            terminal_momentum: 10.0,
            force: 1e-3,
            torque: 1e-2,
            joint_velocity: 0.5,
            object: default_object(),
            object_velocity: default_object_velocity(),
            terminal_object: default_terminal_object(),
        }
    }
}

/// An SE(2) base pose `(x, y, yaw)`.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Se2 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Yaw, rad.
    pub yaw: f64,
}

/// The structure of one segment OCP.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OcpStructure {
    /// Horizon `T`, s (the paper: 1.4 s).
    pub horizon: f64,
    /// Grid step, s (`N = T / dt` intervals).
    pub dt: f64,
    /// Integration scheme per interval.
    pub scheme: Scheme,
    /// One phase list per end effector, in the model's end-effector order.
    pub contacts: Vec<Vec<Phase>>,
    /// Cost weights.
    pub weights: Weights,
    /// Nominal joint posture (regularisation target), model joint order.
    pub nominal_joints: Vec<f64>,
    /// Nominal base height above the ground, m.
    pub nominal_height: f64,
    /// The reference `r̃`: target base pose at the end of the segment. The stage reference
    /// interpolates linearly from the initial pose to it over the horizon.
    pub target: Se2,
    /// Swing-height profile.
    pub swing: SwingProfile,
    /// Gain `k` of the swing normal-velocity tracking `v_z = ż_ref + k (z_ref − p_z)`, 1/s.
    pub swing_gain: f64,
    /// Whether joint position and velocity limits of the model are imposed.
    pub joint_limits: bool,
    /// The object part of `r̃`: target object coordinates at the end of the segment (empty
    /// without an object). The stage reference interpolates from the initial coordinates.
    #[serde(default)]
    pub object_target: Vec<f64>,
}

impl OcpStructure {
    /// A structure with default weights, swing profile (gain 10 /s), RK2 and joint limits on.
    pub fn new(
        horizon: f64,
        dt: f64,
        contacts: Vec<Vec<Phase>>,
        nominal_joints: Vec<f64>,
        nominal_height: f64,
        target: Se2,
    ) -> Self {
        OcpStructure {
            horizon,
            dt,
            scheme: Scheme::Rk2,
            contacts,
            weights: Weights::default(),
            nominal_joints,
            nominal_height,
            target,
            swing: SwingProfile::default(),
            swing_gain: 10.0,
            joint_limits: true,
            object_target: Vec::new(),
        }
    }

    /// Number of intervals `N`.
    pub fn intervals(&self) -> usize {
        (self.horizon / self.dt).round() as usize
    }

    /// Time of node `k`.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.dt
    }

    /// The phase of end effector `e` at node `k` (events belong to the phase they start; the
    /// terminal node takes the last phase).
    pub fn phase(&self, e: usize, k: usize) -> &Phase {
        let t = self.time(k) + 1e-9 * self.dt;
        let ph = &self.contacts[e];
        ph.iter()
            .find(|p| t >= p.t0 && t < p.t1)
            .unwrap_or_else(|| ph.last().expect("validated: phases are non-empty"))
    }

    /// The active object contacts at node `k` (which wrenches drive the object).
    pub fn object_loads(&self, k: usize) -> Vec<ObjectLoad> {
        (0..self.contacts.len())
            .filter_map(|e| {
                let affordance = self.phase(e, k).kind.object_contact()?;
                Some(ObjectLoad { ee: e, affordance })
            })
            .collect()
    }

    /// Number of end effectors in stance at node `k`.
    pub fn n_stance(&self, k: usize) -> usize {
        (0..self.contacts.len())
            .filter(|&e| matches!(self.phase(e, k).kind, PhaseKind::Stance { .. }))
            .count()
    }

    /// Check the structure against a layout (see the module invariants).
    pub fn validate(&self, layout: &Layout) -> Result<(), OcpError> {
        let bad = |m: String| Err(OcpError::Structure(m));
        if !(self.dt.is_finite() && self.dt > 0.0 && self.horizon.is_finite() && self.horizon > 0.0)
        {
            return bad(format!(
                "horizon {} and dt {} must be finite and positive",
                self.horizon, self.dt
            ));
        }
        let n = self.horizon / self.dt;
        if (n - n.round()).abs() > 1e-6 || n.round() < 1.0 {
            return bad(format!(
                "horizon {} is not a whole number of steps dt = {}",
                self.horizon, self.dt
            ));
        }
        if self.contacts.len() != layout.n_ee() {
            return bad(format!(
                "{} contact plans for {} end effectors",
                self.contacts.len(),
                layout.n_ee()
            ));
        }
        if self.nominal_joints.len() != layout.nj {
            return bad(format!(
                "nominal_joints has {} entries for {} joints",
                self.nominal_joints.len(),
                layout.nj
            ));
        }
        let on_grid = |t: f64| {
            let s = t / self.dt;
            (s - s.round()).abs() < 1e-6
        };
        for (e, phases) in self.contacts.iter().enumerate() {
            if phases.is_empty() {
                return bad(format!("end effector {e} has no phase"));
            }
            let mut t = 0.0;
            for (i, p) in phases.iter().enumerate() {
                if (p.t0 - t).abs() > 1e-9 || p.t1 <= p.t0 {
                    return bad(format!(
                        "end effector {e}, phase {i}: [{}, {}] does not continue at {t}",
                        p.t0, p.t1
                    ));
                }
                if !on_grid(p.t0) || !on_grid(p.t1) {
                    return bad(format!(
                        "end effector {e}, phase {i}: events {} / {} are off the dt grid",
                        p.t0, p.t1
                    ));
                }
                match p.kind {
                    PhaseKind::Stance { mu, ground_height } => {
                        if layout.contacts[e] != ContactKind::Point {
                            return bad(format!(
                                "end effector {e}, phase {i}: stance needs a point contact"
                            ));
                        }
                        if !(mu.is_finite() && mu > 0.0 && ground_height.is_finite()) {
                            return bad(format!(
                                "end effector {e}, phase {i}: mu {mu} / ground {ground_height}"
                            ));
                        }
                    }
                    PhaseKind::Swing {
                        liftoff_height,
                        touchdown_height,
                        start,
                        end,
                    } => {
                        if layout.contacts[e] != ContactKind::Point {
                            return bad(format!(
                                "end effector {e}, phase {i}: swing needs a point contact"
                            ));
                        }
                        let ok = [liftoff_height, touchdown_height, start, end]
                            .iter()
                            .all(|v| v.is_finite());
                        if !ok || end <= start || start > p.t0 + 1e-9 || end < p.t1 - 1e-9 {
                            return bad(format!(
                                "end effector {e}, phase {i}: swing [{start}, {end}] must contain the phase"
                            ));
                        }
                    }
                    PhaseKind::Free => {}
                    PhaseKind::Nonprehensile { mu, establish, .. } => {
                        if layout.no == 0 {
                            return bad(format!(
                                "end effector {e}, phase {i}: an object contact needs an object"
                            ));
                        }
                        if !(mu.is_finite() && mu > 0.0) {
                            return bad(format!("end effector {e}, phase {i}: mu {mu}"));
                        }
                        let before_free = i > 0 && phases[i - 1].kind == PhaseKind::Free;
                        if establish && !before_free {
                            return bad(format!(
                                "end effector {e}, phase {i}: establishing needs a free phase before"
                            ));
                        }
                    }
                    PhaseKind::Prehensile {
                        max_force,
                        max_torque,
                        establish,
                        ..
                    } => {
                        if layout.no == 0 || layout.contacts[e] != ContactKind::Wrench {
                            return bad(format!(
                                "end effector {e}, phase {i}: a grasp needs an object and a wrench end effector"
                            ));
                        }
                        if !(max_force > 0.0 && max_torque > 0.0) {
                            return bad(format!(
                                "end effector {e}, phase {i}: wrench limits {max_force} / {max_torque} must be > 0"
                            ));
                        }
                        let before_free = i > 0 && phases[i - 1].kind == PhaseKind::Free;
                        if establish && !before_free {
                            return bad(format!(
                                "end effector {e}, phase {i}: establishing needs a free phase before"
                            ));
                        }
                    }
                    PhaseKind::Release { clearance, .. } => {
                        let after = i > 0 && phases[i - 1].kind.object_contact().is_some();
                        if !(clearance.is_finite() && clearance >= 0.0 && after) {
                            return bad(format!(
                                "end effector {e}, phase {i}: a release follows an object contact and has a clearance ≥ 0"
                            ));
                        }
                    }
                }
                t = p.t1;
            }
            if (t - self.horizon).abs() > 1e-9 {
                return bad(format!(
                    "end effector {e}: phases end at {t}, not at the horizon {}",
                    self.horizon
                ));
            }
        }
        let w = &self.weights;
        let all = w.momentum.iter().copied().chain([
            w.base_height,
            w.base_tilt,
            w.joints,
            w.base_xy,
            w.base_yaw,
            w.terminal_xy,
            w.terminal_yaw,
            w.terminal_momentum,
            w.force,
            w.torque,
            w.joint_velocity,
            w.object,
            w.object_velocity,
            w.terminal_object,
        ]);
        for v in all {
            if !(v.is_finite() && v >= 0.0) {
                return bad(format!("weight {v} must be finite and ≥ 0"));
            }
        }
        if !(w.force > 0.0 && w.torque > 0.0 && w.joint_velocity > 0.0) {
            return bad("input weights must be > 0 (the QP needs R ≻ 0)".into());
        }
        if self.object_target.len() != layout.no
            || self.object_target.iter().any(|v| !v.is_finite())
        {
            return bad(format!(
                "object_target has {} entries for {} object coordinates (all finite)",
                self.object_target.len(),
                layout.no
            ));
        }
        if !(self.swing_gain.is_finite() && self.swing_gain >= 0.0) {
            return bad(format!(
                "swing_gain {} must be finite and ≥ 0",
                self.swing_gain
            ));
        }
        Ok(())
    }
}
