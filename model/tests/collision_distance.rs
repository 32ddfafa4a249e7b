//! Signed distances: known answers, gradients against finite differences of the
//! poses, and finiteness on touching, coincident and random configurations.

use locoman_model::collision::{CollisionShape, Geometry, SignedDistance, signed_distance};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;

fn shape(g: Geometry) -> CollisionShape {
    CollisionShape::new(g, Isometry3::identity()).unwrap()
}

fn sphere(r: f64) -> CollisionShape {
    shape(Geometry::Sphere { radius: r })
}

fn cuboid(hx: f64, hy: f64, hz: f64) -> CollisionShape {
    shape(Geometry::Box {
        half_extents: Vector3::new(hx, hy, hz),
    })
}

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

fn posed(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

fn dist(
    a: &CollisionShape,
    pa: &Isometry3<f64>,
    b: &CollisionShape,
    pb: &Isometry3<f64>,
) -> SignedDistance {
    signed_distance(a, pa, b, pb, f64::INFINITY)
        .expect("infinite activation distance always gives a value")
}

fn close(x: f64, y: f64, tol: f64) -> bool {
    (x - y).abs() <= tol
}

#[test]
fn sphere_sphere_separated_and_penetrating() {
    let d = dist(
        &sphere(0.5),
        &at(0.0, 0.0, 0.0),
        &sphere(0.3),
        &at(2.0, 0.0, 0.0),
    );
    assert!(close(d.distance, 1.2, 1e-12), "{d:?}");
    assert!((d.point_a - Point3::new(0.5, 0.0, 0.0)).norm() < 1e-12);
    assert!((d.point_b - Point3::new(1.7, 0.0, 0.0)).norm() < 1e-12);
    assert!((d.normal.into_inner() - Vector3::x()).norm() < 1e-12);
    let d = dist(
        &sphere(0.5),
        &at(0.0, 0.0, 0.0),
        &sphere(0.3),
        &at(0.0, 0.6, 0.0),
    );
    assert!(close(d.distance, -0.2, 1e-12), "{d:?}");
    assert!((d.normal.into_inner() - Vector3::y()).norm() < 1e-12);
}

#[test]
fn box_sphere_face_and_corner() {
    let b = cuboid(1.0, 0.5, 0.25);
    let d = dist(&b, &at(0.0, 0.0, 0.0), &sphere(0.2), &at(0.3, -0.1, 1.0));
    assert!(close(d.distance, 1.0 - 0.25 - 0.2, 1e-12), "{d:?}");
    assert!((d.normal.into_inner() - Vector3::z()).norm() < 1e-12);
    // Yawing the box about z does not change a face distance along z.
    let d = dist(
        &b,
        &posed(0.0, 0.0, 0.0, 0.0, 0.0, 0.7),
        &sphere(0.2),
        &at(0.3, -0.1, 1.0),
    );
    assert!(close(d.distance, 0.55, 1e-12), "{d:?}");
    // Corner region: nearest box point (1, 0.5, 0.25).
    let d = dist(&b, &at(0.0, 0.0, 0.0), &sphere(0.2), &at(2.0, 1.5, 1.25));
    assert!(close(d.distance, 3f64.sqrt() - 0.2, 1e-12), "{d:?}");
    assert!((d.point_a - Point3::new(1.0, 0.5, 0.25)).norm() < 1e-12);
    // Sphere centre inside the box, 0.1 below the top face: depth 0.1 + r.
    let d = dist(&b, &at(0.0, 0.0, 0.0), &sphere(0.2), &at(0.2, 0.1, 0.15));
    assert!(close(d.distance, -0.3, 1e-12), "{d:?}");
}

#[test]
fn capsule_box_and_cylinder_box_use_the_z_axis_convention() {
    let b = cuboid(0.3, 0.3, 0.3);
    let capsule = shape(Geometry::capsule(0.1, 1.0));
    // Upright capsule above the box: lowest point at 2 − 0.5 − 0.1.
    let d = dist(&b, &at(0.0, 0.0, 0.0), &capsule, &at(0.1, 0.0, 2.0));
    assert!(close(d.distance, 1.1, 1e-9), "{d:?}");
    // Lying along x (rotated about y): lowest point at 2 − 0.1.
    let d = dist(
        &b,
        &at(0.0, 0.0, 0.0),
        &capsule,
        &posed(0.0, 0.0, 2.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0),
    );
    assert!(close(d.distance, 1.6, 1e-9), "{d:?}");
    // Beside the box, touching its side face along x at 0.45 − 0.1 − 0.3 = 0.05.
    let d = dist(&b, &at(0.0, 0.0, 0.0), &capsule, &at(0.45, 0.0, 0.2));
    assert!(close(d.distance, 0.05, 1e-9), "{d:?}");
    let cyl = shape(Geometry::cylinder(0.2, 0.8));
    let d = dist(&b, &at(0.0, 0.0, 0.0), &cyl, &at(0.0, 0.0, 1.0));
    assert!(close(d.distance, 1.0 - 0.4 - 0.3, 1e-9), "{d:?}");
    let d = dist(&b, &at(0.0, 0.0, 0.0), &cyl, &at(1.0, 0.0, 0.0));
    assert!(close(d.distance, 1.0 - 0.2 - 0.3, 1e-9), "{d:?}");
    // Tilted by θ about x: the rim's lowest point is h cos θ + r sin θ below the centre.
    let slab = cuboid(1.0, 1.0, 0.3);
    for theta in [0.1f64, 0.4, 0.9, 1.3] {
        let d = dist(
            &slab,
            &at(0.0, 0.0, 0.0),
            &cyl,
            &posed(0.05, -0.02, 1.0, theta, 0.0, 0.0),
        );
        let expected = 1.0 - (0.4 * theta.cos() + 0.2 * theta.sin()) - 0.3;
        assert!(
            close(d.distance, expected, 1e-10),
            "θ={theta}: {} vs {expected}",
            d.distance
        );
        assert!(
            (d.normal.into_inner() - Vector3::z()).norm() < 1e-5,
            "{d:?}"
        );
    }
}

#[test]
fn box_box_penetration_depth_and_normal() {
    let a = cuboid(0.5, 0.5, 0.5);
    let d = dist(&a, &at(0.0, 0.0, 0.0), &a, &at(0.9, 0.1, 0.05));
    assert!(close(d.distance, -0.1, 1e-9), "{d:?}");
    assert!(
        (d.normal.into_inner() - Vector3::x()).norm() < 1e-9,
        "{d:?}"
    );
    assert!(!d.fallback);
}

#[test]
fn convex_mesh_is_its_hull_and_shape_origins_are_applied() {
    // A unit cube given by its 8 corners and 5 interior points.
    let mut vertices: Vec<Point3<f64>> = (0..8)
        .map(|i| {
            Point3::new(
                (i & 1) as f64 - 0.5,
                ((i >> 1) & 1) as f64 - 0.5,
                ((i >> 2) & 1) as f64 - 0.5,
            )
        })
        .collect();
    vertices.extend([
        Point3::origin(),
        Point3::new(0.1, 0.2, -0.1),
        Point3::new(-0.3, 0.1, 0.4),
        Point3::new(0.2, -0.2, 0.2),
        Point3::new(0.4, 0.4, -0.4),
    ]);
    let mesh = shape(Geometry::ConvexMesh { vertices });
    let d = dist(&mesh, &at(0.0, 0.0, 0.0), &sphere(0.25), &at(0.0, 0.0, 1.5));
    assert!(close(d.distance, 0.75, 1e-9), "{d:?}");
    // The same sphere offset inside its body frame.
    let offset = CollisionShape::new(
        Geometry::Sphere { radius: 0.25 },
        Isometry3::translation(0.0, 0.0, 0.5),
    )
    .unwrap();
    let d = dist(&mesh, &at(0.0, 0.0, 0.0), &offset, &at(0.0, 0.0, 1.0));
    assert!(close(d.distance, 0.75, 1e-9), "{d:?}");
    // Coplanar points have no volume.
    let flat = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(1.0, 1.0, 0.0),
    ];
    let err = CollisionShape::new(
        Geometry::ConvexMesh { vertices: flat },
        Isometry3::identity(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("convex mesh"), "{err}");
}

#[test]
fn invalid_dimensions_are_errors() {
    for g in [
        Geometry::Sphere { radius: 0.0 },
        Geometry::Sphere { radius: f64::NAN },
        Geometry::Box {
            half_extents: Vector3::new(1.0, -1.0, 1.0),
        },
        Geometry::Cylinder {
            radius: 0.1,
            half_length: f64::INFINITY,
        },
        Geometry::Capsule {
            radius: 0.1,
            half_length: -0.1,
        },
    ] {
        assert!(
            CollisionShape::new(g.clone(), Isometry3::identity()).is_err(),
            "{g:?} accepted"
        );
    }
}

#[test]
fn activation_distance_skips_far_pairs_only() {
    let (a, b) = (sphere(0.5), cuboid(0.2, 0.2, 0.2));
    assert!(signed_distance(&a, &at(0.0, 0.0, 0.0), &b, &at(3.0, 0.0, 0.0), 0.5).is_none());
    let d = signed_distance(&a, &at(0.0, 0.0, 0.0), &b, &at(1.0, 0.0, 0.0), 0.5).unwrap();
    assert!(close(d.distance, 0.3, 1e-12), "{d:?}");
    // Penetrating pairs are always reported.
    assert!(
        signed_distance(&a, &at(0.0, 0.0, 0.0), &b, &at(0.3, 0.0, 0.0), 0.0)
            .unwrap()
            .distance
            < 0.0
    );
}

/// Perturbs a pose by a world-aligned twist at its origin: p + h v, exp(h ω) R.
fn perturb(pose: &Isometry3<f64>, twist: &Vector6<f64>, h: f64) -> Isometry3<f64> {
    let v = Vector3::new(twist[0], twist[1], twist[2]);
    let w = Vector3::new(twist[3], twist[4], twist[5]);
    Isometry3::from_parts(
        Translation3::from(pose.translation.vector + h * v),
        UnitQuaternion::from_scaled_axis(h * w) * pose.rotation,
    )
}

fn is_cylinder(s: &CollisionShape) -> bool {
    matches!(s.geometry(), Geometry::Cylinder { .. })
}

/// Central differences; pairs with a cylinder (distance accurate to ~1e-10 after
/// polishing, see the distance module) use a larger step to stay above that noise.
fn check_gradient(
    a: &CollisionShape,
    pa: &Isometry3<f64>,
    b: &CollisionShape,
    pb: &Isometry3<f64>,
    tol: f64,
) {
    let d = dist(a, pa, b, pb);
    let g = d.gradient(pa, pb);
    let curved = is_cylinder(a) || is_cylinder(b);
    let h = if curved { 1e-4 } else { 1e-5 };
    let tol = if curved { 1e-5 } else { tol };
    for k in 0..6 {
        let mut e = Vector6::zeros();
        e[k] = 1.0;
        let fd_a = (dist(a, &perturb(pa, &e, h), b, pb).distance
            - dist(a, &perturb(pa, &e, -h), b, pb).distance)
            / (2.0 * h);
        let fd_b = (dist(a, pa, b, &perturb(pb, &e, h)).distance
            - dist(a, pa, b, &perturb(pb, &e, -h)).distance)
            / (2.0 * h);
        assert!(
            close(fd_a, g.body_a[k], tol),
            "d={} a[{k}]: fd {fd_a} vs {}\n{a:?}\n{b:?}",
            d.distance,
            g.body_a[k]
        );
        assert!(
            close(fd_b, g.body_b[k], tol),
            "d={} b[{k}]: fd {fd_b} vs {}\n{a:?}\n{b:?}",
            d.distance,
            g.body_b[k]
        );
    }
}

fn offset_shape(g: Geometry) -> CollisionShape {
    // Shape frames away from their body origins, so the angular gradient matters.
    CollisionShape::new(g, posed(0.1, -0.2, 0.15, 0.3, -0.2, 0.5)).unwrap()
}

#[test]
fn gradient_matches_finite_differences_when_separated() {
    let shapes = [
        offset_shape(Geometry::Sphere { radius: 0.2 }),
        offset_shape(Geometry::Box {
            half_extents: Vector3::new(0.3, 0.2, 0.1),
        }),
        offset_shape(Geometry::capsule(0.1, 0.6)),
        offset_shape(Geometry::cylinder(0.15, 0.5)),
    ];
    let pa = posed(0.2, 0.1, -0.1, 0.4, 0.1, -0.3);
    let pb = posed(1.2, 0.5, 0.4, -0.2, 0.7, 0.9);
    for a in &shapes {
        for b in &shapes {
            assert!(dist(a, &pa, b, &pb).distance > 0.1);
            check_gradient(a, &pa, b, &pb, 1e-5);
        }
    }
}

#[test]
fn gradient_matches_finite_differences_when_penetrating() {
    // Overlaps where EPA converges exactly (polytopes, capsule cores) or parry is
    // exact (balls).
    let ball = offset_shape(Geometry::Sphere { radius: 0.3 });
    let cube = offset_shape(Geometry::Box {
        half_extents: Vector3::new(0.3, 0.25, 0.2),
    });
    let capsule = offset_shape(Geometry::capsule(0.15, 0.4));
    let pa = posed(0.2, 0.1, -0.1, 0.4, 0.1, -0.3);
    let pb = posed(0.4, 0.25, -0.05, 0.6, 0.0, -0.1);
    for (a, b) in [
        (&ball, &ball),
        (&ball, &cube),
        (&cube, &ball),
        (&cube, &cube),
        (&capsule, &cube),
        (&ball, &capsule),
        (&capsule, &capsule),
    ] {
        let d = dist(a, &pa, b, &pb);
        assert!(d.distance < -0.01 && !d.fallback, "{d:?}");
        check_gradient(a, &pa, b, &pb, 1e-5);
    }
}

fn any_geometry() -> impl Strategy<Value = Geometry> {
    prop_oneof![
        (0.01..0.5f64).prop_map(|radius| Geometry::Sphere { radius }),
        (0.01..0.5f64, 0.01..0.5f64, 0.01..0.5f64).prop_map(|(x, y, z)| Geometry::Box {
            half_extents: Vector3::new(x, y, z)
        }),
        (0.01..0.3f64, 0.0..0.5f64).prop_map(|(radius, half_length)| Geometry::Capsule {
            radius,
            half_length
        }),
        (0.01..0.3f64, 0.01..0.5f64).prop_map(|(radius, half_length)| Geometry::Cylinder {
            radius,
            half_length
        }),
    ]
}

/// Poses near each other (often overlapping, sometimes identical).
fn any_pose() -> impl Strategy<Value = Isometry3<f64>> {
    (
        prop::array::uniform3(-0.4..0.4f64),
        prop::array::uniform3(-3.2..3.2f64),
        any::<bool>(),
    )
        .prop_map(|(p, r, snap)| {
            if snap {
                // Exactly coincident centres and aligned frames are common in practice.
                Isometry3::identity()
            } else {
                posed(p[0], p[1], p[2], r[0], r[1], r[2])
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn distance_and_gradient_are_always_finite(ga in any_geometry(), gb in any_geometry(), pa in any_pose(), pb in any_pose()) {
        let (a, b) = (shape(ga), shape(gb));
        let d = dist(&a, &pa, &b, &pb);
        prop_assert!(d.distance.is_finite());
        prop_assert!(d.point_a.iter().chain(d.point_b.iter()).all(|v| v.is_finite()));
        prop_assert!((d.normal.norm() - 1.0).abs() < 1e-9);
        let g = d.gradient(&pa, &pb);
        prop_assert!(g.body_a.iter().chain(g.body_b.iter()).all(|v| v.is_finite()));
        // d = nᵀ(p_b − p_a) holds for the reported witness points.
        prop_assert!((d.normal.dot(&(d.point_b - d.point_a)) - d.distance).abs() < 1e-6 * (1.0 + d.distance.abs()));
        // The sign agrees with an independent bounding test: two shapes whose
        // bounding spheres are apart are apart.
        let centres = (pb.translation.vector - pa.translation.vector).norm();
        if centres > a.bounding_radius() + b.bounding_radius() {
            prop_assert!(d.distance > 0.0);
        }
    }

    #[test]
    fn moving_along_the_normal_changes_the_distance_by_the_step(ga in any_geometry(), gb in any_geometry(), pa in any_pose(), pb in any_pose()) {
        // For convex shapes, translating b by δ along the normal changes the signed
        // distance by exactly δ, apart or overlapping (while the sign does not flip).
        let (a, b) = (shape(ga), shape(gb));
        let d = dist(&a, &pa, &b, &pb);
        let step = 1e-3;
        let moved = Isometry3::from_parts(Translation3::from(pb.translation.vector + step * d.normal.into_inner()), pb.rotation);
        let d2 = dist(&a, &pa, &b, &moved);
        // EPA on a cylinder (curved, not a dilated polytope) is approximate when overlapping.
        let curved_overlap = d.distance < 0.0 && (is_cylinder(&a) || is_cylinder(&b));
        if !d.fallback && !d2.fallback && !curved_overlap && (d.distance > 1e-3 || d.distance < -2e-3) {
            prop_assert!((d2.distance - d.distance - step).abs() < 1e-8, "{} -> {} ({:?} / {:?})", d.distance, d2.distance, a, b);
        }
    }

    #[test]
    fn touching_spheres_and_boxes_stay_finite(r in 0.05..0.5f64, h in 0.05..0.5f64, yaw in -3.0..3.0f64) {
        // Exactly touching: sphere resting on a box's top face, witness points coincide.
        let b = cuboid(h, h, h);
        let s = sphere(r);
        let pb = posed(0.0, 0.0, 0.0, 0.0, 0.0, yaw);
        let ps = at(0.0, 0.0, h + r);
        let d = dist(&b, &pb, &s, &ps);
        prop_assert!(d.distance.abs() < 1e-9);
        prop_assert!((d.normal.into_inner() - Vector3::z()).norm() < 1e-6);
        let g = d.gradient(&pb, &ps);
        prop_assert!(g.body_a.iter().chain(g.body_b.iter()).all(|v| v.is_finite()));
    }
}
