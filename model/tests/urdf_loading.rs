//! URDF loading on good input: tree shape, merged fixed joints, lumped inertia, frames, geometry,
//! package:// resolution, missing-mesh warnings and SRDF pairs.

mod common;

use locoman_model::{
    FrameKind, JointKind, KinematicsData, LoadOptions, Shape, load_urdf, load_urdf_str,
};
use nalgebra::Vector3;

const TWO_BODY: &str = r#"<robot name="t">
  <link name="base">
    <inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><mesh filename="package://pkg/meshes/base.stl" scale="2 2 2"/></geometry></collision>
    <collision><geometry><cylinder radius="0.1" length="0.3"/></geometry></collision>
  </link>
  <link name="weight">
    <inertial><mass value="6"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="weld" type="fixed"><origin xyz="0.5 0 0"/><parent link="base"/><child link="weight"/></joint>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="shoulder" type="revolute"><origin xyz="0 0 1"/><parent link="weight"/><child link="arm"/>
    <axis xyz="0 0 2"/><limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed"><origin xyz="1 0 0"/><parent link="arm"/><child link="tip"/></joint>
</robot>"#;

#[test]
fn fixed_joints_are_merged_and_their_frames_kept() {
    let m = load_urdf_str(TWO_BODY, None, &LoadOptions::default()).unwrap();
    assert_eq!(m.bodies.len(), 2, "base+weight merged, arm+tip merged");
    assert_eq!(m.joints.len(), 1);
    assert_eq!(m.joints[0].kind, JointKind::Revolute);
    assert!(
        (m.joints[0].axis - Vector3::z()).norm() < 1e-15,
        "axis normalised"
    );
    assert_eq!((m.nq(), m.nv()), (8, 7));
    assert!((m.mass() - 9.0).abs() < 1e-15);
    // Lumped base: mass 8 with CoM at (2*0.1 + 6*0.5)/8 = 0.4.
    assert!((m.bodies[0].mass - 8.0).abs() < 1e-15);
    assert!((m.bodies[0].com - Vector3::new(0.4, 0.0, 0.0)).norm() < 1e-15);
    // Parallel axis about the lumped CoM: Iyy = 1 + 0.1 + 2*0.3² + 6*0.1².
    assert!((m.bodies[0].inertia[(1, 1)] - (1.1 + 2.0 * 0.09 + 6.0 * 0.01)).abs() < 1e-12);
    for (name, kind) in [
        ("base", FrameKind::Link),
        ("weld", FrameKind::FixedJoint),
        ("weight", FrameKind::Link),
        ("tip_joint", FrameKind::FixedJoint),
        ("tip", FrameKind::Link),
    ] {
        let f = m.frame_id(name).unwrap_or_else(|| panic!("frame {name}"));
        assert_eq!(m.frames[f].kind, kind);
    }
    let mut data = KinematicsData::new(&m);
    let mut q = m.neutral();
    q[7] = std::f64::consts::FRAC_PI_2;
    m.forward_kinematics(&mut data, &q);
    let tip = data.frame_position(m.frame_id("tip").unwrap());
    assert!(
        (tip - Vector3::new(0.5, 1.0, 1.0)).norm() < 1e-12,
        "tip at {tip}"
    );
    let weld = data.frame_position(m.frame_id("weld").unwrap());
    assert!((weld - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
}

#[test]
fn package_uris_resolve_through_the_search_path_and_missing_meshes_warn() {
    let dir = std::env::temp_dir().join(format!("locoman-model-pkg-{}", std::process::id()));
    let mesh = dir.join("pkg/meshes/base.stl");
    std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
    std::fs::write(&mesh, b"solid x\nendsolid x\n").unwrap();
    let found = load_urdf_str(
        TWO_BODY,
        None,
        &LoadOptions {
            package_paths: vec![dir.clone()],
            ..Default::default()
        },
    )
    .unwrap();
    let base = &found.links[0];
    match &base.collisions[0].shape {
        Shape::Mesh { path, scale, uri } => {
            assert_eq!(path.as_deref(), Some(mesh.as_path()));
            assert_eq!(*scale, [2.0; 3]);
            assert_eq!(uri, "package://pkg/meshes/base.stl");
        }
        other => panic!("expected a mesh, got {other:?}"),
    }
    assert!((base.collisions[0].origin.translation.vector.z - 0.1).abs() < 1e-15);
    assert_eq!(
        base.collisions[1].shape,
        Shape::Cylinder {
            radius: 0.1,
            length: 0.3
        }
    );
    assert!(found.warnings.is_empty(), "{:?}", found.warnings);
    // Without the search path the mesh is missing: a warning naming the link, and no crash.
    let missing = load_urdf_str(TWO_BODY, None, &LoadOptions::default()).unwrap();
    assert!(matches!(
        &missing.links[0].collisions[0].shape,
        Shape::Mesh { path: None, .. }
    ));
    let w = missing
        .warnings
        .iter()
        .find(|w| w.message.contains("not found"))
        .expect("missing-mesh warning");
    assert!(w.element.contains("link \"base\" <collision> #1"), "{w}");
    assert_eq!(w.line, Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn srdf_beside_the_urdf_is_read() {
    let (_, path) = common::robots()
        .into_iter()
        .find(|(n, _)| *n == "anymal_kinova")
        .unwrap();
    let m = load_urdf(&path, &LoadOptions::default()).unwrap();
    assert!(
        m.disabled_collisions.len() > 100,
        "{}",
        m.disabled_collisions.len()
    );
    assert!(
        m.collision_disabled("LF_SHANK", "LF_THIGH")
            || m.collision_disabled("LF_THIGH", "LF_SHANK")
    );
    let no = load_urdf(
        &path,
        &LoadOptions {
            no_srdf: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(no.disabled_collisions.is_empty());
}

#[test]
fn locobot_has_the_agreed_names_and_mass() {
    let (_, path) = common::robots()
        .into_iter()
        .find(|(n, _)| *n == "locobot")
        .unwrap();
    let m = load_urdf(&path, &LoadOptions::default()).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let names: Vec<&str> = m.joint_names().collect();
    let mut want = Vec::new();
    for leg in ["LF", "RF", "LH", "RH"] {
        for j in ["HAA", "HFE", "KFE"] {
            want.push(format!("{leg}_{j}"));
        }
    }
    want.extend((1..=6).map(|i| format!("arm_j{i}")));
    assert_eq!(names, want);
    assert_eq!(m.bodies[0].link, "base");
    for f in ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT", "gripper"] {
        assert!(m.frame_id(f).is_some(), "{f}");
    }
    assert!((45.0..55.0).contains(&m.mass()), "mass {}", m.mass());
    assert!(m.collision_disabled("LF_SHANK", "LF_FOOT"));
    for l in &m.links {
        assert!(
            !l.collisions.is_empty(),
            "link {} has no collision shape",
            l.name
        );
    }
    // Nominal stance: HFE ±0.6, KFE ∓1.2 puts the feet about 0.525 m below the base origin
    // (0.495 m to the foot centres plus the 0.03 m foot radius).
    let mut q = m.neutral();
    for (k, j) in m.joints.iter().enumerate() {
        let front = j.name.starts_with("LF") || j.name.starts_with("RF");
        let s = if front { 1.0 } else { -1.0 };
        if j.name.ends_with("HFE") {
            q[7 + k] = 0.6 * s;
        } else if j.name.ends_with("KFE") {
            q[7 + k] = -1.2 * s;
        }
    }
    let mut data = KinematicsData::new(&m);
    m.forward_kinematics(&mut data, &q);
    for f in ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"] {
        let p = data.frame_position(m.frame_id(f).unwrap());
        assert!((p.z + 0.4952).abs() < 1e-3, "{f} at {p}");
    }
}

#[test]
fn conformance_robots_have_their_joint_counts() {
    for (name, path) in common::robots() {
        let m = common::load(&path);
        let n = m.joints.len();
        let want = match name {
            "anymal_kinova" => 18,
            "anymal_c" => 12,
            "b1_z1" => 19,
            "locobot" => 18,
            "mixed_joints" => 4,
            _ => unreachable!(),
        };
        assert_eq!(n, want, "{name}");
    }
}

#[test]
fn a_given_srdf_is_applied_and_unknown_links_warn() {
    let dir = std::env::temp_dir().join(format!("locoman-model-srdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let srdf = dir.join("t.srdf");
    std::fs::write(
        &srdf,
        "<robot name=\"t\">\n  <disable_collisions link1=\"weight\" link2=\"base\" reason=\"Adjacent\"/>\n  <disable_collisions link1=\"base\" link2=\"nosuchlink\"/>\n</robot>\n",
    )
    .unwrap();
    let options = LoadOptions {
        srdf: Some(srdf.clone()),
        ..Default::default()
    };
    let m = load_urdf_str(TWO_BODY, None, &options).unwrap();
    assert_eq!(
        m.disabled_collisions,
        vec![("base".to_string(), "weight".to_string())]
    );
    assert!(m.collision_disabled("weight", "base") && m.collision_disabled("base", "weight"));
    assert!(!m.collision_disabled("base", "arm"));
    let w = m
        .warnings
        .iter()
        .find(|w| w.message.contains("nosuchlink"))
        .expect("warning");
    assert_eq!(w.line, Some(3));
    // A malformed SRDF is an error naming the SRDF file.
    std::fs::write(&srdf, "<robot><disable_collisions link1=\"a\"/></robot>").unwrap();
    let e = load_urdf_str(TWO_BODY, None, &options).unwrap_err();
    assert!(
        e.to_string().contains("t.srdf") && e.to_string().contains("link1 and link2"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn integrate_moves_the_base_in_its_own_frame_and_keeps_the_quaternion_unit() {
    let m = load_urdf_str(TWO_BODY, None, &LoadOptions::default()).unwrap();
    let mut q = m.neutral();
    // Base yawed by 90°: a base-frame step along x moves the base along world y.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    q[5] = s;
    q[6] = s;
    let mut out = vec![0.0; m.nq()];
    m.integrate(&q, &[0.5, 0.0, 0.0, 0.0, 0.0, 0.3, 0.2], &mut out);
    assert!(out[0].abs() < 1e-15 && (out[1] - 0.5).abs() < 1e-15 && out[2].abs() < 1e-15);
    let n: f64 = out[3..7].iter().map(|x| x * x).sum();
    assert!((n - 1.0).abs() < 1e-15);
    // Yaw adds up: 90° + 0.3 rad about z.
    let yaw = 2.0 * out[5].atan2(out[6]);
    assert!((yaw - (std::f64::consts::FRAC_PI_2 + 0.3)).abs() < 1e-14);
    assert!((out[7] - 0.2).abs() < 1e-15);
}
