//! Same seed, same tree, whatever the thread count; different seeds, different trees.

mod search_common;

use locoman_planner::search::{Planner, SearchControl, SearchResult, SearchSettings, StopRule};
use search_common::*;

/// Everything the search decided, with floats as bits.
fn fingerprint(r: &SearchResult<PlanarState, PlanarSegment>) -> Vec<String> {
    let mut out: Vec<String> = r
        .tree
        .nodes()
        .iter()
        .map(|n| {
            let bits: Vec<u64> = n
                .point
                .base
                .iter()
                .chain(&n.point.objects)
                .map(|v| v.to_bits())
                .collect();
            format!(
                "n {:?} {:?} {:?} {} {:?} {:?}",
                n.parent,
                n.contacts,
                n.status,
                n.g.to_bits(),
                bits,
                n.prev
            )
        })
        .collect();
    out.extend(r.tree.edges().iter().map(|e| {
        let bits: Vec<u64> = e
            .reference
            .base
            .iter()
            .chain(&e.reference.objects)
            .map(|v| v.to_bits())
            .collect();
        format!(
            "e {:?} {:?} {:?} {} {:?}",
            e.from,
            e.to,
            e.mode,
            e.cost.to_bits(),
            bits
        )
    }));
    out.extend(
        r.solutions
            .iter()
            .map(|s| format!("s {:?} {} {:?}", s.goal, s.cost.to_bits(), s.edges)),
    );
    out.push(format!(
        "{:?} {} {}",
        r.stop, r.stats.segment_solves, r.stats.duplicates
    ));
    out
}

fn run(
    world: &PlanarTestModel,
    seed: u64,
    threads: usize,
) -> SearchResult<PlanarState, PlanarSegment> {
    let settings = SearchSettings {
        seed,
        threads,
        stop: StopRule::Budget,
        max_extensions: 200,
        ..SearchSettings::default()
    };
    Planner::new(world.problem(), world, settings)
        .unwrap()
        .run(SearchControl::new())
        .unwrap()
}

#[test]
fn same_seed_same_tree_on_one_and_two_threads() {
    // The panel variant admits up to 6 actions per node, so two threads really share work.
    let world = door_world(true);
    for seed in [0, 5] {
        let one = run(&world, seed, 1);
        let two = run(&world, seed, 2);
        let global = run(&world, seed, 0);
        assert!(one.tree.nodes().len() > 50, "a tree worth comparing");
        assert_eq!(
            fingerprint(&one),
            fingerprint(&two),
            "seed {seed}: 1 vs 2 threads"
        );
        assert_eq!(
            fingerprint(&one),
            fingerprint(&global),
            "seed {seed}: 1 thread vs the global pool"
        );
        assert_eq!(
            fingerprint(&one),
            fingerprint(&run(&world, seed, 1)),
            "seed {seed}: rerun"
        );
    }
}

#[test]
fn different_seeds_grow_different_trees() {
    let world = door_world(true);
    assert_ne!(
        fingerprint(&run(&world, 1, 1)),
        fingerprint(&run(&world, 2, 1))
    );
}
