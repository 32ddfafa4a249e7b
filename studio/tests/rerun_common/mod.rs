//! Shared by the watch and Rerun tests: a walk task written to a temporary directory, a real
//! `locoman` process whose stderr is read line by line, and the virtual environment with the
//! official `rerun-sdk` of the pinned version under the target directory, built on first use.
//! Building it fails loudly — the tests never skip.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

/// The `rerun` crate's version (root Cargo.toml pins it exactly); the Python package must match.
pub const RERUN_VERSION: &str = "0.36.3";

pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// The workspace's target directory (honours `CARGO_TARGET_DIR`).
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join("target"))
}

/// A fresh directory under the target's tmp dir.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A locomotion task: locobot walks from the origin to a base goal `around(x, 0.1 m)`.
pub fn walk_task(x: f64) -> String {
    let robot = workspace().join("examples/robots/locobot.loco");
    format!(
        r#"use "{}"

task {{
  start {{
    base {{
      x = 0 m
      y = 0 m
      yaw = 0 deg
    }}
  }}
  goal {{
    base {{
      x = around({x} m, 0.1 m)
      y = -0.1 m..0.1 m
    }}
  }}
  gait = trot
  planner {{
    seed = 7
    horizon = 1.4 s
    time_step = 0.05 s
    time_budget = 120 s
  }}
}}
"#,
        robot.display()
    )
}

/// Writes `text` to `path` the way editors' atomic saves do: a temporary file, renamed over.
pub fn atomic_save(path: &Path, text: &str) {
    let tmp = path.with_extension("loco.swp-tmp");
    std::fs::write(&tmp, text).expect("write temp");
    std::fs::rename(&tmp, path).expect("rename over");
}

/// Runs a command, returning its output streams in the error when it fails.
pub fn run(cmd: &mut Command) -> Result<std::process::Output, String> {
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    if out.status.success() {
        Ok(out)
    } else {
        Err(format!(
            "{cmd:?} failed ({}):\n{}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

/// The venv's python with `rerun-sdk==RERUN_VERSION`, built once per test process.
pub fn python() -> &'static Path {
    static PY: OnceLock<PathBuf> = OnceLock::new();
    PY.get_or_init(|| {
        let venv = target_dir().join("rerun-venv");
        let py = venv.join("bin").join("python");
        let probe = format!(
            "import rerun, PIL; assert rerun.__version__ == '{RERUN_VERSION}', rerun.__version__"
        );
        let check = || {
            Command::new(&py)
                .args(["-c", &probe])
                .output()
                .is_ok_and(|o| o.status.success())
        };
        if !check() {
            let build =
                run(Command::new("python3").arg("-m").arg("venv").arg(&venv)).and_then(|_| {
                    run(Command::new(&py).args([
                        "-m",
                        "pip",
                        "install",
                        "--quiet",
                        &format!("rerun-sdk=={RERUN_VERSION}"),
                        "pillow",
                    ]))
                });
            if let Err(e) = build {
                panic!(
                    "cannot build the rerun-sdk virtual environment at {}: {e}",
                    venv.display()
                );
            }
            assert!(
                check(),
                "rerun-sdk {RERUN_VERSION} still not importable from {}",
                py.display()
            );
        }
        py
    })
}

/// A script of tools/rerun/.
pub fn tool(name: &str) -> PathBuf {
    workspace().join("tools/rerun").join(name)
}

/// A free TCP port on 127.0.0.1 (free when asked; good enough for a test).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// A running `locoman` whose stderr lines arrive on a channel; killed when dropped.
pub struct Process {
    child: Child,
    lines: Receiver<String>,
    /// Every line seen so far, for failure messages.
    pub seen: Vec<String>,
}

impl Process {
    pub fn spawn(args: &[&str], cwd: &Path) -> Process {
        let mut child = Command::new(env!("CARGO_BIN_EXE_locoman"))
            .args(args)
            .current_dir(cwd)
            .env("NO_COLOR", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("locoman starts");
        let stderr = child.stderr.take().expect("piped stderr");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Process {
            child,
            lines: rx,
            seen: Vec::new(),
        }
    }

    /// Waits for a line containing `needle`; panics with everything seen after `timeout`.
    pub fn expect(&mut self, needle: &str, timeout: Duration) -> String {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.seen.push(line.clone());
                    if line.contains(needle) {
                        return line;
                    }
                }
                Err(RecvTimeoutError::Timeout) => panic!(
                    "no line with `{needle}` within {timeout:?}; stderr so far:\n{}",
                    self.seen.join("\n")
                ),
                Err(RecvTimeoutError::Disconnected) => panic!(
                    "locoman exited ({:?}) before a line with `{needle}`; stderr:\n{}",
                    self.child.try_wait(),
                    self.seen.join("\n")
                ),
            }
        }
    }

    /// Whether the process is still running.
    pub fn alive(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The x of "base ends at (x, y, z)" in a plan line.
pub fn end_x(line: &str) -> f64 {
    let rest = line
        .split("base ends at (")
        .nth(1)
        .unwrap_or_else(|| panic!("no end position in `{line}`"));
    rest.split(',')
        .next()
        .unwrap()
        .trim()
        .parse()
        .expect("a number")
}
