//! Analytic derivatives against central finite differences in the tangent space (q ⊕ δ), on every
//! conformance robot, several seeded random states each.

mod common;

use common::{Rng, random_q, random_v, robots};
use locoman_model::{KinematicsData, RobotModel};
use nalgebra::{Matrix3xX, Matrix6xX, Vector6};

const H: f64 = 1e-6;

/// Central difference of `f(q ⊕ h e_c)` for every tangent direction c.
fn finite_difference(
    model: &RobotModel,
    q: &[f64],
    f: &mut dyn FnMut(&[f64]) -> Vec<f64>,
) -> Vec<Vec<f64>> {
    let mut cols = Vec::new();
    let mut qp = vec![0.0; model.nq()];
    let mut qm = vec![0.0; model.nq()];
    for c in 0..model.nv() {
        let mut d = vec![0.0; model.nv()];
        d[c] = H;
        model.integrate(q, &d, &mut qp);
        d[c] = -H;
        model.integrate(q, &d, &mut qm);
        let (a, b) = (f(&qp), f(&qm));
        cols.push(a.iter().zip(&b).map(|(x, y)| (x - y) / (2.0 * H)).collect());
    }
    cols
}

fn assert_close(what: &str, analytic: &dyn Fn(usize, usize) -> f64, fd: &[Vec<f64>]) {
    let scale = fd.iter().flatten().fold(1.0f64, |m, x| m.max(x.abs()));
    for (c, col) in fd.iter().enumerate() {
        for (r, x) in col.iter().enumerate() {
            let a = analytic(r, c);
            assert!(
                (a - x).abs() <= 1e-6 * scale,
                "{what}: entry ({r}, {c}) analytic {a} vs finite difference {x} (scale {scale})"
            );
        }
    }
}

fn check(model: &RobotModel, seed: u64) {
    let mut rng = Rng::new(seed);
    let mut data = KinematicsData::new(model);
    let nv = model.nv();
    let frames: Vec<usize> = [
        "LF_FOOT",
        "RH_FOOT",
        "gripper",
        "j2s6s200_end_effector",
        "RR_foot",
        "link06",
        "sensor",
        "toe",
    ]
    .iter()
    .filter_map(|n| model.frame_id(n))
    .chain([model.frames.len() - 1])
    .collect();
    assert!(frames.len() >= 2);
    for _ in 0..3 {
        let q = random_q(model, &mut rng);
        let v = random_v(model, &mut rng);
        model.forward_kinematics(&mut data, &q);
        model.centroidal_momentum_matrix(&mut data);
        model.compute_velocities(&mut data, &v);
        // Centroidal momentum A_G v and its derivative.
        let mut dh = Matrix6xX::zeros(nv);
        model.centroidal_momentum_derivative(&mut data, &mut dh);
        let mut work = KinematicsData::new(model);
        let fd = finite_difference(model, &q, &mut |qq| {
            model.forward_kinematics(&mut work, qq);
            model.centroidal_momentum_matrix(&mut work);
            let h = work.centroidal_momentum_matrix() * nalgebra::DVector::from_column_slice(&v);
            h.as_slice().to_vec()
        });
        assert_close("d(A_G v)/dq", &|r, c| dh[(r, c)], &fd);
        // CoM.
        let mut jc = Matrix3xX::zeros(nv);
        model.com_jacobian(&data, &mut jc);
        let fd = finite_difference(model, &q, &mut |qq| {
            model.forward_kinematics(&mut work, qq);
            model.centroidal_momentum_matrix(&mut work);
            work.com().as_slice().to_vec()
        });
        assert_close("d(com)/dq", &|r, c| jc[(r, c)], &fd);
        for &f in &frames {
            let name = &model.frames[f].name;
            // Frame position: the Jacobian's linear rows; orientation: its angular rows
            // (R(q ⊕ δ) ≈ Exp(J_ang δ) R).
            let mut j = Matrix6xX::zeros(nv);
            model.frame_jacobian(&data, f, &mut j);
            let r0 = *data.frame_rotation(f);
            let fd = finite_difference(model, &q, &mut |qq| {
                model.forward_kinematics(&mut work, qq);
                let dr = work.frame_rotation(f) * r0.transpose();
                // vee of the skew part: sin(θ) · axis, exact to O(θ³).
                let w = nalgebra::Vector3::new(
                    dr[(2, 1)] - dr[(1, 2)],
                    dr[(0, 2)] - dr[(2, 0)],
                    dr[(1, 0)] - dr[(0, 1)],
                ) / 2.0;
                let p = work.frame_position(f);
                vec![p.x, p.y, p.z, w.x, w.y, w.z]
            });
            assert_close(&format!("{name}: frame Jacobian"), &|r, c| j[(r, c)], &fd);
            // J v equals the frame velocity from compute_velocities.
            let jv = &j * nalgebra::DVector::from_column_slice(&v);
            let (lin, ang) = model.frame_velocity(&data, f);
            let direct = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
            assert!(
                (jv - direct).norm() <= 1e-12 * (1.0 + direct.norm()),
                "{name}: J v != frame velocity"
            );
            // d(J v)/dq.
            let mut dj = Matrix6xX::zeros(nv);
            model.frame_velocity_derivative(&data, f, &mut dj);
            let fd = finite_difference(model, &q, &mut |qq| {
                model.forward_kinematics(&mut work, qq);
                model.compute_velocities(&mut work, &v);
                let (l, a) = model.frame_velocity(&work, f);
                vec![l.x, l.y, l.z, a.x, a.y, a.z]
            });
            assert_close(&format!("{name}: d(J v)/dq"), &|r, c| dj[(r, c)], &fd);
        }
    }
}

#[test]
fn derivatives_match_finite_differences_on_every_robot() {
    for (i, (name, path)) in robots().into_iter().enumerate() {
        let model = common::load(&path);
        eprintln!("checking {name}");
        check(&model, 100 + i as u64);
    }
}
