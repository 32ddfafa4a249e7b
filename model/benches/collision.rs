//! Collision evaluation cost: 33 shape pairs (distance + witness points + gradient)
//! of a robot-like scene, and single pairs by shape kind.
//!
//! Run: `cargo bench -p locoman-model --bench collision`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use locoman_model::collision::{
    BodyKind, CollisionBody, CollisionModel, CollisionShape, Geometry, PairFilter, signed_distance,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn shape(g: Geometry) -> CollisionShape {
    CollisionShape::new(g, Isometry3::translation(0.0, 0.0, 0.1)).expect("valid benchmark shape")
}

fn pose(i: usize) -> Isometry3<f64> {
    let t = i as f64;
    Isometry3::from_parts(
        Translation3::new(
            0.35 * (0.7 * t).cos(),
            0.35 * (1.3 * t).sin(),
            0.4 + 0.1 * t.sin(),
        ),
        UnitQuaternion::from_euler_angles(0.4 * t, -0.3 * t, 0.2 * t),
    )
}

/// Six links (capsules, boxes, a cylinder, a sphere), one object box and two walls:
/// 15 self + 6 robot–object + 12 robot–environment = 33 pairs.
fn scene() -> (CollisionModel, Vec<Isometry3<f64>>) {
    let link_shapes = [
        Geometry::cuboid([0.5, 0.3, 0.2]),
        Geometry::capsule(0.04, 0.3),
        Geometry::capsule(0.035, 0.3),
        Geometry::cylinder(0.04, 0.25),
        Geometry::capsule(0.03, 0.25),
        Geometry::Sphere { radius: 0.05 },
    ];
    let mut bodies: Vec<CollisionBody> = link_shapes
        .iter()
        .enumerate()
        .map(|(i, g)| CollisionBody {
            name: format!("link{i}"),
            kind: BodyKind::RobotLink { parent: None },
            shapes: vec![shape(g.clone())],
        })
        .collect();
    bodies.push(CollisionBody {
        name: "box".into(),
        kind: BodyKind::Object,
        shapes: vec![shape(Geometry::cuboid([0.4, 0.4, 0.4]))],
    });
    for w in 0..2 {
        bodies.push(CollisionBody {
            name: format!("wall{w}"),
            kind: BodyKind::Environment,
            shapes: vec![shape(Geometry::Box {
                half_extents: Vector3::new(0.05, 2.0, 1.0),
            })],
        });
    }
    let filter = PairFilter {
        object_environment: false,
        ..PairFilter::default()
    };
    let model = CollisionModel::new(bodies, &filter).expect("valid benchmark scene");
    let mut poses: Vec<_> = (0..6).map(pose).collect();
    poses.push(Isometry3::translation(0.9, 0.1, 0.2));
    poses.push(Isometry3::translation(1.5, 0.0, 1.0));
    poses.push(Isometry3::translation(-1.2, 0.0, 1.0));
    (model, poses)
}

fn bench(c: &mut Criterion) {
    let (model, poses) = scene();
    assert_eq!(model.pairs().len(), 33);
    let mut out = Vec::with_capacity(model.pairs().len());
    c.bench_function("collision/33_pairs_distance_and_gradient", |b| {
        b.iter(|| {
            model
                .evaluate_into(black_box(&poses), &mut out)
                .expect("pose count matches");
            black_box(&out);
        })
    });
    let kinds = [
        (
            "sphere_box",
            Geometry::Sphere { radius: 0.1 },
            Geometry::cuboid([0.3, 0.3, 0.3]),
        ),
        (
            "capsule_capsule",
            Geometry::capsule(0.05, 0.3),
            Geometry::capsule(0.04, 0.25),
        ),
        (
            "capsule_box",
            Geometry::capsule(0.05, 0.3),
            Geometry::cuboid([0.3, 0.3, 0.3]),
        ),
        (
            "box_box",
            Geometry::cuboid([0.2, 0.3, 0.1]),
            Geometry::cuboid([0.3, 0.3, 0.3]),
        ),
        (
            "cylinder_box",
            Geometry::cylinder(0.05, 0.3),
            Geometry::cuboid([0.3, 0.3, 0.3]),
        ),
    ];
    for (name, ga, gb) in kinds {
        let (a, b) = (shape(ga), shape(gb));
        let (pa, pb) = (pose(1), pose(4));
        c.bench_function(&format!("collision/pair/{name}"), |bench| {
            bench.iter(|| {
                let d = signed_distance(
                    black_box(&a),
                    black_box(&pa),
                    black_box(&b),
                    black_box(&pb),
                    f64::INFINITY,
                )
                .expect("infinite activation");
                black_box(d.gradient(&pa, &pb))
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
