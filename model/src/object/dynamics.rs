//! Object forward dynamics and its analytic derivatives.
//!
//! `M v̇ = τ_passive(q, v) + Σ_c J_c(q)ᵀ w_c`, with `M` constant (see the kinds'
//! modules), `J_c` the Jacobian of the affordance a wrench is applied at and
//! `w_c = (f, τ)` in world axes. Derivatives:
//!
//! ```text
//! ∂v̇/∂q = M⁻¹ (∂τ_passive/∂q + Σ_c ∂(J_cᵀ w_c)/∂q),  ∂v̇/∂v = M⁻¹ ∂τ_passive/∂v,  ∂v̇/∂w_c = M⁻¹ J_cᵀ
//! ```

use nalgebra::{DMatrix, DVector, Matrix2x3, Vector3, Vector6};

use super::{ObjectKind, ObjectModel, kinematics};

/// A wrench `(force, torque)` in world axes applied at an affordance's origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppliedWrench {
    /// Index into [`ObjectModel::affordances`].
    pub affordance: usize,
    /// Force (rows 0–2) and torque (rows 3–5), world axes.
    pub wrench: Vector6<f64>,
}

/// The passive generalised force and its derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct PassiveForce {
    /// `τ_passive(q, v)` (n).
    pub force: DVector<f64>,
    /// `∂τ_passive/∂q` (n × n).
    pub d_q: DMatrix<f64>,
    /// `∂τ_passive/∂v` (n × n).
    pub d_v: DMatrix<f64>,
}

/// The object acceleration and its derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardDynamicsDerivatives {
    /// `v̇` (n).
    pub acceleration: DVector<f64>,
    /// `∂v̇/∂q` (n × n).
    pub d_q: DMatrix<f64>,
    /// `∂v̇/∂v` (n × n).
    pub d_v: DMatrix<f64>,
    /// `∂v̇/∂w_c` (n × 6), one per applied wrench, in the order given.
    pub d_wrench: Vec<DMatrix<f64>>,
}

impl ObjectModel {
    /// Passive generalised force (springs, damping, friction, gravity) and its
    /// derivatives.
    ///
    /// # Panics
    /// If `q` or `v` has the wrong length.
    pub fn passive_force(&self, q: &DVector<f64>, v: &DVector<f64>) -> PassiveForce {
        self.check_dim("q", q);
        self.check_dim("v", v);
        let n = self.nq();
        let mut out = PassiveForce {
            force: DVector::zeros(n),
            d_q: DMatrix::zeros(n, n),
            d_v: DMatrix::zeros(n, n),
        };
        let body = kinematics::body_pose(&self.kind, q);
        match &self.kind {
            ObjectKind::Articulated(joint) => {
                let (tau, dq, dv) = joint.joint_passive(q[0], v[0]);
                out.force[0] = tau;
                out.d_q[(0, 0)] = dq;
                out.d_v[(0, 0)] = dv;
                if let Some(load) = joint.gravity_load {
                    let r = body.rotation * load.com.coords;
                    let mut w = Vector6::zeros();
                    w.fixed_rows_mut::<3>(0)
                        .copy_from(&(load.mass * joint.gravity));
                    let jac = kinematics::shifted_jacobian(&self.origin_jacobian, &r);
                    out.force += jac.transpose() * w;
                    out.d_q += kinematics::jacobian_transpose_times_wrench_derivative(
                        &self.origin_jacobian,
                        &r,
                        &w,
                    );
                }
            }
            ObjectKind::Planar(planar) => {
                for i in 0..2 {
                    out.force[i] -= planar.damping * v[i];
                    out.d_v[(i, i)] -= planar.damping;
                }
                for (k, law) in self.ground_laws.iter().enumerate() {
                    let r = body.rotation * planar.support_point_offset(k);
                    let jac = kinematics::shifted_jacobian(&self.origin_jacobian, &r);
                    let jac_xy: Matrix2x3<f64> = jac.fixed_view::<2, 3>(0, 0).into();
                    let (force, d_force) = law.planar(&(jac_xy * v.fixed_rows::<3>(0)));
                    let w = Vector6::new(force.x, force.y, 0.0, 0.0, 0.0, 0.0);
                    out.force += jac.transpose() * w;
                    out.d_v += DMatrix::from_iterator(
                        3,
                        3,
                        (jac_xy.transpose() * d_force * jac_xy).iter().copied(),
                    );
                    let djv =
                        kinematics::jacobian_times_vector_derivative(&self.origin_jacobian, &r, v);
                    let djv_xy: Matrix2x3<f64> = djv.fixed_view::<2, 3>(0, 0).into();
                    let chain = jac_xy.transpose() * d_force * djv_xy;
                    out.d_q += DMatrix::from_iterator(3, 3, chain.iter().copied());
                    out.d_q += kinematics::jacobian_transpose_times_wrench_derivative(
                        &self.origin_jacobian,
                        &r,
                        &w,
                    );
                }
            }
        }
        out
    }

    /// `Σ_c J_c(q)ᵀ w_c`: the generalised force of wrenches applied at affordances.
    ///
    /// # Panics
    /// If an affordance index is out of range or `q` has the wrong length.
    pub fn applied_force(&self, q: &DVector<f64>, wrenches: &[AppliedWrench]) -> DVector<f64> {
        let mut tau = DVector::zeros(self.nq());
        for w in wrenches {
            tau += self.affordance_jacobian(q, w.affordance).transpose() * w.wrench;
        }
        tau
    }

    /// The acceleration `v̇ = M⁻¹ (τ_passive + Σ J_cᵀ w_c)`.
    pub fn forward_dynamics(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        wrenches: &[AppliedWrench],
    ) -> DVector<f64> {
        let tau = self.passive_force(q, v).force + self.applied_force(q, wrenches);
        self.solve_mass(tau)
    }

    /// The acceleration and its derivatives with respect to `q`, `v` and each
    /// applied wrench.
    pub fn forward_dynamics_derivatives(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        wrenches: &[AppliedWrench],
    ) -> ForwardDynamicsDerivatives {
        let passive = self.passive_force(q, v);
        let mut tau = passive.force;
        let mut d_q = passive.d_q;
        let mut d_wrench = Vec::with_capacity(wrenches.len());
        for w in wrenches {
            let local = &self.affordances[w.affordance].local;
            let jac = self.frame_jacobian(q, local);
            tau += jac.transpose() * w.wrench;
            d_q += self.frame_jacobian_transpose_times_wrench_derivative(q, local, &w.wrench);
            d_wrench.push(self.solve_mass(DMatrix::from_iterator(
                self.nq(),
                6,
                jac.transpose().iter().copied(),
            )));
        }
        ForwardDynamicsDerivatives {
            acceleration: self.solve_mass(tau),
            d_q: self.solve_mass(d_q),
            d_v: self.solve_mass(passive.d_v),
            d_wrench,
        }
    }

    /// `M⁻¹ x` for the constant diagonal mass matrix of both kinds.
    fn solve_mass<C: nalgebra::Dim, S: nalgebra::StorageMut<f64, nalgebra::Dyn, C>>(
        &self,
        mut x: nalgebra::Matrix<f64, nalgebra::Dyn, C, S>,
    ) -> nalgebra::Matrix<f64, nalgebra::Dyn, C, S> {
        let diag: Vector3<f64> = match &self.kind {
            ObjectKind::Articulated(j) => Vector3::new(j.inertia, 0.0, 0.0),
            ObjectKind::Planar(b) => Vector3::new(b.mass, b.mass, b.yaw_inertia),
        };
        for i in 0..self.nq() {
            x.row_mut(i).unscale_mut(diag[i]);
        }
        x
    }
}
