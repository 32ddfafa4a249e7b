//! The `workspace` block of a task: it lowers to SI intervals (absent axes unbounded), the
//! formatter brings a messy block back to the canonical form, and a variant may patch it.

mod common;
use common::*;
use locoman_dsl::format::format_source;
use locoman_dsl::{Document, MemoryLoader};

const ROOT: &str = "examples/ws.loco";

const CANONICAL: &str = "use \"robots/locobot.loco\"

task {
  start {
    base {
      x = 0 m
    }
  }
  goal {
    base {
      x = 1 m..1.2 m
    }
  }
  workspace {
    x = -50 cm..2 m // the corridor
    y = -0.4 m..0.4 m
  }
}

variant narrow {
  task.workspace.y = -0.2 m..0.2 m
}
";

fn loader(text: &str) -> MemoryLoader {
    let robot = std::fs::read(examples_dir().join("robots/locobot.loco")).expect("robot file");
    MemoryLoader::new()
        .with("examples/robots/locobot.loco", robot)
        .with(ROOT, text)
}

#[test]
fn workspace_lowers_to_si_intervals() {
    let l = loader(CANONICAL);
    let doc = Document::load(ROOT, &l).expect("loads");
    assert!(doc.check(&l).iter().all(|d| !d.is_error()));
    let base = doc.lower(None, &l).problem;
    let ws = base.task.expect("task").workspace.expect("workspace");
    let (x, y) = (ws.x.expect("x"), ws.y.expect("y"));
    assert_eq!((x.lo, x.hi), (-0.5, 2.0));
    assert_eq!((y.lo, y.hi), (-0.4, 0.4));
    let narrow = doc.lower(Some("narrow"), &l).problem;
    let y = narrow.task.unwrap().workspace.unwrap().y.unwrap();
    assert_eq!((y.lo, y.hi), (-0.2, 0.2));
}

#[test]
fn one_axis_leaves_the_other_unbounded_and_no_block_means_none() {
    let one = CANONICAL.replace("    y = -0.4 m..0.4 m\n", "");
    let l = loader(&one);
    let doc = Document::load(ROOT, &l).expect("loads");
    let ws = doc.lower(None, &l).problem.task.unwrap().workspace.unwrap();
    assert!(ws.x.is_some() && ws.y.is_none());
    let start = CANONICAL.find("  workspace {").unwrap();
    let end = CANONICAL.find("\n}\n\nvariant").unwrap();
    let none = format!("{}{}", &CANONICAL[..start], &CANONICAL[end + 1..]);
    let none = none.replace("  task.workspace.y = -0.2 m..0.2 m\n", "");
    let l = loader(&none);
    let doc = Document::load(ROOT, &l).expect("loads");
    assert!(doc.check(&l).iter().all(|d| !d.is_error()), "{none}");
    assert!(
        doc.lower(None, &l)
            .problem
            .task
            .unwrap()
            .workspace
            .is_none()
    );
}

#[test]
fn formatter_round_trips_the_workspace_block() {
    assert_eq!(format_source(CANONICAL).expect("formats"), CANONICAL);
    let messy = CANONICAL
        .replace(
            "  workspace {\n    x = -50 cm..2 m",
            "workspace{x=-50 cm .. 2 m",
        )
        .replace(
            "    y = -0.4 m..0.4 m\n  }",
            "        y   =   -0.4 m..0.4 m }",
        );
    assert_ne!(messy, CANONICAL);
    assert_eq!(format_source(&messy).expect("formats"), CANONICAL);
}
