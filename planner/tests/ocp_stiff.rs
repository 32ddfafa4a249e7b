//! A stiff object: the valve of `examples/valve.loco` (I = 0.25 kg·m², Coulomb 2 N·m, stiction
//! 3 N·m, ε = 0.05 rad/s) has `dt·∂v̇/∂v ≈ 32` at `dt = 0.05 s`, beyond explicit RK2's
//! stability limit of 2. The shooting interval then substeps the object (integrator module
//! doc): its sensitivities against central finite differences, and a turning segment that
//! converges and passes the physical-consistency checks (re-integrated with the independent
//! rate and the same substeps).

mod ocp_common;

use locoman_model::object::{
    Affordance, ArticulatedJoint, JointType, ObjectKind, ObjectModel, SmoothFriction,
};
use locoman_planner::ocp::{
    Derivatives, ObjectLoad, Scheme, SegmentSolver, Shooting, SqpSettings, SqpStatus,
};
use nalgebra::{DMatrix, DVector, Point3, Vector3};
use ocp_common::objects::*;
use ocp_common::*;

const DT: f64 = 0.05;

/// The valve of [`valve_at`] with the example's inertia and smoothed stiction.
fn stiff_valve(p_g: Vector3<f64>, epsilon: f64) -> ObjectModel {
    let anchor = Point3::from(p_g - Vector3::new(0.0, VALVE_RADIUS, 0.0));
    let mut joint =
        ArticulatedJoint::about_world_axis(JointType::Revolute, anchor, Vector3::x_axis(), 0.25);
    joint.damping = 0.5;
    joint.friction = SmoothFriction {
        kinetic: 2.0,
        stiction: 3.0,
        epsilon,
    };
    joint.range = Some([-1.2, 1.2]);
    let spoke =
        Affordance::nonprehensile_point("spoke", Point3::new(0.0, VALVE_RADIUS, 0.0), Vector3::z())
            .unwrap();
    ObjectModel::new("valve", ObjectKind::Articulated(joint), vec![spoke]).unwrap()
}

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

#[test]
fn stiff_object_is_substepped_and_its_sensitivities_match_finite_differences() {
    let (model, _) = with_object(stiff_valve(Vector3::new(0.5, 0.1, 0.6), 0.05));
    let robot = locobot();
    let (xr, u) = generic_point(&robot);
    let lay = model.layout().clone();
    let mut x = DVector::zeros(lay.nx());
    x.rows_mut(0, xr.len()).copy_from(&xr);
    // Near rest, where tanh(v/ε) is steepest.
    x[lay.object_q()] = 0.3;
    x[lay.object_v()] = -0.02;
    let loads = [ObjectLoad {
        ee: GRIPPER,
        affordance: 0,
    }];
    let mut sh = Shooting::new(&model);
    let m = sh.object_substeps(DT);
    assert!((30..=40).contains(&m), "{m} substeps");
    // A mild valve is not substepped.
    let (mild, _) = with_object(stiff_valve(Vector3::new(0.5, 0.1, 0.6), 1.0));
    assert_eq!(Shooting::new(&mild).object_substeps(DT), 1);

    let mut ws = model.workspace();
    for scheme in [Scheme::Rk2, Scheme::Rk4] {
        sh.step_with(
            &model,
            &mut ws,
            scheme,
            &x,
            &u,
            &loads,
            DT,
            Derivatives::First,
        )
        .unwrap();
        let (a, b) = (sh.a.clone(), sh.b.clone());
        let mut sh2 = Shooting::new(&model);
        let mut ws2 = model.workspace();
        let mut step = |x: &DVector<f64>, u: &DVector<f64>| {
            sh2.step_with(
                &model,
                &mut ws2,
                scheme,
                x,
                u,
                &loads,
                DT,
                Derivatives::None,
            )
            .unwrap();
            sh2.x_next.clone()
        };
        let fa = fd(&x, lay.nx(), |xp| step(xp, &u));
        let fb = fd(&u, lay.nx(), |up| step(&x, up));
        for (name, an, num) in [("A", &a, &fa), ("B", &b, &fb)] {
            let d = (an - num).amax();
            assert!(
                d <= 1e-6 * num.amax().max(1.0),
                "{scheme:?} {name}: max error {d:e}"
            );
        }
        // The object's rows really depend on the robot and the gripper force.
        assert!(b.view((lay.object_v(), lay.wrench(GRIPPER)), (1, 3)).amax() > 1e-3);
        // Stable: the velocity sensitivity stays bounded (explicit RK2 would give ~ 1 − 32 + 512).
        let avv = a[(lay.object_v(), lay.object_v())];
        assert!(avv.abs() < 1.0, "∂v⁺/∂v = {avv}");
    }
}

#[test]
fn stiff_valve_turns_through_a_point_contact() {
    let (model, x0) = with_object(stiff_valve(gripper_at_standing(), 0.05));
    let (t, target) = (1.4, -0.5);
    let s = pushing_structure(&model, &x0, t, DT, pressing(t), target);
    let mut solver = SegmentSolver::new(&model, s.clone(), SqpSettings::default()).unwrap();
    let start = std::time::Instant::now();
    let r = solver.solve(&x0, None).unwrap();
    eprintln!(
        "stiff valve: {:?} after {} iterations in {:.2?}, cost {:.3}, violation {:.2e}, {:?}",
        r.status,
        r.iterations,
        start.elapsed(),
        r.cost,
        r.violation_norm,
        r.message
    );
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    let p = check_physics(&model, &s, &r);
    eprintln!("{p:?}");
    assert_object_physical(&model, DT, &p);
    let lay = model.layout();
    let q_end = r.trajectory.x.last().unwrap()[lay.object_q()];
    assert!(
        (q_end - target).abs() < 0.05,
        "valve ends at {q_end} rad, target {target}"
    );
}
