//! A real `locoman watch` process on a temporary walk task (issue 7): the first plan appears;
//! an edit of the goal changes the plan, and an edit during planning cancels it; a syntax
//! error is reported and the watcher keeps running with the last plan; the fix replans; an
//! atomic save (temporary file renamed over) and a delete-then-recreate are picked up; the
//! watched files are never written; every replan is its own recording in the `.rrd`; a
//! replan replays the last solved plan's schedule as its warm start.

#[path = "rerun_common/mod.rs"]
mod common;

use common::{Process, atomic_save, end_x, python, temp_dir, tool, walk_task};
use std::process::Command;
use std::time::Duration;

const PLAN: Duration = Duration::from_secs(240);
const QUICK: Duration = Duration::from_secs(20);

fn assert_ends_near(line: &str, x: f64) {
    assert!(line.contains(": solved"), "solved: {line}");
    let got = end_x(line);
    assert!(
        (got - x).abs() <= 0.11,
        "base ends at x = {got}, goal {x}: {line}"
    );
}

#[test]
fn watch_replans_on_edits_survives_errors_and_atomic_saves() {
    let dir = temp_dir("watch-session");
    let task = dir.join("walk.loco");
    std::fs::write(&task, walk_task(1.0)).unwrap();
    let rrd = dir.join("session.rrd");
    let mut w = Process::spawn(
        &[
            "watch",
            task.to_str().unwrap(),
            "--rerun",
            "save",
            rrd.to_str().unwrap(),
        ],
        &dir,
    );

    // 1. The first plan.
    w.expect("watch: planning #1", QUICK);
    let first = w.expect("watch: plan #1:", PLAN);
    assert_ends_near(&first, 1.0);

    // 2. Edit the goal; while #2 plans, edit it again: #2 is cancelled, #3 is the new plan.
    std::fs::write(&task, walk_task(2.5)).unwrap();
    w.expect("watch: planning #2", QUICK);
    std::fs::write(&task, walk_task(0.6)).unwrap();
    w.expect("watch: cancelling #2", QUICK);
    w.expect("watch: #2 stopped", PLAN);
    w.expect("watch: planning #3", QUICK);
    let third = w.expect("watch: plan #3:", PLAN);
    assert_ends_near(&third, 0.6);

    // 3. A syntax error: reported with its location, the last plan stays, the watcher lives.
    let broken = walk_task(0.6).replace("goal {", "goal {{ x = ");
    std::fs::write(&task, &broken).unwrap();
    let errors = w.expect("error(s) after", QUICK);
    assert!(errors.contains("keeping plan #3"), "{errors}");
    assert!(
        w.seen.iter().any(|l| l.contains("walk.loco")),
        "the diagnostic names the file:\n{}",
        w.seen.join("\n")
    );
    std::thread::sleep(Duration::from_millis(300));
    assert!(w.alive(), "the watcher keeps running after bad input");

    // 4. The fix replans.
    std::fs::write(&task, walk_task(0.8)).unwrap();
    let fourth = w.expect("watch: plan #4:", PLAN);
    assert_ends_near(&fourth, 0.8);
    // A replan of the same robot and variant starts from the last solved plan's schedule.
    assert!(
        fourth.contains("of the last plan replayed"),
        "plan #4 replays plan #3: {fourth}"
    );

    // 5. An editor's atomic save.
    atomic_save(&task, &walk_task(1.2));
    let fifth = w.expect("watch: plan #5:", PLAN);
    assert_ends_near(&fifth, 1.2);

    // 6. Deleted, then recreated: an error while gone, a plan once back.
    std::fs::remove_file(&task).unwrap();
    let gone = w.expect("error(s) after", QUICK);
    assert!(gone.contains("keeping plan #5"), "{gone}");
    std::fs::write(&task, walk_task(0.9)).unwrap();
    let sixth = w.expect("watch: plan #6:", PLAN);
    assert_ends_near(&sixth, 0.9);
    assert!(w.alive());
    drop(w);

    // The watched file holds exactly what the test wrote; nothing else appeared beside it
    // except the requested recording.
    assert_eq!(std::fs::read_to_string(&task).unwrap(), walk_task(0.9));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["session.rrd", "walk.loco"]);

    // Every planning run is its own recording: #1 … #6 (the cancelled #2 included).
    let out = Command::new(python())
        .arg(tool("readback.py"))
        .arg(&rrd)
        .arg("--summary")
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "readback failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let names: Vec<&str> = summary["recordings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap_or(""))
        .collect();
    for k in 1..=6 {
        let want = format!("walk.loco #{k}");
        assert!(
            names.contains(&want.as_str()),
            "recording {want} in {names:?}"
        );
    }
}
