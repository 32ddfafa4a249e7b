//! `locoman watch --rerun web` in a browser: the web viewer served by the process, opened in
//! headless Chromium (Debian's `chromium`, software WebGL) once the first plan and its tracking
//! run (`--track`) are logged; the screenshot is saved under the target directory and must not
//! be blank.

#[path = "rerun_common/mod.rs"]
mod common;

use common::{Process, free_port, python, run, temp_dir, tool, walk_task};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

const CHROMIUM: &str = "/usr/bin/chromium";

#[test]
fn the_served_web_viewer_shows_the_plan() {
    assert!(
        Path::new(CHROMIUM).exists(),
        "{CHROMIUM} is missing: this test needs Debian's `chromium` (apt-get install -y chromium)"
    );
    let py = python();
    let dir = temp_dir("rerun-web");
    let task = dir.join("walk.loco");
    std::fs::write(&task, walk_task(1.0)).unwrap();
    let (web, grpc) = (free_port(), free_port());
    let mut w = Process::spawn(
        &[
            "watch",
            task.to_str().unwrap(),
            "--rerun",
            "web",
            "--web-port",
            &web.to_string(),
            "--grpc-port",
            &grpc.to_string(),
            "--track",
        ],
        &dir,
    );
    let url_line = w.expect("watch: web viewer at ", Duration::from_secs(30));
    let url = url_line
        .split("web viewer at ")
        .nth(1)
        .unwrap()
        .trim()
        .to_string();
    w.expect("watch: plan #1: solved", Duration::from_secs(240));
    // `--track`: the plan is run in the plant and the run is logged beside it.
    let tracked = w.expect("watch: tracked #1: ", Duration::from_secs(240));
    assert!(tracked.contains("base RMS"), "{tracked}");

    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rerun-web-viewer.png");
    let out = run(Command::new(py).arg(tool("screenshot.py")).args([
        url.as_str(),
        shot.to_str().unwrap(),
        "--wait",
        "15",
        "--chromium",
        CHROMIUM,
    ]))
    .expect("chromium takes a screenshot");
    let stats: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    eprintln!("screenshot {}: {stats}", shot.display());
    assert!(shot.exists());
    let colors = stats["colors"].as_u64().unwrap();
    let busy = stats["non_background"].as_f64().unwrap();
    assert!(
        colors > 500 && busy > 0.2,
        "the viewer page looks blank ({colors} colours, {:.1}% non-background): {}",
        busy * 100.0,
        shot.display()
    );
    assert!(w.alive(), "the session still runs");
}
