//! [`StructureTable`]: the contact structures of every admitted (state, action) pair of a
//! variant, for every gait situation a segment can start in, in a compact encoding for packs.
//!
//! Encoding: an end effector's phase list depends only on its own slots before and after the
//! action, on whether the gait is kept and on the gait situation, so identical lists repeat
//! across pairs. The table stores each distinct phase list once (`plans`) and, per gait
//! situation and per admitted pair (states in index order, actions in dense-index order, as
//! the rule table enumerates them), one entry per end effector (`entries`, flat): the plan's
//! index plus one. A pair whose mode cannot be expressed (a foot holding a grasp point in a state the
//! rules never reach, two objects at once) has [`INEXPRESSIBLE`] (0) in every slot; its reason
//! is recomputed on demand. Small entries keep MessagePack at one byte each. The driven object
//! and the touching end effectors follow from the slots, so they are not stored.
//!
//! Invariant: [`StructureTable::build`] is a pure function of the [`OcpProblem`] and the
//! [`RuleTable`]; [`StructureTable::verify`] rebuilds and compares, so a loaded table is
//! exactly what the compiler would make.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::mode::{ModeError, ModeStructure};
use super::phase::Phase;
use super::problem::OcpProblem;
use crate::contact::{Action, StateIndex};
use crate::rules::RuleTable;

/// The entry of an end effector in a pair whose mode cannot be expressed.
pub const INEXPRESSIBLE: u32 = 0;

/// The structures of every admitted pair, deduplicated per end-effector phase list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StructureTable {
    /// Global start step of each gait situation (`GridGait::segment_starts`).
    pub segment_starts: Vec<usize>,
    /// Number of end effectors (entries per pair).
    pub n_end_effectors: usize,
    /// Number of admitted pairs per gait situation.
    pub n_pairs: usize,
    /// Distinct per-end-effector phase lists.
    pub plans: Vec<Vec<Phase>>,
    /// `segment_starts.len() × n_pairs × n_end_effectors` entries: plan index + 1, or
    /// [`INEXPRESSIBLE`].
    pub entries: Vec<u32>,
}

/// The admitted (state, action) pairs of a table, in table order.
pub fn admitted_pairs(table: &RuleTable) -> Vec<(StateIndex, Action)> {
    let space = table.space();
    space
        .states()
        .flat_map(|s| {
            table
                .admitted_actions(s, None, None)
                .expect("every state of the space is in its table")
                .map(move |a| (s, a))
        })
        .collect()
}

impl StructureTable {
    /// The structures of every pair of `table` the table-stage rules admit.
    pub fn build(problem: &OcpProblem, table: &RuleTable) -> StructureTable {
        let pairs = admitted_pairs(table);
        let space = table.space();
        let n_ee = space.n_end_effectors();
        let starts = problem.modes.gait.segment_starts(problem.grid().intervals);
        let mut plans: Vec<Vec<Phase>> = Vec::new();
        let mut entries = Vec::with_capacity(starts.len() * pairs.len() * n_ee);
        // (end effector, slot before, slot after, gait kept) → plan index (None: inexpressible).
        let mut memo: HashMap<(usize, u8, u8, bool), Option<u32>> = HashMap::new();
        let mut row = vec![0u32; n_ee];
        for &start in &starts {
            memo.clear();
            for &(s, a) in &pairs {
                let from = space.state(s).expect("admitted states exist");
                let to = space.apply(&from, a).expect("admitted actions apply");
                let mut ok = problem.modes.drive(&from, &to).is_ok();
                let kept = problem.modes.gait_kept(&from, &to);
                for (e, slot) in row.iter_mut().enumerate() {
                    if !ok {
                        break;
                    }
                    let (x, y) = (from.slots()[e], to.slots()[e]);
                    let plan = *memo.entry((e, x, y, kept)).or_insert_with(|| {
                        let phases = problem.modes.limb_phases(e, start, x, y, kept).ok()?;
                        Some(intern(&mut plans, phases))
                    });
                    match plan {
                        Some(i) => *slot = i,
                        None => ok = false,
                    }
                }
                if ok {
                    entries.extend_from_slice(&row);
                } else {
                    entries.extend(std::iter::repeat_n(INEXPRESSIBLE, n_ee));
                }
            }
        }
        StructureTable {
            segment_starts: starts,
            n_end_effectors: n_ee,
            n_pairs: pairs.len(),
            plans,
            entries,
        }
    }

    /// Whether the table is what [`Self::build`] makes from `problem` and `table`.
    pub fn verify(&self, problem: &OcpProblem, table: &RuleTable) -> Result<(), String> {
        let fresh = StructureTable::build(problem, table);
        if fresh.segment_starts != self.segment_starts
            || fresh.n_pairs != self.n_pairs
            || fresh.n_end_effectors != self.n_end_effectors
        {
            return Err(format!(
                "OCP structure table shape {} × {} × {} disagrees with the rules' {} × {} × {}",
                self.segment_starts.len(),
                self.n_pairs,
                self.n_end_effectors,
                fresh.segment_starts.len(),
                fresh.n_pairs,
                fresh.n_end_effectors
            ));
        }
        if fresh != *self {
            return Err("the stored OCP structures disagree with the IR".into());
        }
        Ok(())
    }

    /// Number of stored structures (pairs × gait situations), inexpressible pairs included.
    pub fn n_structures(&self) -> usize {
        self.segment_starts.len() * self.n_pairs
    }

    /// Number of structures whose mode cannot be expressed.
    pub fn n_inexpressible(&self) -> usize {
        self.entries
            .chunks(self.n_end_effectors.max(1))
            .filter(|c| c.first() == Some(&INEXPRESSIBLE))
            .count()
    }

    /// The structure of pair `pair` (index in [`admitted_pairs`] order) in gait situation
    /// `situation`, for the given states (the pair's), with the driven object and the
    /// touching end effectors derived from them; an inexpressible mode gives its reason.
    pub fn mode(
        &self,
        problem: &OcpProblem,
        situation: usize,
        pair: usize,
        from: &crate::contact::ContactState,
        to: &crate::contact::ContactState,
    ) -> Option<Result<ModeStructure, ModeError>> {
        if situation >= self.segment_starts.len() || pair >= self.n_pairs {
            return None;
        }
        let n = self.n_end_effectors;
        let at = (situation * self.n_pairs + pair) * n;
        let row = self.entries.get(at..at + n)?;
        if row.first() == Some(&INEXPRESSIBLE) {
            let start = self.segment_starts[situation];
            return Some(problem.mode(start, from, to));
        }
        let contacts = row
            .iter()
            .map(|&i| self.plans.get((i as usize).checked_sub(1)?).cloned())
            .collect::<Option<Vec<_>>>()?;
        let (object, touching) = match problem.modes.drive(from, to) {
            Ok(d) => d,
            Err(e) => return Some(Err(e)),
        };
        Some(Ok(ModeStructure {
            contacts,
            object,
            touching,
        }))
    }
}

/// The entry of `phases`: its index in `plans` + 1, appended when new (first-occurrence order, so the table
/// is deterministic).
fn intern(plans: &mut Vec<Vec<Phase>>, phases: Vec<Phase>) -> u32 {
    if let Some(i) = plans.iter().position(|p| *p == phases) {
        return i as u32 + 1;
    }
    plans.push(phases);
    plans.len() as u32
}
