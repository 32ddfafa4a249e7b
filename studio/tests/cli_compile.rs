//! `locoman compile --dump-ocp` and `locoman pack inspect` end to end on the examples' door:
//! one mode's structure as text and JSON, a state's modes, bad selections (exit 1), `-o`
//! required without `--dump-ocp` (exit 2), and the pack reporting its OCP structures.

use std::process::Output;

mod cli_common;
use cli_common::{door, locoman, scratch};

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn dump_ocp_prints_one_mode_as_text_and_json() {
    let dir = scratch("dump");
    let door = door();
    let args = [
        "compile",
        door.as_str(),
        "--dump-ocp",
        "--state",
        "open",
        "--action",
        "gripper=handle",
    ];
    let o = locoman(&dir, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = stdout(&o);
    assert!(
        text.contains("OCP problem structures of the base task"),
        "{text}"
    );
    assert!(
        text.contains("mode (0 0 0 0 0) (5 1) → (0 0 0 0 1) from step 0"),
        "{text}"
    );
    assert!(
        text.contains("prehensile contact (grasp) on affordance 0"),
        "{text}"
    );
    assert_eq!(text.matches("\nmode ").count(), 1, "{text}");

    let mut json_args = args.to_vec();
    json_args.push("--json");
    let o = locoman(&dir, &json_args);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["modes"].as_array().map(Vec::len), Some(1));
    assert_eq!(v["modes"][0]["structure"]["object"], 0);
    // The segment grid: the door trots with a 0.7 s period, whose second pair's liftoff at
    // 0.35 s is not on a 0.1 s grid; it searches on 0.07 s (docs/language.md).
    assert_eq!(v["problem"]["modes"]["grid"]["intervals"], 20);

    // A state's admitted actions: keep plus the contacts the rules admit from `open`.
    let o = locoman(
        &dir,
        &["compile", door.as_str(), "--dump-ocp", "--state", "open"],
    );
    assert!(o.status.success());
    assert!(stdout(&o).matches("\nmode (0 0 0 0 0) ").count() > 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_selections_and_missing_output_are_refused() {
    let dir = scratch("bad");
    let door = door();
    let o = locoman(
        &dir,
        &["compile", door.as_str(), "--dump-ocp", "--state", "nowhere"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--state `nowhere`"));
    let o = locoman(
        &dir,
        &["compile", door.as_str(), "--dump-ocp", "--variant", "nope"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no variant `nope`"));
    let o = locoman(&dir, &["compile", door.as_str()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "-o is required without --dump-ocp"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pack_inspect_reports_the_ocp_structures() {
    let dir = scratch("inspect");
    let door = door();
    let o = locoman(&dir, &["compile", door.as_str(), "-o", "door.lpk"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = locoman(&dir, &["pack", "inspect", "door.lpk"]);
    assert!(o.status.success());
    assert!(
        stdout(&o).contains("OCP structures 5473 stored"),
        "{}",
        stdout(&o)
    );
    let o = locoman(&dir, &["pack", "inspect", "door.lpk", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["format_version"], 4);
    assert_eq!(
        v["plans"],
        serde_json::json!([]),
        "a compiled pack holds no plans"
    );
    assert_eq!(v["variants"][0]["ocp_structures"], 5473);
    let _ = std::fs::remove_dir_all(&dir);
}
