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
