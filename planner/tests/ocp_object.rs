//! The object state in the OCP: dynamics driven by the mode's object contacts, and the
//! object-contact geometry, against central finite differences and an independent evaluation.

mod ocp_common;

use locoman_planner::ocp::terms::object_contact::{self, AffordanceFrame};
use locoman_planner::ocp::{CentroidalModel, Derivatives, ObjectLoad};
use nalgebra::{DMatrix, DVector};
use ocp_common::objects::*;
use ocp_common::*;

fn fd<F: FnMut(&DVector<f64>) -> DVector<f64>>(
    at: &DVector<f64>,
    rows: usize,
    mut f: F,
) -> DMatrix<f64> {
    let h = 1e-6;
    let mut j = DMatrix::zeros(rows, at.len());
    for c in 0..at.len() {
        let (mut p, mut m) = (at.clone(), at.clone());
        p[c] += h;
        m[c] -= h;
        j.set_column(c, &((f(&p) - f(&m)) / (2.0 * h)));
    }
    j
}

fn assert_close(name: &str, a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) {
    assert_eq!(a.shape(), b.shape(), "{name}: shapes");
    let scale = b.amax().max(1.0);
    let d = (a - b).amax();
    assert!(
        d <= tol * scale,
        "{name}: max error {d:e} (scale {scale})\nanalytic {a:.4}\nfd {b:.4}"
    );
}

/// A generic state/input of locobot with `object` (object away from rest, moving).
fn point_with(
    object: locoman_model::object::ObjectModel,
) -> (CentroidalModel, DVector<f64>, DVector<f64>) {
    let robot = locobot();
    let (xr, u) = generic_point(&robot);
    let model = locobot().with_object(object);
    let mut x = DVector::zeros(model.layout().nx());
    x.rows_mut(0, xr.len()).copy_from(&xr);
    let l = model.layout().clone();
    x[l.object_q()] = 0.3;
    x[l.object_v()] = -0.4;
    (model, x, u)
}

fn objects() -> Vec<locoman_model::object::ObjectModel> {
    let p = nalgebra::Vector3::new(0.5, 0.1, 0.6);
    vec![valve_at(p), door_at(p)]
}

#[test]
fn object_dynamics_jacobians_match_finite_differences() {
    for object in objects() {
        let (model, x, u) = point_with(object);
        let lay = model.layout().clone();
        // The gripper (6-D wrench) and a foot (3-D force) both on affordance 0.
        let loads = [
            ObjectLoad {
                ee: GRIPPER,
                affordance: 0,
            },
            ObjectLoad {
                ee: 0,
                affordance: 0,
            },
        ];
        let mut ws = model.workspace();
        let mut ev = model.node_eval();
        model
            .evaluate_with(
                &mut ws,
                x.as_slice(),
                u.as_slice(),
                &loads,
                Derivatives::First,
                &mut ev,
            )
            .unwrap();
        let mut ws2 = model.workspace();
        let mut ev2 = model.node_eval();
        let mut f = |x: &DVector<f64>, u: &DVector<f64>| {
            model
                .evaluate_with(
                    &mut ws2,
                    x.as_slice(),
                    u.as_slice(),
                    &loads,
                    Derivatives::None,
                    &mut ev2,
                )
                .unwrap();
            ev2.f.clone()
        };
        let fx = fd(&x, lay.nx(), |xp| f(xp, &u));
        let fu = fd(&u, lay.nx(), |up| f(&x, up));
        assert_close(
            &format!("{}: df/dx", model.object().unwrap().name()),
            &ev.fx,
            &fx,
            1e-6,
        );
        assert_close(
            &format!("{}: df/du", model.object().unwrap().name()),
            &ev.fu,
            &fu,
            1e-6,
        );
        // The object rows are really driven by the wrenches (the test above is not vacuous).
        let o = lay.wrench(GRIPPER);
        assert!(ev.fu.view((lay.object_v(), o), (1, 6)).amax() > 1e-3);
        // And they agree with the independent contact-point evaluation.
        let indep = independent_rate_with(&model, &x, &u, &loads);
        let d = (&ev.f - &indep).amax();
        assert!(
            d <= 1e-9 * indep.amax().max(1.0),
            "rate differs from the independent one by {d:e}"
        );
    }
}

/// Without loads the object follows its passive dynamics only, and the robot rows do not
/// depend on the object at all.
#[test]
fn unloaded_object_is_passive() {
    let (model, x, u) = point_with(door_at(nalgebra::Vector3::new(0.5, 0.1, 0.6)));
    let lay = model.layout().clone();
    let mut ws = model.workspace();
    let mut ev = model.node_eval();
    model
        .evaluate_with(
            &mut ws,
            x.as_slice(),
            u.as_slice(),
            &[],
            Derivatives::First,
            &mut ev,
        )
        .unwrap();
    // Door: damping 2, inertia 1, no spring: v̇ = −2 v.
    let v = x[lay.object_v()];
    assert!((ev.f[lay.object_v()] + 2.0 * v).abs() < 1e-12);
    assert!((ev.f[lay.object_q()] - v).abs() < 1e-12);
    assert_eq!(ev.fu.rows(lay.object_v(), 1).amax(), 0.0);
    assert_eq!(
        ev.fx.view((0, lay.object_q()), (lay.object_q(), 2)).amax(),
        0.0
    );
}

#[test]
fn contact_geometry_jacobians_match_finite_differences() {
    for object in objects() {
        let (model, x, u) = point_with(object);
        let lay = model.layout().clone();
        let obj = model.object().unwrap().clone();
        let mut ws = model.workspace();
        let mut ev = model.node_eval();
        model
            .evaluate(
                &mut ws,
                x.as_slice(),
                u.as_slice(),
                Derivatives::First,
                &mut ev,
            )
            .unwrap();
        let frame_at = |x: &DVector<f64>| {
            AffordanceFrame::new(&obj, &model.object_coordinates(x.as_slice()), 0)
        };
        let mut jr = DMatrix::zeros(3, lay.nx());
        let _ = object_contact::relative(
            &lay,
            &frame_at(&x),
            &ev.ee_pos[GRIPPER],
            &ev.ee_pos_x[GRIPPER],
            Some(&mut jr),
        );
        let dummy = DMatrix::zeros(0, 0);
        let mut ws2 = model.workspace();
        let mut pos = vec![nalgebra::Vector3::zeros(); lay.n_ee()];
        let fr = fd(&x, 3, |xp| {
            model.end_effector_positions(&mut ws2, xp.as_slice(), &mut pos, None);
            let r = object_contact::relative(&lay, &frame_at(xp), &pos[GRIPPER], &dummy, None);
            DVector::from_column_slice(r.as_slice())
        });
        assert_close("dr/dx", &jr, &fr, 1e-6);
        // Against the independent kinematics.
        let r = object_contact::relative(&lay, &frame_at(&x), &ev.ee_pos[GRIPPER], &dummy, None);
        assert!((r - relative_position(&model, &x, GRIPPER, 0)).norm() < 1e-12);

        let (mut tx, mut tu, mut t) = (
            DMatrix::zeros(3, lay.nx()),
            DMatrix::zeros(3, lay.nu()),
            DVector::zeros(3),
        );
        let o = lay.wrench(GRIPPER);
        object_contact::cone(
            &lay,
            &frame_at(&x),
            u.as_slice(),
            o,
            0.7,
            &mut tx,
            &mut tu,
            &mut t,
        );
        let cone_of = |x: &DVector<f64>, u: &DVector<f64>| {
            let (mut a, mut b, mut t) = (
                DMatrix::zeros(3, lay.nx()),
                DMatrix::zeros(3, lay.nu()),
                DVector::zeros(3),
            );
            object_contact::cone(
                &lay,
                &frame_at(x),
                u.as_slice(),
                o,
                0.7,
                &mut a,
                &mut b,
                &mut t,
            );
            t
        };
        assert_close("dt/dx", &tx, &fd(&x, 3, |xp| cone_of(xp, &u)), 1e-6);
        assert_close("dt/du", &tu, &fd(&u, 3, |up| cone_of(&x, up)), 1e-6);
        assert!(tx.amax() > 1e-3, "the cone moves with the object");
    }
}

#[test]
fn grasp_terms_match_finite_differences() {
    use locoman_planner::ocp::terms::grasp;
    let grip = nalgebra::Isometry3::from_parts(
        nalgebra::Vector3::new(0.5, 0.1, 0.6).into(),
        nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
    );
    let (model, x, u) = point_with(valve_with_handle(grip));
    let lay = model.layout().clone();
    let obj = model.object().unwrap().clone();
    let mut ws = model.workspace();
    let mut ev = model.node_eval();
    model
        .evaluate(
            &mut ws,
            x.as_slice(),
            u.as_slice(),
            Derivatives::First,
            &mut ev,
        )
        .unwrap();
    let mut ws2 = model.workspace();
    let mut ev2 = model.node_eval();
    let mut eval = |x: &DVector<f64>, u: &DVector<f64>| {
        model
            .evaluate(
                &mut ws2,
                x.as_slice(),
                u.as_slice(),
                Derivatives::None,
                &mut ev2,
            )
            .unwrap();
        ev2.clone()
    };
    let empty = DMatrix::zeros(0, 0);
    let w_of = |ev: &locoman_planner::ocp::NodeEval| {
        nalgebra::Vector3::new(
            ev.ee_vel[GRIPPER][3],
            ev.ee_vel[GRIPPER][4],
            ev.ee_vel[GRIPPER][5],
        )
    };
    let (mut jx, mut ju) = (DMatrix::zeros(3, lay.nx()), DMatrix::zeros(3, lay.nu()));
    let mut v = [0.0; 3];
    let wx = ev.ee_vel_x[GRIPPER].rows(3, 3).into_owned();
    let wu = ev.ee_vel_u[GRIPPER].rows(3, 3).into_owned();
    grasp::relative_angular_velocity(
        &lay,
        &obj,
        x.as_slice(),
        0,
        &w_of(&ev),
        &wx,
        &wu,
        &mut v,
        Some((jx.as_view_mut(), ju.as_view_mut())),
    );
    let mut rel_w = |x: &DVector<f64>, u: &DVector<f64>| {
        let e = eval(x, u);
        let mut v = [0.0; 3];
        grasp::relative_angular_velocity(
            &lay,
            &obj,
            x.as_slice(),
            0,
            &w_of(&e),
            &empty,
            &empty,
            &mut v,
            None,
        );
        DVector::from_column_slice(&v)
    };
    let fx = fd(&x, 3, |xp| rel_w(xp, &u));
    let fu = fd(&u, 3, |up| rel_w(&x, up));
    assert_close("dω_rel/dx", &jx, &fx, 1e-6);
    assert_close("dω_rel/du", &ju, &fu, 1e-6);
    assert!(
        jx.columns(lay.object_v(), 1).amax() > 0.5,
        "the valve's rate enters"
    );

    let mut jo = DMatrix::zeros(3, lay.nx());
    let e0 = grasp::orientation_error(
        &lay,
        &obj,
        x.as_slice(),
        0,
        &ev.ee_rot[GRIPPER],
        &ev.ee_rot_x[GRIPPER],
        Some(&mut jo),
    );
    assert!(e0.norm() > 0.05, "the test point is misaligned: {e0:?}");
    let mut ws3 = model.workspace();
    let mut ev3 = model.node_eval();
    let fo = fd(&x, 3, |xp| {
        model
            .evaluate(
                &mut ws3,
                xp.as_slice(),
                u.as_slice(),
                Derivatives::None,
                &mut ev3,
            )
            .unwrap();
        let e = grasp::orientation_error(
            &lay,
            &obj,
            xp.as_slice(),
            0,
            &ev3.ee_rot[GRIPPER],
            &empty,
            None,
        );
        DVector::from_column_slice(e.as_slice())
    });
    assert_close("de/dx", &jo, &fo, 1e-6);
}

/// The grasp's rotation-holding rows over one shooting interval, chained through the
/// interval sensitivities, against finite differences of the whole map `(x, u) ↦ g`.
#[test]
fn grasp_rotation_holding_matches_finite_differences() {
    use locoman_planner::ocp::terms::grasp;
    use locoman_planner::ocp::{Scheme, Shooting};
    let grip = nalgebra::Isometry3::from_parts(
        nalgebra::Vector3::new(0.5, 0.1, 0.6).into(),
        nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
    );
    let (model, x, u) = point_with(valve_with_handle(grip));
    let lay = model.layout().clone();
    let obj = model.object().unwrap().clone();
    let dt = 0.05;
    let frame = [model.end_effectors()[GRIPPER].frame];
    let loads = [ObjectLoad {
        ee: GRIPPER,
        affordance: 0,
    }];
    let rel = |ws: &mut locoman_planner::ocp::ModelWorkspace, x: &DVector<f64>, jac: bool| {
        let mut pose = [nalgebra::Isometry3::identity()];
        let mut j6 = [DMatrix::zeros(6, lay.nx())];
        model.frame_poses(
            ws,
            x.as_slice(),
            &frame,
            &mut pose,
            if jac { Some(&mut j6) } else { None },
        );
        let re = *pose[0].rotation.to_rotation_matrix().matrix();
        let rot = if jac {
            j6[0].rows(3, 3).into_owned()
        } else {
            DMatrix::zeros(0, 0)
        };
        grasp::relative_rotation(&lay, &obj, x.as_slice(), 0, &re, &rot)
    };
    let mut ws = model.workspace();
    let mut sh = Shooting::new(&model);
    sh.step_with(
        &model,
        &mut ws,
        Scheme::Rk2,
        &x,
        &u,
        &loads,
        dt,
        Derivatives::First,
    )
    .unwrap();
    let (r0, w0) = rel(&mut ws, &x, true);
    let xn = sh.x_next.clone();
    let (r1, w1) = rel(&mut ws, &xn, true);
    let (mut jx, mut ju) = (DMatrix::zeros(3, lay.nx()), DMatrix::zeros(3, lay.nu()));
    let mut v = [0.0; 3];
    grasp::rotation_holding(
        &r0,
        &w0,
        &r1,
        &(&w1 * &sh.a),
        &(&w1 * &sh.b),
        dt,
        &mut v,
        Some((jx.as_view_mut(), ju.as_view_mut())),
    );
    assert!(
        v.iter().any(|a| a.abs() > 1e-2),
        "the test interval rotates: {v:?}"
    );
    let g = |x: &DVector<f64>, u: &DVector<f64>| {
        let mut ws = model.workspace();
        let mut sh = Shooting::new(&model);
        sh.step_with(
            &model,
            &mut ws,
            Scheme::Rk2,
            x,
            u,
            &loads,
            dt,
            Derivatives::None,
        )
        .unwrap();
        let (r0, _) = rel(&mut ws, x, false);
        let (r1, _) = rel(&mut ws, &sh.x_next.clone(), false);
        let e = DMatrix::zeros(0, 0);
        let mut v = [0.0; 3];
        grasp::rotation_holding(&r0, &e, &r1, &e, &e, dt, &mut v, None);
        DVector::from_column_slice(&v)
    };
    assert_close("dg_rot/dx", &jx, &fd(&x, 3, |xp| g(xp, &u)), 1e-5);
    assert_close("dg_rot/du", &ju, &fd(&u, 3, |up| g(&x, up)), 1e-5);
}

/// Object-contact activity is plain data: a structure with every object phase kind
/// round-trips through JSON, and structures that misuse an affordance are refused with an
/// error naming the phase (never a panic).
#[test]
fn object_phases_are_serialisable_data_and_validated() {
    use locoman_planner::ocp::{OcpError, Phase, PhaseKind, SegmentSolver, SqpSettings};
    let (model, x0) = with_object(door_at(gripper_at_standing()));
    let arm = vec![
        Phase {
            t0: 0.0,
            t1: 0.35,
            kind: PhaseKind::Free,
        },
        Phase {
            t0: 0.35,
            t1: 0.7,
            kind: PhaseKind::Nonprehensile {
                affordance: 0,
                mu: 0.5,
                establish: true,
            },
        },
        Phase {
            t0: 0.7,
            t1: 1.4,
            kind: PhaseKind::Release {
                affordance: 0,
                clearance: 0.02,
            },
        },
    ];
    let s = pushing_structure(&model, &x0, 1.4, 0.05, arm, 0.1);
    let json = serde_json::to_string(&s).unwrap();
    let back: locoman_planner::ocp::OcpStructure = serde_json::from_str(&json).unwrap();
    assert_eq!(back, s);
    assert!(SegmentSolver::new(&model, back, SqpSettings::default()).is_ok());

    let bad = |arm: Vec<Phase>| {
        let s = pushing_structure(&model, &x0, 1.4, 0.05, arm, 0.1);
        match SegmentSolver::new(&model, s, SqpSettings::default()) {
            Err(OcpError::Structure(m)) => m,
            Err(e) => panic!("unexpected error {e}"),
            Ok(_) => panic!("accepted a bad structure"),
        }
    };
    // A grasp of a pushable panel.
    let m = bad(grasping(1.4));
    assert!(m.contains("phase 0"), "{m}");
    // An affordance the object does not have.
    let m = bad(vec![Phase {
        t0: 0.0,
        t1: 1.4,
        kind: PhaseKind::Nonprehensile {
            affordance: 3,
            mu: 0.5,
            establish: false,
        },
    }]);
    assert!(m.contains("affordance 3"), "{m}");
    // Establishing without a free phase before; a release that follows no contact.
    let m = bad(vec![Phase {
        t0: 0.0,
        t1: 1.4,
        kind: PhaseKind::Nonprehensile {
            affordance: 0,
            mu: 0.5,
            establish: true,
        },
    }]);
    assert!(m.contains("free phase"), "{m}");
    let m = bad(vec![Phase {
        t0: 0.0,
        t1: 1.4,
        kind: PhaseKind::Release {
            affordance: 0,
            clearance: 0.02,
        },
    }]);
    assert!(m.contains("release"), "{m}");
    // An object contact on a model without an object.
    let robot_only = locobot();
    let mut s = pushing_structure(&model, &x0, 1.4, 0.05, pressing(1.4), 0.1);
    s.object_target.clear();
    assert!(SegmentSolver::new(&robot_only, s, SqpSettings::default()).is_err());
}
