//! Task packs carry plans (issue 9, items 5–6): a walk is compiled into a pack, planned into it
//! with `locoman plan --pack`, listed by `pack inspect`, and tracked by `locoman track PACK`
//! after the task file and the robot's files are gone (the pack alone). A pack of other sources
//! and a second plan for the same variant without `--force` are refused before planning; a
//! pack without plans says how to add one; a format-2 pack is refused with what it lacks.

use std::path::{Path, PathBuf};

mod cli_common;
use cli_common::{code, locoman, scratch};

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// The tracker's walk fixture with the examples' robot copied beside it (so both can be
/// removed), its goal at `x` m.
fn walk_task(dir: &Path, name: &str, x: f64) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    if !dir.join("robots").exists() {
        copy_dir(&root.join("examples/robots"), &dir.join("robots"));
    }
    let text = std::fs::read_to_string(root.join("tracker/tests/fixtures/walk.loco"))
        .expect("the fixture")
        .replace(
            "../../../examples/robots/locobot.loco",
            "robots/locobot.loco",
        )
        .replace("around(1 m, 0.1 m)", &format!("around({x} m, 0.1 m)"));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_plan_stored_in_a_pack_is_tracked_from_the_pack_alone() {
    let dir = scratch("pack-plans");
    walk_task(&dir, "walk.loco", 1.0);
    let o = locoman(&dir, &["compile", "walk.loco", "-o", "walk.lpk"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));

    // No plan yet: tracking the pack says how to add one.
    let o = locoman(&dir, &["track", "walk.lpk", "-o", "none.json"]);
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("holds no plan") && stderr(&o).contains("locoman plan"),
        "{}",
        stderr(&o)
    );

    // A pack of other sources is refused before planning.
    walk_task(&dir, "other.loco", 0.7);
    let o = locoman(&dir, &["plan", "other.loco", "--pack", "walk.lpk"]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("other sources"), "{}", stderr(&o));
    std::fs::remove_file(dir.join("other.loco")).unwrap();

    let before = std::fs::read(dir.join("walk.lpk")).unwrap();
    let o = locoman(&dir, &["plan", "walk.loco", "--pack", "walk.lpk"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stderr(&o).contains("wrote walk.lpk"), "{}", stderr(&o));
    assert!(
        !dir.join("walk.plan.json").exists(),
        "with --pack and no -o, only the pack is written"
    );
    let after = std::fs::read(dir.join("walk.lpk")).unwrap();
    assert!(after.len() > before.len(), "the pack grew by the plan");

    let o = locoman(&dir, &["pack", "inspect", "walk.lpk", "--json"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let plans = v["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 1);
    assert!(plans[0]["variant"].is_null(), "the base task's plan");
    assert!(plans[0]["bytes"].as_u64().unwrap() > 1000);
    let o = locoman(&dir, &["pack", "inspect", "walk.lpk"]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("plans: 1"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );

    // A second plan for the variant is refused without --force, before planning, and the pack
    // is left as it was.
    let o = locoman(&dir, &["plan", "walk.loco", "--pack", "walk.lpk"]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("already"), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.join("walk.lpk")).unwrap(), after);

    // The pack alone: no task file, no URDF on disk.
    std::fs::remove_file(dir.join("walk.loco")).unwrap();
    std::fs::remove_dir_all(dir.join("robots")).unwrap();
    let o = locoman(
        &dir,
        &[
            "track",
            "walk.lpk",
            "--until",
            "2",
            "-o",
            "walk.tracking.json",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let log: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("walk.tracking.json")).unwrap())
            .unwrap();
    assert_eq!(log["success"], true);
    assert_eq!(log["samples"].as_array().unwrap().len(), 201);
    assert!(log["errors"]["base_position_rms"].as_f64().unwrap() <= 0.03);
    // --task belongs to plan files.
    let o = locoman(
        &dir,
        &["track", "walk.lpk", "--task", "x.loco", "-o", "y.json"],
    );
    assert_eq!(code(&o), 2);

    // Format 2 (before the plans section): refused, saying what it lacks.
    let mut old = after.clone();
    old[8..10].copy_from_slice(&2u16.to_le_bytes());
    std::fs::write(dir.join("old.lpk"), old).unwrap();
    let o = locoman(&dir, &["pack", "inspect", "old.lpk"]);
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("no plans section") && stderr(&o).contains("compile the task again"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
