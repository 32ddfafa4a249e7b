//! Contact switching actions a = (e, c) of the paper.
//!
//! (The paper writes the action space as {0..n_e} × {0..n_e}; the second factor indexes object
//! contacts, so it is {0..n_c}.)
//!
//! In the paper's 1-based notation, e = 0 keeps every contact, c = 0 breaks limb e's contact and
//! any other c makes limb e establish object contact c. Here the same three cases are an enum
//! with 0-based ids, so "keep" has one representation and a keep cannot carry a contact.
//! Action indices (used by rule tables) are dense: keep is 0 and (e, c) with e ≥ 1 is
//! 1 + (e − 1)(n_c + 1) + c.

use serde::{Deserialize, Serialize};

use super::catalog::{AffordanceId, EndEffectorId};

/// One contact switch: at most one limb changes (the paper's structural rule).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// e = 0: every limb keeps its contact state; the robot moves within the mode.
    Keep,
    /// (e, 0): limb e breaks its closed contact and becomes open.
    Break(EndEffectorId),
    /// (e, c): limb e establishes object contact c.
    Establish(EndEffectorId, AffordanceId),
}

impl Action {
    /// Builds an action from the paper's 1-based pair (e, c). As in Eq. 3, e = 0 keeps every
    /// contact whatever c says. Range checks against a catalog are the state space's job.
    pub fn from_paper(e: usize, c: usize) -> Option<Action> {
        if e == 0 {
            return Some(Action::Keep);
        }
        let limb = EndEffectorId(u16::try_from(e - 1).ok()?);
        if c == 0 {
            Some(Action::Break(limb))
        } else {
            Some(Action::Establish(
                limb,
                AffordanceId(u16::try_from(c - 1).ok()?),
            ))
        }
    }

    /// The paper's 1-based pair (e, c); keep is (0, 0).
    pub fn to_paper(self) -> (usize, usize) {
        match self {
            Action::Keep => (0, 0),
            Action::Break(e) => (e.index() + 1, 0),
            Action::Establish(e, c) => (e.index() + 1, c.index() + 1),
        }
    }

    /// The limb this action changes, if any.
    pub fn limb(self) -> Option<EndEffectorId> {
        match self {
            Action::Keep => None,
            Action::Break(e) | Action::Establish(e, _) => Some(e),
        }
    }

    /// The slot code limb [`Action::limb`] gets: 0 for open, c + 1 for object contact c.
    pub(crate) fn new_slot(self) -> u8 {
        match self {
            Action::Keep => 0,
            Action::Break(_) => 0,
            Action::Establish(_, c) => c.0 as u8 + 1,
        }
    }
}
