//! Rigid-body dynamics checked against the model's own kinematics, independently of Pinocchio:
//! - the base rows of M(q) are the centroidal momentum matrix A_G moved to the base origin and
//!   expressed in the base frame;
//! - without gravity, the base rows of RNEA(q, v, a) equal the rate of change of the robot's
//!   momentum (from central finite differences of A_G(q(t)) v(t) along q̇ = v, v̇ = a);
//! - M is symmetric positive definite and RNEA(q, v, a) − RNEA(q, v, 0) = M a;
//! - the base rows of g(q) are the weight and its moment about the base origin;
//! - J̇ v of a frame matches finite differences of J(q(t)) v(t) along the same path.

mod common;

use common::{Rng, random_q, random_v, robots};
use locoman_model::KinematicsData;
use locoman_model::dynamics::DynamicsData;
use locoman_model::nalgebra::{DVector, Matrix3, Matrix6xX, Vector3};

fn rot_of(q: &[f64]) -> Matrix3<f64> {
    let uq = locoman_model::nalgebra::UnitQuaternion::from_quaternion(
        locoman_model::nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]),
    );
    *uq.to_rotation_matrix().matrix()
}

/// q(t + h) along q̇ = v + t a, second-order accurate in the base and joints.
fn advance(model: &locoman_model::RobotModel, q: &[f64], v: &[f64], a: &[f64], h: f64) -> Vec<f64> {
    let delta: Vec<f64> = v
        .iter()
        .zip(a)
        .map(|(v, a)| v * h + 0.5 * a * h * h)
        .collect();
    let mut out = vec![0.0; q.len()];
    model.integrate(q, &delta, &mut out);
    out
}

#[test]
fn mass_matrix_base_rows_are_the_centroidal_momentum_matrix() {
    for (name, urdf) in robots() {
        let model = common::load(&urdf);
        let mut kin = KinematicsData::new(&model);
        let mut dynd = DynamicsData::new(&model);
        let mut rng = Rng::new(21);
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            model.forward_kinematics(&mut kin, &q);
            model.centroidal_momentum_matrix(&mut kin);
            model.mass_matrix(&kin, &mut dynd);
            let ag = kin.centroidal_momentum_matrix();
            let rt = rot_of(&q).transpose();
            let d = kin.com() - Vector3::new(q[0], q[1], q[2]);
            let m = dynd.mass_matrix();
            let scale = m.abs().max().max(1.0);
            for c in 0..model.nv() {
                let lin: Vector3<f64> = ag.fixed_view::<3, 1>(0, c).into_owned();
                let ang: Vector3<f64> = ag.fixed_view::<3, 1>(3, c).into_owned() + d.cross(&lin);
                let want = [rt * lin, rt * ang];
                for k in 0..6 {
                    let err = (m[(k, c)] - want[k / 3][k % 3]).abs() / scale;
                    assert!(err < 1e-12, "{name}: M[{k},{c}] off by {err:e}");
                }
            }
            let asym = (m - m.transpose()).abs().max();
            assert!(asym < 1e-12 * scale, "{name}: M not symmetric ({asym:e})");
            assert!(
                m.clone().cholesky().is_some(),
                "{name}: M is not positive definite"
            );
        }
    }
}

#[test]
fn rnea_base_rows_are_the_momentum_rate_and_rnea_is_affine_in_a() {
    for (name, urdf) in robots() {
        let model = common::load(&urdf);
        let nv = model.nv();
        let mut kin = KinematicsData::new(&model);
        let mut dynd = DynamicsData::new(&model);
        dynd.gravity = Vector3::zeros();
        let mut rng = Rng::new(22);
        let h = 1e-5;
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            let v = random_v(&model, &mut rng);
            let a: Vec<f64> = (0..nv).map(|_| rng.uniform(-5.0, 5.0)).collect();
            // World momentum about the fixed point p0 = base origin at t = 0.
            let p0 = Vector3::new(q[0], q[1], q[2]);
            let mut momentum = |t: f64| {
                let qt = advance(&model, &q, &v, &a, t);
                let vt: Vec<f64> = v.iter().zip(&a).map(|(v, a)| v + a * t).collect();
                model.forward_kinematics(&mut kin, &qt);
                model.centroidal_momentum_matrix(&mut kin);
                let hg = kin.centroidal_momentum_matrix() * DVector::from_column_slice(&vt);
                let lin = Vector3::new(hg[0], hg[1], hg[2]);
                let ang = Vector3::new(hg[3], hg[4], hg[5]) + (kin.com() - p0).cross(&lin);
                (lin, ang)
            };
            let (lp, ap) = momentum(h);
            let (lm, am) = momentum(-h);
            let dlin = (lp - lm) / (2.0 * h);
            let dang = (ap - am) / (2.0 * h);
            model.forward_kinematics(&mut kin, &q);
            let tau = model.inverse_dynamics(&kin, &mut dynd, &v, &a).clone();
            let r = rot_of(&q);
            let f = r * Vector3::new(tau[0], tau[1], tau[2]);
            let n = r * Vector3::new(tau[3], tau[4], tau[5]);
            let scale = dlin.norm().max(dang.norm()).max(1.0);
            let err = (f - dlin).norm().max((n - dang).norm()) / scale;
            assert!(err < 1e-6, "{name}: momentum rate mismatch {err:e}");

            model.mass_matrix(&kin, &mut dynd);
            let ma = dynd.mass_matrix() * DVector::from_column_slice(&a);
            let h0 = model.nonlinear_effects(&kin, &mut dynd, &v).clone();
            let diff = (&tau - &h0 - &ma).abs().max() / tau.abs().max().max(1.0);
            assert!(diff < 1e-11, "{name}: RNEA − h ≠ M a ({diff:e})");
        }
    }
}

#[test]
fn gravity_base_rows_are_weight_and_its_moment() {
    for (name, urdf) in robots() {
        let model = common::load(&urdf);
        let mut kin = KinematicsData::new(&model);
        let mut dynd = DynamicsData::new(&model);
        let mut rng = Rng::new(23);
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            model.forward_kinematics(&mut kin, &q);
            model.centroidal_momentum_matrix(&mut kin);
            let g = model.gravity_forces(&kin, &mut dynd).clone();
            let rt = rot_of(&q).transpose();
            let w = -dynd.gravity * model.mass();
            let d = kin.com() - Vector3::new(q[0], q[1], q[2]);
            let want_f = rt * w;
            let want_n = rt * d.cross(&w);
            let err = (Vector3::new(g[0], g[1], g[2]) - want_f)
                .norm()
                .max((Vector3::new(g[3], g[4], g[5]) - want_n).norm());
            assert!(
                err < 1e-10 * w.norm(),
                "{name}: gravity base rows off by {err:e}"
            );
        }
    }
}

#[test]
fn frame_acceleration_bias_matches_finite_differences() {
    for (name, urdf) in robots() {
        let model = common::load(&urdf);
        let nv = model.nv();
        let mut kin = KinematicsData::new(&model);
        let mut dynd = DynamicsData::new(&model);
        let mut jac = Matrix6xX::zeros(nv);
        let mut rng = Rng::new(24);
        let h = 1e-5;
        let zero = vec![0.0; nv];
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            let v = random_v(&model, &mut rng);
            let vv = DVector::from_column_slice(&v);
            for fid in 0..model.frames.len() {
                let mut jv = |t: f64| {
                    let qt = advance(&model, &q, &v, &zero, t);
                    model.forward_kinematics(&mut kin, &qt);
                    model.frame_jacobian(&kin, fid, &mut jac);
                    &jac * &vv
                };
                let fd = (jv(h) - jv(-h)) / (2.0 * h);
                model.forward_kinematics(&mut kin, &q);
                model.compute_acceleration_bias(&kin, &mut dynd, &v);
                let (lin, ang) = model.frame_acceleration_bias(&kin, &dynd, fid);
                let ours = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
                let scale = fd.abs().max().max(1.0);
                let err = (0..6).fold(0.0f64, |m, k| m.max((ours[k] - fd[k]).abs())) / scale;
                assert!(err < 1e-6, "{name}: J̇v of frame {fid} off by {err:e}");
            }
        }
    }
}
