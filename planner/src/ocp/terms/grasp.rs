//! The rotational half of a closed prehensile contact (grasp); the translational half is the
//! sticking term of [`super::object_contact`], so together they hold the relative twist at zero.
//!
//! - Relative angular velocity `ω_e(x, u) − J_{c,ω}(q_o) v_o = 0` (3 rows, world axes) at the
//!   node. Velocity level is enough here: the position-level sticking rows already keep the
//!   grasp point from drifting, and a rotation drift of `O(dt²)` per interval is what the
//!   defect tolerance allows anyway.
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
    0.5 * Vector3::new(a[(2, 1)] - a[(1, 2)], a[(0, 2)] - a[(2, 0)], a[(1, 0)] - a[(0, 1)])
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
