//! The rule table: for every contact state, a bitset of the actions the table-stage rules admit.
//!
//! Layout: `bits` holds `words_per_state` = ⌈|A| / 64⌉ little-endian 64-bit words per state, in
//! state-index order; bit i of a row is the action with dense index i (keep is bit 0, always
//! set). Bits past |A| are zero. The history rule (no immediate undo) and the reach gate are
//! evaluated at query time; they are O(1) per action.
//!
//! Serialised form: `{ "rules": RuleSet, "bits": [u64] }`. It is deterministic (no maps, no
//! floats beyond the catalog's radii) and checked on load: the rule set is re-resolved and the
//! shape and padding of `bits` are checked; [`RuleTable::verify`] also recomputes the bits.
//!
//! Invariant: `bits` equals what [`RuleTable::build`] computes from `rules`.

use serde::ser::SerializeStruct;
use serde::{Deserialize, Serialize, Serializer};

use super::gate::{GateContext, Step};
use super::rule::{LimbMask, Stage, Verdict, Violation};
use super::set::RuleSet;
use crate::contact::{Action, ContactState, StateIndex, StateSpace};
use crate::error::{QueryError, TableError};

/// Precomputed admissibility of every (state, action) pair under the table-stage rules.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "RuleTableData")]
pub struct RuleTable {
    rules: RuleSet,
    words_per_state: usize,
    bits: Vec<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RuleTableData {
    rules: RuleSet,
    bits: Vec<u64>,
}

impl TryFrom<RuleTableData> for RuleTable {
    type Error = TableError;
    fn try_from(data: RuleTableData) -> Result<Self, Self::Error> {
        let space = data.rules.space();
        let words_per_state = words_per_state(space);
        let expected = words_per_state * space.n_states() as usize;
        if data.bits.len() != expected {
            return Err(TableError::Shape {
                got: data.bits.len(),
                expected,
            });
        }
        let tail = space.n_actions() % 64;
        if tail != 0 {
            let pad = !((1u64 << tail) - 1);
            for (s, row) in data.bits.chunks_exact(words_per_state).enumerate() {
                if row[words_per_state - 1] & pad != 0 {
                    return Err(TableError::Padding { state: s as u32 });
                }
            }
        }
        Ok(RuleTable {
            rules: data.rules,
            words_per_state,
            bits: data.bits,
        })
    }
}

impl Serialize for RuleTable {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("RuleTable", 2)?;
        s.serialize_field("rules", &self.rules)?;
        s.serialize_field("bits", &self.bits)?;
        s.end()
    }
}

fn words_per_state(space: &StateSpace) -> usize {
    space.n_actions().div_ceil(64)
}

/// ORs `value` into `row` starting at bit `offset`.
fn or_bits(row: &mut [u64], offset: usize, value: u128) {
    let (mut w, b) = (offset / 64, offset % 64);
    row[w] |= (value << b) as u64;
    let mut rest = value >> (64 - b);
    while rest != 0 {
        w += 1;
        row[w] |= rest as u64;
        rest >>= 64;
    }
}

/// Computes the table rows of `rules` into a fresh bit vector.
fn compute_bits(rules: &RuleSet) -> Vec<u64> {
    let catalog = rules.catalog();
    let space = rules.space();
    let (n_e, n_c) = (space.n_end_effectors(), space.n_affordances());
    let wps = words_per_state(space);
    let table_rules: Vec<_> = rules
        .rules()
        .iter()
        .filter(|r| r.stage() == Stage::Table)
        .collect();
    let all = if n_c == 64 {
        u64::MAX
    } else {
        (1u64 << n_c) - 1
    };
    let fresh = LimbMask {
        break_ok: true,
        establish: all,
    };
    let mut bits = vec![0u64; wps * space.n_states() as usize];
    let mut slots = vec![0u8; n_e];
    let mut masks = vec![fresh; n_e];
    for row in bits.chunks_exact_mut(wps) {
        masks.fill(fresh);
        for r in &table_rules {
            r.restrict(catalog, &slots, &mut masks);
        }
        row[0] |= 1; // keep
        for (e, m) in masks.iter().enumerate() {
            let value = (u128::from(m.establish) << 1) | u128::from(m.break_ok);
            or_bits(row, 1 + e * (n_c + 1), value);
        }
        // Next state: odometer over slots, limb 0 most significant.
        for s in slots.iter_mut().rev() {
            if usize::from(*s) < n_c {
                *s += 1;
                break;
            }
            *s = 0;
        }
    }
    bits
}

impl RuleTable {
    /// Precomputes the table of a rule set.
    pub fn build(rules: RuleSet) -> Self {
        let bits = compute_bits(&rules);
        RuleTable {
            words_per_state: words_per_state(rules.space()),
            rules,
            bits,
        }
    }

    /// Recomputes the bits and fails at the first difference (for tables loaded from a file).
    pub fn verify(&self) -> Result<(), TableError> {
        let fresh = compute_bits(&self.rules);
        let wps = self.words_per_state;
        for (i, (a, b)) in self.bits.iter().zip(&fresh).enumerate() {
            if a != b {
                let bit = (a ^ b).trailing_zeros() as usize;
                return Err(TableError::Mismatch {
                    state: (i / wps) as u32,
                    action_index: (i % wps) * 64 + bit,
                    stored: a >> bit & 1 == 1,
                });
            }
        }
        Ok(())
    }

    /// The rule set the table was built from.
    pub fn rules(&self) -> &RuleSet {
        &self.rules
    }

    /// The state and action spaces.
    pub fn space(&self) -> &StateSpace {
        self.rules.space()
    }

    /// 64-bit words per state row.
    pub fn words_per_state(&self) -> usize {
        self.words_per_state
    }

    /// The raw rows (see the module docs for the layout).
    pub fn bits(&self) -> &[u64] {
        &self.bits
    }

    /// Admitted (state, action) pairs over all of S under the table-stage rules, keep included.
    pub fn admitted_pairs(&self) -> u64 {
        self.bits.iter().map(|w| u64::from(w.count_ones())).sum()
    }

    fn row(&self, state: StateIndex) -> Result<&[u64], QueryError> {
        self.space().check_index(state)?;
        let start = state.0 as usize * self.words_per_state;
        Ok(&self.bits[start..start + self.words_per_state])
    }

    /// The table bit alone: whether the table-stage rules admit the pair.
    pub fn table_admits(&self, state: StateIndex, action: Action) -> Result<bool, QueryError> {
        let i = self.space().action_index(action)?;
        Ok(self.row(state)?[i / 64] >> (i % 64) & 1 == 1)
    }

    /// Whether every rule admits `action` in `state`, given the previous step (for
    /// no-immediate-undo) and the continuous state (for the reach gate); rules whose input is
    /// missing are not evaluated. A pruned verdict names the first pruning rule.
    pub fn admitted(
        &self,
        state: StateIndex,
        action: Action,
        prev: Option<Step>,
        gate: Option<&dyn GateContext>,
    ) -> Result<Verdict, QueryError> {
        let slots = self.space().state(state)?;
        let cx = self.rules.context(slots.slots(), action, prev, gate)?;
        let stages: &[Stage] = if self.table_admits(state, action)? {
            &[Stage::History, Stage::Gate]
        } else {
            // The table says no; the rules say why (they agree by construction).
            &[Stage::Table, Stage::History, Stage::Gate]
        };
        Ok(match self.rules.first_violation(&cx, stages) {
            Some(v) => Verdict::Pruned(v),
            None => Verdict::Admitted,
        })
    }

    /// The actions every rule admits in `state`, in action-index order (keep first).
    pub fn admitted_actions<'a>(
        &'a self,
        state: StateIndex,
        prev: Option<Step>,
        gate: Option<&'a dyn GateContext>,
    ) -> Result<impl Iterator<Item = Action> + 'a, QueryError> {
        let row = self.row(state)?;
        let slots = self.space().state(state)?;
        let undo = match prev {
            Some(step) => Some((step.action, self.rules.undo_of(step)?)),
            None => None,
        };
        let space = self.space();
        let dynamic: Vec<_> = self
            .rules
            .rules()
            .iter()
            .filter(|r| matches!(r.stage(), Stage::History | Stage::Gate))
            .collect();
        let catalog = self.rules.catalog();
        Ok(SetBits::new(row).filter_map(move |i| {
            let action = space.action_at(i)?;
            let cx = super::rule::Cx {
                catalog,
                slots: slots.slots(),
                action,
                prev: undo,
                gate,
            };
            dynamic
                .iter()
                .all(|r| r.check(&cx).is_ok())
                .then_some(action)
        }))
    }

    /// The first violation for `action`, if any (convenience over [`RuleTable::admitted`]).
    pub fn violation(
        &self,
        state: StateIndex,
        action: Action,
        prev: Option<Step>,
        gate: Option<&dyn GateContext>,
    ) -> Result<Option<Violation>, QueryError> {
        Ok(match self.admitted(state, action, prev, gate)? {
            Verdict::Admitted => None,
            Verdict::Pruned(v) => Some(v),
        })
    }

    /// States reachable from `start` through table-admitted actions, in index order. The
    /// history rule never removes a state from this set (it only forbids going straight
    /// back); the reach gate may, depending on x.
    pub fn reachable_states(&self, start: &ContactState) -> Result<Vec<StateIndex>, QueryError> {
        let space = self.space();
        let start = space.index(start)?;
        let mut seen = vec![false; space.n_states() as usize];
        seen[start.0 as usize] = true;
        let mut stack = vec![start];
        while let Some(s) = stack.pop() {
            for i in SetBits::new(self.row(s)?) {
                let Some(a) = space.action_at(i) else {
                    continue;
                };
                let next = space.apply_index(s, a)?;
                if !seen[next.0 as usize] {
                    seen[next.0 as usize] = true;
                    stack.push(next);
                }
            }
        }
        Ok(seen
            .iter()
            .enumerate()
            .filter(|(_, v)| **v)
            .map(|(i, _)| StateIndex(i as u32))
            .collect())
    }
}

/// Indices of the set bits of a row.
struct SetBits<'a> {
    row: &'a [u64],
    word: usize,
    current: u64,
}

impl<'a> SetBits<'a> {
    fn new(row: &'a [u64]) -> Self {
        SetBits {
            row,
            word: 0,
            current: row.first().copied().unwrap_or(0),
        }
    }
}

impl Iterator for SetBits<'_> {
    type Item = usize;
    fn next(&mut self) -> Option<usize> {
        while self.current == 0 {
            self.word += 1;
            self.current = *self.row.get(self.word)?;
        }
        let bit = self.current.trailing_zeros() as usize;
        self.current &= self.current - 1;
        Some(self.word * 64 + bit)
    }
}

#[cfg(test)]
mod tests {
    //! Each table rule's fused mask form against its definition, one rule at a time and
    //! exhaustively over S × A (the table ANDs rules together, which could hide a wrong mask).

    use super::*;
    use crate::contact::{
        Affordance, AffordanceKind, Catalog, ContactType, EndEffector, LimbCategory,
    };
    use crate::rules::config::{ContactCap, ForbidPairing, RuleConfig};

    fn ee(name: &str, category: LimbCategory, contact: ContactType) -> EndEffector {
        EndEffector {
            name: name.into(),
            category,
            contact,
            reach_radius: None,
        }
    }

    fn catalogs() -> Vec<RuleSet> {
        use AffordanceKind::*;
        use ContactType::*;
        use LimbCategory::*;
        let affs = |kinds: &[(AffordanceKind, &str)]| -> Vec<Affordance> {
            kinds
                .iter()
                .enumerate()
                .map(|(i, (k, o))| Affordance {
                    name: format!("c{i}"),
                    object: (*o).into(),
                    kind: *k,
                })
                .collect()
        };
        let config = RuleConfig {
            min_locomoting_feet: 2,
            disabled: vec!["b".into()],
            no_immediate_undo: true,
            forbid: vec![ForbidPairing {
                end_effector: "a".into(),
                affordance: "c1".into(),
            }],
            caps: vec![
                ContactCap {
                    object: Some("door".into()),
                    max: 1,
                },
                ContactCap {
                    object: None,
                    max: 2,
                },
            ],
        };
        let robots = vec![
            vec![
                ee("a", Foot, Nonprehensile),
                ee("b", Foot, Prehensile),
                ee("c", Foot, Nonprehensile),
                ee("d", Arm, Prehensile),
            ],
            vec![
                ee("a", Arm, Prehensile),
                ee("b", Arm, Nonprehensile),
                ee("c", Foot, Nonprehensile),
            ],
        ];
        let objects = affs(&[
            (PrehensilePoint, "door"),
            (NonprehensilePoint, "door"),
            (NonprehensileSurface, "box"),
            (NonprehensilePoint, "box"),
        ]);
        robots
            .into_iter()
            .map(|r| {
                RuleSet::new(Catalog::new(r, objects.clone()).unwrap(), config.clone()).unwrap()
            })
            .collect()
    }

    #[test]
    fn each_mask_matches_its_definition() {
        for set in catalogs() {
            let space = set.space();
            let n_c = space.n_affordances();
            let mut checked = 0;
            for rule in set.rules().iter().filter(|r| r.stage() == Stage::Table) {
                for s in space.states() {
                    let state = space.state(s).unwrap();
                    let mut masks = vec![
                        LimbMask {
                            break_ok: true,
                            establish: (1 << n_c) - 1,
                        };
                        space.n_end_effectors()
                    ];
                    rule.restrict(set.catalog(), state.slots(), &mut masks);
                    for a in space.actions() {
                        let by_mask = match a {
                            Action::Keep => true,
                            Action::Break(e) => masks[e.index()].break_ok,
                            Action::Establish(e, c) => masks[e.index()].establish >> c.0 & 1 == 1,
                        };
                        let cx = set.context(state.slots(), a, None, None).unwrap();
                        assert_eq!(
                            by_mask,
                            rule.check(&cx).is_ok(),
                            "rule {} state {:?} action {a:?}",
                            rule.name,
                            state
                        );
                        checked += 1;
                    }
                }
            }
            assert!(checked > 0);
        }
    }

    #[test]
    fn or_bits_crosses_words() {
        let mut row = [0u64; 3];
        or_bits(&mut row, 60, (1u128 << 65) - 1);
        assert_eq!(row[0], 0xF << 60);
        assert_eq!(row[1], (1 << 61) - 1);
        assert_eq!(row[2], 0);
        let mut row = [0u64; 2];
        or_bits(&mut row, 63, 0b11);
        assert_eq!(row, [1 << 63, 1]);
        let mut row = [0u64; 2];
        or_bits(&mut row, 64, 0b101);
        assert_eq!(row, [0, 0b101]);
    }
}
