//! A real `locoman watch --track` process on a temporary walk task (issue 7): once the first
//! plan is found its tracking run starts; an edit that arrives while it runs cancels it (the
//! run stops early and leaves no tracking log) and the new problem is planned; the new plan is
//! then tracked to the end.

#[path = "rerun_common/mod.rs"]
mod common;

use common::{Process, end_x, temp_dir, walk_task};
use std::time::Duration;

const PLAN: Duration = Duration::from_secs(240);
const QUICK: Duration = Duration::from_secs(20);

#[test]
fn an_edit_during_tracking_cancels_the_run_and_replans() {
    let dir = temp_dir("watch-tracking");
    let task = dir.join("walk.loco");
    std::fs::write(&task, walk_task(1.0)).unwrap();
    let mut w = Process::spawn(&["watch", task.to_str().unwrap(), "--track"], &dir);

    let first = w.expect("watch: plan #1:", PLAN);
    assert!(first.contains(": solved"), "{first}");
    w.expect("watch: tracking #1", QUICK);

    // The edit lands while plan #1 is tracked (a walk of a few seconds of motion, simulated
    // slower than the edit is compiled): the run is asked to stop and stops early.
    std::fs::write(&task, walk_task(0.7)).unwrap();
    // The session asks the run to stop as it starts the new search (both in the same turn);
    // the run's return arrives a controller step later.
    w.expect(
        "watch: cancelling the tracking of #1 (the task changed)",
        QUICK,
    );
    w.expect("watch: planning #2", QUICK);
    w.expect("watch: tracking of #1 stopped", QUICK);
    let second = w.expect("watch: plan #2:", PLAN);
    assert!(second.contains(": solved"), "{second}");
    let x = end_x(&second);
    assert!((x - 0.7).abs() <= 0.11, "plan #2 ends at x = {x}: {second}");

    // Left alone, the new plan's tracking runs to its end and is reported.
    w.expect("watch: tracking #2", QUICK);
    let tracked = w.expect("watch: tracked #2: ", PLAN);
    assert!(tracked.contains("base RMS"), "{tracked}");
    assert!(w.alive());
    assert!(
        !w.seen.iter().any(|l| l.contains("watch: tracked #1")),
        "the cancelled run of plan #1 leaves no tracking report:\n{}",
        w.seen.join("\n")
    );
    drop(w);
    assert_eq!(std::fs::read_to_string(&task).unwrap(), walk_task(0.7));
    let _ = std::fs::remove_dir_all(&dir);
}
