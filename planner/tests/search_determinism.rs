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

fn run_batched(
    world: &PlanarTestModel,
    seed: u64,
    threads: usize,
    batch: usize,
) -> SearchResult<PlanarState, PlanarSegment> {
    let settings = SearchSettings {
        seed,
        threads,
        extension_batch: batch,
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
fn batched_extensions_give_the_same_tree_on_one_and_two_threads() {
    let world = door_world(true);
    for seed in [0, 5] {
        let one = run_batched(&world, seed, 1, 3);
        let two = run_batched(&world, seed, 2, 3);
        assert!(one.tree.nodes().len() > 50, "a tree worth comparing");
        assert!(
            one.solved(),
            "seed {seed}: the batched search still solves the door"
        );
        assert_eq!(
            fingerprint(&one),
            fingerprint(&two),
            "seed {seed}: 1 vs 2 threads"
        );
        // A batch of 1 is the unbatched search.
        assert_eq!(
            fingerprint(&run_batched(&world, seed, 2, 1)),
            fingerprint(&run(&world, seed, 2)),
            "seed {seed}: batch 1"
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

/// The tree as the progress reports carry it: every node's id, parent, contacts, g and
/// reference point (floats as bits), in report order, with the report it came in.
fn reported_tree(world: &PlanarTestModel, seed: u64, threads: usize) -> (Vec<String>, usize) {
    let settings = SearchSettings {
        seed,
        threads,
        stop: StopRule::Budget,
        max_extensions: 120,
        ..SearchSettings::default()
    };
    let mut out = Vec::new();
    let mut report = 0usize;
    let result = Planner::new(world.problem(), world, settings)
        .unwrap()
        .run(SearchControl::new().with_progress(|p| {
            report += 1;
            for n in &p.new_nodes {
                let bits: Vec<u64> = n
                    .point
                    .base
                    .iter()
                    .chain(&n.point.objects)
                    .map(|v| v.to_bits())
                    .collect();
                out.push(format!(
                    "{report} {} {:?} {:?} {} {} {bits:?}",
                    n.id,
                    n.parent,
                    n.contacts,
                    n.g.to_bits(),
                    n.in_goal
                ));
            }
        }))
        .unwrap();
    // The reports rebuild the tree: every node once, in id order, after its parent, with
    // the tree's values.
    let nodes = result.tree.nodes();
    assert_eq!(out.len(), nodes.len(), "every node reported once");
    for (k, (line, n)) in out.iter().zip(nodes).enumerate() {
        let fields: Vec<&str> = line.split(' ').collect();
        assert_eq!(fields[1], k.to_string(), "node {k} in id order");
        let parent = n.parent.map(|e| result.tree.edge(e).from.index());
        assert_eq!(fields[2], format!("{parent:?}"), "node {k}'s parent");
        assert!(parent.is_none_or(|p| p < k), "node {k} after its parent");
        assert_eq!(fields[4], n.g.to_bits().to_string(), "node {k}'s g");
    }
    (out, result.tree.nodes().len())
}

#[test]
fn progress_reports_carry_the_same_tree_on_any_thread_count() {
    let world = door_world(true);
    let (one, n) = reported_tree(&world, 3, 1);
    assert!(n > 30, "a tree worth comparing: {n} nodes");
    assert_eq!(one, reported_tree(&world, 3, 2).0, "1 vs 2 threads");
    assert_eq!(
        one,
        reported_tree(&world, 3, 0).0,
        "1 thread vs the global pool"
    );
}
