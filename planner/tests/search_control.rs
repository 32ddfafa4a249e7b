//! Cancellation and progress reports.

mod search_common;

use std::sync::mpsc;
use std::time::{Duration, Instant};

use locoman_planner::search::{
    CancelToken, Planner, ProgressEvent, SearchControl, SearchSettings, StopReason, StopRule,
};
use search_common::*;

#[test]
fn cancel_between_extensions_stops_at_that_extension() {
    let world = door_world(true);
    let token = CancelToken::new();
    let t = token.clone();
    let control = SearchControl::new()
        .with_cancel(token)
        .with_progress(move |p| {
            if p.event == ProgressEvent::Extension && p.extensions == 5 {
                t.cancel();
            }
        });
    let settings = SearchSettings {
        stop: StopRule::Budget,
        ..SearchSettings::default()
    };
    let r = Planner::new(world.problem(), &world, settings)
        .unwrap()
        .run(control)
        .unwrap();
    assert_eq!(r.stop, StopReason::Cancelled);
    assert_eq!(r.stats.extensions, 5);
    assert_eq!(r.failure().unwrap().stop, StopReason::Cancelled);
}

#[test]
fn cancel_from_another_thread_stops_promptly() {
    let mut world = door_world(true);
    // A slow solver: 20 ms per segment, so a full run would take minutes.
    world.delay = Some(Duration::from_millis(20));
    let token = CancelToken::new();
    let settings = SearchSettings {
        stop: StopRule::Budget,
        threads: 1,
        ..SearchSettings::default()
    };
    let planner = Planner::new(world.problem(), &world, settings).unwrap();
    let (r, stopped_after) = std::thread::scope(|s| {
        let t = token.clone();
        s.spawn(move || {
            std::thread::sleep(Duration::from_millis(150));
            t.cancel();
        });
        let start = Instant::now();
        let r = planner
            .run(SearchControl::new().with_cancel(token.clone()))
            .unwrap();
        (r, start.elapsed())
    });
    assert_eq!(r.stop, StopReason::Cancelled);
    // At most one extension (≤ 6 solves of 20 ms) runs past the cancel; allow ample slack
    // for a loaded machine while staying far below the uncancelled run time.
    assert!(
        stopped_after < Duration::from_secs(5),
        "stopped after {stopped_after:?}"
    );
    assert!(
        r.stats.segment_solves < 250,
        "{} solves",
        r.stats.segment_solves
    );
}

#[test]
fn a_cancelled_token_stops_before_any_extension() {
    let world = valve_world();
    let token = CancelToken::new();
    token.cancel();
    let r = Planner::new(world.problem(), &world, SearchSettings::default())
        .unwrap()
        .run(SearchControl::new().with_cancel(token))
        .unwrap();
    assert_eq!(
        (r.stop, r.stats.extensions, r.tree.nodes().len()),
        (StopReason::Cancelled, 0, 1)
    );
}

#[test]
fn progress_reports_every_extension_and_solution() {
    let world = valve_world();
    let (tx, rx) = mpsc::channel();
    let settings = SearchSettings {
        stop: StopRule::Budget,
        max_extensions: 300,
        seed: 4,
        ..SearchSettings::default()
    };
    let r = Planner::new(world.problem(), &world, settings)
        .unwrap()
        .run(SearchControl::new().with_channel(tx))
        .unwrap();
    let reports: Vec<_> = rx.try_iter().collect();
    let extensions: Vec<_> = reports
        .iter()
        .filter(|p| p.event == ProgressEvent::Extension)
        .collect();
    assert_eq!(extensions.len() as u64, r.stats.extensions);
    for (i, p) in extensions.iter().enumerate() {
        assert_eq!(p.extensions, i as u64 + 1);
    }
    let solutions: Vec<_> = reports
        .iter()
        .filter(|p| p.event == ProgressEvent::Solution)
        .collect();
    assert_eq!(solutions.len(), r.solutions.len());
    assert!(!solutions.is_empty());
    for (p, s) in solutions.iter().zip(&r.solutions) {
        assert_eq!(p.best_cost, s.cost);
    }
    let last = reports.last().unwrap();
    assert_eq!(last.event, ProgressEvent::Finished);
    assert_eq!(
        (last.nodes, last.edges),
        (r.tree.nodes().len(), r.tree.edges().len())
    );
    assert_eq!(last.best_cost, r.best().unwrap().cost);
    assert!(
        reports
            .windows(2)
            .all(|w| w[0].nodes <= w[1].nodes && w[0].best_cost >= w[1].best_cost)
    );
}
