//! State and admitted-action counts for small configurations, against numbers derived by hand
//! (the derivations are in the comments; "pairs" counts keep too, over all of S).
//!
//! Robot: four nonprehensile feet and a prehensile arm; defaults: at least 3 feet walking.
//! Affordances: handle (prehensile point), button (nonprehensile point), box_top (surface),
//! knob (prehensile point), wall (surface), taken in that order.

mod common;

use common::{affordances, quadruped_arm, rules};
use locoman_compiler::{ContactCap, ContactState, RuleConfig, RuleTable};

fn table(n_aff: usize, config: RuleConfig) -> RuleTable {
    RuleTable::build(rules(quadruped_arm(), affordances(n_aff), config))
}

/// (states, actions, admitted pairs over S, reachable states from all-open, admitted pairs
/// over the reachable states)
fn counts(t: &RuleTable) -> (u32, usize, u64, usize, u64) {
    let space = t.space();
    let reach = t
        .reachable_states(&ContactState::all_open(space.n_end_effectors()))
        .unwrap();
    let reach_pairs: u64 = reach
        .iter()
        .map(|&s| t.admitted_actions(s, None, None).unwrap().count() as u64)
        .sum();
    (
        space.n_states(),
        space.n_actions(),
        t.admitted_pairs(),
        reach.len(),
        reach_pairs,
    )
}

#[test]
fn one_affordance() {
    // S = 2^5 = 32, A = 1 + 5·2 = 11.
    // keep: 32. breaks: every closed slot, 5 · 16 = 80. establishes: only the arm may take the
    // prehensile handle, and only when it and every foot are open: 1. Total 113.
    // Reachable: all-open and arm-on-handle; each admits keep plus one switch: 4 pairs.
    assert_eq!(
        counts(&table(1, RuleConfig::default())),
        (32, 11, 113, 2, 4)
    );
}

#[test]
fn three_affordances() {
    // S = 4^5 = 1024, A = 1 + 5·4 = 21.
    // keep 1024; breaks 5 · 768 = 3840.
    // arm open (256 states of the feet): handle needs no foot on it, 3^4 = 81; button 81;
    // box_top 256 → 418.
    // a foot establishes only with the other three feet open (min 3): arm slot free (4);
    // button needs the arm off it (3), box_top any (4) → 7 per foot, 28.
    // Total 1024 + 3840 + 418 + 28 = 5310.
    // Reachable: at most one foot closed (on button or box_top) and any arm slot, button
    // held once: 4 + 4·3 + 4·4 = 32 states; per-state sums give 38 + 40 + 56 = 134 pairs.
    assert_eq!(
        counts(&table(3, RuleConfig::default())),
        (1024, 21, 5310, 32, 134)
    );
}

#[test]
fn five_affordances() {
    // S = 6^5 = 7776, A = 1 + 5·6 = 31.
    // keep 7776; breaks 5 · 6480 = 32400.
    // arm: three points need no foot on them, 3 · 5^4 = 1875; two surfaces 2 · 6^4 = 2592
    // → 4467. feet (other feet open, arm any): button 5, box_top 6, wall 6 → 17 each, 68.
    // Total 7776 + 32400 + 4467 + 68 = 44711.
    // Reachable: 6 (no foot closed) + 4·5 (a foot on button) + 4·6 + 4·6 (box_top, wall) = 74;
    // pairs 84 + 72 + 88 + 88 = 332.
    assert_eq!(
        counts(&table(5, RuleConfig::default())),
        (7776, 31, 44711, 74, 332)
    );
}

#[test]
fn three_affordances_without_support_rule() {
    // min 0: a foot f establishes whenever open. Others (3 feet + arm) 4^4 = 256:
    // button needs nobody else on it, 3^4 = 81; box_top 256 → 337 per foot, 1348.
    // Total 1024 + 3840 + 418 + 1348 = 6630.
    let config = RuleConfig {
        min_locomoting_feet: 0,
        ..RuleConfig::default()
    };
    assert_eq!(table(3, config).admitted_pairs(), 6630);
}

#[test]
fn three_affordances_arm_disabled() {
    // The arm's 418 establishes go: 5310 − 418 = 4892.
    let config = RuleConfig {
        disabled: vec!["arm".into()],
        ..RuleConfig::default()
    };
    assert_eq!(table(3, config).admitted_pairs(), 4892);
}

#[test]
fn three_affordances_one_contact_cap() {
    // Cap 1: establish only when no limb is closed. Arm: 3 targets; each foot: button and
    // box_top → 3 + 8 = 11. Total 1024 + 3840 + 11 = 4875.
    let config = RuleConfig {
        caps: vec![ContactCap {
            object: None,
            max: 1,
        }],
        ..RuleConfig::default()
    };
    assert_eq!(table(3, config).admitted_pairs(), 4875);
}
