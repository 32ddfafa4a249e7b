//! The structure of one contact-driven segment OCP as plain data: time grid, which contact
//! terms are active in which time phase, weights, nominal posture and the reference; what the
//! planner's segment solver evaluates for a mode `(s_k, a_k)` (paper: Contact-driven
//! trajectory optimization).
//!
//! [`OcpProblem::structure`](super::OcpProblem::structure) builds one from a mode's
//! [`ModeStructure`](super::ModeStructure) and the search's reference `r̃`; it is
//! serialisable (serde) so it can be written out, cached and diffed.
//!
//! Invariants checked by [`OcpStructure::validate`]: `horizon = N · dt` for an integer `N ≥ 1`;
//! one contact plan per end effector of the layout, whose phases tile `[0, horizon]` in order
//! with every event on the grid; stance and swing only on point contacts; object-contact phases
//! only with an object in the layout, grasps only on wrench end effectors, an establishing phase
//! right after a free one and a release right after an object contact; an object target per
//! object coordinate; finite, non-negative weights; workspace bounds finite with lo < hi; friction coefficients `> 0`. That each
//! affordance exists and has the phase's kind is checked against the object model when the
//! solver is built.

use super::layout::LayoutShape;
use super::phase::{ObjectLoad, Phase, PhaseKind};
use super::swing::SwingProfile;
use super::weights::Weights;
use crate::ir::WorkspaceIr;

/// The integration scheme of each shooting interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Scheme {
    /// Heun's method (2 model evaluations per interval).
    #[default]
    Rk2,
    /// Classical 4th-order Runge–Kutta (4 evaluations).
    Rk4,
}

/// Why a structure does not fit its layout (the message names the item).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct StructureError(pub String);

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
    /// Workspace limits: box bounds on the base position (world x, y) at every node; an axis
    /// given as `None` is free.
    #[serde(default)]
    pub workspace: WorkspaceIr,
    /// Whether the segment ends the plan at rest: the terminal momentum cost pulls the
    /// centroidal momentum to zero instead of to the segment's mean velocity (the reference
    /// a tree extension ends on, so the next segment continues the motion). Polishing's long
    /// OCP sets it: a plan that ends moving (the door's, 0.49 m/s forward and sinking at
    /// 0.16 m/s) leaves the tracker a stop it cannot make.
    #[serde(default)]
    pub terminal_at_rest: bool,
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
            workspace: WorkspaceIr::default(),
            terminal_at_rest: false,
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
    pub fn validate<L: LayoutShape + ?Sized>(&self, layout: &L) -> Result<(), StructureError> {
        let bad = |m: String| Err(StructureError(m));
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
        for (name, b) in [("x", self.workspace.x), ("y", self.workspace.y)] {
            if let Some([lo, hi]) = b
                && !(lo.is_finite() && hi.is_finite() && lo < hi)
            {
                return bad(format!(
                    "workspace {name} bounds [{lo}, {hi}] are not a finite interval"
                ));
            }
        }
        if self.contacts.len() != layout.n_end_effectors() {
            return bad(format!(
                "{} contact plans for {} end effectors",
                self.contacts.len(),
                layout.n_end_effectors()
            ));
        }
        if self.nominal_joints.len() != layout.n_joints() {
            return bad(format!(
                "nominal_joints has {} entries for {} joints",
                self.nominal_joints.len(),
                layout.n_joints()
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
                        if layout.has_torque(e) {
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
                        if layout.has_torque(e) {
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
                        if layout.n_object() == 0 {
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
                        if layout.n_object() == 0 || !layout.has_torque(e) {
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
        if self.object_target.len() != layout.n_object()
            || self.object_target.iter().any(|v| !v.is_finite())
        {
            return bad(format!(
                "object_target has {} entries for {} object coordinates (all finite)",
                self.object_target.len(),
                layout.n_object()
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
