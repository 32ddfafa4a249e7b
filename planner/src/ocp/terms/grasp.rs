//! The rotational half of a closed prehensile contact (grasp); the translational half is the
//! sticking term of [`super::object_contact`], so together they hold the relative twist at zero.
//!
//! - Rotation holding over each shooting interval: with `R_rel = R_cᵀ R_e` at `x_k` (`R_0`) and
//!   at `F(x_k, u_k)` (`R_1`), `g = ½ vee(M − Mᵀ) / dt = 0`, `M = R_0ᵀ R_1` (3 rows). Position
//!   level, like the sticking rows: the node form `ω_e − J_{c,ω} v_o = 0`
//!   ([`relative_angular_velocity`], kept for reporting) let the gripper turn 5 mrad against
//!   a turning valve handle over 28 intervals (found by the grasp test). With
//!   `δR_i = R_i [w_i]×`, `δM = M [w_1 − Mᵀ w_0]×`, so `∂g = ½ (tr M · I − Mᵀ)(w_1 − Mᵀ w_0)/dt`.
//! - Orientation error at the switch node of an establishing grasp:
//!   `e = ½ vee(R_rel − R_relᵀ)`, `R_rel = R_cᵀ R_e` (zero iff aligned, for errors below π).
//!   With `δR_rel = R_rel [w]×`, `w = R_eᵀ (δθ_e − δθ_c)`, the identity
//!   `[w]× A + Aᵀ [w]× = [(tr A · I − A) w]×` gives `∂e = ½ (tr R_rel · I − R_relᵀ) w`.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use locoman_model::object::ObjectModel;

use super::JacobianRows;
use crate::ocp::layout::Layout;

/// Rows of each grasp term.
pub const ROWS: usize = 3;

/// `ω_e − J_{c,ω} v_o` with Jacobians; `w_e`, `w_e_x`, `w_e_u` are the angular rows of the end
/// effector's velocity and its Jacobians.
#[allow(clippy::too_many_arguments)]
pub fn relative_angular_velocity(
    lay: &Layout,
    object: &ObjectModel,
    x: &[f64],
    aff: usize,
    w_e: &Vector3<f64>,
    w_e_x: &DMatrix<f64>,
    w_e_u: &DMatrix<f64>,
    value: &mut [f64],
    jac: Option<JacobianRows<'_>>,
) {
    let (oq, ov, no) = (lay.object_q(), lay.object_v(), lay.no);
    let qo = DVector::from_column_slice(&x[oq..oq + no]);
    let vo = DVector::from_column_slice(&x[ov..ov + no]);
    let jc = object.affordance_jacobian(&qo, aff);
    let w_c = jc.rows(3, 3) * &vo;
    let v = w_e - w_c;
    value[..ROWS].copy_from_slice(v.as_slice());
    if let Some((mut jx, mut ju)) = jac {
        jx.copy_from(w_e_x);
        ju.copy_from(w_e_u);
        let local = &object.affordances()[aff].local;
        let djv = object.frame_jacobian_times_vector_derivative(&qo, local, &vo);
        for r in 0..3 {
            for k in 0..no {
                jx[(r, oq + k)] -= djv[(3 + r, k)];
                jx[(r, ov + k)] -= jc[(3 + r, k)];
            }
        }
    }
}

fn vee_skew(a: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        a[(2, 1)] - a[(1, 2)],
        a[(0, 2)] - a[(2, 0)],
        a[(1, 0)] - a[(0, 1)],
    )
}

/// Orientation error `e` of the gripper rotation `r_e` against the grasp frame of `aff`, and
/// if asked `∂e/∂x` (3 × nx) from the gripper's angular Jacobian `rot_x` (3 × nx).
pub fn orientation_error(
    lay: &Layout,
    object: &ObjectModel,
    x: &[f64],
    aff: usize,
    r_e: &Matrix3<f64>,
    rot_x: &DMatrix<f64>,
    jac: Option<&mut DMatrix<f64>>,
) -> Vector3<f64> {
    let (oq, no) = (lay.object_q(), lay.no);
    let qo = DVector::from_column_slice(&x[oq..oq + no]);
    let pose = object.affordance_pose(&qo, aff);
    let r_c = *pose.rotation.to_rotation_matrix().matrix();
    let rel = r_c.transpose() * r_e;
    if let Some(out) = jac {
        let m = 0.5 * (Matrix3::identity() * rel.trace() - rel.transpose()) * r_e.transpose();
        let md = DMatrix::from_fn(3, 3, |r, c| m[(r, c)]);
        out.gemm(1.0, &md, rot_x, 0.0);
        let jc = object.affordance_jacobian(&qo, aff);
        for k in 0..no {
            let col = m * Vector3::new(jc[(3, k)], jc[(4, k)], jc[(5, k)]);
            for r in 0..3 {
                out[(r, oq + k)] -= col[r];
            }
        }
    }
    vee_skew(&rel)
}

/// `R_rel = R_cᵀ R_e` at `x` and `W = ∂w/∂x` (3 × nx) with `δR_rel = R_rel [w]×`,
/// `w = R_eᵀ (δθ_e − δθ_c)`, from the gripper's angular Jacobian `rot_x` (3 × nx).
pub fn relative_rotation(
    lay: &Layout,
    object: &ObjectModel,
    x: &[f64],
    aff: usize,
    r_e: &Matrix3<f64>,
    rot_x: &DMatrix<f64>,
) -> (Matrix3<f64>, DMatrix<f64>) {
    let (oq, no) = (lay.object_q(), lay.no);
    let qo = DVector::from_column_slice(&x[oq..oq + no]);
    let pose = object.affordance_pose(&qo, aff);
    let r_c = *pose.rotation.to_rotation_matrix().matrix();
    let ret = r_e.transpose();
    let mut w = DMatrix::zeros(3, lay.nx());
    if rot_x.nrows() == 3 {
        w.gemm(1.0, &DMatrix::from_fn(3, 3, |r, c| ret[(r, c)]), rot_x, 0.0);
        let jc = object.affordance_jacobian(&qo, aff);
        for k in 0..no {
            let col = ret * Vector3::new(jc[(3, k)], jc[(4, k)], jc[(5, k)]);
            for r in 0..3 {
                w[(r, oq + k)] -= col[r];
            }
        }
    }
    (r_c.transpose() * r_e, w)
}

/// The rotation-holding rows from `R_0, W_0` at `x_k` and `R_1` at `F(x_k, u_k)` with
/// `W_1 A`, `W_1 B` (its Jacobian chained through the interval sensitivities).
#[allow(clippy::too_many_arguments)]
pub fn rotation_holding(
    r0: &Matrix3<f64>,
    w0: &DMatrix<f64>,
    r1: &Matrix3<f64>,
    w1_x: &DMatrix<f64>,
    w1_u: &DMatrix<f64>,
    dt: f64,
    value: &mut [f64],
    jac: Option<JacobianRows<'_>>,
) {
    let m = r0.transpose() * r1;
    let e = vee_skew(&m) / dt;
    value[..ROWS].copy_from_slice(e.as_slice());
    if let Some((mut jx, mut ju)) = jac {
        let g = 0.5 * (Matrix3::identity() * m.trace() - m.transpose()) / dt;
        let gd = DMatrix::from_fn(3, 3, |r, c| g[(r, c)]);
        let gmt = DMatrix::from_fn(3, 3, |r, c| (g * m.transpose())[(r, c)]);
        jx.gemm(1.0, &gd, w1_x, 0.0);
        jx.gemm(-1.0, &gmt, w0, 1.0);
        ju.gemm(1.0, &gd, w1_u, 0.0);
    }
}
