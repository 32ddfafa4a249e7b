//! Explanations for `locoman explain`: for one (state, action), every rule's outcome in words;
//! for one state, the admitted actions.
//!
//! Explanations are plain data with resolved names, rendered by `Display`; the CLI decides
//! where they go.

use std::fmt;

use serde::Serialize;

use super::gate::{GateContext, Step};
use super::rule::{Origin, Pass, Rule, RuleKind, Verdict};
use super::set::{RuleSet, origin_word};
use super::table::RuleTable;
use crate::contact::notation::{describe_action, describe_state, format_action, format_state};
use crate::contact::{Action, LimbCategory, StateIndex};
use crate::error::QueryError;

/// How one rule relates to the explained action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The rule applies and admits.
    Admits,
    /// The rule prunes.
    Prunes,
    /// The rule does not concern this action.
    NotApplicable,
    /// The rule's input (previous step or continuous state) was not given.
    NotEvaluated,
}

/// One rule's outcome, in words.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Finding {
    /// Rule name.
    pub rule: String,
    /// Paper, domain or user.
    pub origin: Origin,
    /// The outcome.
    pub outcome: Outcome,
    /// Why.
    pub text: String,
}

/// Why an action is admitted or pruned in a state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Explanation {
    /// The state in the paper's notation, then by name.
    pub state: String,
    /// The action in the paper's notation, then by name.
    pub action: String,
    /// Γ(s, a) in the paper's notation.
    pub next_state: String,
    /// The verdict.
    pub verdict: Verdict,
    /// The verdict in words.
    pub verdict_text: String,
    /// Every rule's outcome, in rule order.
    pub findings: Vec<Finding>,
}

/// The admitted actions of one state.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct StateListing {
    /// The state in the paper's notation, then by name.
    pub state: String,
    /// Admitted actions: (paper notation, description, next state).
    pub admitted: Vec<(String, String, String)>,
    /// Rules not evaluated for lack of input.
    pub not_evaluated: Vec<String>,
}

/// Text for a rule that admits (`Pass::Satisfied`) an action.
fn satisfied_text(set: &RuleSet, rule: &Rule, slots: &[u8], action: Action) -> String {
    let cat = set.catalog();
    let ee = |e| cat.ee_name(e).to_owned();
    match (&rule.kind, action) {
        (RuleKind::OneLimbPerAction, Action::Keep) => "keep changes no limb".to_owned(),
        (RuleKind::OneLimbPerAction, _) => "the action changes one limb".to_owned(),
        (RuleKind::BreakNeedsContact, Action::Break(e)) => format!(
            "`{}` holds `{}`",
            ee(e),
            cat.affordances()[usize::from(slots[e.index()]) - 1].name
        ),
        (RuleKind::EstablishFromOpen, Action::Establish(e, _)) => format!("`{}` is open", ee(e)),
        (RuleKind::PointSingleOccupancy, Action::Establish(_, c)) => {
            if cat.affordance(c).kind.is_point() {
                format!("no other limb holds the point `{}`", cat.aff_name(c))
            } else {
                format!(
                    "`{}` is a surface; it may host several limbs",
                    cat.aff_name(c)
                )
            }
        }
        (RuleKind::PrehensilePairing, Action::Establish(e, c)) => {
            if cat.affordance(c).kind.is_prehensile() {
                format!("`{}` is prehensile", ee(e))
            } else {
                format!("`{}` is a nonprehensile contact", cat.aff_name(c))
            }
        }
        (RuleKind::MinLocomotingFeet { min }, Action::Establish(e, _)) => {
            let open = cat
                .end_effectors()
                .iter()
                .zip(slots)
                .filter(|(d, s)| d.category == LimbCategory::Foot && **s == 0)
                .count()
                - usize::from(slots[e.index()] == 0);
            format!("{open} feet stay walking; at least {min} must")
        }
        (RuleKind::DisabledEndEffectors { .. }, Action::Establish(e, _)) => {
            format!("`{}` is not disabled", ee(e))
        }
        (RuleKind::NoImmediateUndo, _) => "it does not undo the previous action".to_owned(),
        (RuleKind::ForbidPairing { .. }, _) => "the pairing is not the forbidden one".to_owned(),
        (RuleKind::ContactCap { max, .. }, _) => format!("at most {max} stay closed"),
        (RuleKind::ReachGate, Action::Establish(e, c)) => {
            format!("`{}` is within the reach of `{}`", cat.aff_name(c), ee(e))
        }
        _ => "met".to_owned(),
    }
}

fn not_applicable_text(rule: &Rule, action: Action) -> String {
    match (&rule.kind, action) {
        (_, Action::Keep) => "keep is always admitted".to_owned(),
        (RuleKind::BreakNeedsContact, _) => "applies to breaks only".to_owned(),
        (RuleKind::MinLocomotingFeet { .. }, Action::Establish(..)) => {
            "applies to feet only".to_owned()
        }
        (RuleKind::ForbidPairing { .. }, Action::Establish(..)) => {
            "concerns another end effector".to_owned()
        }
        (RuleKind::ContactCap { .. }, Action::Establish(..)) => {
            "the contact is outside the cap's scope".to_owned()
        }
        (RuleKind::ReachGate, Action::Establish(..)) => {
            "the end effector has no reach radius".to_owned()
        }
        (_, Action::Break(_)) => {
            "breaking a contact is allowed unless a rule says otherwise".to_owned()
        }
        _ => "does not apply".to_owned(),
    }
}

fn not_evaluated_text(rule: &Rule) -> String {
    match rule.kind {
        RuleKind::NoImmediateUndo => "no previous step given".to_owned(),
        _ => "no continuous state given".to_owned(),
    }
}

fn state_text(set: &RuleSet, state: StateIndex) -> Result<String, QueryError> {
    let s = set.space().state(state)?;
    Ok(format!(
        "{} = {}",
        format_state(&s),
        describe_state(set.catalog(), &s)
    ))
}

impl RuleSet {
    /// Explains the verdict on `action` in `state`, rule by rule.
    pub fn explain(
        &self,
        state: StateIndex,
        action: Action,
        prev: Option<Step>,
        gate: Option<&dyn GateContext>,
    ) -> Result<Explanation, QueryError> {
        let slots = self.space().state(state)?;
        let next = self.space().apply(&slots, action)?;
        let verdict = self.check(state, action, prev, gate)?;
        let findings = self
            .outcomes(state, action, prev, gate)?
            .into_iter()
            .map(|(id, result)| {
                let rule = &self.rules()[usize::from(id.0)];
                let (outcome, text) = match result {
                    Ok(Pass::Satisfied) => (
                        Outcome::Admits,
                        satisfied_text(self, rule, slots.slots(), action),
                    ),
                    Ok(Pass::NotApplicable) => {
                        (Outcome::NotApplicable, not_applicable_text(rule, action))
                    }
                    Ok(Pass::NotEvaluated) => (Outcome::NotEvaluated, not_evaluated_text(rule)),
                    Err(reason) => (Outcome::Prunes, self.describe_reason(&reason)),
                };
                Finding {
                    rule: rule.name.clone(),
                    origin: rule.origin,
                    outcome,
                    text,
                }
            })
            .collect();
        let verdict_text = match &verdict {
            Verdict::Admitted => "admitted: no rule prunes it".to_owned(),
            Verdict::Pruned(v) => self.describe_violation(v),
        };
        Ok(Explanation {
            state: state_text(self, state)?,
            action: format!(
                "{} = {}",
                format_action(action),
                describe_action(self.catalog(), action)
            ),
            next_state: format_state(&next),
            verdict,
            verdict_text,
            findings,
        })
    }
}

impl RuleTable {
    /// Lists the actions admitted in `state` (for `locoman explain --state S`).
    pub fn list(
        &self,
        state: StateIndex,
        prev: Option<Step>,
        gate: Option<&dyn GateContext>,
    ) -> Result<StateListing, QueryError> {
        let rules = self.rules();
        let space = self.space();
        let mut admitted = Vec::new();
        for a in self.admitted_actions(state, prev, gate)? {
            let next = space.state(space.apply_index(state, a)?)?;
            admitted.push((
                format_action(a),
                describe_action(rules.catalog(), a),
                format_state(&next),
            ));
        }
        let not_evaluated = rules
            .rules()
            .iter()
            .filter(|r| match r.kind {
                RuleKind::NoImmediateUndo => prev.is_none(),
                RuleKind::ReachGate => gate.is_none(),
                _ => false,
            })
            .map(|r| r.name.clone())
            .collect();
        Ok(StateListing {
            state: state_text(rules, state)?,
            admitted,
            not_evaluated,
        })
    }
}

fn mark(outcome: Outcome) -> &'static str {
    match outcome {
        Outcome::Admits => "admits",
        Outcome::Prunes => "PRUNES",
        Outcome::NotApplicable => "n/a",
        Outcome::NotEvaluated => "not evaluated",
    }
}

impl fmt::Display for Explanation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "state  {}", self.state)?;
        writeln!(f, "action {} -> {}", self.action, self.next_state)?;
        writeln!(f, "{}", self.verdict_text)?;
        for x in &self.findings {
            writeln!(
                f,
                "  {:<13} {} ({}): {}",
                mark(x.outcome),
                x.rule,
                origin_word(x.origin),
                x.text
            )?;
        }
        Ok(())
    }
}

impl fmt::Display for StateListing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "state {}", self.state)?;
        writeln!(f, "{} admitted actions:", self.admitted.len())?;
        for (pair, text, next) in &self.admitted {
            writeln!(f, "  {pair:<8} {text} -> {next}")?;
        }
        if !self.not_evaluated.is_empty() {
            writeln!(f, "not evaluated: {}", self.not_evaluated.join(", "))?;
        }
        Ok(())
    }
}
