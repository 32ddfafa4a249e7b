//! `locoman track` end to end: the tracker's walk fixture is planned with `locoman plan`, then
//! its first 2 s are tracked in the plant from the plan file (robot from the plan's task file
//! next to it), with a push; the log is written and parses, an existing log is kept without
//! `--force` (exit 2), a malformed `--push` is a usage error (exit 2), a task pack without
//! plans is refused with how to add one (exit 1).

use std::path::{Path, PathBuf};

mod cli_common;
use cli_common::{code, locoman, scratch};

/// The tracker's walk fixture, its `use` pointed at the examples' robot.
fn walk_task(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = root
        .join("examples/robots/locobot.loco")
        .canonicalize()
        .expect("the examples' robot");
    let text = std::fs::read_to_string(root.join("tracker/tests/fixtures/walk.loco"))
        .expect("the fixture")
        .replace(
            "../../../examples/robots/locobot.loco",
            &robot.to_string_lossy(),
        );
    let path = dir.join("walk.loco");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_planned_walk_is_tracked_and_logged() {
    let dir = scratch("walk");
    walk_task(&dir);
    let o = locoman(&dir, &["plan", "walk.loco", "-o", "walk.plan.json"]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));

    let args = [
        "track",
        "walk.plan.json",
        "--until",
        "2",
        "--push",
        "1.0:50,0,0:0.2",
    ];
    let o = locoman(&dir, &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(code(&o), 0, "{err}");
    assert!(err.contains("wrote walk.tracking.json"), "{err}");
    let text = std::fs::read_to_string(dir.join("walk.tracking.json")).unwrap();
    let log: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(log["success"], true);
    assert_eq!(log["pushes"].as_array().unwrap().len(), 1);
    assert!(log["errors"]["base_position_rms"].as_f64().unwrap() <= 0.03);
    assert!(log["errors"]["ee_position_rms_all"].as_f64().unwrap() <= 0.02);
    assert_eq!(log["samples"].as_array().unwrap().len(), 201);

    // Kept without --force.
    let again = locoman(&dir, &args);
    assert_eq!(
        code(&again),
        2,
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("walk.tracking.json")).unwrap(),
        text
    );

    // A malformed push is a usage error.
    let bad = locoman(
        &dir,
        &[
            "track",
            "walk.plan.json",
            "--push",
            "1:50,0:0.2",
            "-o",
            "x.json",
        ],
    );
    assert_eq!(code(&bad), 2);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("T:FX,FY,FZ:DUR"));
    assert!(!dir.join("x.json").exists());

    // A task pack without plans: refused, saying how to add one (tests/cli_pack_plans.rs).
    let c = locoman(&dir, &["compile", "walk.loco", "-o", "walk.lpk"]);
    assert_eq!(code(&c), 0, "{}", String::from_utf8_lossy(&c.stderr));
    let p = locoman(&dir, &["track", "walk.lpk", "-o", "y.json"]);
    assert_eq!(code(&p), 1);
    assert!(String::from_utf8_lossy(&p.stderr).contains("locoman plan"));
}
