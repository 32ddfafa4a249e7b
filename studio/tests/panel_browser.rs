//! The browser panel end to end (issue 8): a real `locoman watch --panel` on a temporary walk
//! task with a tunable goal, opened in headless Chromium (Debian's `chromium`) driven by
//! Playwright (`playwright-core` from npm, installed under the target directory on first use by
//! this test). The page shows the first plan's mode timeline; moving the slider replans and the
//! timeline changes; the scrubber moves the cursor; Replan plans again; Save writes the value
//! into the task file (comments and layout kept).
//! Screenshots: `<target>/panel-e2e/*.png`. A missing prerequisite fails with the reason —
//! the test never skips.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join("target"))
}

fn run(cmd: &mut Command) -> Result<String, String> {
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    } else {
        Err(format!(
            "{cmd:?} failed ({}):\n{}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

/// `<target>/panel-e2e` with `node_modules/playwright-core`, installed when missing.
fn playwright() -> PathBuf {
    let dir = target_dir().join("panel-e2e");
    std::fs::create_dir_all(&dir).expect("panel-e2e dir");
    let module = dir.join("node_modules/playwright-core/package.json");
    if !module.exists() {
        if let Err(e) = run(Command::new("npm")
            .args(["install", "--no-audit", "--no-fund", "--prefix"])
            .arg(&dir)
            .arg("playwright-core@1"))
        {
            panic!("cannot install playwright-core with npm (this test needs node and npm): {e}");
        }
        assert!(
            module.exists(),
            "npm ran but {} is missing",
            module.display()
        );
    }
    dir
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

const TASK: &str = r#"use "ROBOT"

let goal_x = tunable(1 m, 0.4 m..2.4 m) // the goal, tuned in the panel

task {
  start {
    base {
      x = 0 m
      y = 0 m
      yaw = 0 deg
    }
  }
  goal {
    base {
      x = around(goal_x, 0.1 m)
      y = -0.1 m..0.1 m
    }
  }
  gait = trot
  planner {
    seed = 7
    horizon = 1.4 s
    time_step = 0.05 s
    time_budget = 120 s
  }
}
"#;

/// A `locoman watch` whose stderr lines arrive on a channel; killed when dropped.
struct Watch {
    child: Child,
    lines: Receiver<String>,
    seen: Vec<String>,
}

impl Watch {
    fn expect(&mut self, what: &str, within: Duration) -> String {
        let t0 = Instant::now();
        loop {
            let left = within.saturating_sub(t0.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    self.seen.push(l.clone());
                    if l.contains(what) {
                        return l;
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    panic!("no `{what}` within {within:?}:\n{}", self.seen.join("\n"))
                }
                Err(RecvTimeoutError::Disconnected) => {
                    panic!("locoman exited before `{what}`:\n{}", self.seen.join("\n"))
                }
            }
        }
    }
}

impl Drop for Watch {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn the_panel_shows_plans_replans_on_a_slider_and_saves() {
    assert!(
        Path::new(CHROMIUM).exists(),
        "{CHROMIUM} is missing: this test needs Debian's `chromium` (apt-get install -y chromium)"
    );
    let node = run(Command::new("node").arg("--version"));
    assert!(node.is_ok(), "this test needs node on PATH: {node:?}");
    let pw = playwright();

    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("panel-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let task = dir.join("walk.loco");
    let robot = workspace().join("examples/robots/locobot.loco");
    let text = TASK.replace("ROBOT", &robot.display().to_string());
    std::fs::write(&task, &text).unwrap();

    let port = free_port();
    let mut child = Command::new(env!("CARGO_BIN_EXE_locoman"))
        .arg("watch")
        .arg(&task)
        .args(["--panel", &format!("127.0.0.1:{port}")])
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("locoman starts");
    let stderr = child.stderr.take().unwrap();
    let (tx, lines) = channel();
    std::thread::spawn(move || {
        for l in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(l).is_err() {
                break;
            }
        }
    });
    let mut w = Watch {
        child,
        lines,
        seen: Vec::new(),
    };
    let at = w.expect("watch: panel at ", Duration::from_secs(30));
    let url = at.split("panel at ").nth(1).unwrap().trim().to_string();
    assert_eq!(url, format!("http://127.0.0.1:{port}/"));

    let shots = target_dir().join("panel-e2e");
    let out = Command::new("node")
        .arg(workspace().join("tools/panel/e2e.cjs"))
        .arg(&url)
        .arg(&task)
        .arg(&shots)
        .env("PLAYWRIGHT_DIR", &pw)
        .output()
        .expect("node runs");
    let report = format!(
        "{}\n{}\n--- locoman ---\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
        w.seen.join("\n")
    );
    assert!(out.status.success(), "the browser test failed:\n{report}");
    assert!(report.contains("e2e: ok"), "{report}");
    println!("{}", String::from_utf8_lossy(&out.stdout));
    // The planner really replanned for the new goal, and the file changed only at the value.
    w.expect("watch: plan #2:", Duration::from_secs(5));
    let saved = std::fs::read_to_string(&task).unwrap();
    assert_eq!(saved, text.replace("tunable(1 m,", "tunable(2 m,"));
    for shot in [
        "panel-first-plan.png",
        "panel-after-slider.png",
        "panel-saved.png",
    ] {
        let len = std::fs::metadata(shots.join(shot)).map_or(0, |m| m.len());
        assert!(len > 10_000, "{shot} is missing or blank ({len} bytes)");
    }
}
