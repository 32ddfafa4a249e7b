//! Collision meshes from the third-party fixtures: STL (Unitree Z1) and COLLADA (Kinova) files
//! are read into convex hulls; missing meshes (the B1 trunk) are reported, not fatal.

use locoman_model::collision::{mesh_vertices_from_bytes, read_mesh_vertices, robot_collision};
use locoman_model::{LoadOptions, load_urdf};
use std::path::{Path, PathBuf};

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/robots/example-robot-data")
}

fn options() -> LoadOptions {
    LoadOptions {
        package_paths: vec![robots()],
        ..LoadOptions::default()
    }
}

#[test]
fn stl_and_collada_files_give_vertices() {
    let stl = robots().join("robots/z1_description/meshes/collision/z1_GripperStator.STL");
    let v = read_mesh_vertices(&stl).expect("Z1 STL mesh");
    assert!(v.len() > 10, "{} vertices", v.len());
    // The Z1 links are a few centimetres to decimetres: the hull must be of that size.
    let extent = v.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
    assert!(extent > 0.01 && extent < 1.0, "extent {extent}");

    let dae = robots().join("robots/kinova_description/meshes/shoulder.dae");
    let v = read_mesh_vertices(&dae).expect("Kinova COLLADA mesh");
    assert!(v.len() > 10, "{} vertices", v.len());
}

#[test]
fn unreadable_meshes_are_errors_naming_the_file() {
    let err = read_mesh_vertices(Path::new("/nonexistent/part.stl")).unwrap_err();
    assert!(err.contains("part.stl"), "{err}");
    let err =
        mesh_vertices_from_bytes(b"solid broken\n facet nonsense", Path::new("x.stl")).unwrap_err();
    assert!(err.contains("x.stl"), "{err}");
    assert!(mesh_vertices_from_bytes(b"", Path::new("empty.dae")).is_err());
}

#[test]
fn robot_meshes_become_convex_shapes_and_missing_ones_are_listed() {
    let urdf = robots().join("robots/b1_description/urdf/b1-z1.urdf");
    let robot = load_urdf(&urdf, &options()).expect("B1 + Z1 loads");
    let with = robot_collision(&robot, &|p| read_mesh_vertices(p).ok()).unwrap();
    let without = robot_collision(&robot, &|_| None).unwrap();
    let count = |rc: &locoman_model::collision::RobotCollision| {
        rc.bodies.iter().map(|b| b.shapes.len()).sum::<usize>()
    };
    assert!(
        count(&with) > count(&without),
        "reading the Z1 STL files adds shapes ({} vs {})",
        count(&with),
        count(&without)
    );
    assert!(with.skipped.is_empty(), "{:?}", with.skipped);
}

#[test]
fn a_missing_mesh_is_skipped_with_its_reason() {
    let urdf = r#"<robot name="r">
      <link name="base">
        <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
        <collision><geometry><mesh filename="package://nowhere/trunk.stl"/></geometry></collision>
        <collision><geometry><box size="0.4 0.2 0.1"/></geometry></collision>
      </link>
    </robot>"#;
    let robot = locoman_model::load_urdf_str(urdf, Some(Path::new(".")), &options())
        .expect("loads with a warning");
    let rc = robot_collision(&robot, &|p| read_mesh_vertices(p).ok()).unwrap();
    assert_eq!(rc.bodies[0].shapes.len(), 1, "the box stays");
    assert!(
        rc.skipped
            .iter()
            .any(|s| s.contains("trunk.stl") && s.contains("not found")),
        "{:?}",
        rc.skipped
    );
}
