//! The watch loop's incremental compilation (`locoman_studio::watch::Incremental`) on a copy of
//! the door example: an edit of the task that leaves the robot unchanged does not rebuild the
//! robot model; an edit of the URDF does; an unchanged save returns the last result; switching
//! the variant lowers only that variant; an edit of the task re-parses the task file alone,
//! not the robot file it `use`s, while an edit of that file re-parses it; and every result
//! equals what a fresh `compile_document` gives for the variant.

use locoman_compiler::ir::{IrData, compile_document};
use locoman_dsl::Document;
use locoman_studio::commands::check::FsLoader;
use locoman_studio::watch::{Compilation, Incremental, ParseCount, Reuse};
use std::path::{Path, PathBuf};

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

/// `examples/door.loco` and its robot in a fresh directory of its own (`name`: the tests run
/// in parallel).
fn door_copy(name: &str) -> PathBuf {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("watch-reuse-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&examples.join("robots"), &dir.join("robots"));
    std::fs::copy(examples.join("door.loco"), dir.join("door.loco")).unwrap();
    dir
}

/// The variant's IR data and diagnostic messages as `locoman compile` makes them, from scratch.
fn fresh(file: &Path, variant: &str) -> (IrData, Vec<String>) {
    let path = file.to_string_lossy().into_owned();
    let doc = Document::load(&path, &FsLoader).unwrap();
    let compiled = compile_document(&doc, &FsLoader);
    let v = compiled.variant(Some(variant)).unwrap();
    let messages = v.diagnostics.iter().map(|d| d.message.clone()).collect();
    let ir = v.ir.as_ref().unwrap_or_else(|| {
        panic!(
            "{variant} compiles from scratch: {:?} {:?}",
            v.diagnostics, compiled.diagnostics
        )
    });
    (ir.data().clone(), messages)
}

fn assert_same_problem(got: &Compilation, want: &(IrData, Vec<String>)) {
    assert!(
        got.ir.as_ref().unwrap().data() == &want.0,
        "the incremental IR equals a fresh compilation's"
    );
    let messages: Vec<String> = got.diagnostics.iter().map(|d| d.message.clone()).collect();
    assert_eq!(messages, want.1);
}

#[test]
fn an_edit_of_the_task_reuses_the_robot_model_and_an_edit_of_the_urdf_rebuilds_it() {
    let dir = door_copy("edits");
    let task = dir.join("door.loco");
    let urdf = dir.join("robots/locobot/locobot.urdf");
    let mut inc = Incremental::new();

    let first = inc.compile(&task, Some("push_no_recoil"), None);
    assert!(first.ir.is_some(), "{:?}", first.diagnostics);
    assert_eq!(first.reuse, Reuse::Nothing);
    assert_eq!(inc.robot_builds(), 1, "one robot model built");
    assert!(
        first.dependencies.contains(&urdf),
        "the URDF is a dependency"
    );
    assert_same_problem(&first, &fresh(&task, "push_no_recoil"));

    // Saved without a change: the last result, nothing rebuilt.
    let again = inc.compile(&task, Some("push_no_recoil"), None);
    assert_eq!(again.reuse, Reuse::Everything);
    assert_eq!(inc.robot_builds(), 1);

    // An edit of the task (the door's mass): recompiled with the same robot model.
    let text = std::fs::read_to_string(&task).unwrap();
    let edited = text.replace("let door_mass = 20 kg", "let door_mass = 26 kg");
    assert_ne!(edited, text, "the example defines door_mass");
    std::fs::write(&task, &edited).unwrap();
    let second = inc.compile(&task, Some("push_no_recoil"), None);
    assert_eq!(second.reuse, Reuse::RobotModel);
    assert_eq!(inc.robot_builds(), 1, "the URDF was not loaded again");
    assert!(
        (second.ir.as_ref().unwrap().data().objects[0].mass - 26.0).abs() < 1e-12,
        "the edit is in the problem"
    );
    assert_same_problem(&second, &fresh(&task, "push_no_recoil"));

    // Another variant: lowered alone, the robot model reused.
    let other = inc.compile(&task, Some("pull_recoil"), None);
    assert_eq!(other.reuse, Reuse::RobotModel);
    assert_eq!(inc.robot_builds(), 1);
    assert_same_problem(&other, &fresh(&task, "pull_recoil"));

    // A syntax error: no problem, diagnostics with a location, no rebuild.
    std::fs::write(&task, edited.replace("object door {", "object door {{ =")).unwrap();
    let broken = inc.compile(&task, Some("pull_recoil"), None);
    assert!(broken.ir.is_none() && broken.errors() > 0);
    std::fs::write(&task, &edited).unwrap();

    // An edit of the URDF (a comment: same robot, different text) rebuilds the model.
    let urdf_text = std::fs::read_to_string(&urdf).unwrap();
    std::fs::write(&urdf, format!("{urdf_text}\n<!-- edited -->\n")).unwrap();
    let third = inc.compile(&task, Some("pull_recoil"), None);
    assert!(third.ir.is_some());
    assert_eq!(third.reuse, Reuse::Nothing);
    assert_eq!(inc.robot_builds(), 2, "a changed URDF is loaded again");
    assert_same_problem(&third, &fresh(&task, "pull_recoil"));

    // An unknown variant is a failure, not a panic.
    let unknown = inc.compile(&task, Some("no_such_variant"), None);
    assert!(unknown.ir.is_none());
    assert!(
        unknown
            .failure
            .as_deref()
            .is_some_and(|f| f.contains("push_no_recoil")),
        "{:?}",
        unknown.failure
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_overlay_stands_for_the_task_file_and_is_part_of_the_key() {
    let dir = door_copy("overlay");
    let task = dir.join("door.loco");
    let text = std::fs::read_to_string(&task).unwrap();
    let mut inc = Incremental::new();
    let disk = inc.compile(&task, None, None);
    let overlaid_text = text.replace("let door_mass = 20 kg", "let door_mass = 31 kg");
    let overlaid = inc.compile(&task, None, Some(&overlaid_text));
    assert_eq!(overlaid.reuse, Reuse::RobotModel, "not the on-disk result");
    let mass = |c: &Compilation| c.ir.as_ref().unwrap().data().objects[0].mass;
    assert!((mass(&disk) - 20.0).abs() < 1e-12);
    assert!((mass(&overlaid) - 31.0).abs() < 1e-12);
    assert_eq!(inc.robot_builds(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Parses and reuses of the file whose path ends with `tail`.
fn count(inc: &Incremental, tail: &str) -> ParseCount {
    let found: Vec<_> = inc
        .parse_counts()
        .iter()
        .filter(|(p, _)| p.ends_with(tail))
        .collect();
    assert_eq!(found.len(), 1, "one file ends with {tail}: {found:?}");
    *found[0].1
}

#[test]
fn an_edit_of_the_task_reparses_the_task_alone_and_an_edit_of_a_used_file_reparses_it() {
    let dir = door_copy("parses");
    let task = dir.join("door.loco");
    let robot = dir.join("robots/locobot.loco");
    let text = std::fs::read_to_string(&task).unwrap();
    let mut inc = Incremental::new();
    let variant = Some("push_no_recoil");
    assert!(inc.compile(&task, variant, None).ir.is_some());
    let once = ParseCount {
        parsed: 1,
        reused: 0,
    };
    assert_eq!(count(&inc, "/door.loco"), once);
    assert_eq!(count(&inc, "/robots/locobot.loco"), once);

    // An edit of the task: the task parsed again, the robot file's tree reused.
    std::fs::write(
        &task,
        text.replace("let door_mass = 20 kg", "let door_mass = 24 kg"),
    )
    .unwrap();
    let edited = inc.compile(&task, variant, None);
    assert_eq!(edited.reuse, Reuse::RobotModel);
    assert_eq!(count(&inc, "/door.loco").parsed, 2);
    assert_eq!(
        count(&inc, "/robots/locobot.loco"),
        ParseCount {
            parsed: 1,
            reused: 1
        },
        "the unchanged robot file is not parsed again"
    );
    assert_same_problem(&edited, &fresh(&task, "push_no_recoil"));

    // An edit of the robot file (its foot force): parsed again, and the change is in the IR.
    let robot_text = std::fs::read_to_string(&robot).unwrap();
    assert!(robot_text.contains("let foot_force = 1000 N"));
    std::fs::write(
        &robot,
        robot_text.replace("let foot_force = 1000 N", "let foot_force = 900 N"),
    )
    .unwrap();
    let robot_edited = inc.compile(&task, variant, None);
    assert_eq!(
        count(&inc, "/robots/locobot.loco"),
        ParseCount {
            parsed: 2,
            reused: 1
        },
        "the changed robot file is parsed again"
    );
    assert_eq!(
        count(&inc, "/door.loco").reused,
        1,
        "the task did not change"
    );
    let want = fresh(&task, "push_no_recoil");
    assert_same_problem(&robot_edited, &want);

    // A syntax error in the robot file is reported (its tree is parsed, not taken from the
    // cache), and restoring the text parses it again into the original problem.
    std::fs::write(&robot, format!("{robot_text}\nrobot {{{{ =\n")).unwrap();
    let broken = inc.compile(&task, variant, None);
    assert!(broken.ir.is_none() && broken.errors() > 0);
    std::fs::write(&robot, &robot_text).unwrap();
    let fixed = inc.compile(&task, variant, None);
    assert_same_problem(&fixed, &fresh(&task, "push_no_recoil"));
    assert_eq!(count(&inc, "/robots/locobot.loco").parsed, 4);
    let _ = std::fs::remove_dir_all(&dir);
}
