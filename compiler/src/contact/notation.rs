//! Text notation for states and actions, for `locoman explain` and messages.
//!
//! States: the paper's vector `(0 0 2)` (also `0 0 2` or `0,0,2`), one 0-based-free slot per
//! limb with 0 open and k object contact k; or names, `arm=handle,LF=box_top` (unnamed limbs
//! open); or `open` for all open.
//! Actions: `keep`; the paper's pair `(e c)` (1-based e, c = 0 breaks); `arm=handle`
//! (establish); `arm=open` (break).
//! Formatting is the inverse: [`format_state`] and [`format_action`] give the paper's numbers,
//! [`describe_state`] and [`describe_action`] the names.

use super::action::Action;
use super::catalog::Catalog;
use super::state::ContactState;
use crate::error::NotationError;

fn is_numeric(text: &str) -> bool {
    text.chars()
        .all(|ch| ch.is_ascii_digit() || ch.is_whitespace() || matches!(ch, ',' | '(' | ')'))
}

fn numbers(text: &str) -> Result<Vec<usize>, NotationError> {
    let inner = text.trim();
    let inner = inner.strip_prefix('(').unwrap_or(inner);
    let inner = inner.strip_suffix(')').unwrap_or(inner);
    inner
        .split(|ch: char| ch.is_whitespace() || ch == ',')
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<usize>().map_err(|_| NotationError::BadNumber {
                token: t.to_owned(),
            })
        })
        .collect()
}

/// Parses a contact state (see the module docs for the forms).
pub fn parse_state(catalog: &Catalog, text: &str) -> Result<ContactState, NotationError> {
    let text = text.trim();
    let n_e = catalog.n_end_effectors();
    let n_c = catalog.n_affordances();
    if text == "open" {
        return Ok(ContactState::all_open(n_e));
    }
    if is_numeric(text) {
        let slots = numbers(text)?;
        if slots.len() != n_e {
            return Err(NotationError::StateLength {
                got: slots.len(),
                expected: n_e,
            });
        }
        let mut out = Vec::with_capacity(n_e);
        for (e, &k) in slots.iter().enumerate() {
            if k > n_c {
                return Err(NotationError::SlotOutOfRange {
                    limb: catalog.end_effectors()[e].name.clone(),
                    slot: k,
                    n_affordances: n_c,
                });
            }
            out.push(k as u8);
        }
        return Ok(ContactState::from_slots(out));
    }
    let mut slots = vec![0u8; n_e];
    let mut named = vec![false; n_e];
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (limb, slot) = parse_assignment(catalog, part)?;
        if named[limb] {
            return Err(NotationError::RepeatedLimb {
                limb: catalog.end_effectors()[limb].name.clone(),
            });
        }
        named[limb] = true;
        slots[limb] = slot;
    }
    Ok(ContactState::from_slots(slots))
}

/// `NAME=AFFORDANCE` or `NAME=open` → (limb index, slot code).
fn parse_assignment(catalog: &Catalog, part: &str) -> Result<(usize, u8), NotationError> {
    let Some((limb, target)) = part.split_once('=') else {
        return Err(NotationError::Malformed {
            text: part.to_owned(),
            expected: "`END_EFFECTOR=OBJECT_CONTACT` or `END_EFFECTOR=open`",
        });
    };
    let (limb, target) = (limb.trim(), target.trim());
    let e = catalog
        .find_end_effector(limb)
        .ok_or_else(|| NotationError::UnknownEndEffector {
            name: limb.to_owned(),
        })?;
    if target == "open" {
        return Ok((e.index(), 0));
    }
    let c = catalog
        .find_affordance(target)
        .ok_or_else(|| NotationError::UnknownAffordance {
            name: target.to_owned(),
        })?;
    Ok((e.index(), c.0 as u8 + 1))
}

/// Parses an action (see the module docs for the forms).
pub fn parse_action(catalog: &Catalog, text: &str) -> Result<Action, NotationError> {
    let text = text.trim();
    if text == "keep" {
        return Ok(Action::Keep);
    }
    if is_numeric(text) {
        let pair = numbers(text)?;
        let [e, c] = pair[..] else {
            return Err(NotationError::Malformed {
                text: text.to_owned(),
                expected: "a pair `(e c)`",
            });
        };
        if e > catalog.n_end_effectors() || c > catalog.n_affordances() {
            return Err(NotationError::PairOutOfRange {
                e,
                c,
                n_end_effectors: catalog.n_end_effectors(),
                n_affordances: catalog.n_affordances(),
            });
        }
        return Action::from_paper(e, c).ok_or(NotationError::Malformed {
            text: text.to_owned(),
            expected: "a pair `(e c)`",
        });
    }
    let (e, slot) = parse_assignment(catalog, text)?;
    Ok(Action::from_paper(e + 1, usize::from(slot)).expect("indices come from the catalog"))
}

/// The paper's vector, e.g. `(0 0 2)`.
pub fn format_state(state: &ContactState) -> String {
    let parts: Vec<String> = state.slots().iter().map(u8::to_string).collect();
    format!("({})", parts.join(" "))
}

/// The paper's pair, e.g. `(3 0)`.
pub fn format_action(action: Action) -> String {
    let (e, c) = action.to_paper();
    format!("({e} {c})")
}

/// Names, e.g. `LF open, arm on handle`. Slots must be in range for the catalog.
pub fn describe_state(catalog: &Catalog, state: &ContactState) -> String {
    let parts: Vec<String> = catalog
        .end_effectors()
        .iter()
        .zip(state.slots())
        .map(|(e, &k)| match k {
            0 => format!("{} open", e.name),
            k => format!(
                "{} on {}",
                e.name,
                catalog.affordances()[usize::from(k) - 1].name
            ),
        })
        .collect();
    parts.join(", ")
}

/// Names, e.g. `arm establishes handle`. Ids must be in range for the catalog.
pub fn describe_action(catalog: &Catalog, action: Action) -> String {
    match action {
        Action::Keep => "keep every contact".to_owned(),
        Action::Break(e) => format!("{} breaks its contact", catalog.ee_name(e)),
        Action::Establish(e, c) => {
            format!("{} establishes {}", catalog.ee_name(e), catalog.aff_name(c))
        }
    }
}
