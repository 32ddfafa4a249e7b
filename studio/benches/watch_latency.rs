//! Edit → diagnostics and edit → recompiled problem in a real watch session (issue 7 targets:
//! ≤ 50 ms and ≤ 100 ms). The session runs in-process with its real `notify` watcher and
//! debounce (20 ms, the CLI default); each iteration writes the task file and times until the
//! session reports the compilation. Planning is off, so the figure is the edit → compile path
//! alone.
//!
//! The `recompile` group sets the watch loop's incremental compilation
//! (`watch::Incremental`: only the watched variant, the robot model reused) beside what the
//! loop did before it (`compile_document` of the base task and every variant, the URDF loaded
//! again), on an edit of `examples/door.loco` (the door's mass) compiled for `push_no_recoil`,
//! without file events or debounce.
//!
//! Run: `cargo bench -p locoman-studio --bench watch_latency`.

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_compiler::ir::compile_document;
use locoman_dsl::Document;
use locoman_studio::commands::check::FsLoader;
use locoman_studio::watch::{Incremental, Observer, Report, WatchOptions, run};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

fn task(x: f64, broken: bool) -> String {
    let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/robots/locobot.loco");
    let goal = if broken { "goal {{ x =" } else { "goal {" };
    format!(
        "use \"{}\"\n\ntask {{\n  start {{\n    base {{\n      x = 0 m\n      y = 0 m\n      yaw = 0 deg\n    }}\n  }}\n  {goal}\n    base {{\n      x = around({x} m, 0.1 m)\n      y = -0.1 m..0.1 m\n    }}\n  }}\n  gait = trot\n}}\n",
        robot.display()
    )
}

/// Sends (had errors, when) for every compilation.
struct Probe(Sender<(bool, Instant)>);

impl Observer for Probe {
    fn report(&mut self, r: Report<'_>) {
        if let Report::Compiled { compilation, .. } = r {
            let _ = self.0.send((compilation.ir.is_none(), Instant::now()));
        }
    }
}

struct Session {
    file: PathBuf,
    rx: Receiver<(bool, Instant)>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    n: u64,
}

impl Session {
    fn start() -> Session {
        let dir = std::env::temp_dir().join(format!("locoman-watch-bench-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("walk.loco");
        std::fs::write(&file, task(1.0, false)).unwrap();
        let (tx, rx) = channel();
        let stop = Arc::new(AtomicBool::new(false));
        let options = WatchOptions {
            file: file.clone(),
            variant: None,
            seed: None,
            time_budget: None,
            threads: 1,
            debounce: Duration::from_millis(20),
            plan: false,
            track: false,
        };
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            run(&options, None, &mut Probe(tx), &s).expect("the session runs");
        });
        let (errors, _) = rx.recv().expect("the first compilation");
        assert!(!errors, "the bench task compiles");
        Session {
            file,
            rx,
            stop,
            thread: Some(thread),
            n: 0,
        }
    }

    /// Writes a new version and returns the time until the session compiled it.
    fn edit(&mut self, broken: bool) -> Duration {
        self.n += 1;
        // A different goal every time, so the contents always change.
        let x = 1.0 + (self.n % 50) as f64 * 0.01;
        // Drop reports of earlier iterations.
        while self.rx.try_recv().is_ok() {}
        let t0 = Instant::now();
        std::fs::write(&self.file, task(x, broken)).unwrap();
        loop {
            let (errors, at) = self
                .rx
                .recv_timeout(Duration::from_secs(10))
                .expect("the session reports the compilation");
            if errors == broken {
                return at - t0;
            }
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        if let Some(d) = self.file.parent() {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

fn bench(c: &mut Criterion) {
    let mut s = Session::start();
    let mut g = c.benchmark_group("watch");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5));
    g.bench_function("edit_to_diagnostics", |b| {
        b.iter_custom(|iters| {
            (0..iters)
                .map(|_| {
                    let d = s.edit(true);
                    // Back to a good file, untimed, so each timed edit starts from one.
                    s.edit(false);
                    d
                })
                .sum()
        })
    });
    g.bench_function("edit_to_recompiled", |b| {
        b.iter_custom(|iters| (0..iters).map(|_| s.edit(false)).sum())
    });
    g.finish();
}

/// A copy of the door example whose mass the `recompile` benches edit.
struct DoorCopy {
    dir: PathBuf,
    task: PathBuf,
    text: String,
    n: u64,
}

impl DoorCopy {
    fn new() -> DoorCopy {
        let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
        let dir =
            std::env::temp_dir().join(format!("locoman-recompile-bench-{}", std::process::id()));
        let robot = dir.join("robots/locobot");
        std::fs::create_dir_all(&robot).unwrap();
        std::fs::copy(
            examples.join("robots/locobot.loco"),
            dir.join("robots/locobot.loco"),
        )
        .unwrap();
        for f in ["locobot.urdf", "locobot.srdf"] {
            std::fs::copy(examples.join("robots/locobot").join(f), robot.join(f)).unwrap();
        }
        let text = std::fs::read_to_string(examples.join("door.loco")).unwrap();
        assert!(text.contains("let door_mass = 20 kg"));
        let task = dir.join("door.loco");
        std::fs::write(&task, &text).unwrap();
        DoorCopy {
            dir,
            task,
            text,
            n: 0,
        }
    }

    /// A new door mass every call, so the contents always change.
    fn edit(&mut self) {
        self.n += 1;
        let mass = format!("let door_mass = {} kg", 20 + self.n % 7);
        std::fs::write(
            &self.task,
            self.text.replace("let door_mass = 20 kg", &mass),
        )
        .unwrap();
    }
}

impl Drop for DoorCopy {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn recompile(c: &mut Criterion) {
    let mut door = DoorCopy::new();
    let variant = "push_no_recoil";
    let mut g = c.benchmark_group("recompile");
    g.sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4));
    g.bench_function("door_every_variant", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                door.edit();
                let t0 = Instant::now();
                let path = door.task.to_string_lossy().into_owned();
                let doc = Document::load(&path, &FsLoader).unwrap();
                let compiled = compile_document(&doc, &FsLoader);
                assert!(compiled.variant(Some(variant)).unwrap().ir.is_some());
                total += t0.elapsed();
            }
            total
        })
    });
    let mut inc = Incremental::new();
    g.bench_function("door_incremental", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                door.edit();
                let t0 = Instant::now();
                let c = inc.compile(&door.task, Some(variant), None);
                assert!(c.ir.is_some());
                total += t0.elapsed();
            }
            total
        })
    });
    g.finish();
    assert_eq!(inc.robot_builds(), 1, "the URDF was loaded once");
}

criterion_group!(benches, bench, recompile);
criterion_main!(benches);
