//! Pruning keeps the tree sparse: no two live nodes with the same contact state within the
//! duplicate radius, and blocked robots do not pile up copies of one node.

mod search_common;

use locoman_planner::search::{NodeStatus, Planner, SearchControl, SearchSettings, StopRule};
use search_common::*;

fn live(status: NodeStatus) -> bool {
    !matches!(status, NodeStatus::Superseded | NodeStatus::Dominated)
}

#[test]
fn no_live_duplicates_and_blocked_keeps_are_dropped() {
    // The locked door: every goal-directed keep at the wall ends where it started.
    let world = locked_door_world();
    let settings = SearchSettings {
        stop: StopRule::Budget,
        max_extensions: 400,
        seed: 9,
        ..SearchSettings::default()
    };
    let planner = Planner::new(world.problem(), &world, settings.clone()).unwrap();
    let r = planner.run(SearchControl::new()).unwrap();
    assert!(r.stats.duplicates > 0, "{:?}", r.stats);
    let nodes = r.tree.nodes();
    for (i, a) in nodes.iter().enumerate() {
        for b in &nodes[i + 1..] {
            if a.contacts == b.contacts && live(a.status) && live(b.status) {
                let d = planner.metric().distance(&a.point, &b.point);
                assert!(
                    d > settings.duplicate_radius,
                    "live duplicates at distance {d}: {:?} / {:?}",
                    a.point,
                    b.point
                );
            }
        }
    }
    // Statuses agree with the counters.
    let count = |s: NodeStatus| nodes.iter().filter(|n| n.status == s).count() as u64;
    assert_eq!(count(NodeStatus::Superseded), r.stats.superseded);
    assert_eq!(count(NodeStatus::Dominated), r.stats.dominated_open);
}

#[test]
fn pruning_makes_the_tree_sparser() {
    let world = locked_door_world();
    let run = |dup: f64, dom: f64| {
        let settings = SearchSettings {
            stop: StopRule::Budget,
            max_extensions: 300,
            seed: 2,
            duplicate_radius: dup,
            dominance_radius: dom,
            ..SearchSettings::default()
        };
        Planner::new(world.problem(), &world, settings)
            .unwrap()
            .run(SearchControl::new())
            .unwrap()
    };
    let pruned = run(0.05, 0.3);
    let exact_only = run(0.0, 0.0);
    // Same number of extensions; with pruning, fewer nodes per extension survive.
    let per_ext = |r: &locoman_planner::search::SearchResult<PlanarState, PlanarSegment>| {
        r.tree.nodes().len() as f64 / r.stats.extensions as f64
    };
    assert!(pruned.stats.duplicates + pruned.stats.dominated > exact_only.stats.duplicates);
    assert!(
        per_ext(&pruned) < per_ext(&exact_only),
        "{} vs {}",
        per_ext(&pruned),
        per_ext(&exact_only)
    );
}
