//! `locoman check` and `locoman fmt` end to end: exit codes, miette rendering of the bad-input
//! corpus (snapshot `tests/snapshots/bad_corpus.txt`, refresh with `UPDATE_EXPECT=1`), JSON
//! output, and the formatter's file handling.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn locoman(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_locoman"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("locoman runs")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code")
}

fn examples() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir("../examples")
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loco"))
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("locoman-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

#[test]
fn examples_are_clean() {
    let files = examples();
    assert!(files.len() >= 5);
    let mut args = vec!["check"];
    args.extend(files.iter().map(String::as_str));
    let o = locoman(&args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stderr.is_empty());
    let mut args = vec!["fmt", "--check"];
    args.extend(files.iter().map(String::as_str));
    args.push("../examples/robots/locobot.loco");
    let o = locoman(&args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn bad_corpus_renders_as_snapshot() {
    let mut cases: Vec<PathBuf> = std::fs::read_dir("../dsl/tests/bad")
        .expect("corpus")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loco"))
        .collect();
    cases.sort();
    let mut all = String::new();
    for c in &cases {
        let path = c.to_string_lossy();
        let o = locoman(&["check", &path]);
        assert_eq!(code(&o), 1, "{path}");
        let stderr = String::from_utf8(o.stderr).expect("utf-8 output");
        assert!(stderr.contains(&*path), "{path}: no location in\n{stderr}");
        all += &format!("=== {path}\n{stderr}");
    }
    let snap = Path::new("tests/snapshots/bad_corpus.txt");
    if std::env::var_os("UPDATE_EXPECT").is_some() {
        std::fs::write(snap, &all).expect("write snapshot");
    } else {
        let want = std::fs::read_to_string(snap).expect("snapshot committed");
        assert!(
            want == all,
            "rendered diagnostics changed (UPDATE_EXPECT=1 to accept)"
        );
    }
}

#[test]
fn json_output_is_machine_readable() {
    let o = locoman(&[
        "check",
        "--format",
        "json",
        "../dsl/tests/bad/typo_gait.loco",
        "../examples/door.loco",
    ]);
    assert_eq!(code(&o), 1);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("valid JSON");
    assert_eq!(v["errors"], 1);
    let d = &v["files"][0]["diagnostics"][0];
    assert_eq!(d["code"], "E0407");
    assert_eq!(d["severity"], "error");
    assert_eq!(d["span"]["line"], 10);
    assert_eq!(d["span"]["column"], 10);
    assert_eq!(d["suggestion"]["replacement"], "trot");
    assert_eq!(
        v["files"][1]["diagnostics"].as_array().map(Vec::len),
        Some(0)
    );
    assert_eq!(v["files"][1]["variants"][1], "pull_recoil");
}

#[test]
fn io_and_usage_errors_exit_2() {
    let o = locoman(&["check", "../examples/no_such_task.loco"]);
    assert_eq!(code(&o), 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read"));
    assert_eq!(code(&locoman(&["check"])), 2);
    assert_eq!(
        code(&locoman(&[
            "check",
            "--format",
            "yaml",
            "../examples/door.loco"
        ])),
        2
    );
    assert_eq!(code(&locoman(&["fmt", "../examples/no_such_task.loco"])), 2);
}

#[test]
fn help_shows_examples() {
    for cmd in ["check", "fmt"] {
        let o = locoman(&[cmd, "--help"]);
        assert_eq!(code(&o), 0);
        assert!(
            String::from_utf8_lossy(&o.stdout).contains("Examples:"),
            "{cmd}"
        );
    }
}

#[test]
fn fmt_rewrites_checks_and_refuses_broken_files() {
    let dir = scratch("fmt");
    let messy = dir.join("messy.loco");
    let original = "// keep me\nlet  w=0.9 m   // width\nobject door{mass=2 kg\n}\n";
    std::fs::write(&messy, original).expect("write");
    let p = messy.to_string_lossy().into_owned();
    let o = locoman(&["fmt", "--check", &p]);
    assert_eq!(code(&o), 1);
    assert_eq!(
        std::fs::read_to_string(&messy).expect("read"),
        original,
        "--check must not write"
    );
    assert_eq!(code(&locoman(&["fmt", &p])), 0);
    let formatted = std::fs::read_to_string(&messy).expect("read");
    assert_eq!(
        formatted,
        "// keep me\nlet w = 0.9 m // width\nobject door {\n  mass = 2 kg\n}\n"
    );
    assert_eq!(code(&locoman(&["fmt", "--check", &p])), 0);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("fmt-tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");

    let broken = dir.join("broken.loco");
    let text = "object door {\n  mass = = 2\n}\n";
    std::fs::write(&broken, text).expect("write");
    let o = locoman(&["fmt", &broken.to_string_lossy()]);
    assert_eq!(code(&o), 1);
    assert!(String::from_utf8_lossy(&o.stderr).contains("E0101"));
    assert_eq!(std::fs::read_to_string(&broken).expect("read"), text);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn semantic_errors_that_need_the_urdf_are_reported() {
    let o = locoman(&["check", "../compiler/tests/semantic/ee_frame_typo.loco"]);
    assert_eq!(code(&o), 1);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not a frame of the URDF"), "{err}");
    assert!(err.contains("did you mean `gripper`?"), "{err}");
    assert!(err.contains("ee_frame_typo.loco:48:"), "{err}");
}
