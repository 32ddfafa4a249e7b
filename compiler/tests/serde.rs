//! Serialised rule tables: deterministic bytes, faithful round trips, and refusal of damaged
//! or inconsistent files.

mod common;

use common::{affordances, arm, foot, quadruped_arm, rules};
use locoman_compiler::{ContactCap, ForbidPairing, RuleConfig, RuleTable, TableError};

fn config() -> RuleConfig {
    RuleConfig {
        disabled: vec!["RH".into()],
        forbid: vec![ForbidPairing {
            end_effector: "arm".into(),
            affordance: "knob".into(),
        }],
        caps: vec![ContactCap {
            object: None,
            max: 2,
        }],
        ..RuleConfig::default()
    }
}

fn big() -> RuleTable {
    let mut ees = quadruped_arm();
    ees[4].reach_radius = Some(0.85);
    RuleTable::build(rules(ees, affordances(5), config()))
}

#[test]
fn same_inputs_same_bytes() {
    let a = serde_json::to_vec(&big()).unwrap();
    let b = serde_json::to_vec(&big()).unwrap();
    assert_eq!(a, b);
    let loaded: RuleTable = serde_json::from_slice(&a).unwrap();
    assert_eq!(loaded, big());
    loaded.verify().unwrap();
    assert_eq!(serde_json::to_vec(&loaded).unwrap(), a);
}

#[test]
fn format_is_stable() {
    // One foot, one arm, one handle: 4 states × 5 actions, one word per state.
    // Row bits: keep, LF break, LF→handle, arm break, arm→handle.
    let t = RuleTable::build(rules(
        vec![foot("LF"), arm("arm")],
        affordances(1),
        RuleConfig::default(),
    ));
    let json = serde_json::to_string(&t).unwrap();
    let expected = concat!(
        r#"{"rules":{"catalog":{"end_effectors":["#,
        r#"{"name":"LF","category":"foot","contact":"nonprehensile","reach_radius":null},"#,
        r#"{"name":"arm","category":"arm","contact":"prehensile","reach_radius":null}],"#,
        r#""affordances":[{"name":"handle","object":"door","kind":"prehensile_point"}]},"#,
        r#""config":{"min_locomoting_feet":3,"disabled":[],"no_immediate_undo":true,"forbid":[],"caps":[]}},"#,
        // (0 0): keep, arm→handle. (0 1): keep, arm break. (1 0): keep, LF break
        // (the handle is held, and LF is nonprehensile anyway). (1 1): keep, both breaks.
        r#""bits":[17,9,3,11]}"#
    );
    assert_eq!(json, expected);
}

#[test]
fn damaged_tables_are_refused() {
    let good = serde_json::to_value(big()).unwrap();

    let mut short = good.clone();
    short["bits"].as_array_mut().unwrap().pop();
    let err = serde_json::from_value::<RuleTable>(short)
        .unwrap_err()
        .to_string();
    assert!(err.contains("words; its rule set implies"), "{err}");

    let mut padded = good.clone();
    let w = padded["bits"][3].as_u64().unwrap();
    padded["bits"][3] = (w | 1 << 63).into();
    let err = serde_json::from_value::<RuleTable>(padded)
        .unwrap_err()
        .to_string();
    assert!(err.contains("past the last action of state 3"), "{err}");

    // A flipped bit inside the row loads (the shape is fine) but fails verification.
    let mut flipped = good.clone();
    let w = flipped["bits"][0].as_u64().unwrap();
    flipped["bits"][0] = (w ^ 0b10).into();
    let t: RuleTable = serde_json::from_value(flipped).unwrap();
    assert_eq!(
        t.verify(),
        Err(TableError::Mismatch {
            state: 0,
            action_index: 1,
            stored: true
        })
    );

    let mut dup = good.clone();
    dup["rules"]["catalog"]["end_effectors"][1]["name"] = "LF".into();
    let err = serde_json::from_value::<RuleTable>(dup)
        .unwrap_err()
        .to_string();
    assert!(err.contains("end effector `LF` is declared twice"), "{err}");

    let mut unknown = good.clone();
    unknown["rules"]["config"]["disabled"][0] = "tail".into();
    let err = serde_json::from_value::<RuleTable>(unknown)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("disabled[0]: no end effector is named `tail`"),
        "{err}"
    );

    let mut extra = good;
    extra["rules"]["config"]["min_feet"] = 2.into();
    assert!(serde_json::from_value::<RuleTable>(extra).is_err());
}
