//! The configuration manifold and its tangent space.
//!
//! `q` = [p (3), quaternion x y z w (4), joints (n)], `v`/`δ` = [base linear (3), base angular
//! (3), joints (n)], the linear and angular parts expressed in the base frame.
//!
//! Tangent-space convention (used by every derivative in this crate): a perturbation `δ` of `q` is
//! `q ⊕ δ = (p + R δ_lin, R · Exp(δ_ang), q_j + δ_j)` — the base is perturbed on the right, in its
//! own frame. To first order this equals Pinocchio's `integrate(q, δ)` (which uses the SE(3)
//! exponential), so `d f(q ⊕ δ)/dδ` at `δ = 0` is what Pinocchio calls the derivative with respect
//! to `q`, and a velocity `v` integrates as `q ⊕ v dt`.

use crate::robot::RobotModel;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

impl RobotModel {
    /// `out = q ⊕ delta` (see the module docs). `out` may not alias `q`.
    pub fn integrate(&self, q: &[f64], delta: &[f64], out: &mut [f64]) {
        assert_eq!(q.len(), self.nq());
        assert_eq!(delta.len(), self.nv());
        assert_eq!(out.len(), self.nq());
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
        let p = Vector3::new(q[0], q[1], q[2]) + rot * Vector3::new(delta[0], delta[1], delta[2]);
        let r = rot * UnitQuaternion::from_scaled_axis(Vector3::new(delta[3], delta[4], delta[5]));
        out[..3].copy_from_slice(p.as_slice());
        out[3] = r.i;
        out[4] = r.j;
        out[5] = r.k;
        out[6] = r.w;
        for k in 0..self.joints.len() {
            out[7 + k] = q[7 + k] + delta[6 + k];
        }
    }
}
