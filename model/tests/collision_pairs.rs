//! Pair filtering (adjacency, disabled list, kinds, margins), batch evaluation,
//! and the chain rule through an object's Jacobian against finite differences.

use locoman_model::collision::{
    BodyKind, CollisionBody, CollisionError, CollisionModel, CollisionShape, Geometry, PairFilter,
    PairKind,
};
use locoman_model::object::{Affordance, ArticulatedJoint, ObjectKind, ObjectModel};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};

fn capsule(z: f64) -> CollisionShape {
    CollisionShape::new(
        Geometry::capsule(0.05, 0.3),
        Isometry3::translation(0.0, 0.0, z),
    )
    .unwrap()
}

fn link(name: &str, parent: Option<usize>, shapes: Vec<CollisionShape>) -> CollisionBody {
    CollisionBody {
        name: name.into(),
        kind: BodyKind::RobotLink { parent },
        shapes,
    }
}

/// base(0) ─ thigh(1) ─ shank(2) ─ foot(3); base ─ arm1(4) ─ arm2(5) ─ gripper(6, no
/// shapes); a door (object) and a wall (environment).
fn bodies() -> Vec<CollisionBody> {
    let box_shape =
        CollisionShape::new(Geometry::cuboid([0.6, 0.3, 0.2]), Isometry3::identity()).unwrap();
    vec![
        link("base", None, vec![box_shape.clone()]),
        link("thigh", Some(0), vec![capsule(-0.15)]),
        link("shank", Some(1), vec![capsule(-0.15)]),
        link(
            "foot",
            Some(2),
            vec![
                CollisionShape::new(Geometry::Sphere { radius: 0.03 }, Isometry3::identity())
                    .unwrap(),
            ],
        ),
        link("arm1", Some(0), vec![capsule(0.15), capsule(0.3)]),
        link("arm2", Some(4), vec![capsule(0.15)]),
        link("gripper", Some(5), vec![]),
        CollisionBody {
            name: "door".into(),
            kind: BodyKind::Object,
            shapes: vec![box_shape.clone()],
        },
        CollisionBody {
            name: "wall".into(),
            kind: BodyKind::Environment,
            shapes: vec![box_shape],
        },
    ]
}

fn body_pairs(model: &CollisionModel) -> Vec<(String, String, PairKind)> {
    let mut out: Vec<_> = model
        .pairs()
        .iter()
        .map(|p| {
            (
                model.bodies()[p.body_a].name.clone(),
                model.bodies()[p.body_b].name.clone(),
                p.kind,
            )
        })
        .collect();
    out.dedup();
    out
}

#[test]
fn self_pairs_skip_adjacent_links_and_disabled_pairs() {
    let filter = PairFilter {
        disabled: vec![
            ("shank".into(), "arm2".into()),
            ("door".into(), "foot".into()),
        ],
        ..PairFilter::default()
    };
    let model = CollisionModel::new(bodies(), &filter).unwrap();
    let pairs = body_pairs(&model);
    let has = |a: &str, b: &str| {
        pairs
            .iter()
            .any(|(x, y, _)| (x == a && y == b) || (x == b && y == a))
    };
    // Adjacent (parent–child) links are skipped.
    for (a, b) in [
        ("base", "thigh"),
        ("thigh", "shank"),
        ("shank", "foot"),
        ("base", "arm1"),
        ("arm1", "arm2"),
    ] {
        assert!(!has(a, b), "{a}–{b} should be filtered as adjacent");
    }
    // Two joints apart is checked; disabled pairs are not; shape-less links give no pairs.
    assert!(has("base", "shank") && has("thigh", "arm1") && has("foot", "arm2"));
    assert!(!has("shank", "arm2") && !has("door", "foot"));
    assert!(
        !pairs
            .iter()
            .any(|(a, b, _)| a == "gripper" || b == "gripper")
    );
    // Kinds: robot link on side a, object/environment on side b; no door–door style pairs.
    assert!(pairs.contains(&("base".into(), "door".into(), PairKind::RobotObject)));
    assert!(pairs.contains(&("arm2".into(), "wall".into(), PairKind::RobotEnvironment)));
    assert!(pairs.contains(&("door".into(), "wall".into(), PairKind::ObjectEnvironment)));
    // Count: 6 links with shapes; self pairs = C(6,2) − 5 adjacent − 1 disabled = 9;
    // robot–object 6 − 1 disabled = 5; robot–environment 6; object–environment 1.
    assert_eq!(pairs.len(), 9 + 5 + 6 + 1, "{pairs:?}");
    // arm1 has two shapes: its pairs appear once per shape.
    let arm1_wall = model
        .pairs()
        .iter()
        .filter(|p| model.bodies()[p.body_a].name == "arm1" && p.kind == PairKind::RobotEnvironment)
        .count();
    assert_eq!(arm1_wall, 2);
}

#[test]
fn adjacency_depth_and_kind_switches() {
    let filter = PairFilter {
        adjacency_depth: 2,
        robot_environment: false,
        object_environment: false,
        ..PairFilter::default()
    };
    let model = CollisionModel::new(bodies(), &filter).unwrap();
    let pairs = body_pairs(&model);
    let has = |a: &str, b: &str| {
        pairs
            .iter()
            .any(|(x, y, _)| (x == a && y == b) || (x == b && y == a))
    };
    assert!(!has("base", "shank") && !has("thigh", "arm1") && !has("foot", "thigh"));
    assert!(has("shank", "arm1"), "three joints apart");
    assert!(has("foot", "arm1") && has("shank", "arm2"));
    assert!(
        !pairs
            .iter()
            .any(|(_, _, k)| matches!(k, PairKind::RobotEnvironment | PairKind::ObjectEnvironment))
    );
    let filter = PairFilter {
        adjacency_depth: 0,
        robot_self: true,
        ..PairFilter::default()
    };
    let all = CollisionModel::new(bodies(), &filter).unwrap();
    assert!(
        body_pairs(&all)
            .iter()
            .any(|(a, b, _)| a == "base" && b == "thigh")
    );
}

#[test]
fn margins_per_kind_and_overrides() {
    let mut filter = PairFilter::default();
    filter.margins.robot_self = 0.03;
    filter.margins.robot_environment = 0.1;
    filter.margin_overrides = vec![("wall".into(), "foot".into(), 0.0)];
    let model = CollisionModel::new(bodies(), &filter).unwrap();
    for p in model.pairs() {
        let (a, b) = (
            &model.bodies()[p.body_a].name,
            &model.bodies()[p.body_b].name,
        );
        let expected = match (a.as_str(), b.as_str(), p.kind) {
            ("foot", "wall", _) => 0.0,
            (_, _, PairKind::RobotSelf) => 0.03,
            (_, _, PairKind::RobotEnvironment) => 0.1,
            (_, _, PairKind::RobotObject) => 0.02,
            (_, _, PairKind::ObjectEnvironment) => 0.01,
        };
        assert_eq!(p.margin, expected, "{a}–{b}");
    }
}

#[test]
fn bad_input_is_a_named_error() {
    let filter = PairFilter {
        disabled: vec![("base".into(), "elbow".into())],
        ..PairFilter::default()
    };
    let err = CollisionModel::new(bodies(), &filter).unwrap_err();
    assert_eq!(
        err,
        CollisionError::UnknownBody {
            name: "elbow".into(),
            context: "disabled collision pair"
        }
    );
    let mut dup = bodies();
    dup[2].name = "thigh".into();
    assert!(matches!(
        CollisionModel::new(dup, &PairFilter::default()),
        Err(CollisionError::DuplicateBody { .. })
    ));
    let mut looped = bodies();
    looped[1].kind = BodyKind::RobotLink { parent: Some(2) };
    assert!(matches!(
        CollisionModel::new(looped, &PairFilter::default()),
        Err(CollisionError::KinematicLoop { .. })
    ));
    let mut bad_parent = bodies();
    bad_parent[3].kind = BodyKind::RobotLink { parent: Some(7) };
    assert!(matches!(
        CollisionModel::new(bad_parent, &PairFilter::default()),
        Err(CollisionError::InvalidParent { .. })
    ));
    let model = CollisionModel::new(bodies(), &PairFilter::default()).unwrap();
    assert_eq!(
        model.evaluate(&[Isometry3::identity(); 3]).unwrap_err(),
        CollisionError::PoseCount {
            expected: 9,
            got: 3
        }
    );
    let mut bad_poses = poses();
    bad_poses[4].translation.vector.y = f64::NAN;
    assert_eq!(
        model.evaluate(&bad_poses).unwrap_err(),
        CollisionError::NonFinitePose {
            body: "arm1".into()
        }
    );
    let nan = PairFilter {
        margin_overrides: vec![("base".into(), "wall".into(), f64::NAN)],
        ..PairFilter::default()
    };
    assert!(matches!(
        CollisionModel::new(bodies(), &nan),
        Err(CollisionError::InvalidMargin { .. })
    ));
}

fn poses() -> Vec<Isometry3<f64>> {
    let p = |x: f64, y: f64, z: f64, r: f64, pt: f64, yw: f64| {
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, pt, yw),
        )
    };
    vec![
        p(0.0, 0.0, 0.5, 0.0, 0.0, 0.0),
        p(0.3, 0.15, 0.5, 0.2, 0.0, 0.0),
        p(0.32, 0.18, 0.2, -0.4, 0.0, 0.0),
        p(0.35, 0.2, -0.05, 0.0, 0.0, 0.0),
        p(0.2, 0.0, 0.6, 0.0, 0.5, 0.0),
        p(0.4, 0.0, 0.85, 0.0, 1.2, 0.0),
        p(0.6, 0.0, 0.9, 0.0, 0.0, 0.0),
        p(1.2, 0.1, 0.6, 0.0, 0.0, 0.3),
        p(0.0, 2.0, 1.0, 0.0, 0.0, 0.0),
    ]
}

#[test]
fn batch_evaluation_matches_single_pairs_and_respects_activation() {
    let model = CollisionModel::new(bodies(), &PairFilter::default()).unwrap();
    let all = model.evaluate(&poses()).unwrap();
    assert_eq!(all.len(), model.pairs().len());
    for r in &all {
        let single = model.evaluate_pair(r.pair, &poses()).unwrap().unwrap();
        assert_eq!(single, *r);
        assert!(
            (r.constraint() - (r.distance.distance - model.pairs()[r.pair].margin)).abs() == 0.0
        );
    }
    let near = CollisionModel::new(
        bodies(),
        &PairFilter {
            activation_distance: 0.3,
            ..PairFilter::default()
        },
    )
    .unwrap();
    let active = near.evaluate(&poses()).unwrap();
    assert!(!active.is_empty() && active.len() < all.len());
    for r in &all {
        let is_active = active.iter().any(|a| a.pair == r.pair);
        if r.distance.distance <= 0.3 {
            assert!(
                is_active,
                "pair {} at {} must be active",
                r.pair, r.distance.distance
            );
        } else if is_active {
            // Reported only if its bounding spheres could not rule it out; the value agrees.
            let a = active.iter().find(|a| a.pair == r.pair).unwrap();
            assert!((a.distance.distance - r.distance.distance).abs() < 1e-9);
        }
    }
}

#[test]
fn robot_object_gradient_chains_through_the_object_jacobian() {
    // A door body (box panel) on a vertical hinge near a capsule link; the distance
    // gradient times the door's body Jacobian must equal ∂d/∂θ by finite differences.
    let hinge = Isometry3::from_parts(
        Translation3::new(1.0, -0.4, 0.0),
        UnitQuaternion::identity(),
    );
    let joint = ArticulatedJoint::revolute(hinge, Vector3::z_axis(), 3.0);
    let door = ObjectModel::new(
        "door",
        ObjectKind::Articulated(joint),
        vec![
            Affordance::prehensile_point("handle", Isometry3::translation(0.0, 0.7, 1.0)).unwrap(),
        ],
    )
    .unwrap();
    let panel = CollisionShape::new(
        Geometry::cuboid([0.04, 0.8, 2.0]),
        Isometry3::translation(0.0, 0.4, 1.0),
    )
    .unwrap();
    let arm = CollisionShape::new(Geometry::capsule(0.05, 0.4), Isometry3::identity()).unwrap();
    let model = CollisionModel::new(
        vec![
            CollisionBody {
                name: "arm".into(),
                kind: BodyKind::RobotLink { parent: None },
                shapes: vec![arm],
            },
            CollisionBody {
                name: "door".into(),
                kind: BodyKind::Object,
                shapes: vec![panel],
            },
        ],
        &PairFilter::default(),
    )
    .unwrap();
    let arm_pose = Isometry3::from_parts(
        Translation3::new(0.7, 0.1, 1.1),
        UnitQuaternion::from_euler_angles(0.3, 0.9, 0.0),
    );
    let eval = |theta: f64| {
        let q = DVector::from_vec(vec![theta]);
        model.evaluate(&[arm_pose, door.body_pose(&q)]).unwrap()[0]
    };
    for theta in [0.2, 0.5, 0.8] {
        let r = eval(theta);
        let q = DVector::from_vec(vec![theta]);
        let jac = door.body_jacobian(&q);
        let analytic = (r.gradient_b.transpose() * jac)[0];
        let h = 1e-6;
        let fd =
            (eval(theta + h).distance.distance - eval(theta - h).distance.distance) / (2.0 * h);
        assert!(
            (analytic - fd).abs() < 1e-6,
            "θ={theta} d={}: {analytic} vs {fd}",
            r.distance.distance
        );
    }
}
