//! `locoman plan --rrd` read back with the official rerun-sdk (the pinned version, in its own
//! virtual environment): the recording's entities, and its values against the plan written
//! beside it — the contact-mode timeline of every end effector, the contact forces at every
//! sample, the base link's pose along the plan, the search tree, and the planner's progress on
//! the timeline the default layout shows; then `locoman track --rrd` of the same plan: the
//! tracking entities (simulated robot, reference vs actual base, errors, forces) against the
//! tracking log written beside them.

#[path = "rerun_common/mod.rs"]
mod common;

use common::{python, run, temp_dir, tool, walk_task};
use serde_json::Value;
use std::process::Command;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

#[test]
fn the_rrd_of_a_plan_holds_its_scene_modes_forces_and_poses() {
    let dir = temp_dir("rerun-rrd");
    let task = dir.join("walk.loco");
    std::fs::write(&task, walk_task(1.0)).unwrap();
    let plan_file = dir.join("walk.plan.json");
    let rrd = dir.join("walk.rrd");
    run(Command::new(env!("CARGO_BIN_EXE_locoman")).args([
        "plan",
        task.to_str().unwrap(),
        "-o",
        plan_file.to_str().unwrap(),
        "--rrd",
        rrd.to_str().unwrap(),
    ]))
    .expect("the walk plans");
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&plan_file).unwrap()).unwrap();
    let out = run(Command::new(python()).arg(tool("readback.py")).arg(&rrd)).expect("readback");
    let rec: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let recs = rec["recordings"].as_array().unwrap();
    assert_eq!(recs.len(), 1, "one recording");
    let r = &recs[0];
    assert_eq!(r["application_id"], "locoman");

    let entities: Vec<&str> = r["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    let ees: Vec<&str> = plan["robot"]["end_effectors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    let mut wanted = vec![
        "/world/goal".to_string(),
        "/world/environment/ground".into(),
        "/world/robot/base".into(),
        "/world/robot/base/shape_0".into(),
        "/world/forces".into(),
        "/world/trajectories/base".into(),
        "/world/trajectories/com".into(),
        "/planner/tree/nodes".into(),
        "/planner/search_tree/nodes".into(),
        "/planner/search_tree/edges".into(),
        "/diagnostics".into(),
    ];
    for e in &ees {
        wanted.push(format!("/modes/{e}"));
        wanted.push(format!("/forces/{e}"));
    }
    for w in &wanted {
        assert!(entities.contains(&w.as_str()), "entity {w} in {entities:?}");
    }

    let samples = plan["samples"].as_array().unwrap();
    let temporal = &r["temporal"];
    let mut switching = 0;
    for (k, e) in ees.iter().enumerate() {
        // The mode timeline: one state change wherever the sample's contact changes.
        let mut want = Vec::new();
        let mut last = "";
        for s in samples {
            let c = s["end_effectors"][k]["contact"].as_str().unwrap();
            if c != last {
                want.push((f(&s["t"]), c.to_string()));
                last = c;
            }
        }
        let got: Vec<(f64, String)> = temporal[format!("/modes/{e}")]["StateChange:state"]
            .as_array()
            .unwrap_or_else(|| panic!("modes of {e}: {}", temporal[format!("/modes/{e}")]))
            .iter()
            .map(|row| (f(&row[0]), row[1][0].as_str().unwrap().to_string()))
            .collect();
        assert_eq!(got.len(), want.len(), "{e}: {got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g.0 - w.0).abs() < 1e-6 && g.1 == w.1,
                "{e}: {g:?} vs {w:?}"
            );
        }
        switching += usize::from(want.len() >= 2);

        // Forces: every sample, every component.
        let rows = temporal[format!("/forces/{e}")]["Scalars:scalars"]
            .as_array()
            .unwrap();
        assert_eq!(rows.len(), samples.len(), "{e}: one force row per sample");
        for (row, s) in rows.iter().zip(samples) {
            assert!((f(&row[0]) - f(&s["t"])).abs() < 1e-6);
            let want = s["end_effectors"][k]["force"].as_array().unwrap();
            for i in 0..3 {
                assert!(
                    (f(&row[1][i]) - f(&want[i])).abs() <= 1e-9 * f(&want[i]).abs().max(1.0),
                    "{e} force at t = {}: {} vs {}",
                    s["t"],
                    row[1][i],
                    want[i]
                );
            }
        }
    }

    assert!(switching >= 4, "the four feet lift and land in a trot");

    // The base link's pose: the plan's base position and quaternion (f32 in the viewer).
    let base = &temporal["/world/robot/base"];
    let translations = base["Transform3D:translation"].as_array().unwrap();
    let quaternions = base["Transform3D:quaternion"].as_array().unwrap();
    let at = |rows: &[Value], t: f64| -> Option<Value> {
        rows.iter()
            .find(|r| (f(&r[0]) - t).abs() < 1e-6)
            .map(|r| r[1].clone())
    };
    for s in samples {
        let t = f(&s["t"]);
        let p = at(translations, t).unwrap_or_else(|| panic!("base pose at t = {t}"));
        for i in 0..3 {
            assert!(
                (f(&p[0][i]) - f(&s["base_position"][i])).abs() < 1e-5,
                "t = {t}"
            );
        }
        let q = at(quaternions, t).unwrap();
        let dot: f64 = (0..4)
            .map(|i| f(&q[0][i]) * f(&s["base_quaternion"][i]))
            .sum();
        assert!(
            dot.abs() > 1.0 - 1e-5,
            "base orientation at t = {t}: {q} vs {}",
            s["base_quaternion"]
        );
    }
    // The search tree: its last snapshot holds every node the planner's final report counted
    // (one edge fewer), and goal nodes (drawn larger) only if the plan reached the goal.
    let last = |entity: &str, column: &str| -> Value {
        let rows = temporal[entity][column]
            .as_array()
            .unwrap_or_else(|| panic!("{entity} {column}: {}", temporal[entity]));
        rows.last().unwrap()[1].clone()
    };
    let reported = f(&last("/planner/tree/nodes", "Scalars:scalars")[0]) as usize;
    let nodes = last("/planner/search_tree/nodes", "Points3D:positions");
    let nodes = nodes.as_array().unwrap();
    assert!(reported >= 2, "the search grew a tree: {reported} nodes");
    assert_eq!(nodes.len(), reported, "one point per reported node");
    let colors = last("/planner/search_tree/nodes", "Points3D:colors");
    assert_eq!(
        colors.as_array().unwrap().len(),
        reported,
        "a colour per node"
    );
    let edges = last("/planner/search_tree/edges", "LineStrips3D:strips");
    let edges = edges.as_array().unwrap();
    assert_eq!(edges.len(), reported - 1, "one edge per non-root node");
    // Every edge joins two of the nodes; the root sits at the start's base (x, y).
    let is_node = |p: &Value| {
        nodes
            .iter()
            .any(|n| (0..3).all(|i| (f(&n[i]) - f(&p[i])).abs() < 1e-6))
    };
    for e in edges {
        let e = e.as_array().unwrap();
        assert_eq!(e.len(), 2, "parent → child: {e:?}");
        assert!(is_node(&e[0]) && is_node(&e[1]), "edge {e:?} joins nodes");
    }
    let root = &nodes[0];
    let start = &samples[0]["base_position"];
    for i in 0..2 {
        assert!(
            (f(&root[i]) - f(&start[i])).abs() < 0.05,
            "root {root} vs start {start}"
        );
    }

    // The planner's progress is on the plan's timeline too (the one the viewer opens on), at
    // the same search seconds as on its own, so the default layout's planner plot has data.
    for entity in ["/planner/tree/nodes", "/planner/best_cost"] {
        let on: Vec<&str> = r["timelines"][entity]
            .as_array()
            .unwrap_or_else(|| panic!("{entity} is temporal: {}", r["timelines"]))
            .iter()
            .map(|t| t.as_str().unwrap())
            .collect();
        assert_eq!(on, ["plan_time", "planner_time"], "{entity}");
    }

    // The static goal region spans the task's goal interval in x: around(1 m, 0.1 m).
    let goal = &r["static"]["/world/goal"];
    let half = f(&goal["Boxes3D:half_sizes"][0][0]);
    let centre = f(&goal["Boxes3D:centers"][0][0]);
    assert!(
        (centre - 1.0).abs() < 1e-6 && (half - 0.1).abs() < 1e-6,
        "goal {goal}"
    );
    // The plan tracked in the plant, recorded beside it: reference vs actual on the plan's
    // timeline, against the tracking log written with it.
    let tracking_file = dir.join("walk.tracking.json");
    let tracked_rrd = dir.join("walk.tracked.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_locoman"))
        .args(["track", plan_file.to_str().unwrap(), "-o"])
        .arg(&tracking_file)
        .arg("--rrd")
        .arg(&tracked_rrd)
        .output()
        .unwrap();
    // 0: task achieved, 1: the run failed; the log and the recording are written either way.
    assert!(
        matches!(out.status.code(), Some(0 | 1)) && tracked_rrd.exists(),
        "track: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let log: Value =
        serde_json::from_str(&std::fs::read_to_string(&tracking_file).unwrap()).unwrap();
    let out = run(Command::new(python())
        .arg(tool("readback.py"))
        .arg(&tracked_rrd))
    .unwrap();
    let back: Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = &back["recordings"][0];
    let entities: Vec<&str> = t["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    let mut wanted: Vec<String> = [
        "/world/robot/base",
        "/world/tracked/base",
        "/world/tracked/base/shape_0",
        "/world/tracking/base/reference",
        "/world/tracking/base/actual",
        "/world/tracking/end_effectors",
        "/tracking/base/reference",
        "/tracking/base/actual",
        "/tracking/errors/base",
    ]
    .map(String::from)
    .to_vec();
    for e in &ees {
        wanted.push(format!("/modes/{e}"));
        wanted.push(format!("/tracking/errors/{e}"));
        wanted.push(format!("/tracking/forces/{e}/reference"));
        wanted.push(format!("/tracking/forces/{e}/actual"));
    }
    for w in &wanted {
        assert!(entities.contains(&w.as_str()), "entity {w} in {entities:?}");
    }
    let tracked = log["samples"].as_array().unwrap();
    assert!(tracked.len() > 10, "the log has samples");
    let temporal = &t["temporal"];
    let series = |entity: &str, column: &str| -> Vec<Value> {
        temporal[entity][column]
            .as_array()
            .unwrap_or_else(|| panic!("{entity} {column}: {}", temporal[entity]))
            .clone()
    };
    let actual = series("/tracking/base/actual", "Scalars:scalars");
    let reference = series("/tracking/base/reference", "Scalars:scalars");
    let errors = series("/tracking/errors/base", "Scalars:scalars");
    let poses = series("/world/tracked/base", "Transform3D:translation");
    assert_eq!(actual.len(), tracked.len(), "one row per logged sample");
    assert_eq!(poses.len(), tracked.len());
    for (k, s) in tracked.iter().enumerate() {
        let time = f(&s["t"]);
        for (rows, key) in [
            (&actual, "base_position"),
            (&reference, "base_position_ref"),
        ] {
            assert!((f(&rows[k][0]) - time).abs() < 1e-6, "{key} at t = {time}");
            for i in 0..3 {
                assert!(
                    (f(&rows[k][1][i]) - f(&s[key][i])).abs() < 1e-9,
                    "{key} at {time}"
                );
            }
        }
        let err: f64 = (0..3)
            .map(|i| (f(&s["base_position"][i]) - f(&s["base_position_ref"][i])).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            (f(&errors[k][1][0]) - err).abs() < 1e-9,
            "base error at {time}"
        );
        // The simulated robot's base link sits at the simulated base position.
        for i in 0..3 {
            assert!(
                (f(&poses[k][1][0][i]) - f(&s["base_position"][i])).abs() < 1e-4,
                "tracked base pose at {time}"
            );
        }
    }
    let lines = series("/diagnostics", "TextLog:text");
    assert!(
        lines.iter().any(|l| l[1][0]
            .as_str()
            .is_some_and(|t| t.starts_with("tracking: "))),
        "the outcome is a text log: {lines:?}"
    );
}
