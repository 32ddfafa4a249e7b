//! Analytic derivatives with respect to the configuration, in the tangent-space convention of
//! [`crate::configuration`] (columns = `δ` directions: base linear, base angular in the base frame,
//! then joints).
//!
//! What the OCP needs and where it comes from:
//! - d(frame position)/dq = the linear rows of the frame Jacobian ([`RobotModel::frame_jacobian`]);
//! - d(CoM)/dq = A_G's linear rows / mass ([`RobotModel::com_jacobian`]);
//! - d(frame velocity J v)/dq ([`RobotModel::frame_velocity_derivative`]);
//! - d(centroidal momentum A_G v)/dq ([`RobotModel::centroidal_momentum_derivative`]).
//!
//! Derivation (all quantities in world axes at a fixed reference point r, the base origin): moving
//! joint k by ε moves every body of its subtree rigidly by exp(ε S_k); a body velocity
//! V_b = Σ S_i v_i then changes by S_k ×m (V_b − V_k), with V_k the velocity of joint k's body (for
//! a base direction the whole robot moves and V_k = 0). Inertias change as S ×* I − I S ×m, so the
//! momentum of subtree k changes by S_k ×* H_k − I^C_k (S_k ×m V_k): one term per column.

use crate::kinematics::{KinematicsData, joint_motion};
use crate::robot::RobotModel;
use crate::spatial::{Force, Motion};
use nalgebra::{Matrix3xX, Matrix6xX, Vector3};

impl RobotModel {
    /// Velocities of every body (at the reference point) for velocity `v`, after forward
    /// kinematics; needed by the derivative functions below.
    pub fn compute_velocities(&self, data: &mut KinematicsData, v: &[f64]) {
        assert_eq!(v.len(), self.nv(), "velocity length must be nv");
        let r = data.pos[0];
        data.ref_point = r;
        let rot0 = data.rot[0];
        data.vel[0] = Motion {
            lin: rot0 * Vector3::new(v[0], v[1], v[2]),
            ang: rot0 * Vector3::new(v[3], v[4], v[5]),
        };
        for b in 1..data.vel.len() {
            let s = joint_motion(data, b, &r);
            let p = data.vel[data.parent[b]];
            let qd = v[5 + b];
            data.vel[b] = Motion {
                lin: p.lin + s.lin * qd,
                ang: p.ang + s.ang * qd,
            };
        }
    }

    /// The world-aligned spatial velocity of a frame: linear velocity of its origin, then angular
    /// velocity (equals `J v`), after [`Self::compute_velocities`].
    pub fn frame_velocity(
        &self,
        data: &KinematicsData,
        frame: usize,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let vb = data.vel[data.fr_body[frame]];
        let d = data.frame_pos[frame] - data.ref_point;
        (vb.lin + vb.ang.cross(&d), vb.ang)
    }

    /// d(J v)/dq of a frame (6 × nv: linear-velocity rows then angular), after forward kinematics
    /// and [`Self::compute_velocities`].
    pub fn frame_velocity_derivative(
        &self,
        data: &KinematicsData,
        frame: usize,
        out: &mut Matrix6xX<f64>,
    ) {
        out.fill(0.0);
        let body = data.fr_body[frame];
        let r = data.ref_point;
        let d = data.frame_pos[frame] - r;
        let vb = data.vel[body];
        let mut column = |c: usize, xi: &Motion, vk: &Motion| {
            let rel = Motion {
                lin: vb.lin - vk.lin,
                ang: vb.ang - vk.ang,
            };
            let dv = xi.cross(&rel);
            let dp = xi.lin + xi.ang.cross(&d);
            let dlin = dv.lin + dv.ang.cross(&d) + vb.ang.cross(&dp);
            out.fixed_view_mut::<3, 1>(0, c).copy_from(&dlin);
            out.fixed_view_mut::<3, 1>(3, c).copy_from(&dv.ang);
        };
        let zero = Motion::default();
        let rot0 = data.rot[0];
        for c in 0..3 {
            let e = rot0.column(c).into_owned();
            column(
                c,
                &Motion {
                    lin: e,
                    ang: Vector3::zeros(),
                },
                &zero,
            );
            column(
                3 + c,
                &Motion {
                    lin: Vector3::zeros(),
                    ang: e,
                },
                &zero,
            );
        }
        let mut b = body;
        while b != 0 {
            let s = joint_motion(data, b, &r);
            column(5 + b, &s, &data.vel[b]);
            b = data.parent[b];
        }
    }

    /// d(A_G v)/dq (6 × nv: linear momentum, then angular momentum about the CoM), after
    /// forward kinematics, [`Self::centroidal_momentum_matrix`] and [`Self::compute_velocities`].
    pub fn centroidal_momentum_derivative(
        &self,
        data: &mut KinematicsData,
        out: &mut Matrix6xX<f64>,
    ) {
        let nb = data.vel.len();
        for b in 0..nb {
            data.momentum[b] = data.inertia[b].apply(&data.vel[b]);
        }
        for b in (1..nb).rev() {
            let f = data.momentum[b];
            let p = &mut data.momentum[data.parent[b]];
            p.lin += f.lin;
            p.ang += f.ang;
        }
        let r = data.ref_point;
        let total = data.momentum[0];
        let mass = data.composite[0].m;
        let g_rel = data.com - r;
        let rot0 = data.rot[0];
        let mut write = |c: usize, df: &Force, ag: &Matrix6xX<f64>| {
            let dg: Vector3<f64> = ag.fixed_view::<3, 1>(0, c) / mass;
            let dang = df.ang - dg.cross(&total.lin) - g_rel.cross(&df.lin);
            out.fixed_view_mut::<3, 1>(0, c).copy_from(&df.lin);
            out.fixed_view_mut::<3, 1>(3, c).copy_from(&dang);
        };
        for c in 0..3 {
            let e = rot0.column(c).into_owned();
            write(
                c,
                &Motion {
                    lin: e,
                    ang: Vector3::zeros(),
                }
                .cross_force(&total),
                &data.ag,
            );
            write(
                3 + c,
                &Motion {
                    lin: Vector3::zeros(),
                    ang: e,
                }
                .cross_force(&total),
                &data.ag,
            );
        }
        for b in 1..nb {
            let s = joint_motion(data, b, &r);
            let a = s.cross_force(&data.momentum[b]);
            let w = data.composite[b].apply(&s.cross(&data.vel[b]));
            write(
                5 + b,
                &Force {
                    lin: a.lin - w.lin,
                    ang: a.ang - w.ang,
                },
                &data.ag,
            );
        }
    }

    /// d(CoM)/dq (3 × nv), after [`Self::centroidal_momentum_matrix`].
    pub fn com_jacobian(&self, data: &KinematicsData, out: &mut Matrix3xX<f64>) {
        let m = data.composite[0].m;
        for c in 0..data.ag.ncols() {
            for r in 0..3 {
                out[(r, c)] = data.ag[(r, c)] / m;
            }
        }
    }
}
