//! The robot's URDF shapes in the Rerun scene, read back with the official rerun-sdk, on
//! example-robot-data's ANYmal B with a Kinova arm (/work/shared/robots): its COLLADA collision
//! meshes (the Kinova links') are drawn as triangle meshes in metres, with the vertices the
//! model crate reads from the same files; links whose visual meshes are absent are drawn with
//! their collision shapes (the ANYmal base's box), and the loss is a warning.

#[path = "rerun_common/mod.rs"]
mod common;

use common::{python, run, temp_dir, tool};
use locoman_model::collision::read_mesh_vertices;
use locoman_model::{LoadOptions, Shape, load_urdf};
use locoman_studio::viz::scene::log_robot;
use locoman_studio::viz::{Target, Viewer};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn anymal_kinova() -> PathBuf {
    PathBuf::from(
        "/work/shared/robots/example-robot-data/robots/anymal_b_simple_description/robots/anymal-kinova.urdf",
    )
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

#[test]
fn collada_meshes_are_drawn_and_missing_visuals_fall_back_to_collision_shapes() {
    let urdf = anymal_kinova();
    assert!(urdf.exists(), "{} is a test fixture", urdf.display());
    let model = load_urdf(&urdf, &LoadOptions::default()).expect("the robot loads");
    let dir = temp_dir("rerun-meshes");
    let rrd = dir.join("robot.rrd");
    let mut viewer = Viewer::open(Target::Save(rrd.clone()), false).unwrap();
    let rec = viewer.recording("anymal-kinova").unwrap();
    let warnings = log_robot(&rec, &model).expect("logged");
    viewer.flush().unwrap();
    drop(rec);

    // The links whose collision shapes are all COLLADA files that exist, and those files.
    let dae_links: Vec<(&str, Vec<PathBuf>)> = model
        .links
        .iter()
        .filter_map(|l| {
            let files: Vec<PathBuf> = l
                .collisions
                .iter()
                .filter_map(|g| match &g.shape {
                    Shape::Mesh { path: Some(p), .. }
                        if p.extension().is_some_and(|e| e == "dae") && p.exists() =>
                    {
                        Some(p.clone())
                    }
                    _ => None,
                })
                .collect();
            (!files.is_empty() && files.len() == l.collisions.len())
                .then_some((l.name.as_str(), files))
        })
        .collect();
    assert!(
        dae_links.len() >= 6,
        "the Kinova arm's links have COLLADA collision meshes: {dae_links:?}"
    );

    let out = run(Command::new(python()).arg(tool("readback.py")).arg(&rrd)).expect("readback");
    let back: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let statics = &back["recordings"][0]["static"];
    for (link, files) in &dae_links {
        for (k, file) in files.iter().enumerate() {
            let entity = format!("/world/robot/{link}/shape_{k}");
            let shape = &statics[&entity];
            let positions = shape["Mesh3D:vertex_positions"]
                .as_array()
                .unwrap_or_else(|| panic!("{entity} is a triangle mesh: {shape}"));
            let triangles = shape["Mesh3D:triangle_indices"].as_array().unwrap();
            assert!(!triangles.is_empty(), "{entity} has triangles");
            assert!(
                triangles
                    .iter()
                    .flat_map(|t| t.as_array().unwrap())
                    .all(|i| (f(i) as usize) < positions.len()),
                "{entity}: every index names a vertex"
            );
            // The same vertices as the model crate's mesh reader (the collision hulls' input).
            let want = read_mesh_vertices(Path::new(file)).unwrap();
            assert_eq!(positions.len(), want.len(), "{entity}: {}", file.display());
            for (p, w) in positions.iter().zip(&want) {
                for i in 0..3 {
                    assert!((f(&p[i]) - w[i]).abs() < 1e-5, "{entity}: {p} vs {w}");
                }
            }
            // In metres: an arm link is centimetres to decimetres across.
            let extent = (0..3)
                .map(|i| {
                    let xs = positions.iter().map(|p| f(&p[i]));
                    xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min)
                })
                .fold(0.0, f64::max);
            assert!((0.01..0.6).contains(&extent), "{entity}: {extent} m across");
            assert!(
                shape["Transform3D:translation"].is_array(),
                "{entity} is placed in its link"
            );
        }
    }

    // The ANYmal base's visual mesh is absent: its collision box stands in, with a warning.
    let base = &statics["/world/robot/base/shape_0"];
    assert!(
        base["Boxes3D:half_sizes"].is_array(),
        "the base is drawn with its collision box: {base}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("`base`") && w.contains("drawn with its collision shapes")),
        "{warnings:?}"
    );
    // Every link whose collision shapes are primitives or meshes that exist is drawn.
    let drawable = |g: &locoman_model::LinkGeometry| match &g.shape {
        Shape::Mesh { path, .. } => path.as_ref().is_some_and(|p| p.exists()),
        _ => true,
    };
    for l in model
        .links
        .iter()
        .filter(|l| !l.collisions.is_empty() && l.collisions.iter().all(drawable))
    {
        let entity = format!("/world/robot/{}/shape_0", l.name);
        assert!(
            statics.get(&entity).is_some(),
            "{entity} is drawn; warnings {warnings:?}"
        );
    }
}
