//! Rule-table build time for 5 end effectors × 10 object contacts (issue 4: within 100 ms),
//! and the per-node query cost the planner pays (admitted actions of one state).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_compiler::{
    Action, Affordance, AffordanceId, AffordanceKind, Catalog, ContactCap, ContactType,
    EndEffector, EndEffectorId, ForbidPairing, LimbCategory, RuleConfig, RuleSet, RuleTable,
    StateIndex, Step,
};

/// Four point feet and a gripper arm; ten mixed object contacts on three objects.
fn rules_5x10() -> RuleSet {
    let foot = |name: &str| EndEffector {
        name: name.into(),
        category: LimbCategory::Foot,
        contact: ContactType::Nonprehensile,
        reach_radius: Some(0.6),
    };
    let mut ees: Vec<_> = ["LF", "RF", "LH", "RH"].into_iter().map(foot).collect();
    ees.push(EndEffector {
        name: "arm".into(),
        category: LimbCategory::Arm,
        contact: ContactType::Prehensile,
        reach_radius: Some(1.0),
    });
    let kinds = [
        AffordanceKind::PrehensilePoint,
        AffordanceKind::NonprehensilePoint,
        AffordanceKind::NonprehensileSurface,
    ];
    let affs = (0..10)
        .map(|i| Affordance {
            name: format!("c{i}"),
            object: format!("obj{}", i % 3),
            kind: kinds[i % 3],
        })
        .collect();
    let config = RuleConfig {
        forbid: vec![ForbidPairing {
            end_effector: "arm".into(),
            affordance: "c4".into(),
        }],
        caps: vec![ContactCap {
            object: None,
            max: 3,
        }],
        ..RuleConfig::default()
    };
    RuleSet::new(Catalog::new(ees, affs).unwrap(), config).unwrap()
}

fn bench(c: &mut Criterion) {
    let rules = rules_5x10();
    c.bench_function("rule_table_build_5x10", |b| {
        b.iter(|| RuleTable::build(black_box(rules.clone())))
    });
    let table = RuleTable::build(rules);
    let prev = Step {
        from: StateIndex(0),
        action: Action::Establish(EndEffectorId(4), AffordanceId(0)),
    };
    let state = table
        .space()
        .apply_index(StateIndex(0), prev.action)
        .unwrap();
    c.bench_function("admitted_actions_one_state_5x10", |b| {
        b.iter(|| {
            table
                .admitted_actions(black_box(state), Some(prev), None)
                .unwrap()
                .count()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
