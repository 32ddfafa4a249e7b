//! Rigid-body dynamics of the floating-base tree: the joint-space mass matrix by the composite
//! rigid-body algorithm (CRBA), inverse dynamics by the recursive Newton–Euler algorithm (RNEA),
//! and the acceleration bias `J̇ v` of frames.
//!
//! Equations of motion (Pinocchio conventions): `M(q) v̇ + h(q, v) = τ + Σ J_cᵀ f`, with `v` and
//! `v̇` in the layout of [`crate::kinematics`] (base linear and angular velocity in the base frame,
//! then joints) and `τ` = [base wrench in the base frame (force, moment about the base origin),
//! joint efforts]. For a floating base the first six entries of τ are zero in reality; inverse
//! dynamics reports them so callers can check them or solve for contact forces.
//!
//! Method: everything is computed in world axes about one fixed point `r` — the base origin at
//! the current instant, as in [`crate::kinematics`] — so no per-body coordinate transforms are
//! needed: the motion subspace of joint `i` is the world-frame twist `S_i` of
//! [`crate::kinematics::joint_motion`], its time derivative is `V_i ×m S_i`, and spatial
//! inertias are summed directly. Invariants: [`DynamicsData`] is allocated once per model; no
//! function here allocates; each reads the poses of the last
//! [`RobotModel::forward_kinematics`] on the [`KinematicsData`] it is given.

use crate::kinematics::{KinematicsData, joint_motion};
use crate::robot::RobotModel;
use crate::spatial::{Force, Inertia, Motion, parallel_axis};
use nalgebra::{DMatrix, DVector, Vector3};

/// Standard gravity, Pinocchio's default `(0, 0, −9.81)`.
pub const STANDARD_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// The workspace and results of the dynamics algorithms for one model.
#[derive(Debug, Clone)]
pub struct DynamicsData {
    /// Gravity in world axes; [`STANDARD_GRAVITY`] unless changed.
    pub gravity: Vector3<f64>,
    pub(crate) inertia: Vec<Inertia>,
    pub(crate) composite: Vec<Inertia>,
    pub(crate) vel: Vec<Motion>,
    pub(crate) acc: Vec<Motion>,
    pub(crate) force: Vec<Force>,
    /// Spatial acceleration of each body from the last bias pass (a = 0, no gravity).
    pub(crate) bias_acc: Vec<Motion>,
    pub(crate) bias_vel: Vec<Motion>,
    pub(crate) ref_point: Vector3<f64>,
    mass_matrix: DMatrix<f64>,
    tau: DVector<f64>,
}

impl DynamicsData {
    /// Allocates the workspace for `model` once.
    pub fn new(model: &RobotModel) -> Self {
        let nb = model.bodies.len();
        let nv = model.nv();
        DynamicsData {
            gravity: STANDARD_GRAVITY,
            inertia: vec![Inertia::default(); nb],
            composite: vec![Inertia::default(); nb],
            vel: vec![Motion::default(); nb],
            acc: vec![Motion::default(); nb],
            force: vec![Force::default(); nb],
            bias_acc: vec![Motion::default(); nb],
            bias_vel: vec![Motion::default(); nb],
            ref_point: Vector3::zeros(),
            mass_matrix: DMatrix::zeros(nv, nv),
            tau: DVector::zeros(nv),
        }
    }

    /// The joint-space mass matrix M(q), nv × nv, symmetric (after [`RobotModel::mass_matrix`]).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// The generalised forces of the last [`RobotModel::inverse_dynamics`],
    /// [`RobotModel::nonlinear_effects`] or [`RobotModel::gravity_forces`].
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }
}

#[inline]
fn dot(f: &Force, m: &Motion) -> f64 {
    f.lin.dot(&m.lin) + f.ang.dot(&m.ang)
}

impl RobotModel {
    /// World-frame spatial inertias of every body about the base origin (after FK).
    fn body_inertias(&self, kin: &KinematicsData, dynd: &mut DynamicsData) {
        assert_eq!(
            dynd.inertia.len(),
            self.bodies.len(),
            "dynamics workspace made for another model"
        );
        let r = kin.pos[0];
        dynd.ref_point = r;
        for (b, body) in self.bodies.iter().enumerate() {
            let rot = &kin.rot[b];
            let d = kin.pos[b] + rot * body.com - r;
            let m = body.mass;
            dynd.inertia[b] = Inertia {
                m,
                h: d * m,
                i: rot * body.inertia * rot.transpose() + parallel_axis(&d) * m,
            };
        }
    }

    /// The mass matrix M(q) by the composite rigid-body algorithm, after forward kinematics;
    /// read it with [`DynamicsData::mass_matrix`].
    pub fn mass_matrix(&self, kin: &KinematicsData, dynd: &mut DynamicsData) {
        self.body_inertias(kin, dynd);
        let nb = self.bodies.len();
        dynd.composite.copy_from_slice(&dynd.inertia);
        for b in (1..nb).rev() {
            let c = dynd.composite[b];
            dynd.composite[kin.parent[b]].add(&c);
        }
        let r = dynd.ref_point;
        let rot0 = kin.rot[0];
        let m = &mut dynd.mass_matrix;
        m.fill(0.0);
        // Base block: the composite inertia of the whole robot seen through the base subspace.
        let total = dynd.composite[0];
        for c in 0..6 {
            let e = rot0.column(c % 3).into_owned();
            let s = if c < 3 {
                Motion {
                    lin: e,
                    ang: Vector3::zeros(),
                }
            } else {
                Motion {
                    lin: Vector3::zeros(),
                    ang: e,
                }
            };
            let f = total.apply(&s);
            write_base_rows(m, c, &rot0.transpose(), &f);
        }
        for b in 1..nb {
            let col = 5 + b;
            let s = joint_motion(kin, b, &r);
            let f = dynd.composite[b].apply(&s);
            let mut a = b;
            while a != 0 {
                let sa = joint_motion(kin, a, &r);
                let x = dot(&f, &sa);
                m[(5 + a, col)] = x;
                m[(col, 5 + a)] = x;
                a = kin.parent[a];
            }
            write_base_rows(m, col, &rot0.transpose(), &f);
            for k in 0..6 {
                m[(col, k)] = m[(k, col)];
            }
        }
    }

    /// Forward pass of RNEA: body velocities and accelerations (world axes, about the base
    /// origin) for `v`, `a`, with `gravity` entering as an upward acceleration of the base.
    fn rnea_forward(
        &self,
        kin: &KinematicsData,
        dynd: &mut DynamicsData,
        v: &[f64],
        a: Option<&[f64]>,
        gravity: &Vector3<f64>,
    ) {
        let r = dynd.ref_point;
        let rot0 = kin.rot[0];
        dynd.vel[0] = base_motion(&rot0, v);
        let mut a0 = a.map_or(Motion::default(), |a| base_motion(&rot0, a));
        a0.lin -= gravity;
        dynd.acc[0] = a0;
        for b in 1..self.bodies.len() {
            let p = kin.parent[b];
            let s = joint_motion(kin, b, &r);
            let qd = v[5 + b];
            let qdd = a.map_or(0.0, |a| a[5 + b]);
            let vp = dynd.vel[p];
            let vb = Motion {
                lin: vp.lin + s.lin * qd,
                ang: vp.ang + s.ang * qd,
            };
            let sd = vb.cross(&s);
            let ap = dynd.acc[p];
            dynd.vel[b] = vb;
            dynd.acc[b] = Motion {
                lin: ap.lin + s.lin * qdd + sd.lin * qd,
                ang: ap.ang + s.ang * qdd + sd.ang * qd,
            };
        }
    }

    /// Backward pass of RNEA: body forces, summed to the root, projected on each joint.
    fn rnea_backward(&self, kin: &KinematicsData, dynd: &mut DynamicsData) {
        let nb = self.bodies.len();
        for b in 0..nb {
            let i = &dynd.inertia[b];
            let vb = &dynd.vel[b];
            let mom = i.apply(vb);
            let ia = i.apply(&dynd.acc[b]);
            let gyro = vb.cross_force(&mom);
            dynd.force[b] = Force {
                lin: ia.lin + gyro.lin,
                ang: ia.ang + gyro.ang,
            };
        }
        let r = dynd.ref_point;
        for b in (1..nb).rev() {
            let f = dynd.force[b];
            dynd.tau[5 + b] = dot(&f, &joint_motion(kin, b, &r));
            let p = &mut dynd.force[kin.parent[b]];
            p.lin += f.lin;
            p.ang += f.ang;
        }
        let rt = kin.rot[0].transpose();
        let f0 = dynd.force[0];
        dynd.tau.fixed_rows_mut::<3>(0).copy_from(&(rt * f0.lin));
        dynd.tau.fixed_rows_mut::<3>(3).copy_from(&(rt * f0.ang));
    }

    fn check_dims(&self, v: &[f64], a: Option<&[f64]>) {
        assert_eq!(v.len(), self.nv(), "velocity length must be nv");
        if let Some(a) = a {
            assert_eq!(a.len(), self.nv(), "acceleration length must be nv");
        }
    }

    /// Inverse dynamics τ = M(q) a + h(q, v) by RNEA, after forward kinematics on `q`; read the
    /// result with [`DynamicsData::tau`] (also returned).
    pub fn inverse_dynamics<'d>(
        &self,
        kin: &KinematicsData,
        dynd: &'d mut DynamicsData,
        v: &[f64],
        a: &[f64],
    ) -> &'d DVector<f64> {
        self.check_dims(v, Some(a));
        self.body_inertias(kin, dynd);
        let g = dynd.gravity;
        self.rnea_forward(kin, dynd, v, Some(a), &g);
        self.rnea_backward(kin, dynd);
        &dynd.tau
    }

    /// Nonlinear effects h(q, v) = C(q, v) v + g(q) (RNEA with zero acceleration).
    pub fn nonlinear_effects<'d>(
        &self,
        kin: &KinematicsData,
        dynd: &'d mut DynamicsData,
        v: &[f64],
    ) -> &'d DVector<f64> {
        self.check_dims(v, None);
        self.body_inertias(kin, dynd);
        let g = dynd.gravity;
        self.rnea_forward(kin, dynd, v, None, &g);
        self.rnea_backward(kin, dynd);
        &dynd.tau
    }

    /// Generalised gravity g(q) (RNEA with zero velocity and acceleration).
    pub fn gravity_forces<'d>(
        &self,
        kin: &KinematicsData,
        dynd: &'d mut DynamicsData,
    ) -> &'d DVector<f64> {
        self.body_inertias(kin, dynd);
        let g = dynd.gravity;
        for b in 0..self.bodies.len() {
            dynd.vel[b] = Motion::default();
        }
        // Zero velocity: the forward pass reduces to the constant upward acceleration.
        let up = Motion {
            lin: -g,
            ang: Vector3::zeros(),
        };
        for b in 0..self.bodies.len() {
            dynd.acc[b] = up;
        }
        self.rnea_backward(kin, dynd);
        &dynd.tau
    }

    /// Velocity-dependent accelerations of every body for `v` with `v̇ = 0` and no gravity —
    /// what [`Self::frame_acceleration_bias`] reads. After forward kinematics on `q`.
    pub fn compute_acceleration_bias(
        &self,
        kin: &KinematicsData,
        dynd: &mut DynamicsData,
        v: &[f64],
    ) {
        self.check_dims(v, None);
        dynd.ref_point = kin.pos[0];
        self.rnea_forward(kin, dynd, v, None, &Vector3::zeros());
        dynd.bias_acc.copy_from_slice(&dynd.acc);
        dynd.bias_vel.copy_from_slice(&dynd.vel);
    }

    /// `J̇ v` of a frame (LOCAL_WORLD_ALIGNED): the classical linear acceleration of its origin and
    /// its angular acceleration when `v̇ = 0`, after [`Self::compute_acceleration_bias`]. The
    /// contact constraint `J v̇ + J̇ v = 0` uses the linear part.
    pub fn frame_acceleration_bias(
        &self,
        kin: &KinematicsData,
        dynd: &DynamicsData,
        frame: usize,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let b = kin.fr_body[frame];
        let d = kin.frame_pos[frame] - dynd.ref_point;
        let vb = dynd.bias_vel[b];
        let ab = dynd.bias_acc[b];
        let vp = vb.lin + vb.ang.cross(&d);
        (ab.lin + ab.ang.cross(&d) + vb.ang.cross(&vp), ab.ang)
    }
}

/// A base velocity or acceleration (base frame, first six entries of `x`) in world axes.
#[inline]
fn base_motion(rot0: &nalgebra::Matrix3<f64>, x: &[f64]) -> Motion {
    Motion {
        lin: rot0 * Vector3::new(x[0], x[1], x[2]),
        ang: rot0 * Vector3::new(x[3], x[4], x[5]),
    }
}

/// The base rows of column `col`: the subtree wrench `f` (world, about the base origin) in the
/// base frame.
#[inline]
fn write_base_rows(m: &mut DMatrix<f64>, col: usize, rt: &nalgebra::Matrix3<f64>, f: &Force) {
    let lin = rt * f.lin;
    let ang = rt * f.ang;
    for k in 0..3 {
        m[(k, col)] = lin[k];
        m[(3 + k, col)] = ang[k];
    }
}
