//! Inputs of the rules that look beyond the current contact state: the previous step (for
//! no-immediate-undo) and the continuous state x (for the reach gate).
//!
//! The gate reads positions through [`GateContext`], a small trait the planner implements from
//! its kinematic model at the node's state x_{T_k}, so this crate stays independent of the model.

use crate::contact::{Action, AffordanceId, EndEffectorId, StateIndex};

/// The previous step s_{k−1}, a_{k−1} of a search branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Step {
    /// s_{k−1}.
    pub from: StateIndex,
    /// a_{k−1}, which took s_{k−1} to the current state.
    pub action: Action,
}

/// World positions at the current continuous state, for the reach gate.
pub trait GateContext {
    /// Position of limb `e`'s root (hip or shoulder), in metres.
    fn limb_root(&self, e: EndEffectorId) -> [f64; 3];
    /// Current position of object contact `c` (it moves with its object), in metres.
    fn affordance_position(&self, c: AffordanceId) -> [f64; 3];
}

/// World positions at one continuous state, stored: what the compiler computes at the start
/// state and the planner at each tree node. A missing entry reads as NaN, which no reach test
/// admits.
#[derive(Clone, Debug, PartialEq)]
pub struct GatePositions {
    /// Limb root (hip or shoulder) per end effector, m.
    pub limb_roots: Vec<[f64; 3]>,
    /// Position per catalog object contact, m.
    pub affordances: Vec<[f64; 3]>,
}

impl GateContext for GatePositions {
    fn limb_root(&self, e: EndEffectorId) -> [f64; 3] {
        self.limb_roots
            .get(e.index())
            .copied()
            .unwrap_or([f64::NAN; 3])
    }
    fn affordance_position(&self, c: AffordanceId) -> [f64; 3] {
        self.affordances
            .get(c.index())
            .copied()
            .unwrap_or([f64::NAN; 3])
    }
}

/// A [`GateContext`] made of two closures.
pub struct GateFns<R, P> {
    /// Limb root positions.
    pub limb_root: R,
    /// Object-contact positions.
    pub affordance_position: P,
}

impl<R, P> GateContext for GateFns<R, P>
where
    R: Fn(EndEffectorId) -> [f64; 3],
    P: Fn(AffordanceId) -> [f64; 3],
{
    fn limb_root(&self, e: EndEffectorId) -> [f64; 3] {
        (self.limb_root)(e)
    }
    fn affordance_position(&self, c: AffordanceId) -> [f64; 3] {
        (self.affordance_position)(c)
    }
}

/// Euclidean distance between two points.
pub(crate) fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}
