//! Property tests against the independent brute-force evaluator in `common`:
//! every admitted action meets every rule, every pruned one breaks at least one (and the
//! verdict names a rule that is really broken), for the table, the reference evaluator and the
//! admitted-action iterator, on random catalogs, configurations, states, previous steps and
//! positions.

mod common;

use common::{BruteInput, Plain, brute, brute_name, gamma};
use locoman_compiler::{
    Action, Affordance, AffordanceKind, Catalog, ContactCap, ContactState, ContactType,
    EndEffector, ForbidPairing, GateFns, LimbCategory, RuleConfig, RuleSet, RuleTable, Step,
    Verdict,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

#[derive(Clone, Debug)]
struct Case {
    ees: Vec<EndEffector>,
    affs: Vec<Affordance>,
    config: RuleConfig,
    roots: Vec<[f64; 3]>,
    positions: Vec<[f64; 3]>,
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-1.5f64..1.5, -1.5f64..1.5, -0.5f64..0.5]
}

fn case() -> impl Strategy<Value = Case> {
    sized_case(1..=4, 0..=4)
}

/// Few limbs, many contacts: rows of two or more 64-bit words.
fn wide_case() -> impl Strategy<Value = Case> {
    sized_case(2..=2, 32..=45)
}

fn sized_case(
    n_e: std::ops::RangeInclusive<usize>,
    n_c: std::ops::RangeInclusive<usize>,
) -> impl Strategy<Value = Case> {
    (n_e, n_c)
        .prop_flat_map(|(n_e, n_c)| {
            let ees = prop::collection::vec(
                (any::<bool>(), any::<bool>(), prop::option::of(0.3f64..1.5)),
                n_e,
            );
            let affs = prop::collection::vec((0u8..3, 0u8..2), n_c);
            let forbid = prop::collection::vec((0..n_e, 0..n_c.max(1)), 0..3);
            let caps = prop::collection::vec((0u8..3, 0u8..4), 0..3);
            let disabled = prop::collection::vec(any::<bool>(), n_e);
            (
                ees,
                affs,
                forbid,
                caps,
                disabled,
                (0u8..=4, any::<bool>()),
                prop::collection::vec(point(), n_e),
                prop::collection::vec(point(), n_c),
            )
        })
        .prop_map(
            |(ees, affs, forbid, caps, disabled, (min_feet, no_undo), roots, positions)| {
                let ees: Vec<EndEffector> = ees
                    .into_iter()
                    .enumerate()
                    .map(|(i, (is_foot, prehensile, reach))| EndEffector {
                        name: format!("e{i}"),
                        category: if is_foot {
                            LimbCategory::Foot
                        } else {
                            LimbCategory::Arm
                        },
                        contact: if prehensile {
                            ContactType::Prehensile
                        } else {
                            ContactType::Nonprehensile
                        },
                        reach_radius: reach,
                    })
                    .collect();
                let kinds = [
                    AffordanceKind::PrehensilePoint,
                    AffordanceKind::NonprehensilePoint,
                    AffordanceKind::NonprehensileSurface,
                ];
                let affs: Vec<Affordance> = affs
                    .into_iter()
                    .enumerate()
                    .map(|(i, (k, o))| Affordance {
                        name: format!("c{i}"),
                        object: format!("o{o}"),
                        kind: kinds[usize::from(k)],
                    })
                    .collect();
                let n_c = affs.len();
                let forbid = if n_c == 0 {
                    Vec::new()
                } else {
                    forbid
                        .into_iter()
                        .map(|(e, c)| ForbidPairing {
                            end_effector: format!("e{e}"),
                            affordance: format!("c{c}"),
                        })
                        .collect()
                };
                let caps = caps
                    .into_iter()
                    .filter_map(|(scope, max)| {
                        let object = match scope {
                            0 => None,
                            o => Some(format!("o{}", o - 1)),
                        };
                        if let Some(o) = &object
                            && !affs.iter().any(|a| a.object == *o)
                        {
                            return None;
                        }
                        Some(ContactCap { object, max })
                    })
                    .collect();
                let disabled = ees
                    .iter()
                    .zip(disabled)
                    .filter(|(_, d)| *d)
                    .map(|(e, _)| e.name.clone())
                    .collect();
                Case {
                    config: RuleConfig {
                        min_locomoting_feet: min_feet,
                        disabled,
                        no_immediate_undo: no_undo,
                        forbid,
                        caps,
                    },
                    ees,
                    affs,
                    roots,
                    positions,
                }
            },
        )
}

fn build(case: &Case) -> (Plain, RuleTable) {
    let set = RuleSet::new(
        Catalog::new(case.ees.clone(), case.affs.clone()).unwrap(),
        case.config.clone(),
    )
    .unwrap();
    (
        Plain::from_inputs(&case.ees, &case.affs, &case.config),
        RuleTable::build(set),
    )
}

/// Checks one verdict against the brute-force outcomes.
fn agree(
    p: &Plain,
    set: &RuleSet,
    verdict: &Verdict,
    outcomes: &[(String, Option<bool>)],
) -> Result<(), TestCaseError> {
    let all_met = outcomes.iter().all(|(_, ok)| ok.unwrap_or(true));
    match verdict {
        Verdict::Admitted => prop_assert!(all_met, "admitted but brute force breaks: {outcomes:?}"),
        Verdict::Pruned(v) => {
            let name = brute_name(p, set, &set.rule(v.rule).unwrap().name);
            let broken = outcomes
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, ok)| *ok == Some(false));
            prop_assert_eq!(
                broken,
                Some(true),
                "pruned by {} but brute force says {:?}",
                name,
                outcomes
            );
        }
    }
    Ok(())
}

proptest! {
    // A fixed seed: CI runs are reproducible; change the seed to explore further.
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x10C0_4A11),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Exhaustively over S × A for a random configuration, without history or gate: the table
    /// bit, the reference evaluator and the brute force agree.
    #[test]
    fn table_matches_brute_force_everywhere(case in case()) {
        let (p, table) = build(&case);
        let set = table.rules();
        let space = table.space();
        for s in space.states() {
            let slots: Vec<usize> =
                space.state(s).unwrap().slots().iter().map(|&k| usize::from(k)).collect();
            for a in space.actions() {
                let outcomes = brute(&p, &BruteInput {
                    state: &slots, action: a.to_paper(), prev: None, gate: None,
                });
                let verdict = table.admitted(s, a, None, None).unwrap();
                agree(&p, set, &verdict, &outcomes)?;
                let reference = set.check(s, a, None, None).unwrap();
                prop_assert_eq!(verdict, reference);
                // No history or gate given: the table bit alone decides.
                prop_assert_eq!(table.table_admits(s, a).unwrap(), verdict.is_admitted());
            }
        }
    }

    /// As above on rows wider than one word.
    #[test]
    fn wide_tables_match_brute_force(case in wide_case()) {
        let (p, table) = build(&case);
        let set = table.rules();
        let space = table.space();
        prop_assert!(table.words_per_state() >= 2);
        for s in space.states().step_by(7) {
            let slots: Vec<usize> =
                space.state(s).unwrap().slots().iter().map(|&k| usize::from(k)).collect();
            for a in space.actions() {
                let outcomes = brute(&p, &BruteInput {
                    state: &slots, action: a.to_paper(), prev: None, gate: None,
                });
                let verdict = table.admitted(s, a, None, None).unwrap();
                agree(&p, set, &verdict, &outcomes)?;
                prop_assert_eq!(table.table_admits(s, a).unwrap(), verdict.is_admitted());
            }
        }
    }

    /// With a previous step and positions: verdicts and the admitted-action iterator agree
    /// with the brute force.
    #[test]
    fn dynamic_rules_match_brute_force(
        case in case(),
        prev_seed in any::<u64>(),
        action_seed in any::<u64>(),
    ) {
        let (p, table) = build(&case);
        let set = table.rules();
        let space = table.space();
        let prev_state = prop_state(space.n_states(), prev_seed);
        let prev_action = space.action_at((prev_seed >> 32) as usize % space.n_actions()).unwrap();
        let state = space.apply_index(prev_state, prev_action).unwrap();
        let prev = Step { from: prev_state, action: prev_action };
        let gate = GateFns {
            limb_root: |e: locoman_compiler::EndEffectorId| case.roots[e.index()],
            affordance_position: |c: locoman_compiler::AffordanceId| case.positions[c.index()],
        };
        let before: Vec<usize> =
            space.state(prev_state).unwrap().slots().iter().map(|&k| usize::from(k)).collect();
        let now = gamma(&before, prev_action.to_paper());
        prop_assert_eq!(
            space.state(state).unwrap(),
            ContactState::from_slots(now.iter().map(|&k| k as u8).collect())
        );
        let admitted: Vec<Action> =
            table.admitted_actions(state, Some(prev), Some(&gate)).unwrap().collect();
        for a in space.actions() {
            let outcomes = brute(&p, &BruteInput {
                state: &now,
                action: a.to_paper(),
                prev: Some((&before, prev_action.to_paper())),
                gate: Some((&case.roots, &case.positions)),
            });
            let verdict = table.admitted(state, a, Some(prev), Some(&gate)).unwrap();
            agree(&p, set, &verdict, &outcomes)?;
            prop_assert_eq!(verdict, set.check(state, a, Some(prev), Some(&gate)).unwrap());
            prop_assert_eq!(admitted.contains(&a), verdict.is_admitted());
        }
        // Spot-check one action's explanation agrees with its verdict.
        let a = space.action_at(action_seed as usize % space.n_actions()).unwrap();
        let x = set.explain(state, a, Some(prev), Some(&gate)).unwrap();
        let prunes = x.findings.iter().filter(|f| f.outcome == locoman_compiler::Outcome::Prunes).count();
        prop_assert_eq!(prunes == 0, x.verdict.is_admitted());
    }
}

fn prop_state(n_states: u32, seed: u64) -> locoman_compiler::StateIndex {
    locoman_compiler::StateIndex((seed % u64::from(n_states)) as u32)
}
