//! Collision-avoidance rows: Jacobians against finite differences, and a converged segment
//! that keeps its margin to a wall placed inside the margin at the start.

mod ocp_common;

use locoman_model::collision::{
    BodyKind, CollisionBody, CollisionModel, CollisionShape, Geometry, PairFilter,
    read_mesh_vertices, robot_collision,
};
use locoman_planner::ocp::terms::collision::CollisionTerms;
use locoman_planner::ocp::{CentroidalModel, SegmentSolver, SqpSettings, SqpStatus, TermKind};
use nalgebra::{DMatrix, DVector, Isometry3};
use ocp_common::objects::*;
use ocp_common::*;

fn wall(x: f64) -> CollisionBody {
    CollisionBody {
        name: "wall".into(),
        kind: BodyKind::Environment,
        shapes: vec![
            CollisionShape::new(
                Geometry::cuboid([0.1, 4.0, 4.0]),
                Isometry3::translation(x, 0.0, 0.5),
            )
            .unwrap(),
        ],
    }
}

fn filter() -> PairFilter {
    PairFilter {
        robot_self: false,
        ..PairFilter::default()
    }
}

fn terms(
    model: &CentroidalModel,
    object: Option<CollisionBody>,
    env: Vec<CollisionBody>,
) -> CollisionTerms {
    let rc = robot_collision(model.robot(), &|p| read_mesh_vertices(p).ok()).unwrap();
    CollisionTerms::new(model, &rc, object, env, &filter()).unwrap()
}

/// Independent check: distances of every robot link to the environment with poses straight
/// from locoman-model's forward kinematics (not through the OCP's frame map).
fn min_clearance(model: &CentroidalModel, x: &DVector<f64>, env: &[CollisionBody]) -> f64 {
    let rc = robot_collision(model.robot(), &|p| read_mesh_vertices(p).ok()).unwrap();
    let mut bodies = rc.bodies.clone();
    bodies.extend(env.iter().cloned());
    let cm = CollisionModel::new(bodies, &filter()).unwrap();
    let robot = model.robot();
    let mut data = locoman_model::KinematicsData::new(robot);
    robot.forward_kinematics(&mut data, &configuration(model, x));
    let mut poses: Vec<Isometry3<f64>> = rc
        .frames
        .iter()
        .map(|&f| {
            let r = nalgebra::Rotation3::from_matrix_unchecked(*data.frame_rotation(f));
            Isometry3::from_parts(
                (*data.frame_position(f)).into(),
                nalgebra::UnitQuaternion::from_rotation_matrix(&r),
            )
        })
        .collect();
    poses.extend(env.iter().map(|_| Isometry3::identity()));
    cm.evaluate(&poses)
        .unwrap()
        .iter()
        .map(|d| d.constraint())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn collision_rows_match_finite_differences() {
    // The door as a collision body (a thin panel in its body frame) and a wall.
    let p_g = gripper_at_standing();
    let (model, mut x) = with_object(door_at(p_g));
    let lay = model.layout().clone();
    x[lay.object_q()] = 0.3;
    // Box–box distances have kinks where faces are parallel: keep the base away from them.
    x[9] += 0.2;
    x[10] += 0.07;
    x[11] -= 0.05;
    for (i, v) in x.iter_mut().enumerate().take(12 + lay.nj).skip(12) {
        *v += 0.05 * ((i as f64) * 1.3).sin();
    }
    let panel = CollisionBody {
        name: "door".into(),
        kind: BodyKind::Object,
        shapes: vec![
            CollisionShape::new(
                Geometry::cuboid([0.02, 0.6, 0.8]),
                Isometry3::translation(0.05, -0.3, 0.0),
            )
            .unwrap(),
        ],
    };
    let mut t = terms(&model, Some(panel), vec![wall(1.2)]);
    let rows = t.rows();
    assert!(
        rows > 10,
        "robot–object and robot–environment pairs: {rows}"
    );
    let mut ws = model.workspace();
    let (mut v, mut j) = (vec![0.0; rows], DMatrix::zeros(rows, lay.nx()));
    t.evaluate(&model, &mut ws, x.as_slice(), &mut v, Some(&mut j))
        .unwrap();
    let h = 1e-6;
    let mut fdj = DMatrix::zeros(rows, lay.nx());
    let mut vp = vec![0.0; rows];
    let mut vm = vec![0.0; rows];
    for c in 0..lay.nx() {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[c] += h;
        xm[c] -= h;
        t.evaluate(&model, &mut ws, xp.as_slice(), &mut vp, None)
            .unwrap();
        t.evaluate(&model, &mut ws, xm.as_slice(), &mut vm, None)
            .unwrap();
        for r in 0..rows {
            fdj[(r, c)] = (vp[r] - vm[r]) / (2.0 * h);
        }
    }
    let d = (&j - &fdj).amax();
    for (r, val) in v.iter().enumerate() {
        let e = (j.row(r) - fdj.row(r)).amax();
        if e > 1e-5 {
            let p = t.collision_model().pairs()[r];
            let b = t.collision_model().bodies();
            eprintln!(
                "row {r}: err {e:e}, {} – {}, value {}",
                b[p.body_a].name, b[p.body_b].name, val
            );
        }
    }
    assert!(d < 1e-5, "collision Jacobian error {d:e}");
    assert!(
        j.column(lay.object_q()).amax() > 1e-2,
        "the door's angle moves the panel"
    );
}

#[test]
fn standing_keeps_the_margin_to_a_wall() {
    let model = locobot();
    let x0 = standing_state(&model);
    // Place the wall so that the closest link starts 1.5 cm inside the margin.
    let d_far = min_clearance(&model, &x0, &[wall(2.0)]);
    let x_wall = 2.0 - (d_far + 0.015);
    let env = vec![wall(x_wall)];
    let d0 = min_clearance(&model, &x0, &env);
    assert!((d0 + 0.015).abs() < 1e-6, "start clearance {d0}");
    let s = standing_structure(&model, 1.4, 0.05);
    let t = terms(&model, None, env.clone());
    let mut solver =
        SegmentSolver::with_collision(&model, s.clone(), SqpSettings::default(), Some(t)).unwrap();
    let r = solver.solve(&x0, None).unwrap();
    eprintln!("{:?} {} its {:?}", r.status, r.iterations, r.message);
    assert_eq!(r.status, SqpStatus::Converged, "{:?}", r.message);
    assert_physical(&model, s.dt, &check_physics(&model, &s, &r));
    for (k, x) in r.trajectory.x.iter().enumerate().skip(1) {
        let d = min_clearance(&model, x, &env);
        assert!(d >= -1e-6, "node {k}: {d} m inside the margin");
    }
    assert!(r.violation_of(TermKind::Collision) <= 1e-6);
}
