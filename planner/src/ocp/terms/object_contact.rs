//! Closed nonprehensile contact between an end effector and an object affordance (point or
//! surface), and the rows of establishing and breaking one.
//!
//! Everything is expressed in the affordance frame `(a_c(q_o), R_c(q_o))`, whose z axis is the
//! outward normal: the end effector's relative position `r = R_cᵀ (p_e(x) − a_c(q_o))`.
//! - Sticking: `(r(F(x_k, u_k)) − r(x_k)) / dt = 0` (3 rows): the end effector keeps its place
//!   on the moving object over each shooting interval (position-level holding, like
//!   [`super::stance`], so nothing drifts between nodes).
//! - Friction cone: the force on the robot `f` (the object gets `−f`) in the exact SOC
//!   `μ (R_cᵀf)_z ≥ ‖((R_cᵀf)_x, (R_cᵀf)_y)‖`, which makes the push unilateral. The cone map
//!   depends on `q_o` through `R_c`, so it is linearised (`t + T_x δx + T_u δu ∈ K`).
//! - Zero torque: the torque entries of a wrench end effector are removed from the QP.
//! - Surface bounds: `|r_x| ≤ a`, `|r_y| ≤ b` at every node (inequality rows).
//! - Establishing: at the first closed node `r = 0` (point) or `r_z = 0` (surface, with the
//!   bounds); breaking: at the release phase's last node `r_z ≥ clearance`.
//!
//! Derivatives: `∂r/∂x_robot = R_cᵀ ∂p_e/∂x`, `∂r/∂q_o = R_cᵀ ([d]× J_ω − J_v)` with
//! `d = p_e − a_c` (from `d R_cᵀ = −R_cᵀ [ω]×`), and the cone's `∂(R_cᵀ f)/∂q_o = R_cᵀ [f]× J_ω`.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use locoman_model::object::ObjectModel;

use crate::ocp::layout::Layout;

/// Rows of the sticking term.
pub const ROWS: usize = 3;

/// The affordance frame at `q_o` and its Jacobian (6 × n_o: linear, then angular).
pub struct AffordanceFrame {
    /// Origin, world.
    pub origin: Vector3<f64>,
    /// Rotation (columns: tangent 1, tangent 2, outward normal), world.
    pub rot: Matrix3<f64>,
    /// Jacobian of the frame (6 × n_o).
    pub jac: DMatrix<f64>,
}

impl AffordanceFrame {
    /// The frame of affordance `index` at object coordinates `qo`.
    pub fn new(object: &ObjectModel, qo: &DVector<f64>, index: usize) -> Self {
        let pose = object.affordance_pose(qo, index);
        let j = object.affordance_jacobian(qo, index);
        AffordanceFrame {
            origin: pose.translation.vector,
            rot: *pose.rotation.to_rotation_matrix().matrix(),
            jac: DMatrix::from_fn(6, j.ncols(), |r, c| j[(r, c)]),
        }
    }
}

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `r = R_cᵀ (p_e − a_c)` and, if `jac` is given, `∂r/∂x` (3 × nx) from `∂p_e/∂x` (3 × nx).
pub fn relative(
    lay: &Layout,
    frame: &AffordanceFrame,
    p_e: &Vector3<f64>,
    p_e_x: &DMatrix<f64>,
    jac: Option<&mut DMatrix<f64>>,
) -> Vector3<f64> {
    let rt = frame.rot.transpose();
    let d = p_e - frame.origin;
    if let Some(out) = jac {
        out.gemm(1.0, &DMatrix::from_fn(3, 3, |r, c| rt[(r, c)]), p_e_x, 0.0);
        let jv = frame.jac.rows(0, 3);
        let jw = frame.jac.rows(3, 3);
        let m = rt * skew(&d);
        for k in 0..lay.no {
            let col = m * jw.column(k) - rt * jv.column(k);
            for r in 0..3 {
                out[(r, lay.object_q() + k)] += col[r];
            }
        }
    }
    rt * d
}

/// The cone vector `(μ f_z, f_x, f_y)` of `f_c = R_cᵀ f` for the force at `u[offset..]`, with
/// its Jacobians `tx` (3 × nx) and `tu` (3 × nu).
#[allow(clippy::too_many_arguments)]
pub fn cone(
    lay: &Layout,
    frame: &AffordanceFrame,
    u: &[f64],
    offset: usize,
    mu: f64,
    tx: &mut DMatrix<f64>,
    tu: &mut DMatrix<f64>,
    t: &mut DVector<f64>,
) {
    let rt = frame.rot.transpose();
    let f = Vector3::new(u[offset], u[offset + 1], u[offset + 2]);
    let fc = rt * f;
    // Row order of the cone: normal (scaled by μ), tangent 1, tangent 2.
    let rows = [(2, mu), (0, 1.0), (1, 1.0)];
    tx.fill(0.0);
    tu.fill(0.0);
    let m = rt * skew(&f);
    let jw = frame.jac.rows(3, 3);
    for (i, &(axis, scale)) in rows.iter().enumerate() {
        t[i] = scale * fc[axis];
        for c in 0..3 {
            tu[(i, offset + c)] = scale * rt[(axis, c)];
        }
        for k in 0..lay.no {
            let col = m * jw.column(k);
            tx[(i, lay.object_q() + k)] = scale * col[axis];
        }
    }
}

/// How far the force is outside the affordance cone, `max(0, ‖f_t‖ − μ f_n)`.
pub fn cone_violation(frame: &AffordanceFrame, u: &[f64], offset: usize, mu: f64) -> f64 {
    let fc = frame.rot.transpose() * Vector3::new(u[offset], u[offset + 1], u[offset + 2]);
    (fc.x.hypot(fc.y) - mu * fc.z).max(0.0)
}
