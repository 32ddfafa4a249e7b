//! Object models: known answers and analytic derivatives against central
//! finite differences, for revolute, prismatic and planar objects.

use locoman_model::object::{
    Affordance, AppliedWrench, ArticulatedJoint, GravityLoad, JointType, ObjectError, ObjectKind,
    ObjectModel, PlanarBody, SmoothFriction, Spring,
};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3,
    Vector6,
};

const H: f64 = 1e-6;

/// Drake's dishwasher door (horizontal hinge along world y, the door falling open
/// under gravity), with ε widened for a solver and a handle, a front surface and a
/// push point as affordances.
fn dishwasher() -> ObjectModel {
    let frame = Isometry3::from_parts(Translation3::new(1.0, 0.2, 0.1), UnitQuaternion::identity());
    let mut joint = ArticulatedJoint::revolute(frame, Vector3::y_axis(), 0.0);
    let com = Point3::new(0.0, 0.0, 0.3);
    joint.inertia = ArticulatedJoint::inertia_about_axis(
        8.0,
        &com,
        &Matrix3::from_diagonal(&Vector3::new(0.3, 0.25, 0.06)),
        &Vector3::y_axis(),
    );
    joint.damping = 1.0;
    joint.friction = SmoothFriction {
        kinetic: 3.0,
        stiction: 2.0,
        epsilon: 0.05,
    };
    joint.spring = Some(Spring {
        stiffness: 1.5,
        rest: -1.5,
    });
    joint.gravity_load = Some(GravityLoad { mass: 8.0, com });
    joint.range = Some([-1.6, 0.0]);
    ObjectModel::new("dishwasher", ObjectKind::Articulated(joint), affordances()).unwrap()
}

fn affordances() -> Vec<Affordance> {
    let handle = Isometry3::from_parts(
        Translation3::new(0.05, 0.0, 0.55),
        UnitQuaternion::from_euler_angles(0.1, -0.4, 0.3),
    );
    vec![
        Affordance::prehensile_point("handle", handle).unwrap(),
        Affordance::nonprehensile_surface(
            "front",
            Point3::new(0.02, 0.1, 0.3),
            Vector3::x(),
            Vector3::y(),
            [0.25, 0.28],
        )
        .unwrap(),
        Affordance::nonprehensile_point(
            "edge",
            Point3::new(-0.03, -0.2, 0.6),
            Vector3::new(-1.0, 0.0, 0.2),
        )
        .unwrap(),
    ]
}

fn drawer() -> ObjectModel {
    let frame = Isometry3::from_parts(
        Translation3::new(0.3, -0.4, 0.5),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.7),
    );
    let mut joint = ArticulatedJoint::prismatic(
        frame,
        Unit::new_normalize(Vector3::new(1.0, 0.0, -0.2)),
        4.0,
    );
    joint.damping = 2.0;
    joint.friction = SmoothFriction {
        kinetic: 5.0,
        stiction: 1.0,
        epsilon: 0.02,
    };
    joint.spring = Some(Spring {
        stiffness: 30.0,
        rest: 0.1,
    });
    joint.gravity_load = Some(GravityLoad {
        mass: 4.0,
        com: Point3::new(0.2, 0.0, 0.0),
    });
    ObjectModel::new("drawer", ObjectKind::Articulated(joint), affordances()).unwrap()
}

fn off_centre_box() -> ObjectModel {
    let mut body = PlanarBody::cuboid(2.0, [0.6, 0.4, 0.5], 0.4, 0.02);
    body.friction.stiction = 0.2;
    body.damping = 1.5;
    // An irregular support set (five points, CoM inside).
    body.support_points.push(nalgebra::Vector2::new(0.1, 0.05));
    body.support_points[0].x = 0.35;
    ObjectModel::new("box", ObjectKind::Planar(body), affordances()).unwrap()
}

fn objects() -> Vec<(ObjectModel, DVector<f64>, DVector<f64>)> {
    vec![
        (
            dishwasher(),
            DVector::from_vec(vec![-0.7]),
            DVector::from_vec(vec![0.03]),
        ),
        (
            dishwasher(),
            DVector::from_vec(vec![-0.2]),
            DVector::from_vec(vec![-0.8]),
        ),
        (
            drawer(),
            DVector::from_vec(vec![0.15]),
            DVector::from_vec(vec![-0.01]),
        ),
        (
            off_centre_box(),
            DVector::from_vec(vec![0.3, -0.2, 0.8]),
            DVector::from_vec(vec![0.05, -0.02, 0.3]),
        ),
        (
            off_centre_box(),
            DVector::from_vec(vec![0.0, 0.0, -2.0]),
            DVector::from_vec(vec![0.0, 0.0, 0.0]),
        ),
        (
            off_centre_box(),
            DVector::from_vec(vec![1.0, 2.0, 3.0]),
            DVector::from_vec(vec![0.4, 0.2, 0.0]),
        ),
    ]
}

fn wrenches(n_aff: usize) -> Vec<AppliedWrench> {
    (0..n_aff)
        .map(|i| AppliedWrench {
            affordance: i,
            wrench: Vector6::new(
                3.0 - i as f64,
                1.5,
                -2.0 + i as f64,
                0.4,
                -0.3 * i as f64,
                0.7,
            ),
        })
        .collect()
}

fn assert_close(what: &str, fd: &DMatrix<f64>, an: &DMatrix<f64>, tol: f64) {
    assert_eq!(fd.shape(), an.shape(), "{what}: shape");
    let err = (fd - an).abs().max();
    let scale = 1.0 + an.abs().max();
    assert!(
        err <= tol * scale,
        "{what}: max error {err:e}\nfinite difference {fd}\nanalytic {an}"
    );
}

fn unit(n: usize, k: usize) -> DVector<f64> {
    let mut e = DVector::zeros(n);
    e[k] = 1.0;
    e
}

/// Central difference of a matrix-valued function of a vector.
fn central(n: usize, f: impl Fn(&DVector<f64>) -> DMatrix<f64>) -> DMatrix<f64> {
    let cols: Vec<DMatrix<f64>> = (0..n)
        .map(|k| (f(&(unit(n, k) * H)) - f(&(unit(n, k) * -H))) / (2.0 * H))
        .collect();
    let rows = cols[0].len();
    DMatrix::from_fn(rows, n, |i, k| cols[k][i])
}

fn vec_mat(v: DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v.as_slice())
}

#[test]
fn forward_dynamics_derivatives_match_finite_differences() {
    for (obj, q, v) in objects() {
        let n = obj.nq();
        let ws = wrenches(obj.affordances().len());
        let d = obj.forward_dynamics_derivatives(&q, &v, &ws);
        assert_close(
            "acceleration",
            &vec_mat(obj.forward_dynamics(&q, &v, &ws)),
            &vec_mat(d.acceleration.clone()),
            1e-14,
        );
        let fd_q = central(n, |dq| vec_mat(obj.forward_dynamics(&(&q + dq), &v, &ws)));
        assert_close(&format!("{} d/dq", obj.name()), &fd_q, &d.d_q, 1e-6);
        let fd_v = central(n, |dv| vec_mat(obj.forward_dynamics(&q, &(&v + dv), &ws)));
        assert_close(&format!("{} d/dv", obj.name()), &fd_v, &d.d_v, 1e-6);
        for (c, w) in ws.iter().enumerate() {
            let fd_w = central(6, |dw| {
                let mut ws2 = ws.clone();
                ws2[c].wrench = w.wrench + Vector6::from_column_slice(dw.as_slice());
                vec_mat(obj.forward_dynamics(&q, &v, &ws2))
            });
            assert_close(
                &format!("{} d/dw{c}", obj.name()),
                &fd_w,
                &d.d_wrench[c],
                1e-7,
            );
        }
    }
}

#[test]
fn affordance_jacobians_match_pose_finite_differences() {
    for (obj, q, v) in objects() {
        let n = obj.nq();
        for i in 0..obj.affordances().len() {
            let jac = obj.affordance_jacobian(&q, i);
            // Linear rows: derivative of the origin; angular rows: ω with Ṙ = [ω]× R.
            let fd = central(n, |dq| {
                let pose = obj.affordance_pose(&(&q + dq), i);
                let p = pose.translation.vector;
                let rot = pose.rotation.to_rotation_matrix().into_inner();
                DMatrix::from_iterator(12, 1, p.iter().copied().chain(rot.iter().copied()))
            });
            let r0 = obj
                .affordance_pose(&q, i)
                .rotation
                .to_rotation_matrix()
                .into_inner();
            for k in 0..n {
                let dp = Vector3::new(fd[(0, k)], fd[(1, k)], fd[(2, k)]);
                let dr = Matrix3::from_iterator((3..12).map(|r| fd[(r, k)]));
                let omega_hat = dr * r0.transpose();
                let omega = Vector3::new(omega_hat[(2, 1)], omega_hat[(0, 2)], omega_hat[(1, 0)]);
                let col = jac.column(k);
                let lin = Vector3::new(col[0], col[1], col[2]);
                let ang = Vector3::new(col[3], col[4], col[5]);
                assert!(
                    (dp - lin).norm() < 1e-8,
                    "{} aff {i} col {k}: linear {dp} vs {lin}",
                    obj.name()
                );
                assert!(
                    (omega - ang).norm() < 1e-8,
                    "{} aff {i} col {k}: angular {omega} vs {ang}",
                    obj.name()
                );
                assert!(
                    (omega_hat + omega_hat.transpose()).norm() < 1e-7,
                    "finite-difference rotation rate is skew"
                );
            }
            // ∂(J v)/∂q and ∂(Jᵀ w)/∂q.
            let local = obj.affordances()[i].local;
            let an = obj.frame_jacobian_times_vector_derivative(&q, &local, &v);
            let fd = central(n, |dq| {
                DMatrix::from_column_slice(
                    6,
                    1,
                    (obj.frame_jacobian(&(&q + dq), &local) * &v).as_slice(),
                )
            });
            assert_close(
                "d(Jv)/dq",
                &fd,
                &DMatrix::from_column_slice(6, n, an.as_slice()),
                1e-8,
            );
            let w = Vector6::new(1.0, -2.0, 0.5, 0.3, 0.2, -0.9);
            let an = obj.frame_jacobian_transpose_times_wrench_derivative(&q, &local, &w);
            let fd = central(n, |dq| {
                vec_mat(obj.frame_jacobian(&(&q + dq), &local).transpose() * w)
            });
            assert_close("d(J^T w)/dq", &fd, &an, 1e-8);
            // Normal derivative.
            let an = obj.affordance_normal_jacobian(&q, i);
            let fd = central(n, |dq| {
                DMatrix::from_column_slice(3, 1, obj.affordance_normal(&(&q + dq), i).as_slice())
            });
            assert_close(
                "dn/dq",
                &fd,
                &DMatrix::from_column_slice(3, n, an.as_slice()),
                1e-8,
            );
        }
    }
}

#[test]
fn hinge_passive_torque_has_the_drake_door_form() {
    // No gravity load: τ = −k(θ−θ0) − bθ̇ − τ_d s − τ_s 2s(1−s²).
    let mut joint = ArticulatedJoint::revolute(Isometry3::identity(), Vector3::z_axis(), 0.5);
    joint.damping = 1.0;
    joint.friction = SmoothFriction {
        kinetic: 3.0,
        stiction: 2.0,
        epsilon: 1e-3,
    };
    joint.spring = Some(Spring {
        stiffness: 1.5,
        rest: -1.5,
    });
    let door = ObjectModel::new("door", ObjectKind::Articulated(joint), vec![]).unwrap();
    let (theta, rate) = (-0.4_f64, 4e-4_f64);
    let s = (rate / 1e-3).tanh();
    let expected = -1.5 * (theta + 1.5) - rate - 3.0 * s - 2.0 * 2.0 * s * (1.0 - s * s);
    let tau = door
        .passive_force(
            &DVector::from_vec(vec![theta]),
            &DVector::from_vec(vec![rate]),
        )
        .force[0];
    assert!((tau - expected).abs() < 1e-12, "{tau} vs {expected}");
    // Released at rest away from the spring's rest position, the door recoils
    // towards it: the acceleration points to θ0 = −1.5.
    let acc = door.forward_dynamics(&DVector::from_vec(vec![0.3]), &DVector::zeros(1), &[]);
    assert!((acc[0] - (-1.5 * 1.8 / 0.5)).abs() < 1e-12);
}

#[test]
fn gravity_torque_of_a_horizontal_hinge_is_m_g_lever() {
    // Hinge along y at the origin, CoM 0.3 m up the door: at θ the CoM is at
    // (0.3 sin θ, 0, 0.3 cos θ), so gravity (−z) gives τ_y = m g 0.3 sin θ.
    let mut joint = ArticulatedJoint::revolute(Isometry3::identity(), Vector3::y_axis(), 1.0);
    joint.gravity_load = Some(GravityLoad {
        mass: 8.0,
        com: Point3::new(0.0, 0.0, 0.3),
    });
    let door = ObjectModel::new("door", ObjectKind::Articulated(joint), vec![]).unwrap();
    for theta in [-1.2, -0.3, 0.0, 0.5] {
        let tau = door
            .passive_force(&DVector::from_vec(vec![theta]), &DVector::zeros(1))
            .force[0];
        let expected = 8.0 * 9.81 * 0.3 * f64::sin(theta);
        assert!(
            (tau - expected).abs() < 1e-12,
            "θ={theta}: {tau} vs {expected}"
        );
    }
}

#[test]
fn inertia_about_axis_uses_the_parallel_axis_theorem() {
    // Thin rod of length L along z, rotating about y through one end: m L²/3.
    let (m, l) = (2.0, 0.9);
    let ic = Matrix3::from_diagonal(&Vector3::new(m * l * l / 12.0, m * l * l / 12.0, 0.0));
    let i = ArticulatedJoint::inertia_about_axis(
        m,
        &Point3::new(0.0, 0.0, l / 2.0),
        &ic,
        &Vector3::y_axis(),
    );
    assert!((i - m * l * l / 3.0).abs() < 1e-12);
}

#[test]
fn planar_box_weight_split_and_sliding_friction() {
    let body = PlanarBody::cuboid(2.0, [0.6, 0.4, 0.5], 0.4, 1e-3);
    let normals = body.normal_forces("box").unwrap();
    for n in &normals {
        assert!(
            (n - 2.0 * 9.81 / 4.0).abs() < 1e-12,
            "equal split for a symmetric box: {n}"
        );
    }
    let boxed = ObjectModel::new("box", ObjectKind::Planar(body), vec![]).unwrap();
    // Sliding fast along +x without rotation: total friction −μ m g along x, no torque.
    let q = DVector::from_vec(vec![0.5, 0.1, 0.7]);
    let force = boxed
        .passive_force(&q, &DVector::from_vec(vec![1.0, 0.0, 0.0]))
        .force;
    assert!(
        (force[0] + 0.4 * 2.0 * 9.81).abs() < 1e-9
            && force[1].abs() < 1e-9
            && force[2].abs() < 1e-9,
        "{force}"
    );
    // At rest, no friction.
    assert!(boxed.passive_force(&q, &DVector::zeros(3)).force.norm() < 1e-15);
    // Spinning fast: the torque is −μ (m g / 4) Σ ‖c_k‖.
    let tau = boxed
        .passive_force(&q, &DVector::from_vec(vec![0.0, 0.0, 50.0]))
        .force[2];
    let expected = -0.4 * 2.0 * 9.81 * (0.3f64.hypot(0.2));
    assert!((tau - expected).abs() < 1e-9, "{tau} vs {expected}");
    // The mass matrix is diag(m, m, m (a² + b²)/12).
    let m = boxed.mass_matrix();
    assert!((m[(2, 2)] - 2.0 * (0.36 + 0.16) / 12.0).abs() < 1e-15 && m[(0, 0)] == 2.0);
}

#[test]
fn planar_damping_is_viscous_on_the_translation_only() {
    let mut body = PlanarBody::cuboid(2.0, [0.6, 0.4, 0.5], 0.0, 1e-3);
    body.damping = 2.5;
    let boxed = ObjectModel::new("box", ObjectKind::Planar(body), vec![]).unwrap();
    let v = DVector::from_vec(vec![0.4, -0.2, 1.0]);
    let p = boxed.passive_force(&DVector::from_vec(vec![0.1, 0.2, 0.3]), &v);
    assert!(
        (&p.force - DVector::from_vec(vec![-1.0, 0.5, 0.0])).norm() < 1e-12,
        "{}",
        p.force
    );
    assert!(
        (p.d_v - DMatrix::from_diagonal(&DVector::from_vec(vec![-2.5, -2.5, 0.0]))).norm() < 1e-12
    );
}

#[test]
fn planar_weight_split_balances_an_asymmetric_support() {
    let mut body = PlanarBody::cuboid(3.0, [0.6, 0.4, 0.5], 0.4, 1e-3);
    body.support_points = vec![
        nalgebra::Vector2::new(0.5, 0.0),
        nalgebra::Vector2::new(-0.1, 0.3),
        nalgebra::Vector2::new(-0.1, -0.3),
    ];
    let n = body.normal_forces("tri").unwrap();
    let total: f64 = n.iter().sum();
    let mx: f64 = n
        .iter()
        .zip(&body.support_points)
        .map(|(f, c)| f * c.x)
        .sum();
    let my: f64 = n
        .iter()
        .zip(&body.support_points)
        .map(|(f, c)| f * c.y)
        .sum();
    assert!(
        (total - 3.0 * 9.81).abs() < 1e-9 && mx.abs() < 1e-9 && my.abs() < 1e-9,
        "{n:?}"
    );
    // CoM outside the support: an error naming the field.
    body.support_points = vec![
        nalgebra::Vector2::new(0.5, 0.1),
        nalgebra::Vector2::new(0.6, 0.3),
        nalgebra::Vector2::new(0.7, -0.3),
    ];
    let err = ObjectModel::new("tri", ObjectKind::Planar(body), vec![]).unwrap_err();
    assert!(err.to_string().contains("support_points"), "{err}");
}

#[test]
fn wrench_at_an_affordance_gives_the_expected_generalised_force() {
    // A vertical-axis door (hinge along z through (2, 1, 0)): a force along +y at a
    // handle 0.8 m out along x produces τ = 0.8 f.
    let joint = ArticulatedJoint::about_world_axis(
        JointType::Revolute,
        Point3::new(2.0, 1.0, 0.0),
        Vector3::z_axis(),
        2.0,
    );
    let handle =
        Affordance::prehensile_point("handle", Isometry3::translation(0.8, 0.0, 1.0)).unwrap();
    let door = ObjectModel::new("door", ObjectKind::Articulated(joint), vec![handle]).unwrap();
    let at_zero = door
        .affordance_pose(&DVector::zeros(1), 0)
        .translation
        .vector;
    assert!(
        (at_zero - Vector3::new(2.8, 1.0, 1.0)).norm() < 1e-15,
        "{at_zero}"
    );
    let w = AppliedWrench {
        affordance: 0,
        wrench: Vector6::new(0.0, 10.0, 0.0, 0.0, 0.0, 1.0),
    };
    let tau = door.applied_force(&DVector::zeros(1), &[w]);
    assert!((tau[0] - (8.0 + 1.0)).abs() < 1e-12, "{tau}");
    let acc = door.forward_dynamics(&DVector::zeros(1), &DVector::zeros(1), &[w]);
    assert!((acc[0] - 4.5).abs() < 1e-12);
}

#[test]
fn invalid_parameters_are_errors_naming_the_field() {
    let base = ArticulatedJoint::revolute(Isometry3::identity(), Vector3::z_axis(), 1.0);
    let cases: Vec<(ArticulatedJoint, &str)> = vec![
        (
            ArticulatedJoint {
                inertia: 0.0,
                ..base.clone()
            },
            "inertia",
        ),
        (
            ArticulatedJoint {
                damping: -1.0,
                ..base.clone()
            },
            "damping",
        ),
        (
            ArticulatedJoint {
                friction: SmoothFriction {
                    kinetic: 1.0,
                    stiction: 0.0,
                    epsilon: 0.0,
                },
                ..base.clone()
            },
            "friction.epsilon",
        ),
        (
            ArticulatedJoint {
                friction: SmoothFriction {
                    kinetic: f64::NAN,
                    stiction: 0.0,
                    epsilon: 0.1,
                },
                ..base.clone()
            },
            "friction.kinetic",
        ),
        (
            ArticulatedJoint {
                range: Some([1.0, -1.0]),
                ..base.clone()
            },
            "range",
        ),
        (
            ArticulatedJoint {
                spring: Some(Spring {
                    stiffness: -2.0,
                    rest: 0.0,
                }),
                ..base.clone()
            },
            "spring.stiffness",
        ),
        (
            ArticulatedJoint {
                gravity_load: Some(GravityLoad {
                    mass: -1.0,
                    com: Point3::origin(),
                }),
                ..base.clone()
            },
            "gravity_load.mass",
        ),
    ];
    for (joint, field) in cases {
        let err = ObjectModel::new("door", ObjectKind::Articulated(joint), vec![]).unwrap_err();
        let ObjectError::Invalid { item, field: f, .. } = &err;
        assert_eq!(item, "door");
        assert_eq!(f, field, "{err}");
    }
    let mut body = PlanarBody::cuboid(2.0, [0.6, 0.4, 0.5], 0.4, 1e-3);
    body.mass = 0.0;
    assert!(
        ObjectModel::new("box", ObjectKind::Planar(body), vec![])
            .unwrap_err()
            .to_string()
            .contains("mass")
    );
    let twice = vec![affordances()[0].clone(), affordances()[0].clone()];
    let err = ObjectModel::new("door", ObjectKind::Articulated(base), twice).unwrap_err();
    assert!(err.to_string().contains("used twice"), "{err}");
}

mod random_states {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Derivatives at random states (including near-zero speeds, where the
        /// smooth friction is steepest) and random wrenches.
        #[test]
        fn derivatives_match_finite_differences_at_random_states(
            which in 0usize..3,
            q in prop::array::uniform3(-2.0..2.0f64),
            v in prop::array::uniform3(-0.1..0.1f64),
            w in prop::array::uniform6(-20.0..20.0f64),
        ) {
            let obj = [dishwasher(), drawer(), off_centre_box()][which].clone();
            let n = obj.nq();
            let q = DVector::from_iterator(n, q.iter().copied().take(n));
            let v = DVector::from_iterator(n, v.iter().copied().take(n));
            let ws = vec![AppliedWrench { affordance: 1, wrench: Vector6::from_row_slice(&w) }];
            let d = obj.forward_dynamics_derivatives(&q, &v, &ws);
            let fd_q = central(n, |dq| vec_mat(obj.forward_dynamics(&(&q + dq), &v, &ws)));
            let fd_v = central(n, |dv| vec_mat(obj.forward_dynamics(&q, &(&v + dv), &ws)));
            let scale = 1.0 + d.d_v.abs().max();
            prop_assert!((&fd_q - &d.d_q).abs().max() < 1e-5 * (1.0 + d.d_q.abs().max()), "{fd_q} vs {}", d.d_q);
            prop_assert!((&fd_v - &d.d_v).abs().max() < 1e-5 * scale, "{fd_v} vs {}", d.d_v);
        }
    }
}
