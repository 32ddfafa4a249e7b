//! Contact states S = {0..n_c}^{n_e}, their mixed-radix index, and the transition map Γ.
//!
//! A state holds one slot per end effector: 0 is open, k ≥ 1 is object contact k − 1 (the
//! paper's 1-based contact index). The index reads the slots as digits of a number in base
//! n_c + 1 with limb 0 the most significant, so the paper's vector (0 0 2) with n_c = 2 has
//! index 2 and indices grow in the lexicographic order of the vectors.
//!
//! Invariant of a [`StateSpace`]: its catalog passed validation, so n_states ≤ `MAX_STATES`
//! fits a `u32` and every slot fits a `u8`.

use serde::{Deserialize, Serialize};

use super::action::Action;
use super::catalog::{AffordanceId, Catalog, EndEffectorId, state_count};
use crate::error::QueryError;

/// A contact state: one slot per end effector (0 open, k = object contact k − 1).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ContactState(Vec<u8>);

impl ContactState {
    /// The state with every limb open.
    pub fn all_open(n_end_effectors: usize) -> Self {
        ContactState(vec![0; n_end_effectors])
    }

    /// A state from raw slots; check it with [`StateSpace::index`] before use.
    pub fn from_slots(slots: Vec<u8>) -> Self {
        ContactState(slots)
    }

    /// The raw slots (0 open, k = object contact k − 1).
    pub fn slots(&self) -> &[u8] {
        &self.0
    }

    /// What limb `e` holds, if anything. Panics on a limb outside the state.
    pub fn contact(&self, e: EndEffectorId) -> Option<AffordanceId> {
        match self.0[e.index()] {
            0 => None,
            k => Some(AffordanceId(u16::from(k) - 1)),
        }
    }

    /// Whether limb `e` is open.
    pub fn is_open(&self, e: EndEffectorId) -> bool {
        self.0[e.index()] == 0
    }
}

/// Dense index of a contact state in its [`StateSpace`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct StateIndex(pub u32);

/// The state and action spaces of one catalog, with the transition map Γ.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateSpace {
    n_end_effectors: usize,
    n_affordances: usize,
    n_states: u32,
    /// `weights[e]` = (n_c + 1)^(n_e − 1 − e): the place value of limb e's digit.
    weights: Vec<u32>,
}

impl StateSpace {
    /// The spaces spanned by a catalog.
    pub fn new(catalog: &Catalog) -> Self {
        let n_e = catalog.n_end_effectors();
        let n_c = catalog.n_affordances();
        let radix = n_c as u32 + 1;
        let mut weights = vec![1u32; n_e];
        for e in (0..n_e.saturating_sub(1)).rev() {
            weights[e] = weights[e + 1] * radix;
        }
        StateSpace {
            n_end_effectors: n_e,
            n_affordances: n_c,
            n_states: state_count(n_e, n_c) as u32,
            weights,
        }
    }

    /// n_e.
    pub fn n_end_effectors(&self) -> usize {
        self.n_end_effectors
    }

    /// n_c.
    pub fn n_affordances(&self) -> usize {
        self.n_affordances
    }

    /// |S| = (n_c + 1)^n_e.
    pub fn n_states(&self) -> u32 {
        self.n_states
    }

    /// |A| = 1 + n_e (n_c + 1): keep, then a break and n_c establishes per limb.
    pub fn n_actions(&self) -> usize {
        1 + self.n_end_effectors * (self.n_affordances + 1)
    }

    /// The index of a state, or why it is not a state of this space.
    pub fn index(&self, state: &ContactState) -> Result<StateIndex, QueryError> {
        if state.0.len() != self.n_end_effectors {
            return Err(QueryError::StateLength {
                got: state.0.len(),
                expected: self.n_end_effectors,
            });
        }
        let mut index = 0u32;
        for (e, &slot) in state.0.iter().enumerate() {
            if usize::from(slot) > self.n_affordances {
                return Err(QueryError::SlotOutOfRange {
                    limb: e,
                    slot,
                    n_affordances: self.n_affordances,
                });
            }
            index += u32::from(slot) * self.weights[e];
        }
        Ok(StateIndex(index))
    }

    /// The state with this index.
    pub fn state(&self, index: StateIndex) -> Result<ContactState, QueryError> {
        self.check_index(index)?;
        Ok(ContactState(
            (0..self.n_end_effectors)
                .map(|e| self.slot_at(index, e))
                .collect(),
        ))
    }

    /// Fails unless `index` names a state of this space.
    pub fn check_index(&self, index: StateIndex) -> Result<(), QueryError> {
        if index.0 >= self.n_states {
            return Err(QueryError::StateIndexOutOfRange {
                index: index.0,
                n_states: self.n_states,
            });
        }
        Ok(())
    }

    /// Limb `e`'s slot in the state with this index (index assumed in range).
    pub(crate) fn slot_at(&self, index: StateIndex, e: usize) -> u8 {
        ((index.0 / self.weights[e]) % (self.n_affordances as u32 + 1)) as u8
    }

    /// Fails unless the action's limb and contact exist in this space.
    pub fn check_action(&self, action: Action) -> Result<(), QueryError> {
        if let Some(e) = action.limb()
            && e.index() >= self.n_end_effectors
        {
            return Err(QueryError::LimbOutOfRange {
                limb: e.index(),
                n_end_effectors: self.n_end_effectors,
            });
        }
        if let Action::Establish(_, c) = action
            && c.index() >= self.n_affordances
        {
            return Err(QueryError::AffordanceOutOfRange {
                affordance: c.index(),
                n_affordances: self.n_affordances,
            });
        }
        Ok(())
    }

    /// The dense index of an action (keep 0; (e, c) at 1 + (e − 1)(n_c + 1) + c, 1-based e).
    pub fn action_index(&self, action: Action) -> Result<usize, QueryError> {
        self.check_action(action)?;
        let (e, c) = action.to_paper();
        Ok(if e == 0 {
            0
        } else {
            1 + (e - 1) * (self.n_affordances + 1) + c
        })
    }

    /// The action with this dense index.
    pub fn action_at(&self, index: usize) -> Option<Action> {
        if index >= self.n_actions() {
            return None;
        }
        if index == 0 {
            return Some(Action::Keep);
        }
        let radix = self.n_affordances + 1;
        Action::from_paper(1 + (index - 1) / radix, (index - 1) % radix)
    }

    /// All actions in index order.
    pub fn actions(&self) -> impl Iterator<Item = Action> + '_ {
        (0..self.n_actions()).filter_map(|i| self.action_at(i))
    }

    /// All states in index order.
    pub fn states(&self) -> impl Iterator<Item = StateIndex> + use<> {
        (0..self.n_states).map(StateIndex)
    }

    /// The transition map Γ of the paper's Eq. 3: `s'[i] = s[i]` for i ≠ e, `s'[e] = c`
    /// (the paper prints `s_k[1]` for `s_k[i]`). Γ applies no rules: breaking an open limb leaves
    /// it open, establishing from a closed one switches it.
    pub fn apply(&self, state: &ContactState, action: Action) -> Result<ContactState, QueryError> {
        self.index(state)?;
        self.check_action(action)?;
        let mut next = state.clone();
        if let Some(e) = action.limb() {
            next.0[e.index()] = action.new_slot();
        }
        Ok(next)
    }

    /// Γ on indices, without decoding the state.
    pub fn apply_index(&self, state: StateIndex, action: Action) -> Result<StateIndex, QueryError> {
        self.check_index(state)?;
        self.check_action(action)?;
        Ok(match action.limb() {
            None => state,
            Some(e) => {
                let old = u32::from(self.slot_at(state, e.index()));
                let new = u32::from(action.new_slot());
                StateIndex(state.0 - old * self.weights[e.index()] + new * self.weights[e.index()])
            }
        })
    }

    /// The single action taking `from` to `to`, or the limbs that both change when more than
    /// one does (the paper's one-limb-per-action rule makes such pairs unreachable in one step).
    pub fn action_between(
        &self,
        from: &ContactState,
        to: &ContactState,
    ) -> Result<Result<Action, (EndEffectorId, EndEffectorId)>, QueryError> {
        self.index(from)?;
        self.index(to)?;
        let mut changed = (0..self.n_end_effectors).filter(|&e| from.0[e] != to.0[e]);
        let Some(first) = changed.next() else {
            return Ok(Ok(Action::Keep));
        };
        if let Some(second) = changed.next() {
            return Ok(Err((
                EndEffectorId(first as u16),
                EndEffectorId(second as u16),
            )));
        }
        let e = EndEffectorId(first as u16);
        Ok(Ok(match to.0[first] {
            0 => Action::Break(e),
            k => Action::Establish(e, AffordanceId(u16::from(k) - 1)),
        }))
    }
}
