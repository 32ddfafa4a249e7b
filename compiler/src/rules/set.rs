//! A rule set: a catalog, its configuration and the resolved rules, in evaluation order.
//!
//! The order is: the paper's rules, then the domain rules, then the user's, with the history
//! rule and the reach gate last (they need inputs beyond (s, a)). A verdict names the first
//! rule that prunes. This module is the reference evaluator; `RuleTable` precomputes its
//! table-stage part and must agree with it.
//!
//! Invariant: every `RuleKind` id and mask refers to this set's catalog.

use serde::ser::SerializeStruct;
use serde::{Deserialize, Serialize, Serializer};

use super::config::RuleConfig;
use super::gate::{GateContext, Step};
use super::rule::{
    Cx, Origin, Reason, Rule, RuleId, RuleKind, RuleOutcome, Stage, Verdict, Violation,
};
use crate::contact::notation::format_action;
use crate::contact::{Action, AffordanceId, Catalog, ContactState, StateIndex, StateSpace};
use crate::error::{QueryError, RuleConfigError};

/// The rules of one task variant over its catalog.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "RuleSetData")]
pub struct RuleSet {
    catalog: Catalog,
    config: RuleConfig,
    space: StateSpace,
    rules: Vec<Rule>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RuleSetData {
    catalog: Catalog,
    config: RuleConfig,
}

impl TryFrom<RuleSetData> for RuleSet {
    type Error = RuleConfigError;
    fn try_from(data: RuleSetData) -> Result<Self, Self::Error> {
        RuleSet::new(data.catalog, data.config)
    }
}

/// Only the inputs are stored; the resolved rules are rebuilt on load.
impl Serialize for RuleSet {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("RuleSet", 2)?;
        s.serialize_field("catalog", &self.catalog)?;
        s.serialize_field("config", &self.config)?;
        s.end()
    }
}

fn paper_rule(name: &str, kind: RuleKind) -> Rule {
    Rule {
        name: name.to_owned(),
        origin: Origin::Paper,
        kind,
    }
}

impl RuleSet {
    /// Resolves a configuration against a catalog.
    pub fn new(catalog: Catalog, config: RuleConfig) -> Result<Self, RuleConfigError> {
        let mut rules = vec![
            paper_rule("one-limb-per-action", RuleKind::OneLimbPerAction),
            paper_rule("break-needs-contact", RuleKind::BreakNeedsContact),
            paper_rule("establish-from-open", RuleKind::EstablishFromOpen),
            paper_rule("point-single-occupancy", RuleKind::PointSingleOccupancy),
            paper_rule("prehensile-pairing", RuleKind::PrehensilePairing),
        ];
        let domain = |name: &str, kind| Rule {
            name: name.to_owned(),
            origin: Origin::Domain,
            kind,
        };
        if config.min_locomoting_feet > 0 {
            rules.push(domain(
                "min-locomoting-feet",
                RuleKind::MinLocomotingFeet {
                    min: config.min_locomoting_feet,
                },
            ));
        }
        let mut disabled = 0u64;
        for (i, name) in config.disabled.iter().enumerate() {
            let e = catalog.find_end_effector(name).ok_or_else(|| {
                RuleConfigError::UnknownEndEffector {
                    rule: format!("disabled[{i}]"),
                    name: name.clone(),
                }
            })?;
            disabled |= 1 << e.0;
        }
        if disabled != 0 {
            rules.push(domain(
                "disabled-end-effectors",
                RuleKind::DisabledEndEffectors { limbs: disabled },
            ));
        }
        for (i, f) in config.forbid.iter().enumerate() {
            let rule = format!("forbid[{i}]");
            let limb = catalog.find_end_effector(&f.end_effector).ok_or_else(|| {
                RuleConfigError::UnknownEndEffector {
                    rule: rule.clone(),
                    name: f.end_effector.clone(),
                }
            })?;
            let affordance = catalog.find_affordance(&f.affordance).ok_or_else(|| {
                RuleConfigError::UnknownAffordance {
                    rule,
                    name: f.affordance.clone(),
                }
            })?;
            rules.push(Rule {
                name: format!("forbid {} with {}", f.end_effector, f.affordance),
                origin: Origin::User,
                kind: RuleKind::ForbidPairing { limb, affordance },
            });
        }
        for (i, cap) in config.caps.iter().enumerate() {
            let in_scope = |c: AffordanceId| {
                cap.object
                    .as_ref()
                    .is_none_or(|o| catalog.affordance(c).object == *o)
            };
            if let Some(object) = &cap.object
                && !catalog.has_object(object)
            {
                return Err(RuleConfigError::UnknownObject {
                    rule: format!("caps[{i}]"),
                    name: object.clone(),
                });
            }
            let scope = catalog
                .affordance_ids()
                .filter(|&c| in_scope(c))
                .fold(0u64, |m, c| m | (1 << c.0));
            let name = match &cap.object {
                Some(o) => format!("at most {} contacts on {o}", cap.max),
                None => format!("at most {} object contacts", cap.max),
            };
            rules.push(Rule {
                name,
                origin: Origin::User,
                kind: RuleKind::ContactCap {
                    object: cap.object.clone(),
                    scope,
                    max: cap.max,
                },
            });
        }
        if config.no_immediate_undo {
            rules.push(domain("no-immediate-undo", RuleKind::NoImmediateUndo));
        }
        if catalog
            .end_effectors()
            .iter()
            .any(|e| e.reach_radius.is_some())
        {
            rules.push(domain("reach-gate", RuleKind::ReachGate));
        }
        let space = StateSpace::new(&catalog);
        Ok(RuleSet {
            catalog,
            config,
            space,
            rules,
        })
    }

    /// The catalog.
    pub fn catalog(&self) -> &Catalog {
        &self.catalog
    }

    /// The configuration the rules came from.
    pub fn config(&self) -> &RuleConfig {
        &self.config
    }

    /// The state and action spaces.
    pub fn space(&self) -> &StateSpace {
        &self.space
    }

    /// The rules in evaluation order.
    pub fn rules(&self) -> &[Rule] {
        &self.rules
    }

    /// The rule with this id, if it exists.
    pub fn rule(&self, id: RuleId) -> Option<&Rule> {
        self.rules.get(usize::from(id.0))
    }

    /// The rule with this name, if any.
    pub fn find_rule(&self, name: &str) -> Option<RuleId> {
        self.rules
            .iter()
            .position(|r| r.name == name)
            .map(|i| RuleId(i as u16))
    }

    /// The action that would undo a step: the one that returns from s_k = Γ(s_{k−1}, a_{k−1})
    /// straight to s_{k−1} (break after establish, re-establish after break). A step that
    /// changed nothing (keep, or a no-op) has no undo.
    pub fn undo_of(&self, step: Step) -> Result<Option<Action>, QueryError> {
        self.space.check_index(step.from)?;
        self.space.check_action(step.action)?;
        let Some(e) = step.action.limb() else {
            return Ok(None);
        };
        let before = self.space.slot_at(step.from, e.index());
        if before == step.action.new_slot() {
            return Ok(None);
        }
        Ok(Some(match before {
            0 => Action::Break(e),
            k => Action::Establish(e, AffordanceId(u16::from(k) - 1)),
        }))
    }

    pub(crate) fn context<'a>(
        &'a self,
        slots: &'a [u8],
        action: Action,
        prev: Option<Step>,
        gate: Option<&'a dyn GateContext>,
    ) -> Result<Cx<'a>, QueryError> {
        self.space.check_action(action)?;
        let prev = match prev {
            Some(step) => Some((step.action, self.undo_of(step)?)),
            None => None,
        };
        Ok(Cx {
            catalog: &self.catalog,
            slots,
            action,
            prev,
            gate,
        })
    }

    /// First violation among rules of the given stages.
    pub(crate) fn first_violation(&self, cx: &Cx, stages: &[Stage]) -> Option<Violation> {
        self.rules
            .iter()
            .enumerate()
            .filter(|(_, r)| stages.contains(&r.stage()))
            .find_map(|(i, r)| {
                r.check(cx).err().map(|reason| Violation {
                    rule: RuleId(i as u16),
                    reason,
                })
            })
    }

    /// Reference evaluation of one action, without a table. `prev` enables
    /// no-immediate-undo, `gate` the reach gate; without them those rules are not evaluated.
    pub fn check(
        &self,
        state: StateIndex,
        action: Action,
        prev: Option<Step>,
        gate: Option<&dyn GateContext>,
    ) -> Result<Verdict, QueryError> {
        let slots = self.space.state(state)?;
        let cx = self.context(slots.slots(), action, prev, gate)?;
        let all = [Stage::Structural, Stage::Table, Stage::History, Stage::Gate];
        Ok(match self.first_violation(&cx, &all) {
            Some(v) => Verdict::Pruned(v),
            None => Verdict::Admitted,
        })
    }

    /// Like [`RuleSet::check`] for the step `from` → `to`; two or more limbs changing is pruned
    /// by `one-limb-per-action`.
    pub fn check_transition(
        &self,
        from: &ContactState,
        to: &ContactState,
        prev: Option<Step>,
        gate: Option<&dyn GateContext>,
    ) -> Result<Verdict, QueryError> {
        match self.space.action_between(from, to)? {
            Ok(action) => self.check(self.space.index(from)?, action, prev, gate),
            Err((first, second)) => Ok(Verdict::Pruned(Violation {
                rule: RuleId(0),
                reason: Reason::SeveralLimbsChange { first, second },
            })),
        }
    }

    /// Every rule's outcome for one action, in rule order (for explanations and tests).
    pub fn outcomes(
        &self,
        state: StateIndex,
        action: Action,
        prev: Option<Step>,
        gate: Option<&dyn GateContext>,
    ) -> Result<Vec<(RuleId, RuleOutcome)>, QueryError> {
        let slots = self.space.state(state)?;
        let cx = self.context(slots.slots(), action, prev, gate)?;
        Ok(self
            .rules
            .iter()
            .enumerate()
            .map(|(i, r)| (RuleId(i as u16), r.check(&cx)))
            .collect())
    }

    /// Whether a state can exist under the rules that restrict contact configurations
    /// (prehensile pairing, point occupancy, forbidden pairings, caps): each closed contact is
    /// checked as if its limb had established it last. For validating a task's start state;
    /// the support and disabled rules concern actions, so they are not applied here.
    pub fn check_state(&self, state: &ContactState) -> Result<Option<Violation>, QueryError> {
        self.space.index(state)?;
        let mut slots = state.slots().to_vec();
        for e in self.catalog.end_effector_ids() {
            let Some(c) = state.contact(e) else { continue };
            slots[e.index()] = 0;
            let cx = self.context(&slots, Action::Establish(e, c), None, None)?;
            let found = self.rules.iter().enumerate().find_map(|(i, r)| {
                let configurational = matches!(
                    r.kind,
                    RuleKind::PointSingleOccupancy
                        | RuleKind::PrehensilePairing
                        | RuleKind::ForbidPairing { .. }
                        | RuleKind::ContactCap { .. }
                );
                configurational
                    .then(|| r.check(&cx).err())
                    .flatten()
                    .map(|reason| Violation {
                        rule: RuleId(i as u16),
                        reason,
                    })
            });
            slots[e.index()] = state.slots()[e.index()];
            if found.is_some() {
                return Ok(found);
            }
        }
        Ok(None)
    }

    /// Human text for a reason, with names from the catalog.
    pub fn describe_reason(&self, reason: &Reason) -> String {
        let ee = |e| self.catalog.ee_name(e);
        let aff = |c| self.catalog.aff_name(c);
        match *reason {
            Reason::NothingToBreak { limb } => {
                format!("`{}` is open, so it has no contact to break", ee(limb))
            }
            Reason::NotOpen { limb, holds } => format!(
                "`{}` holds `{}`; it must break that contact before establishing another",
                ee(limb),
                aff(holds)
            ),
            Reason::PointOccupied { affordance, by } => format!(
                "`{}` is a point contact and `{}` already holds it",
                aff(affordance),
                ee(by)
            ),
            Reason::PrehensileMismatch { limb, affordance } => format!(
                "`{}` is nonprehensile and `{}` is a prehensile contact",
                ee(limb),
                aff(affordance)
            ),
            Reason::TooFewLocomotingFeet {
                limb,
                open_after,
                min,
            } => format!(
                "if `{}` manipulates, {open_after} feet are left walking; at least {min} must be",
                ee(limb)
            ),
            Reason::Disabled { limb } => {
                format!("the task disables `{}` for manipulation", ee(limb))
            }
            Reason::Undo { previous } => format!(
                "it undoes the previous action {} ({})",
                format_action(previous),
                crate::contact::notation::describe_action(&self.catalog, previous)
            ),
            Reason::Forbidden { limb, affordance } => {
                format!("the task forbids `{}` with `{}`", ee(limb), aff(affordance))
            }
            Reason::CapExceeded { closed_after, max } => {
                format!("{closed_after} object contacts in scope would be closed; the cap is {max}")
            }
            Reason::OutOfReach {
                limb,
                affordance,
                distance,
                radius,
            } => format!(
                "`{}` is {distance:.3} m from the root of `{}`; its reach is {radius:.3} m",
                aff(affordance),
                ee(limb)
            ),
            Reason::SeveralLimbsChange { first, second } => format!(
                "both `{}` and `{}` change; an action changes one limb at most",
                ee(first),
                ee(second)
            ),
        }
    }

    /// "pruned by rule `NAME` (origin): reason".
    pub fn describe_violation(&self, v: &Violation) -> String {
        let (name, origin) = self
            .rule(v.rule)
            .map_or(("?", Origin::Domain), |r| (r.name.as_str(), r.origin));
        format!(
            "pruned by rule `{name}` ({}): {}",
            origin_word(origin),
            self.describe_reason(&v.reason)
        )
    }
}

pub(crate) fn origin_word(origin: Origin) -> &'static str {
    match origin {
        Origin::Paper => "paper",
        Origin::Domain => "domain",
        Origin::User => "user rule",
    }
}
