//! The state space encoding, the action indexing, the transition map Γ (Eq. 3), the text
//! notation, and catalog validation.

mod common;

use common::{aff, affordances, arm, foot, quadruped_arm};
use locoman_compiler::contact::notation::{
    describe_state, format_action, format_state, parse_action, parse_state,
};
use locoman_compiler::{
    Action, AffordanceId, AffordanceKind, Catalog, CatalogError, ContactState, EndEffectorId,
    QueryError, StateIndex, StateSpace,
};

fn catalog(n: usize) -> Catalog {
    Catalog::new(quadruped_arm(), affordances(n)).unwrap()
}

#[test]
fn mixed_radix_index_is_a_bijection_in_lexicographic_order() {
    let cat = catalog(2);
    let space = StateSpace::new(&cat);
    assert_eq!(space.n_states(), 243);
    let mut previous: Option<ContactState> = None;
    for s in space.states() {
        let state = space.state(s).unwrap();
        assert_eq!(space.index(&state).unwrap(), s);
        if let Some(p) = previous {
            assert!(
                p < state,
                "indices follow the lexicographic order of the vectors"
            );
        }
        previous = Some(state);
    }
    // The paper's example: (0 0 2) has index 2 with n_c = 2 (here padded to five limbs).
    let s = ContactState::from_slots(vec![0, 0, 0, 0, 2]);
    assert_eq!(space.index(&s).unwrap(), StateIndex(2));
    let s = ContactState::from_slots(vec![1, 0, 0, 0, 0]);
    assert_eq!(space.index(&s).unwrap(), StateIndex(81));
    assert_eq!(
        space.index(&ContactState::from_slots(vec![0, 0, 3, 0, 0])),
        Err(QueryError::SlotOutOfRange {
            limb: 2,
            slot: 3,
            n_affordances: 2
        })
    );
    assert!(space.index(&ContactState::all_open(4)).is_err());
    assert!(space.state(StateIndex(243)).is_err());
}

#[test]
fn action_indices_are_dense_and_match_the_paper_pairs() {
    let space = StateSpace::new(&catalog(3));
    assert_eq!(space.n_actions(), 21);
    for i in 0..space.n_actions() {
        let a = space.action_at(i).unwrap();
        assert_eq!(space.action_index(a).unwrap(), i);
        let (e, c) = a.to_paper();
        assert_eq!(Action::from_paper(e, c), Some(a));
        if e > 0 {
            assert_eq!(i, 1 + (e - 1) * 4 + c);
        }
    }
    assert_eq!(space.action_at(21), None);
    // e = 0 keeps whatever c says (Eq. 3: no limb matches a[1] = 0).
    assert_eq!(Action::from_paper(0, 2), Some(Action::Keep));
    assert!(space.check_action(Action::Break(EndEffectorId(5))).is_err());
    assert!(
        space
            .check_action(Action::Establish(EndEffectorId(0), AffordanceId(3)))
            .is_err()
    );
}

#[test]
fn transition_map_changes_only_the_named_limb() {
    let space = StateSpace::new(&catalog(3));
    for s in space.states() {
        let state = space.state(s).unwrap();
        for a in space.actions() {
            let next = space.apply(&state, a).unwrap();
            assert_eq!(
                space.apply_index(s, a).unwrap(),
                space.index(&next).unwrap()
            );
            let (e, c) = a.to_paper();
            for i in 0..5 {
                let expected = if e == i + 1 {
                    c as u8
                } else {
                    state.slots()[i]
                };
                assert_eq!(next.slots()[i], expected, "Eq. 3, s={state:?} a={a:?}");
            }
            assert_eq!(
                space.action_between(&state, &next).unwrap(),
                Ok(if next == state { Action::Keep } else { a }),
            );
        }
    }
}

#[test]
fn notation_round_trips() {
    let cat = catalog(3);
    let s = parse_state(&cat, "arm=handle, LF=box_top").unwrap();
    assert_eq!(s.slots(), &[3, 0, 0, 0, 1]);
    assert_eq!(format_state(&s), "(3 0 0 0 1)");
    assert_eq!(parse_state(&cat, "(3 0 0 0 1)").unwrap(), s);
    assert_eq!(parse_state(&cat, "3,0,0,0,1").unwrap(), s);
    assert_eq!(
        describe_state(&cat, &s),
        "LF on box_top, RF open, LH open, RH open, arm on handle"
    );
    assert_eq!(
        parse_state(&cat, "open").unwrap(),
        ContactState::all_open(5)
    );
    for text in ["keep", "(0 0)", "(2 0)", "(5 3)", "arm=button", "RF=open"] {
        let a = parse_action(&cat, text).unwrap();
        assert_eq!(parse_action(&cat, &format_action(a)).unwrap(), a);
    }
    assert_eq!(
        parse_action(&cat, "arm=button").unwrap(),
        Action::Establish(EndEffectorId(4), AffordanceId(1))
    );
    let errors = [
        (
            parse_state(&cat, "0 0 0").unwrap_err().to_string(),
            "state has 3 entries",
        ),
        (
            parse_state(&cat, "0 0 0 0 4").unwrap_err().to_string(),
            "slot 4 of `arm`",
        ),
        (
            parse_state(&cat, "leg=handle").unwrap_err().to_string(),
            "no end effector is named `leg`",
        ),
        (
            parse_state(&cat, "arm=door").unwrap_err().to_string(),
            "no object contact is named `door`",
        ),
        (
            parse_state(&cat, "arm=handle,arm=open")
                .unwrap_err()
                .to_string(),
            "`arm` is given twice",
        ),
        (
            parse_action(&cat, "(6 0)").unwrap_err().to_string(),
            "outside {0..5} × {0..3}",
        ),
        (
            parse_action(&cat, "(1 2 3)").unwrap_err().to_string(),
            "expected a pair",
        ),
        (
            parse_action(&cat, "grab").unwrap_err().to_string(),
            "cannot read `grab`",
        ),
    ];
    for (got, want) in errors {
        assert!(got.contains(want), "{got:?} should contain {want:?}");
    }
}

#[test]
fn catalog_validation() {
    use AffordanceKind::NonprehensileSurface as S;
    let err = |ees, affs| Catalog::new(ees, affs).unwrap_err();
    assert_eq!(err(vec![], vec![]), CatalogError::NoEndEffectors);
    assert!(matches!(
        err(vec![foot("a"), foot("a")], vec![]),
        CatalogError::DuplicateName {
            first: 0,
            second: 1,
            ..
        }
    ));
    assert!(matches!(
        err(vec![foot("a b")], vec![]),
        CatalogError::InvalidName { index: 0, .. }
    ));
    assert!(matches!(
        err(vec![foot("LF")], vec![aff("open", "x", S)]),
        CatalogError::InvalidName {
            what: "object contact",
            ..
        }
    ));
    assert!(matches!(
        err(vec![foot("LF")], vec![aff("wall", "", S)]),
        CatalogError::EmptyObjectName { index: 0, .. }
    ));
    let mut bad_reach = arm("arm");
    bad_reach.reach_radius = Some(f64::NAN);
    assert!(matches!(
        err(vec![bad_reach], vec![]),
        CatalogError::InvalidReach { .. }
    ));
    let many: Vec<_> = (0..10).map(|i| foot(&format!("f{i}"))).collect();
    let affs: Vec<_> = (0..10).map(|i| aff(&format!("c{i}"), "o", S)).collect();
    assert!(matches!(
        err(many, affs),
        CatalogError::StateSpaceTooLarge {
            n_end_effectors: 10,
            n_affordances: 10,
            ..
        }
    ));
    let affs: Vec<_> = (0..65).map(|i| aff(&format!("c{i}"), "o", S)).collect();
    assert!(matches!(
        err(vec![arm("arm")], affs),
        CatalogError::TooManyAffordances { count: 65, .. }
    ));
    // 64 object contacts is the supported maximum, and tables handle rows past one word.
    let affs: Vec<_> = (0..64).map(|i| aff(&format!("c{i}"), "o", S)).collect();
    let set = locoman_compiler::RuleSet::new(
        Catalog::new(vec![arm("a1"), arm("a2")], affs).unwrap(),
        Default::default(),
    )
    .unwrap();
    let t = locoman_compiler::RuleTable::build(set);
    assert_eq!(t.words_per_state(), 3);
    // All open: keep + 64 per arm. Both on c63 (a surface): keep + two breaks.
    assert_eq!(
        t.admitted_actions(StateIndex(0), None, None)
            .unwrap()
            .count(),
        129
    );
    assert_eq!(
        t.admitted_actions(StateIndex(65 * 65 - 1), None, None)
            .unwrap()
            .count(),
        3
    );
    t.verify().unwrap();
}
