//! For each rule, an action it prunes (the verdict names it, with its reason) and one it
//! admits, on four feet + a gripper arm with five object contacts. States and actions are
//! written in the `locoman explain` notation.

mod common;

use common::{affordances, quadruped_arm, rules};
use locoman_compiler::contact::notation::{parse_action, parse_state};
use locoman_compiler::{
    ContactCap, ForbidPairing, GateFns, Outcome, Reason, RuleConfig, RuleSet, RuleTable, Step,
    Verdict,
};

fn config() -> RuleConfig {
    RuleConfig {
        disabled: vec!["RH".into()],
        forbid: vec![ForbidPairing {
            end_effector: "arm".into(),
            affordance: "knob".into(),
        }],
        caps: vec![ContactCap {
            object: Some("box".into()),
            max: 1,
        }],
        ..RuleConfig::default()
    }
}

fn table_with(reach: Option<f64>) -> RuleTable {
    let mut ees = quadruped_arm();
    ees[4].reach_radius = reach;
    RuleTable::build(rules(ees, affordances(5), config()))
}

fn table() -> RuleTable {
    table_with(None)
}

struct Q<'a> {
    t: &'a RuleTable,
    prev: Option<Step>,
    gate: Option<&'a dyn locoman_compiler::GateContext>,
}

impl Q<'_> {
    fn verdict(&self, state: &str, action: &str) -> Verdict {
        let set = self.t.rules();
        let s = set
            .space()
            .index(&parse_state(set.catalog(), state).unwrap())
            .unwrap();
        let a = parse_action(set.catalog(), action).unwrap();
        let v = self.t.admitted(s, a, self.prev, self.gate).unwrap();
        // The reference evaluator must say the same (compared as text: a NaN distance is not
        // equal to itself).
        let reference = set.check(s, a, self.prev, self.gate).unwrap();
        assert_eq!(format!("{v:?}"), format!("{reference:?}"));
        v
    }
}

fn q(t: &RuleTable) -> Q<'_> {
    Q {
        t,
        prev: None,
        gate: None,
    }
}

/// Asserts the verdict is pruned by `rule` and returns the reason.
fn pruned_by(set: &RuleSet, v: Verdict, rule: &str) -> Reason {
    match v {
        Verdict::Pruned(x) => {
            assert_eq!(
                set.rule(x.rule).unwrap().name,
                rule,
                "{}",
                set.describe_violation(&x)
            );
            x.reason
        }
        Verdict::Admitted => panic!("expected pruning by {rule}, got admitted"),
    }
}

#[test]
fn one_limb_per_action() {
    let t = table();
    let set = t.rules();
    let cat = set.catalog();
    let open = parse_state(cat, "open").unwrap();
    let two = parse_state(cat, "arm=handle,LF=box_top").unwrap();
    let one = parse_state(cat, "arm=handle").unwrap();
    let v = set.check_transition(&open, &two, None, None).unwrap();
    let reason = pruned_by(set, v, "one-limb-per-action");
    assert!(matches!(reason, Reason::SeveralLimbsChange { .. }));
    assert!(
        set.describe_reason(&reason)
            .contains("both `LF` and `arm` change")
    );
    assert_eq!(
        set.check_transition(&open, &one, None, None).unwrap(),
        Verdict::Admitted
    );
}

#[test]
fn break_needs_contact() {
    let t = table();
    let v = q(&t).verdict("open", "arm=open");
    let r = pruned_by(t.rules(), v, "break-needs-contact");
    assert_eq!(
        t.rules().describe_reason(&r),
        "`arm` is open, so it has no contact to break"
    );
    assert!(q(&t).verdict("arm=handle", "arm=open").is_admitted());
    // The paper's numeric pair for the same break: (5 0).
    assert!(q(&t).verdict("0 0 0 0 1", "(5 0)").is_admitted());
}

#[test]
fn establish_from_open() {
    let t = table();
    let v = q(&t).verdict("arm=handle", "arm=box_top");
    pruned_by(t.rules(), v, "establish-from-open");
    assert!(q(&t).verdict("open", "arm=box_top").is_admitted());
}

#[test]
fn point_single_occupancy() {
    let t = table();
    let v = q(&t).verdict("LF=button", "arm=button");
    let r = pruned_by(t.rules(), v, "point-single-occupancy");
    assert_eq!(
        t.rules().describe_reason(&r),
        "`button` is a point contact and `LF` already holds it"
    );
    // A surface may host several limbs (wall has no cap).
    assert!(q(&t).verdict("LF=wall", "arm=wall").is_admitted());
}

#[test]
fn prehensile_pairing() {
    let t = table();
    let v = q(&t).verdict("open", "LF=handle");
    pruned_by(t.rules(), v, "prehensile-pairing");
    // A prehensile gripper may push a nonprehensile point.
    assert!(q(&t).verdict("open", "arm=button").is_admitted());
    assert!(q(&t).verdict("open", "LF=button").is_admitted());
}

#[test]
fn min_locomoting_feet() {
    let t = table();
    let v = q(&t).verdict("LF=wall", "RF=wall");
    let r = pruned_by(t.rules(), v, "min-locomoting-feet");
    assert_eq!(
        r,
        Reason::TooFewLocomotingFeet {
            limb: locoman_compiler::EndEffectorId(1),
            open_after: 2,
            min: 3
        }
    );
    assert!(q(&t).verdict("open", "RF=wall").is_admitted());
    // The arm is not a foot: it manipulates while a foot does.
    assert!(q(&t).verdict("LF=wall", "arm=handle").is_admitted());
}

#[test]
fn disabled_end_effectors() {
    let t = table();
    let v = q(&t).verdict("open", "RH=wall");
    pruned_by(t.rules(), v, "disabled-end-effectors");
    // A disabled limb may still break a contact it starts with; others still establish.
    assert!(q(&t).verdict("RH=wall", "RH=open").is_admitted());
    assert!(q(&t).verdict("open", "LH=wall").is_admitted());
}

#[test]
fn no_immediate_undo() {
    let t = table();
    let set = t.rules();
    let cat = set.catalog();
    let open = set
        .space()
        .index(&parse_state(cat, "open").unwrap())
        .unwrap();
    let grasp = parse_action(cat, "arm=handle").unwrap();
    let after_grasp = Q {
        t: &t,
        prev: Some(Step {
            from: open,
            action: grasp,
        }),
        gate: None,
    };
    let v = after_grasp.verdict("arm=handle", "arm=open");
    let r = pruned_by(set, v, "no-immediate-undo");
    assert_eq!(
        set.describe_reason(&r),
        "it undoes the previous action (5 1) (arm establishes handle)"
    );
    assert!(after_grasp.verdict("arm=handle", "LF=wall").is_admitted());
    assert!(after_grasp.verdict("arm=handle", "keep").is_admitted());
    // Re-establishing right after a break is an undo too.
    let held = set
        .space()
        .index(&parse_state(cat, "arm=handle").unwrap())
        .unwrap();
    let after_release = Q {
        t: &t,
        prev: Some(Step {
            from: held,
            action: parse_action(cat, "arm=open").unwrap(),
        }),
        gate: None,
    };
    pruned_by(
        set,
        after_release.verdict("open", "arm=handle"),
        "no-immediate-undo",
    );
    assert!(
        after_release
            .verdict("open", "arm=knob")
            .verdict_is_pruned_by(set, "forbid arm with knob")
    );
    assert!(after_release.verdict("open", "arm=button").is_admitted());
    // Turned off, the same action is admitted.
    let off = RuleTable::build(rules(
        quadruped_arm(),
        affordances(5),
        RuleConfig {
            no_immediate_undo: false,
            ..config()
        },
    ));
    let q_off = Q {
        t: &off,
        prev: after_grasp.prev,
        gate: None,
    };
    assert!(q_off.verdict("arm=handle", "arm=open").is_admitted());
}

trait PrunedBy {
    fn verdict_is_pruned_by(&self, set: &RuleSet, rule: &str) -> bool;
}

impl PrunedBy for Verdict {
    fn verdict_is_pruned_by(&self, set: &RuleSet, rule: &str) -> bool {
        matches!(self, Verdict::Pruned(v) if set.rule(v.rule).unwrap().name == rule)
    }
}

#[test]
fn forbid_pairing() {
    let t = table();
    let v = q(&t).verdict("open", "arm=knob");
    let r = pruned_by(t.rules(), v, "forbid arm with knob");
    assert_eq!(
        t.rules().describe_reason(&r),
        "the task forbids `arm` with `knob`"
    );
    assert!(q(&t).verdict("open", "arm=handle").is_admitted());
}

#[test]
fn contact_cap() {
    let t = table();
    // box_top is a surface, so occupancy allows a second limb; the cap on `box` does not.
    let v = q(&t).verdict("LF=box_top", "arm=box_top");
    let r = pruned_by(t.rules(), v, "at most 1 contacts on box");
    assert_eq!(
        r,
        Reason::CapExceeded {
            closed_after: 2,
            max: 1
        }
    );
    assert!(q(&t).verdict("LF=box_top", "arm=wall").is_admitted());
    assert!(q(&t).verdict("open", "arm=box_top").is_admitted());
}

#[test]
fn reach_gate() {
    let t = table_with(Some(1.0));
    let near = GateFns {
        limb_root: |_| [0.0, 0.0, 0.5],
        affordance_position: |_| [0.6, 0.0, 0.5],
    };
    let far = GateFns {
        limb_root: |_| [0.0, 0.0, 0.5],
        affordance_position: |_| [2.0, 0.0, 0.5],
    };
    let broken = GateFns {
        limb_root: |_| [f64::NAN, 0.0, 0.0],
        affordance_position: |_| [0.0, 0.0, 0.0],
    };
    let with = |gate: &'static dyn locoman_compiler::GateContext| Q {
        t: &t,
        prev: None,
        gate: Some(gate),
    };
    let near: &'static _ = Box::leak(Box::new(near));
    let far: &'static _ = Box::leak(Box::new(far));
    let broken: &'static _ = Box::leak(Box::new(broken));
    assert!(with(near).verdict("open", "arm=handle").is_admitted());
    let r = pruned_by(
        t.rules(),
        with(far).verdict("open", "arm=handle"),
        "reach-gate",
    );
    assert_eq!(
        t.rules().describe_reason(&r),
        "`handle` is 2.000 m from the root of `arm`; its reach is 1.000 m"
    );
    pruned_by(
        t.rules(),
        with(broken).verdict("open", "arm=handle"),
        "reach-gate",
    );
    // At the boundary: within the radius admits, just past it prunes.
    let edge = |x: f64| -> &'static dyn locoman_compiler::GateContext {
        Box::leak(Box::new(GateFns {
            limb_root: |_| [0.0, 0.0, 0.0],
            affordance_position: move |_| [x, 0.0, 0.0],
        }))
    };
    assert!(
        with(edge(0.999))
            .verdict("open", "arm=handle")
            .is_admitted()
    );
    pruned_by(
        t.rules(),
        with(edge(1.001)).verdict("open", "arm=handle"),
        "reach-gate",
    );
    // Feet have no reach radius here: ungated. Breaking is never gated.
    assert!(with(far).verdict("open", "LF=wall").is_admitted());
    assert!(with(far).verdict("arm=handle", "arm=open").is_admitted());
    // Without positions the gate is not evaluated, and says so.
    assert!(q(&t).verdict("open", "arm=handle").is_admitted());
    let set = t.rules();
    let open = set
        .space()
        .index(&parse_state(set.catalog(), "open").unwrap())
        .unwrap();
    let x = set
        .explain(
            open,
            parse_action(set.catalog(), "arm=handle").unwrap(),
            None,
            None,
        )
        .unwrap();
    let gate = x.findings.iter().find(|f| f.rule == "reach-gate").unwrap();
    assert_eq!(gate.outcome, Outcome::NotEvaluated);
}

#[test]
fn keep_is_always_admitted() {
    let t = table_with(Some(1.0));
    let far = GateFns {
        limb_root: |_| [0.0; 3],
        affordance_position: |_| [9.0; 3],
    };
    let set = t.rules();
    let prev = Some(Step {
        from: locoman_compiler::StateIndex(0),
        action: locoman_compiler::Action::Keep,
    });
    // Every state, even ones the rules never reach (two limbs on one point, RH disabled but
    // closed, three feet closed).
    for s in set.space().states() {
        assert!(
            t.admitted(s, locoman_compiler::Action::Keep, prev, Some(&far))
                .unwrap()
                .is_admitted()
        );
    }
}

#[test]
fn explanation_text() {
    let t = table();
    let set = t.rules();
    let s = set
        .space()
        .index(&parse_state(set.catalog(), "LF=button").unwrap())
        .unwrap();
    let a = parse_action(set.catalog(), "arm=button").unwrap();
    let explanation = set.explain(s, a, None, None).unwrap();
    let json = serde_json::to_value(&explanation).unwrap();
    assert_eq!(
        json["verdict"]["pruned"]["reason"]["point_occupied"]["by"],
        0
    );
    assert_eq!(json["findings"][3]["outcome"], "prunes");
    let text = explanation.to_string();
    let expected = "\
state  (2 0 0 0 0) = LF on button, RF open, LH open, RH open, arm open
action (5 2) = arm establishes button -> (2 0 0 0 2)
pruned by rule `point-single-occupancy` (paper): `button` is a point contact and `LF` already holds it
  admits        one-limb-per-action (paper): the action changes one limb
  n/a           break-needs-contact (paper): applies to breaks only
  admits        establish-from-open (paper): `arm` is open
  PRUNES        point-single-occupancy (paper): `button` is a point contact and `LF` already holds it
  admits        prehensile-pairing (paper): `button` is a nonprehensile contact
  n/a           min-locomoting-feet (domain): applies to feet only
  admits        disabled-end-effectors (domain): `arm` is not disabled
  admits        forbid arm with knob (user rule): the pairing is not the forbidden one
  n/a           at most 1 contacts on box (user rule): the contact is outside the cap's scope
  not evaluated no-immediate-undo (domain): no previous step given
";
    assert_eq!(text, expected);
    let listing = t.list(s, None, None).unwrap().to_string();
    assert!(
        listing.starts_with("state (2 0 0 0 0) = LF on button"),
        "{listing}"
    );
    assert!(
        listing.contains("(1 0)    LF breaks its contact -> (0 0 0 0 0)"),
        "{listing}"
    );
    assert!(!listing.contains("arm establishes button"), "{listing}");
    assert!(
        listing.contains("not evaluated: no-immediate-undo"),
        "{listing}"
    );
}

#[test]
fn start_state_consistency() {
    let t = table();
    let set = t.rules();
    let check = |text: &str| {
        set.check_state(&parse_state(set.catalog(), text).unwrap())
            .unwrap()
            .map(|v| set.rule(v.rule).unwrap().name.clone())
    };
    assert_eq!(check("open"), None);
    assert_eq!(check("arm=handle,LF=wall,RF=wall"), None);
    assert_eq!(
        check("LF=button,arm=button").as_deref(),
        Some("point-single-occupancy")
    );
    assert_eq!(check("LF=handle").as_deref(), Some("prehensile-pairing"));
    assert_eq!(check("arm=knob").as_deref(), Some("forbid arm with knob"));
    assert_eq!(
        check("LF=box_top,arm=box_top").as_deref(),
        Some("at most 1 contacts on box")
    );
}
