//! The whole-body controller: motion references → generalised accelerations, contact forces,
//! joint torques (by inverse dynamics) and joint position/velocity set-points.
//!
//! Decision variables x = [v̇ (nv), f (3 per stance contact, world axes)]. Task hierarchy (the
//! paper's table S7 ordering, solved by [`crate::hqp`]):
//! 1. floating-base equations of motion (base rows: M_b v̇ + h_b = J_c,bᵀ f + J_e,bᵀ f_e, with
//!    f_e the known external forces of [`WholeBodyController::set_external_forces`]) and stance contact
//!    constraints (J_c v̇ + J̇_c v = −k J_c v: a stance foot is brought to rest);
//! 2. joint torque limits (τ = M_j v̇ + h_j − J_c,jᵀ f within the URDF effort) and linearised
//!    friction cones (inscribed four-sided pyramid, normal force within [f_min, f_max]);
//! 3. base pose and end-effector (and swing-foot) motion tracking: PD on the references plus the
//!    reference accelerations;
//! 4. posture regularisation (joint PD towards the reference joints) and a small contact-force
//!    regularisation towards the force references.
//!
//! Joint torques come from RNEA at the optimal (q, v, v̇) minus the contact and external
//! forces' joint torques, so they are exact for the model even where a level had to compromise.

use crate::hqp::{self, HqpError, HqpSettings, Level};
use locoman_model::dynamics::DynamicsData;
use locoman_model::nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, UnitQuaternion, Vector3};
use locoman_model::{KinematicsData, RobotModel};

/// Gains and limits.
#[derive(Debug, Clone)]
pub struct WbcConfig {
    /// Controller period, for the position/velocity set-points (default 1/400 s).
    pub dt: f64,
    /// Friction coefficient assumed at contacts (default 0.6; below the plant's on purpose).
    pub friction: f64,
    /// Normal-force bounds per contact (default 5 N … 1000 N).
    pub f_min: f64,
    pub f_max: f64,
    /// Base PD gains: position, orientation (stiffness), and damping.
    pub base_kp: (f64, f64),
    pub base_kd: (f64, f64),
    /// End-effector / swing-foot PD gains (position, orientation) and damping.
    pub ee_kp: (f64, f64),
    pub ee_kd: (f64, f64),
    /// Posture PD gains.
    pub posture_kp: f64,
    pub posture_kd: f64,
    /// Weight of the contact-force regularisation relative to the posture task (default 1e-3).
    pub force_weight: f64,
    /// Fraction of the URDF effort limits the controller may use (default 1).
    pub torque_scale: f64,
    /// Stance feet: the contact constraint asks J_c v̇ + J̇_c v = −k J_c v, so a foot that lands
    /// with some velocity (or slips) is brought to rest instead of sliding on at constant
    /// velocity, as J_c v̇ + J̇_c v = 0 alone would allow (1/s, default 50).
    pub contact_velocity_gain: f64,
}

impl Default for WbcConfig {
    fn default() -> Self {
        WbcConfig {
            dt: 1.0 / 400.0,
            friction: 0.6,
            f_min: 5.0,
            f_max: 1000.0,
            base_kp: (400.0, 400.0),
            base_kd: (40.0, 40.0),
            ee_kp: (400.0, 200.0),
            ee_kd: (40.0, 28.0),
            posture_kp: 100.0,
            posture_kd: 20.0,
            force_weight: 1e-3,
            torque_scale: 1.0,
            contact_velocity_gain: 50.0,
        }
    }
}

/// A motion reference for a frame: position and optionally orientation, with velocities and
/// feed-forward accelerations (world axes).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReference {
    pub frame: usize,
    pub position: Vector3<f64>,
    pub rotation: Option<Matrix3<f64>>,
    pub linear_velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
    pub linear_acceleration: Vector3<f64>,
    pub angular_acceleration: Vector3<f64>,
}

impl FrameReference {
    /// Hold a frame still at a pose.
    pub fn hold(frame: usize, position: Vector3<f64>, rotation: Option<Matrix3<f64>>) -> Self {
        FrameReference {
            frame,
            position,
            rotation,
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            linear_acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}

/// A contact the controller may use: its frame and the surface normal (world).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    pub frame: usize,
    pub normal: Vector3<f64>,
}

/// What to track at one control step.
#[derive(Debug, Clone, PartialEq)]
pub struct WbcReference {
    /// The base link frame's reference (orientation required).
    pub base: FrameReference,
    /// End-effector and swing-foot references (level 3).
    pub frames: Vec<FrameReference>,
    /// Reference joint positions and velocities (level 4), model joint order.
    pub joints: Vec<f64>,
    pub joint_velocities: Vec<f64>,
    /// Which of the controller's contacts are in stance, and their force references.
    pub stance: Vec<bool>,
    pub forces: Vec<Vector3<f64>>,
}

/// The controller's output.
#[derive(Debug, Clone, Default)]
pub struct WbcCommand {
    pub vdot: DVector<f64>,
    /// Contact force per controller contact (zero when not in stance), world axes.
    pub forces: Vec<Vector3<f64>>,
    /// Joint torques (feed-forward).
    pub tau: Vec<f64>,
    /// Joint position and velocity set-points one period ahead.
    pub q_des: Vec<f64>,
    pub v_des: Vec<f64>,
    /// Per level: residual norm of its equality tasks and slack norm of its inequalities.
    pub residuals: Vec<f64>,
    pub slacks: Vec<f64>,
    pub qp_solves: usize,
    /// Levels whose QP stalled (kept at the levels above; see `hqp`).
    pub qp_fallbacks: usize,
}

/// Why a control step failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum WbcError {
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error(transparent)]
    Hqp(#[from] HqpError),
}

/// The controller with its model workspaces.
pub struct WholeBodyController {
    model: RobotModel,
    contacts: Vec<Contact>,
    pub config: WbcConfig,
    pub hqp: HqpSettings,
    kin: KinematicsData,
    dynd: DynamicsData,
    jac: Matrix6xX<f64>,
    base_frame: usize,
    command: WbcCommand,
    /// Known forces on the robot at frames other than its ground contacts (an object pushing
    /// back on the gripper), world axes: see [`WholeBodyController::set_external_forces`].
    external: Vec<(usize, Vector3<f64>)>,
}

fn rotation_error(target: &Matrix3<f64>, actual: &Matrix3<f64>) -> Vector3<f64> {
    // log(R_ref Rᵀ) in world axes.
    let r = target * actual.transpose();
    UnitQuaternion::from_matrix(&r).scaled_axis()
}

impl WholeBodyController {
    /// A controller for `model` with the given candidate contacts.
    pub fn new(model: &RobotModel, contacts: Vec<Contact>, config: WbcConfig) -> Self {
        let base_frame = model
            .frame_id(&model.bodies[0].link)
            .expect("the base link is a frame");
        WholeBodyController {
            kin: KinematicsData::new(model),
            dynd: DynamicsData::new(model),
            jac: Matrix6xX::zeros(model.nv()),
            model: model.clone(),
            contacts,
            config,
            hqp: HqpSettings::default(),
            base_frame,
            command: WbcCommand::default(),
            external: Vec::new(),
        }
    }

    /// Forces the robot is expected to receive at frames (an object's reaction on the end
    /// effector pushing it, from the plan), kept until replaced. They enter the base's
    /// equations of motion and the torques as known terms (τ = M v̇ + h − J_cᵀ f − J_eᵀ f_e), so
    /// the arm exerts the planned force on the object instead of meeting it as a disturbance
    /// that only its position PD resists.
    pub fn set_external_forces(&mut self, forces: &[(usize, Vector3<f64>)]) {
        self.external.clear();
        self.external.extend_from_slice(forces);
    }

    /// The base link's frame index (the frame [`WbcReference::base`] refers to).
    pub fn base_frame(&self) -> usize {
        self.base_frame
    }

    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Diagonal of the joint block of M(q) at the last step: each joint's inertia with the
    /// others held (what bounds a stable explicit drive gain).
    pub fn joint_inertias(&self) -> impl Iterator<Item = f64> + '_ {
        let m = self.dynd.mass_matrix();
        (6..self.model.nv()).map(move |k| m[(k, k)])
    }

    /// The command of the last successful [`Self::step`].
    pub fn last_command(&self) -> &WbcCommand {
        &self.command
    }

    fn check(&self, q: &[f64], v: &[f64], r: &WbcReference) -> Result<(), WbcError> {
        let m = &self.model;
        let nj = m.joints.len();
        let nc = self.contacts.len();
        for (what, got, expected) in [
            ("q", q.len(), m.nq()),
            ("v", v.len(), m.nv()),
            ("reference joints", r.joints.len(), nj),
            ("reference joint velocities", r.joint_velocities.len(), nj),
            ("stance flags", r.stance.len(), nc),
            ("force references", r.forces.len(), nc),
        ] {
            if got != expected {
                return Err(WbcError::Dimension {
                    what,
                    got,
                    expected,
                });
            }
        }
        Ok(())
    }

    /// Rows of a frame-tracking task (linear, and angular when a rotation is given) into `a`, `b`
    /// at row `row`, over the v̇ columns; returns the next row.
    #[allow(clippy::too_many_arguments)]
    fn frame_task(
        &mut self,
        r: &FrameReference,
        v: &[f64],
        kp: (f64, f64),
        kd: (f64, f64),
        a: &mut DMatrix<f64>,
        b: &mut DVector<f64>,
        row: usize,
    ) -> usize {
        let nv = self.model.nv();
        self.model.frame_jacobian(&self.kin, r.frame, &mut self.jac);
        let (bias_lin, bias_ang) = self
            .model
            .frame_acceleration_bias(&self.kin, &self.dynd, r.frame);
        let vel = &self.jac * DVector::from_column_slice(v);
        let lin_v = Vector3::new(vel[0], vel[1], vel[2]);
        let ang_v = Vector3::new(vel[3], vel[4], vel[5]);
        let p = self.kin.frame_position(r.frame);
        let acc =
            r.linear_acceleration + (r.position - p) * kp.0 + (r.linear_velocity - lin_v) * kd.0
                - bias_lin;
        a.view_mut((row, 0), (3, nv))
            .copy_from(&self.jac.fixed_rows::<3>(0));
        b.rows_mut(row, 3).copy_from(&acc);
        let mut next = row + 3;
        if let Some(rot) = &r.rotation {
            let e = rotation_error(rot, self.kin.frame_rotation(r.frame));
            let acc =
                r.angular_acceleration + e * kp.1 + (r.angular_velocity - ang_v) * kd.1 - bias_ang;
            a.view_mut((next, 0), (3, nv))
                .copy_from(&self.jac.fixed_rows::<3>(3));
            b.rows_mut(next, 3).copy_from(&acc);
            next += 3;
        }
        next
    }

    /// One control step at state (q, v).
    pub fn step(
        &mut self,
        q: &[f64],
        v: &[f64],
        reference: &WbcReference,
    ) -> Result<&WbcCommand, WbcError> {
        self.check(q, v, reference)?;
        let cfg = self.config.clone();
        let nv = self.model.nv();
        let nj = self.model.joints.len();
        self.model.forward_kinematics(&mut self.kin, q);
        self.model.mass_matrix(&self.kin, &mut self.dynd);
        let mass = self.dynd.mass_matrix().clone();
        let h = self
            .model
            .nonlinear_effects(&self.kin, &mut self.dynd, v)
            .clone();
        self.model
            .compute_acceleration_bias(&self.kin, &mut self.dynd, v);

        let stance: Vec<usize> = (0..self.contacts.len())
            .filter(|&i| reference.stance[i])
            .collect();
        let ns = stance.len();
        let n = nv + 3 * ns;
        // Contact Jacobians (linear rows) and biases.
        let mut jc = DMatrix::zeros(3 * ns, nv);
        let mut jc_bias = DVector::zeros(3 * ns);
        let vv = DVector::from_column_slice(v);
        for (k, &ci) in stance.iter().enumerate() {
            let frame = self.contacts[ci].frame;
            self.model.frame_jacobian(&self.kin, frame, &mut self.jac);
            jc.view_mut((3 * k, 0), (3, nv))
                .copy_from(&self.jac.fixed_rows::<3>(0));
            let (bl, _) = self
                .model
                .frame_acceleration_bias(&self.kin, &self.dynd, frame);
            let foot_v = self.jac.fixed_rows::<3>(0) * &vv;
            jc_bias
                .rows_mut(3 * k, 3)
                .copy_from(&(bl + foot_v * cfg.contact_velocity_gain));
        }

        // Generalised force of the known external forces, J_eᵀ f_e.
        let mut tau_ext = DVector::zeros(nv);
        for &(frame, f) in &self.external {
            self.model.frame_jacobian(&self.kin, frame, &mut self.jac);
            tau_ext += self.jac.fixed_rows::<3>(0).transpose() * f;
        }

        // Level 1: base equations of motion and contact constraints.
        let mut l1 = Level::new("dynamics and contacts", n);
        l1.a = DMatrix::zeros(6 + 3 * ns, n);
        l1.b = DVector::zeros(6 + 3 * ns);
        l1.a.view_mut((0, 0), (6, nv)).copy_from(&mass.rows(0, 6));
        if ns > 0 {
            l1.a.view_mut((0, nv), (6, 3 * ns))
                .copy_from(&(-jc.columns(0, 6).transpose()));
            l1.a.view_mut((6, 0), (3 * ns, nv)).copy_from(&jc);
            l1.b.rows_mut(6, 3 * ns).copy_from(&(-&jc_bias));
        }
        l1.b.rows_mut(0, 6)
            .copy_from(&(tau_ext.rows(0, 6) - h.rows(0, 6)));

        // Level 2: torque limits and friction pyramids.
        let mut l2 = Level::new("torque limits and friction", n);
        let n_ineq = 2 * nj + 6 * ns;
        l2.c = DMatrix::zeros(n_ineq, n);
        l2.d = DVector::zeros(n_ineq);
        {
            let mut tau_map = DMatrix::zeros(nj, n);
            tau_map
                .view_mut((0, 0), (nj, nv))
                .copy_from(&mass.rows(6, nj));
            if ns > 0 {
                tau_map
                    .view_mut((0, nv), (nj, 3 * ns))
                    .copy_from(&(-jc.columns(6, nj).transpose()));
            }
            for k in 0..nj {
                let lim = self.model.joints[k].limits.effort * cfg.torque_scale;
                let lim = if lim > 0.0 { lim } else { f64::INFINITY };
                let row = tau_map.row(k);
                l2.c.row_mut(2 * k).copy_from(&row);
                let bias = h[6 + k] - tau_ext[6 + k];
                l2.d[2 * k] = lim - bias;
                l2.c.row_mut(2 * k + 1).copy_from(&(-row));
                l2.d[2 * k + 1] = lim + bias;
            }
            let mu = cfg.friction / std::f64::consts::SQRT_2;
            for (k, &ci) in stance.iter().enumerate() {
                let nrm = self.contacts[ci].normal.normalize();
                let t1 = nrm
                    .cross(&Vector3::x())
                    .try_normalize(1e-6)
                    .unwrap_or_else(|| nrm.cross(&Vector3::y()).normalize());
                let t2 = nrm.cross(&t1);
                let col = nv + 3 * k;
                let base = 2 * nj + 6 * k;
                let mut put = |i: usize, dir: Vector3<f64>, d: f64| {
                    for j in 0..3 {
                        l2.c[(base + i, col + j)] = dir[j];
                    }
                    l2.d[base + i] = d;
                };
                put(0, t1 - nrm * mu, 0.0);
                put(1, -t1 - nrm * mu, 0.0);
                put(2, t2 - nrm * mu, 0.0);
                put(3, -t2 - nrm * mu, 0.0);
                put(4, -nrm, -cfg.f_min);
                put(5, nrm, cfg.f_max);
            }
        }

        // Level 3: base and frame tracking.
        let rows3 = 6 + reference
            .frames
            .iter()
            .map(|f| if f.rotation.is_some() { 6 } else { 3 })
            .sum::<usize>();
        let mut a3 = DMatrix::zeros(rows3, nv);
        let mut b3 = DVector::zeros(rows3);
        let mut base_ref = reference.base.clone();
        base_ref.frame = self.base_frame;
        if base_ref.rotation.is_none() {
            base_ref.rotation = Some(*self.kin.frame_rotation(self.base_frame));
        }
        let mut row = self.frame_task(&base_ref, v, cfg.base_kp, cfg.base_kd, &mut a3, &mut b3, 0);
        for f in &reference.frames {
            row = self.frame_task(f, v, cfg.ee_kp, cfg.ee_kd, &mut a3, &mut b3, row);
        }
        let mut l3 = Level::new("base and end-effector tracking", n);
        l3.a = DMatrix::zeros(rows3, n);
        l3.a.view_mut((0, 0), (rows3, nv)).copy_from(&a3);
        l3.b = b3;

        // Level 4: posture and force regularisation.
        let mut l4 = Level::new("posture", n);
        l4.a = DMatrix::zeros(nj + 3 * ns, n);
        l4.b = DVector::zeros(nj + 3 * ns);
        for k in 0..nj {
            l4.a[(k, 6 + k)] = 1.0;
            l4.b[k] = cfg.posture_kp * (reference.joints[k] - q[7 + k])
                + cfg.posture_kd * (reference.joint_velocities[k] - v[6 + k]);
        }
        for (k, &ci) in stance.iter().enumerate() {
            for j in 0..3 {
                l4.a[(nj + 3 * k + j, nv + 3 * k + j)] = cfg.force_weight;
                l4.b[nj + 3 * k + j] = cfg.force_weight * reference.forces[ci][j];
            }
        }

        let sol = hqp::solve(&[l1, l2, l3, l4], n, &self.hqp)?;
        let vdot = sol.x.rows(0, nv).into_owned();
        let fvec = sol.x.rows(nv, 3 * ns).into_owned();
        let tau_full = self
            .model
            .inverse_dynamics(&self.kin, &mut self.dynd, v, vdot.as_slice())
            .clone();
        let contact_tau = if ns > 0 {
            jc.columns(6, nj).transpose() * &fvec
        } else {
            DVector::zeros(nj)
        };
        let dt = cfg.dt;
        let cmd = &mut self.command;
        cmd.tau = (0..nj)
            .map(|k| tau_full[6 + k] - contact_tau[k] - tau_ext[6 + k])
            .collect();
        cmd.q_des = (0..nj)
            .map(|k| q[7 + k] + v[6 + k] * dt + 0.5 * vdot[6 + k] * dt * dt)
            .collect();
        cmd.v_des = (0..nj).map(|k| v[6 + k] + vdot[6 + k] * dt).collect();
        cmd.forces = vec![Vector3::zeros(); self.contacts.len()];
        for (k, &ci) in stance.iter().enumerate() {
            cmd.forces[ci] = Vector3::new(fvec[3 * k], fvec[3 * k + 1], fvec[3 * k + 2]);
        }
        cmd.vdot = vdot;
        cmd.residuals = sol.residuals;
        cmd.slacks = sol.slacks;
        cmd.qp_solves = sol.qp_solves;
        cmd.qp_fallbacks = sol.fallbacks;
        Ok(&self.command)
    }
}
