//! A rule as a named, documented value, and what evaluating it yields.
//!
//! Every rule answers one question about one candidate action (a = (e, c) in state s, maybe
//! with the previous step and the continuous state): does it admit it, and why or why not.
//! Rules have two evaluators: `Rule::check`, the definition, which also gives the reason; and
//! a fused mask form used to precompute rule tables fast. Tests hold the two equal.
//! Breaking a closed contact and keeping are admitted by every rule unless its doc says
//! otherwise.

use serde::{Deserialize, Serialize};

use super::gate::GateContext;
use super::{domain, paper, user};
use crate::contact::{Action, AffordanceId, Catalog, EndEffectorId};

/// Where a rule comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// Stated by the paper (Robot-object interaction rules).
    Paper,
    /// A domain rule with settings in `RuleConfig`.
    Domain,
    /// Written by the user in the task.
    User,
}

/// What a rule needs to be evaluated, which decides where it is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Built into the action encoding: no representable action breaks it.
    Structural,
    /// Depends on (s, a) only: precomputed in the rule table.
    Table,
    /// Depends on s_{k−1}, a_{k−1} too: evaluated at query time.
    History,
    /// Depends on the continuous state x: evaluated at query time through a `GateContext`.
    Gate,
}

/// The resolved content of a rule.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RuleKind {
    /// One limb changes per action (paper; structural).
    OneLimbPerAction,
    /// A break needs a closed contact to break (paper: "break a closed contact").
    BreakNeedsContact,
    /// A limb establishes a contact only from an open state (paper).
    EstablishFromOpen,
    /// A point object contact holds at most one limb; surfaces may host several (paper).
    PointSingleOccupancy,
    /// Nonprehensile end effectors never take prehensile object contacts (paper).
    PrehensilePairing,
    /// At least `min` feet stay open after a foot establishes a contact (domain).
    MinLocomotingFeet {
        /// Fewest open feet.
        min: u8,
    },
    /// These limbs never establish contacts (domain).
    DisabledEndEffectors {
        /// Bit e set: limb e is disabled.
        limbs: u64,
    },
    /// No action undoes the previous one (domain; history).
    NoImmediateUndo,
    /// `forbid limb with affordance` (user).
    ForbidPairing {
        /// The limb.
        limb: EndEffectorId,
        /// The object contact.
        affordance: AffordanceId,
    },
    /// At most `max` limbs hold contacts in `scope` at once (user).
    ContactCap {
        /// Object name, `None` for all object contacts.
        object: Option<String>,
        /// Bit c set: contact c counts.
        scope: u64,
        /// Most closed contacts in scope.
        max: u8,
    },
    /// Establish contact c with limb e only within e's reach radius from its root (domain; gate).
    ReachGate,
}

/// A rule: a kind with its name and origin.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rule {
    /// Stable name shown in explanations, e.g. `point-single-occupancy` or
    /// `forbid arm with handle`.
    pub name: String,
    /// Paper, domain or user.
    pub origin: Origin,
    /// What the rule says.
    pub kind: RuleKind,
}

/// Position of a rule in its `RuleSet`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RuleId(pub u16);

/// How a rule that does not prune an action relates to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    /// The rule applies and is met.
    Satisfied,
    /// The rule says nothing about this kind of action.
    NotApplicable,
    /// The rule needs an input that was not given (the previous step, or x): not evaluated.
    NotEvaluated,
}

/// One rule's answer for one action: how it passes, or why it prunes.
pub type RuleOutcome = Result<Pass, Reason>;

/// Why a rule prunes an action. Render with `RuleSet::describe_reason`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// Breaking an open limb: there is no contact to break.
    NothingToBreak {
        /// The limb.
        limb: EndEffectorId,
    },
    /// Establishing from a closed state.
    NotOpen {
        /// The limb.
        limb: EndEffectorId,
        /// What it holds.
        holds: AffordanceId,
    },
    /// The point is held by another limb.
    PointOccupied {
        /// The point.
        affordance: AffordanceId,
        /// Who holds it.
        by: EndEffectorId,
    },
    /// A nonprehensile limb and a prehensile object contact.
    PrehensileMismatch {
        /// The limb.
        limb: EndEffectorId,
        /// The object contact.
        affordance: AffordanceId,
    },
    /// Too few feet would be left walking.
    TooFewLocomotingFeet {
        /// The foot.
        limb: EndEffectorId,
        /// Open feet after the action.
        open_after: u8,
        /// Required.
        min: u8,
    },
    /// The limb is disabled for manipulation.
    Disabled {
        /// The limb.
        limb: EndEffectorId,
    },
    /// The action undoes the previous one.
    Undo {
        /// The previous action.
        previous: Action,
    },
    /// A user-forbidden pairing.
    Forbidden {
        /// The limb.
        limb: EndEffectorId,
        /// The object contact.
        affordance: AffordanceId,
    },
    /// The cap on closed contacts would be exceeded.
    CapExceeded {
        /// Closed contacts in scope after the action.
        closed_after: u8,
        /// The cap.
        max: u8,
    },
    /// The object contact is out of the limb's reach at the current state.
    OutOfReach {
        /// The limb.
        limb: EndEffectorId,
        /// The object contact.
        affordance: AffordanceId,
        /// Root-to-contact distance, metres (NaN if a position was not finite).
        distance: f64,
        /// Reach radius, metres.
        radius: f64,
    },
    /// Two limbs change between two states: no single action connects them.
    SeveralLimbsChange {
        /// One limb that changes.
        first: EndEffectorId,
        /// Another.
        second: EndEffectorId,
    },
}

/// A rule that prunes, and why.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// The pruning rule.
    pub rule: RuleId,
    /// Why.
    pub reason: Reason,
}

/// The answer for one candidate action.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every rule admits the action.
    Admitted,
    /// The first rule (in rule-set order) that prunes it.
    Pruned(Violation),
}

impl Verdict {
    /// Whether the action is admitted.
    pub fn is_admitted(&self) -> bool {
        matches!(self, Verdict::Admitted)
    }
}

/// Everything a rule may look at for one candidate action.
pub(crate) struct Cx<'a> {
    pub catalog: &'a Catalog,
    /// Current state's slots (0 open, k = contact k − 1).
    pub slots: &'a [u8],
    pub action: Action,
    /// The previous action and the action that would undo it, if a previous step was given.
    pub prev: Option<(Action, Option<Action>)>,
    pub gate: Option<&'a dyn GateContext>,
}

/// Per-limb admissibility within one state, for the fused table builder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LimbMask {
    /// Whether (e, 0) is admitted.
    pub break_ok: bool,
    /// Bit c: whether (e, c + 1) is admitted.
    pub establish: u64,
}

impl Rule {
    /// Where the rule is evaluated.
    pub fn stage(&self) -> Stage {
        match self.kind {
            RuleKind::OneLimbPerAction => Stage::Structural,
            RuleKind::NoImmediateUndo => Stage::History,
            RuleKind::ReachGate => Stage::Gate,
            _ => Stage::Table,
        }
    }

    /// One sentence on what the rule says and why it exists.
    pub fn doc(&self) -> &'static str {
        match self.kind {
            RuleKind::OneLimbPerAction => {
                "each action changes at most one limb (keep, break one contact, or establish one); this keeps the branching factor small"
            }
            RuleKind::BreakNeedsContact => "a limb can only break a contact it holds",
            RuleKind::EstablishFromOpen => {
                "a limb establishes an object contact only from an open state; switching contacts takes a break first"
            }
            RuleKind::PointSingleOccupancy => {
                "a point object contact holds at most one limb; surfaces may host several"
            }
            RuleKind::PrehensilePairing => {
                "nonprehensile end effectors cannot take prehensile object contacts; a gripper may still push points and surfaces"
            }
            RuleKind::MinLocomotingFeet { .. } => {
                "enough feet stay open, walking with the gait, while the others manipulate"
            }
            RuleKind::DisabledEndEffectors { .. } => {
                "end effectors the task disables (e.g. an arm carrying a load) establish no contacts"
            }
            RuleKind::NoImmediateUndo => {
                "an action may not undo the previous one; such a pair would return to the previous node"
            }
            RuleKind::ForbidPairing { .. } => {
                "the task forbids this end effector to take this object contact"
            }
            RuleKind::ContactCap { .. } => {
                "the task caps how many object contacts are closed at once"
            }
            RuleKind::ReachGate => {
                "a limb establishes a contact only when it lies within its reach radius from the limb's root at the current state"
            }
        }
    }

    /// The definition: whether the rule admits `cx.action`, and why not.
    pub(crate) fn check(&self, cx: &Cx) -> Result<Pass, Reason> {
        match &self.kind {
            RuleKind::OneLimbPerAction => Ok(Pass::Satisfied),
            RuleKind::BreakNeedsContact => paper::break_needs_contact(cx),
            RuleKind::EstablishFromOpen => paper::establish_from_open(cx),
            RuleKind::PointSingleOccupancy => paper::point_single_occupancy(cx),
            RuleKind::PrehensilePairing => paper::prehensile_pairing(cx),
            RuleKind::MinLocomotingFeet { min } => domain::min_locomoting_feet(cx, *min),
            RuleKind::DisabledEndEffectors { limbs } => domain::disabled(cx, *limbs),
            RuleKind::NoImmediateUndo => domain::no_immediate_undo(cx),
            RuleKind::ForbidPairing { limb, affordance } => user::forbid(cx, *limb, *affordance),
            RuleKind::ContactCap { scope, max, .. } => user::cap(cx, *scope, *max),
            RuleKind::ReachGate => domain::reach_gate(cx),
        }
    }

    /// The fused form of a table rule: AND this rule's admissibility into `out` (one entry per
    /// limb) for the state with these slots. Rules of other stages leave `out` alone.
    pub(crate) fn restrict(&self, catalog: &Catalog, slots: &[u8], out: &mut [LimbMask]) {
        match &self.kind {
            RuleKind::OneLimbPerAction | RuleKind::NoImmediateUndo | RuleKind::ReachGate => {}
            RuleKind::BreakNeedsContact => paper::break_needs_contact_mask(slots, out),
            RuleKind::EstablishFromOpen => paper::establish_from_open_mask(slots, out),
            RuleKind::PointSingleOccupancy => {
                paper::point_single_occupancy_mask(catalog, slots, out)
            }
            RuleKind::PrehensilePairing => paper::prehensile_pairing_mask(catalog, out),
            RuleKind::MinLocomotingFeet { min } => {
                domain::min_locomoting_feet_mask(catalog, slots, *min, out)
            }
            RuleKind::DisabledEndEffectors { limbs } => domain::disabled_mask(*limbs, out),
            RuleKind::ForbidPairing { limb, affordance } => {
                out[limb.index()].establish &= !(1u64 << affordance.0);
            }
            RuleKind::ContactCap { scope, max, .. } => user::cap_mask(slots, *scope, *max, out),
        }
    }
}

/// Bit c of an affordance mask.
pub(crate) fn bit(c: AffordanceId) -> u64 {
    1u64 << c.0
}

/// Contact held in a slot code, if any.
pub(crate) fn held(slot: u8) -> Option<AffordanceId> {
    (slot != 0).then(|| AffordanceId(u16::from(slot) - 1))
}
