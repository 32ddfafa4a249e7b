//! Object kinematics: body pose, frame Jacobians and their derivatives.
//!
//! Both object kinds share one structure that makes everything closed-form: the
//! Jacobian of the body-frame origin, `J_o = [J_v; J_ω]`, is *constant* (a fixed
//! hinge axis; a planar body whose yaw axis is world z), and a body-fixed frame at
//! lever `r(q) = p − o` (world axes) has
//!
//! ```text
//! J(q) = [J_v + J_ω × r(q); J_ω],   ∂r/∂q_k = ω_k × r,
//! ```
//!
//! where `ω_k` is column k of `J_ω` and `×` acts column-wise. Hence
//! `∂(J v)/∂q_k = [(J_ω v) × (ω_k × r); 0]` and
//! `∂(Jᵀ w)/∂q_k |_i = f · (ω_i × (ω_k × r))` for `w = (f, τ)`.

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3, Vector6,
};

use super::{JointType, ObjectKind};

/// World pose of the body frame.
pub(super) fn body_pose(kind: &ObjectKind, q: &DVector<f64>) -> Isometry3<f64> {
    match kind {
        ObjectKind::Articulated(j) => {
            let motion = match j.joint_type {
                JointType::Revolute => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&j.axis, q[0]),
                ),
                JointType::Prismatic => Isometry3::from_parts(
                    Translation3::from(j.axis.into_inner() * q[0]),
                    UnitQuaternion::identity(),
                ),
            };
            j.joint_frame * motion
        }
        ObjectKind::Planar(b) => Isometry3::from_parts(
            Translation3::new(q[0], q[1], b.height),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[2]),
        ),
    }
}

/// The constant Jacobian of the body-frame origin.
pub(super) fn origin_jacobian(kind: &ObjectKind) -> Matrix6xX<f64> {
    match kind {
        ObjectKind::Articulated(j) => {
            let a = j.joint_frame.rotation * j.axis.into_inner();
            let mut jac = Matrix6xX::zeros(1);
            match j.joint_type {
                JointType::Revolute => jac.fixed_view_mut::<3, 1>(3, 0).copy_from(&a),
                JointType::Prismatic => jac.fixed_view_mut::<3, 1>(0, 0).copy_from(&a),
            }
            jac
        }
        ObjectKind::Planar(_) => {
            let mut jac = Matrix6xX::zeros(3);
            jac[(0, 0)] = 1.0;
            jac[(1, 1)] = 1.0;
            jac[(5, 2)] = 1.0;
            jac
        }
    }
}

fn linear_col(jac: &Matrix6xX<f64>, k: usize) -> Vector3<f64> {
    jac.fixed_view::<3, 1>(0, k).into()
}

fn angular_col(jac: &Matrix6xX<f64>, k: usize) -> Vector3<f64> {
    jac.fixed_view::<3, 1>(3, k).into()
}

/// Jacobian of the body-fixed frame at lever `r` from the body origin.
pub(super) fn shifted_jacobian(origin: &Matrix6xX<f64>, r: &Vector3<f64>) -> Matrix6xX<f64> {
    let mut jac = origin.clone();
    for k in 0..origin.ncols() {
        let lin = linear_col(origin, k) + angular_col(origin, k).cross(r);
        jac.fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
    }
    jac
}

/// `∂(J v)/∂q` (6 × n) at lever `r`.
pub(super) fn jacobian_times_vector_derivative(
    origin: &Matrix6xX<f64>,
    r: &Vector3<f64>,
    v: &DVector<f64>,
) -> Matrix6xX<f64> {
    let n = origin.ncols();
    let omega: Vector3<f64> = (0..n).map(|i| angular_col(origin, i) * v[i]).sum();
    let mut out = Matrix6xX::zeros(n);
    for k in 0..n {
        let dr = angular_col(origin, k).cross(r);
        out.fixed_view_mut::<3, 1>(0, k)
            .copy_from(&omega.cross(&dr));
    }
    out
}

/// `∂(Jᵀ w)/∂q` (n × n) at lever `r` for a fixed world wrench `w = (f, τ)`.
pub(super) fn jacobian_transpose_times_wrench_derivative(
    origin: &Matrix6xX<f64>,
    r: &Vector3<f64>,
    wrench: &Vector6<f64>,
) -> DMatrix<f64> {
    let n = origin.ncols();
    let f: Vector3<f64> = wrench.fixed_rows::<3>(0).into();
    let mut out = DMatrix::zeros(n, n);
    for k in 0..n {
        let dr = angular_col(origin, k).cross(r);
        for i in 0..n {
            out[(i, k)] = f.dot(&angular_col(origin, i).cross(&dr));
        }
    }
    out
}
