//! Collision bodies built from a loaded URDF, posed by the robot's forward
//! kinematics, with the distance gradient chained through frame Jacobians.

use std::path::Path;

use locoman_model::collision::{CollisionModel, PairFilter, PairKind, robot_collision};
use locoman_model::{LoadOptions, load_urdf, load_urdf_str};
use nalgebra::{Isometry3, Matrix6xX, Point3, Rotation3, Translation3, UnitQuaternion};

const URDF: &str = r#"<robot name="two_arm">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.4 0.3 0.2"/></geometry></collision>
  </link>
  <link name="upper">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry></collision>
  </link>
  <link name="lower">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><capsule radius="0.03" length="0.3"/></geometry></collision>
    <collision><geometry><mesh filename="missing/forearm.stl"/></geometry></collision>
    <collision><geometry><sphere radius="0"/></geometry></collision>
  </link>
  <link name="tool">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0.1 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="lower"/><child link="tool"/><origin xyz="0 0 0.35"/>
  </joint>
</robot>"#;

fn frame_pose(data: &locoman_model::KinematicsData, frame: usize) -> Isometry3<f64> {
    let rot = Rotation3::from_matrix_unchecked(*data.frame_rotation(frame));
    Isometry3::from_parts(
        Translation3::from(*data.frame_position(frame)),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

#[test]
fn urdf_links_become_bodies_with_merged_fixed_links() {
    let mut robot = load_urdf_str(URDF, None, &LoadOptions::default()).unwrap();
    robot.disabled_collisions = vec![
        ("base".into(), "tool".into()),
        ("lower".into(), "tool".into()),
    ];
    let no_mesh = |_: &Path| -> Option<Vec<Point3<f64>>> { None };
    let rc = robot_collision(&robot, &no_mesh).unwrap();
    let names: Vec<&str> = rc.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        names,
        ["base", "upper", "lower"],
        "the fixed tool link is merged into `lower`"
    );
    // lower: its capsule, the tool sphere (merged); the missing mesh is skipped.
    assert_eq!(rc.bodies[2].shapes.len(), 2);
    assert!(
        rc.skipped.iter().any(|s| s.contains("forearm.stl")),
        "{:?}",
        rc.skipped
    );
    assert!(
        rc.skipped.iter().any(|s| s.starts_with("lower: sphere")),
        "{:?}",
        rc.skipped
    );
    let tool_origin = rc.bodies[2].shapes[1].origin().translation.vector;
    assert!((tool_origin - nalgebra::Vector3::new(0.0, 0.0, 0.35)).norm() < 1e-12);
    // SRDF pairs map onto bodies; base–tool becomes base–lower, lower–tool vanishes.
    assert_eq!(rc.disabled, vec![("base".to_string(), "lower".to_string())]);
    let filter = PairFilter {
        disabled: rc.disabled.clone(),
        ..PairFilter::default()
    };
    let model = CollisionModel::new(rc.bodies.clone(), &filter).unwrap();
    // base–upper and upper–lower are adjacent, base–lower disabled: no self pairs.
    assert!(
        model.pairs().iter().all(|p| p.kind != PairKind::RobotSelf),
        "{:?}",
        model.pairs()
    );
}

#[test]
fn distance_gradient_through_frame_jacobians_matches_finite_differences() {
    let robot = load_urdf_str(URDF, None, &LoadOptions::default()).unwrap();
    let no_mesh = |_: &Path| -> Option<Vec<Point3<f64>>> { None };
    let rc = robot_collision(&robot, &no_mesh).unwrap();
    // Check the forearm (and tool) against the base: allow the pair with depth 2.
    let model = CollisionModel::new(
        rc.bodies.clone(),
        &PairFilter {
            adjacency_depth: 1,
            ..PairFilter::default()
        },
    )
    .unwrap();
    let pairs: Vec<usize> = (0..model.pairs().len())
        .filter(|&i| model.pairs()[i].kind == PairKind::RobotSelf)
        .collect();
    assert_eq!(pairs.len(), 2, "lower's two shapes against the base");
    let mut data = locoman_model::KinematicsData::new(&robot);
    let mut q = robot.neutral();
    let (shoulder, elbow) = (
        7 + robot.joint_id("shoulder").unwrap(),
        7 + robot.joint_id("elbow").unwrap(),
    );
    q[shoulder] = 0.9;
    q[elbow] = 1.9;
    let poses_at = |data: &mut locoman_model::KinematicsData, q: &[f64]| {
        robot.forward_kinematics(data, q);
        rc.frames
            .iter()
            .map(|&f| frame_pose(data, f))
            .collect::<Vec<_>>()
    };
    let poses = poses_at(&mut data, &q);
    let mut jac_a = Matrix6xX::zeros(robot.nv());
    let mut jac_b = Matrix6xX::zeros(robot.nv());
    for &i in &pairs {
        let r = model.evaluate_pair(i, &poses).unwrap().unwrap();
        let p = model.pairs()[i];
        robot.frame_jacobian(&data, rc.frames[p.body_a], &mut jac_a);
        robot.frame_jacobian(&data, rc.frames[p.body_b], &mut jac_b);
        let grad = r.gradient_a.transpose() * &jac_a + r.gradient_b.transpose() * &jac_b;
        for (qi, vi) in [
            (shoulder, 6 + robot.joint_id("shoulder").unwrap()),
            (elbow, 6 + robot.joint_id("elbow").unwrap()),
        ] {
            let h = 1e-6;
            let mut qp = q.clone();
            qp[qi] += h;
            let dp = model
                .evaluate_pair(i, &poses_at(&mut data, &qp))
                .unwrap()
                .unwrap()
                .distance
                .distance;
            qp[qi] -= 2.0 * h;
            let dm = model
                .evaluate_pair(i, &poses_at(&mut data, &qp))
                .unwrap()
                .unwrap()
                .distance
                .distance;
            let fd = (dp - dm) / (2.0 * h);
            assert!(
                (fd - grad[vi]).abs() < 1e-5,
                "pair {i} joint {vi}: fd {fd} vs {}",
                grad[vi]
            );
        }
        robot.forward_kinematics(&mut data, &q);
    }
}

#[test]
fn example_robot_collision_model_is_finite_at_neutral() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/robots/locobot/locobot.urdf");
    let robot = load_urdf(&path, &LoadOptions::default()).unwrap();
    let no_mesh = |_: &Path| -> Option<Vec<Point3<f64>>> { None };
    let rc = robot_collision(&robot, &no_mesh).unwrap();
    let model = CollisionModel::new(
        rc.bodies.clone(),
        &PairFilter {
            disabled: rc.disabled.clone(),
            ..PairFilter::default()
        },
    )
    .unwrap();
    assert!(model.pairs().len() > 10, "{} pairs", model.pairs().len());
    let mut data = locoman_model::KinematicsData::new(&robot);
    robot.forward_kinematics(&mut data, &robot.neutral());
    let poses: Vec<_> = rc.frames.iter().map(|&f| frame_pose(&data, f)).collect();
    for r in model.evaluate(&poses).unwrap() {
        assert!(
            r.distance.distance.is_finite()
                && r.gradient_a
                    .iter()
                    .chain(r.gradient_b.iter())
                    .all(|v| v.is_finite())
        );
    }
}
