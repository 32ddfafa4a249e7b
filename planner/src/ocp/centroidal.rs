//! The robot's full centroidal dynamics with first-order kinematics, and its Jacobians.
//!
//! `ẋ = f(x, u)` with (see [`Layout`] for `x`, `u`):
//! - `d h̄_lin/dt = g + (1/m) Σ f_i`
//! - `d h̄_ang/dt = (1/m) Σ ((p_i(q) − c(q)) × f_i + τ_i)`
//! - `q̇_b = v_b = A_b(q)⁻¹ (m h̄ − A_j(q) v_j)`, `q̇_j = v_j`
//!
//! where `A_G = [A_b | A_j]` is the centroidal momentum matrix of the *full* multibody model
//! (locoman-model), its base columns mapped to the Euler-rate coordinates `q̇_b = (ṗ, ė)`:
//! `A_b = A_G[:, 0..6] · blkdiag(Rᵀ, E_B)`. Nothing is frozen: inertia and `A_j` follow `q_j`.
//!
//! Jacobians are analytic (chain rule over the model's `d(A_G v)/dq` and `d(J v)/dq`):
//! differentiating `A_G(q) T(q) q̇ = m h̄` at fixed `h̄`, `v_j` gives
//! `∂v_b/∂q = −A_b⁻¹ ∂(A_G T q̇)/∂q|_q̇`, with `T = blkdiag(Rᵀ, E_B, I)` the map from coordinate
//! rates to the model's velocity and `∂(Rᵀ a)/∂e = [Rᵀa]× E_B`. Tests check every block against
//! central finite differences.
//!
//! The same evaluation also yields what the contact terms need: end-effector positions, world
//! velocities and their Jacobians with respect to `x` and `u` (velocity `J_i T q̇(x, u)`).
//!
//! With an object ([`CentroidalModel::with_object`]) the state also carries `(q_o, v_o)`:
//! `q̇_o = v_o`, `v̇_o = M_o⁻¹ (τ_passive(q_o, v_o) + Σ_(e,c) J_c(q_o)ᵀ w_{o,e})`, summed over the
//! mode's active object contacts ([`ObjectLoad`], given per evaluation), with the range limits
//! as rigid stops ([`super::stop`]: only the value of `v̇_o` is held, its derivatives are the
//! free object's). `u` holds the wrench acting *on the robot* at `p_e`; the object receives the
//! reaction at the same point, `−(f, τ)`, transported to the affordance origin `a_c(q_o)`:
//! `w_{o,e} = −(f, τ + (p_e − a_c) × f)`. The robot's centroidal rows are therefore unchanged:
//! the reaction on the robot is the input wrench itself.
//!
//! Invariant: after [`CentroidalModel::evaluate`] every field of [`NodeEval`] refers to the
//! evaluated `(x, u)`; derivative fields are valid only when derivatives were requested.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Matrix6xX, Vector3, Vector6};

use locoman_model::object::{AppliedWrench, ObjectModel};
use locoman_model::{KinematicsData, RobotModel};

use super::OcpError;
use super::euler;
use super::layout::{ContactKind, Layout};
use super::stop;

/// Standard gravity used by the model, m/s².
pub const GRAVITY: f64 = 9.81;

/// An end effector: a named model frame and the contact it can make.
#[derive(Clone, Debug, PartialEq)]
pub struct EndEffector {
    /// Frame name in the robot model.
    pub name: String,
    /// Frame index in the robot model.
    pub frame: usize,
    /// Point (foot) or wrench (gripper) contact.
    pub kind: ContactKind,
}

/// The robot's centroidal model, built once per robot and end-effector list.
#[derive(Clone, Debug)]
pub struct CentroidalModel {
    robot: RobotModel,
    ees: Vec<EndEffector>,
    layout: Layout,
    mass: f64,
    gravity: Vector3<f64>,
    object: Option<ObjectModel>,
}

/// An active object contact of a mode (compiler data: `locoman_compiler::ocp::ObjectLoad`).
pub use locoman_compiler::ocp::ObjectLoad;

/// Scratch space of one evaluation (the model's kinematics workspace and temporaries).
#[derive(Clone, Debug)]
pub struct ModelWorkspace {
    data: KinematicsData,
    q: Vec<f64>,
    v: Vec<f64>,
    jac: Matrix6xX<f64>,
    djv: Matrix6xX<f64>,
    dagv: Matrix6xX<f64>,
}

/// Values (and optionally Jacobians) of the model at one `(x, u)`.
#[derive(Clone, Debug)]
pub struct NodeEval {
    /// `f(x, u)`.
    pub f: DVector<f64>,
    /// `∂f/∂x` (`nx × nx`).
    pub fx: DMatrix<f64>,
    /// `∂f/∂u` (`nx × nu`).
    pub fu: DMatrix<f64>,
    /// Centre of mass, world.
    pub com: Vector3<f64>,
    /// Base coordinate rates `(ṗ, ė)`.
    pub base_rate: Vector6<f64>,
    /// End-effector positions, world.
    pub ee_pos: Vec<Vector3<f64>>,
    /// End-effector rotations, world.
    pub ee_rot: Vec<Matrix3<f64>>,
    /// End-effector world velocities: linear (3) then, for wrench contacts, angular (3).
    pub ee_vel: Vec<DVector<f64>>,
    /// `∂p_i/∂x` (`3 × nx`).
    pub ee_pos_x: Vec<DMatrix<f64>>,
    /// `∂θ_i/∂x` (`3 × nx`): the world angular Jacobian of the frame in coordinate rates
    /// (`δθ` the world-axes rotation increment, `δR = [δθ]× R`).
    pub ee_rot_x: Vec<DMatrix<f64>>,
    /// `∂v_i/∂x` (`3|6 × nx`).
    pub ee_vel_x: Vec<DMatrix<f64>>,
    /// `∂v_i/∂u` (`3|6 × nu`).
    pub ee_vel_u: Vec<DMatrix<f64>>,
}

/// Which parts of [`NodeEval`] to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivatives {
    /// Values only (`f`, positions, velocities).
    None,
    /// Values, `∂f/∂(x, u)` and the end-effector Jacobians.
    First,
}

impl CentroidalModel {
    /// Build the model for `robot` with end effectors `(frame name, contact kind)` in input order.
    pub fn new(robot: RobotModel, end_effectors: &[(&str, ContactKind)]) -> Result<Self, OcpError> {
        let mut ees = Vec::with_capacity(end_effectors.len());
        for (name, kind) in end_effectors {
            let frame = robot.frame_id(name).ok_or_else(|| OcpError::UnknownFrame {
                name: name.to_string(),
            })?;
            if ees.iter().any(|e: &EndEffector| e.name == *name) {
                return Err(OcpError::Structure(format!(
                    "end effector `{name}` is listed twice"
                )));
            }
            ees.push(EndEffector {
                name: name.to_string(),
                frame,
                kind: *kind,
            });
        }
        let mass = robot.mass();
        if !(mass.is_finite() && mass > 0.0) {
            return Err(OcpError::Structure(format!(
                "robot `{}` has total mass {mass}",
                robot.name
            )));
        }
        let layout = Layout::new(robot.joints.len(), ees.iter().map(|e| e.kind).collect());
        Ok(CentroidalModel {
            robot,
            ees,
            layout,
            mass,
            gravity: Vector3::new(0.0, 0.0, -GRAVITY),
            object: None,
        })
    }

    /// The same robot with a manipulated object: the state gains `(q_o, v_o)`.
    pub fn with_object(mut self, object: ObjectModel) -> Self {
        self.layout =
            Layout::with_object(self.layout.nj, self.layout.contacts.clone(), object.nq());
        self.object = Some(object);
        self
    }

    /// The object model, if any.
    pub fn object(&self) -> Option<&ObjectModel> {
        self.object.as_ref()
    }

    /// Object coordinates `q_o` of state `x` (empty without an object).
    pub fn object_coordinates(&self, x: &[f64]) -> DVector<f64> {
        let l = &self.layout;
        DVector::from_column_slice(&x[l.object_q()..l.object_q() + l.no])
    }

    /// Object velocities `v_o` of state `x` (empty without an object).
    pub fn object_velocities(&self, x: &[f64]) -> DVector<f64> {
        let l = &self.layout;
        DVector::from_column_slice(&x[l.object_v()..l.object_v() + l.no])
    }

    /// Check the loads of a mode against the model (end effector and affordance exist, no
    /// object contact without an object).
    pub fn check_loads(&self, loads: &[ObjectLoad]) -> Result<(), OcpError> {
        for l in loads {
            let Some(obj) = &self.object else {
                return Err(OcpError::Structure(
                    "an object contact is planned but the model has no object".into(),
                ));
            };
            if l.ee >= self.ees.len() || l.affordance >= obj.affordances().len() {
                return Err(OcpError::Structure(format!(
                    "object contact (end effector {}, affordance {}) is out of range",
                    l.ee, l.affordance
                )));
            }
        }
        Ok(())
    }

    /// The underlying multibody model.
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// The end effectors in input order.
    pub fn end_effectors(&self) -> &[EndEffector] {
        &self.ees
    }

    /// Index of an end effector by frame name.
    pub fn end_effector(&self, name: &str) -> Option<usize> {
        self.ees.iter().position(|e| e.name == name)
    }

    /// The state/input layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Total mass.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Gravity vector, world.
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// A workspace for [`Self::evaluate`].
    pub fn workspace(&self) -> ModelWorkspace {
        let nv = self.robot.nv();
        ModelWorkspace {
            data: KinematicsData::new(&self.robot),
            q: self.robot.neutral(),
            v: vec![0.0; nv],
            jac: Matrix6xX::zeros(nv),
            djv: Matrix6xX::zeros(nv),
            dagv: Matrix6xX::zeros(nv),
        }
    }

    /// An output buffer for [`Self::evaluate`].
    pub fn node_eval(&self) -> NodeEval {
        let (nx, nu) = (self.layout.nx(), self.layout.nu());
        let rows = |e: &EndEffector| if e.kind == ContactKind::Wrench { 6 } else { 3 };
        NodeEval {
            f: DVector::zeros(nx),
            fx: DMatrix::zeros(nx, nx),
            fu: DMatrix::zeros(nx, nu),
            com: Vector3::zeros(),
            base_rate: Vector6::zeros(),
            ee_pos: vec![Vector3::zeros(); self.ees.len()],
            ee_rot: vec![Matrix3::identity(); self.ees.len()],
            ee_vel: self.ees.iter().map(|e| DVector::zeros(rows(e))).collect(),
            ee_pos_x: self.ees.iter().map(|_| DMatrix::zeros(3, nx)).collect(),
            ee_rot_x: self.ees.iter().map(|_| DMatrix::zeros(3, nx)).collect(),
            ee_vel_x: self
                .ees
                .iter()
                .map(|e| DMatrix::zeros(rows(e), nx))
                .collect(),
            ee_vel_u: self
                .ees
                .iter()
                .map(|e| DMatrix::zeros(rows(e), nu))
                .collect(),
        }
    }

    /// The model configuration `(p, quaternion xyzw, q_j)` of state `x`.
    pub fn configuration(&self, x: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.robot.nq()];
        self.write_configuration(x, &mut q);
        q
    }

    fn write_configuration(&self, x: &[f64], q: &mut [f64]) {
        let e = Vector3::new(
            x[Layout::BASE_EULER],
            x[Layout::BASE_EULER + 1],
            x[Layout::BASE_EULER + 2],
        );
        let quat = euler::quaternion(&e);
        q[..3].copy_from_slice(&x[Layout::BASE_POS..Layout::BASE_POS + 3]);
        q[3] = quat.i;
        q[4] = quat.j;
        q[5] = quat.k;
        q[6] = quat.w;
        q[7..].copy_from_slice(&x[Layout::JOINTS..Layout::JOINTS + self.layout.nj]);
    }

    /// A state at rest: zero momentum, base position `p`, Euler angles `e`, joints `q_j`.
    pub fn state_at_rest(
        &self,
        p: Vector3<f64>,
        e: Vector3<f64>,
        q_j: &[f64],
    ) -> Result<DVector<f64>, OcpError> {
        if q_j.len() != self.layout.nj {
            return Err(OcpError::Dimension {
                what: "joint positions",
                expected: self.layout.nj,
                found: q_j.len(),
            });
        }
        let mut x = DVector::zeros(self.layout.nx());
        x.fixed_rows_mut::<3>(Layout::BASE_POS).copy_from(&p);
        x.fixed_rows_mut::<3>(Layout::BASE_EULER).copy_from(&e);
        x.rows_mut(Layout::JOINTS, self.layout.nj)
            .copy_from_slice(q_j);
        Ok(x)
    }

    /// Centre of mass of state `x` (a separate evaluation path from [`Self::evaluate`]).
    pub fn com(&self, ws: &mut ModelWorkspace, x: &[f64]) -> Vector3<f64> {
        self.write_configuration(x, &mut ws.q);
        self.robot.forward_kinematics(&mut ws.data, &ws.q);
        self.robot.centroidal_momentum_matrix(&mut ws.data);
        *ws.data.com()
    }

    /// End-effector positions of state `x` and, if `jac` is given, `∂p_i/∂x` (3 × nx each):
    /// forward kinematics and frame Jacobians only, for terms evaluated at a node's successor.
    pub fn end_effector_positions(
        &self,
        ws: &mut ModelWorkspace,
        x: &[f64],
        pos: &mut [Vector3<f64>],
        jac: Option<&mut [DMatrix<f64>]>,
    ) {
        self.write_configuration(x, &mut ws.q);
        self.robot.forward_kinematics(&mut ws.data, &ws.q);
        for (i, ee) in self.ees.iter().enumerate() {
            pos[i] = *ws.data.frame_position(ee.frame);
        }
        let Some(jac) = jac else { return };
        let map = self.base_velocity_map(x);
        for (i, ee) in self.ees.iter().enumerate() {
            self.robot.frame_jacobian(&ws.data, ee.frame, &mut ws.jac);
            self.jacobian_in_state(&ws.jac, 3, &map, &mut jac[i]);
        }
    }

    /// The maps from the state's base rates to the model's base twist (in the base frame): the
    /// linear part is `Rᵀ ṗ`, the angular part `Rᵀ E(e) ė` for ZYX Euler angles `e`. Returns
    /// `(R, Rᵀ E(e))`.
    fn base_velocity_map(&self, x: &[f64]) -> (nalgebra::Matrix3<f64>, nalgebra::Matrix3<f64>) {
        let e = Vector3::new(
            x[Layout::BASE_EULER],
            x[Layout::BASE_EULER + 1],
            x[Layout::BASE_EULER + 2],
        );
        let rot = euler::rotation(&e);
        let eb = rot.transpose() * euler::rate_to_world(&e);
        (rot, eb)
    }

    /// The first `rows` rows of a model Jacobian (columns: base twist in the base frame, then
    /// joints) written per unit rate of the state's configuration coordinates (base position,
    /// Euler angles, joints) into `out` (rows × nx, other columns zero).
    fn jacobian_in_state(
        &self,
        model_jac: &nalgebra::Matrix6xX<f64>,
        rows: usize,
        (rot, eb): &(nalgebra::Matrix3<f64>, nalgebra::Matrix3<f64>),
        out: &mut DMatrix<f64>,
    ) {
        let (cq, nj) = (self.layout.configuration(), self.layout.nj);
        out.fill(0.0);
        for r in 0..rows {
            for c in 0..3 {
                let mut a = 0.0;
                let mut b = 0.0;
                for k in 0..3 {
                    a += model_jac[(r, k)] * rot[(c, k)];
                    b += model_jac[(r, 3 + k)] * eb[(k, c)];
                }
                out[(r, cq + c)] = a;
                out[(r, cq + 3 + c)] = b;
            }
            for j in 0..nj {
                out[(r, cq + 6 + j)] = model_jac[(r, 6 + j)];
            }
        }
    }

    /// World poses of robot `frames` at state `x` and, if `jac` is given, their Jacobians
    /// (6 × nx: world linear velocity of the origin, then world angular velocity, per unit
    /// rate of each state coordinate) — for terms on bodies other than the end effectors
    /// (collision avoidance).
    pub fn frame_poses(
        &self,
        ws: &mut ModelWorkspace,
        x: &[f64],
        frames: &[usize],
        poses: &mut [nalgebra::Isometry3<f64>],
        jac: Option<&mut [DMatrix<f64>]>,
    ) {
        self.write_configuration(x, &mut ws.q);
        self.robot.forward_kinematics(&mut ws.data, &ws.q);
        for (i, &f) in frames.iter().enumerate() {
            let rot = nalgebra::Rotation3::from_matrix_unchecked(*ws.data.frame_rotation(f));
            poses[i] = nalgebra::Isometry3::from_parts(
                (*ws.data.frame_position(f)).into(),
                nalgebra::UnitQuaternion::from_rotation_matrix(&rot),
            );
        }
        let Some(jac) = jac else { return };
        let map = self.base_velocity_map(x);
        for (i, &f) in frames.iter().enumerate() {
            self.robot.frame_jacobian(&ws.data, f, &mut ws.jac);
            self.jacobian_in_state(&ws.jac, 6, &map, &mut jac[i]);
        }
    }

    /// Evaluate `f(x, u)`, kinematic quantities and, if asked, all first derivatives.
    ///
    /// Fails (without panicking) on a non-finite state or a singular base map
    /// (pitch at ±90°).
    pub fn evaluate(
        &self,
        ws: &mut ModelWorkspace,
        x: &[f64],
        u: &[f64],
        deriv: Derivatives,
        out: &mut NodeEval,
    ) -> Result<(), OcpError> {
        self.evaluate_with(ws, x, u, &[], deriv, out)
    }

    /// [`Self::evaluate`] with the mode's active object contacts `loads` driving the object
    /// (see the module doc; indices are checked by [`Self::check_loads`]).
    pub fn evaluate_with(
        &self,
        ws: &mut ModelWorkspace,
        x: &[f64],
        u: &[f64],
        loads: &[ObjectLoad],
        deriv: Derivatives,
        out: &mut NodeEval,
    ) -> Result<(), OcpError> {
        let lay = &self.layout;
        let (nx, nj) = (lay.nx(), lay.nj);
        debug_assert_eq!(x.len(), nx);
        debug_assert_eq!(u.len(), lay.nu());
        let m = self.mass;
        let e = Vector3::new(
            x[Layout::BASE_EULER],
            x[Layout::BASE_EULER + 1],
            x[Layout::BASE_EULER + 2],
        );
        if !euler::is_regular(&e) || x.iter().chain(u).any(|v| !v.is_finite()) {
            return Err(OcpError::Numerical(
                "state or input is not finite, or the base pitch is at ±90°".into(),
            ));
        }
        self.write_configuration(x, &mut ws.q);
        let robot = &self.robot;
        robot.forward_kinematics(&mut ws.data, &ws.q);
        robot.centroidal_momentum_matrix(&mut ws.data);
        let ag = ws.data.centroidal_momentum_matrix().clone();
        let com = *ws.data.com();
        out.com = com;
        let rot = euler::rotation(&e);
        let ew = euler::rate_to_world(&e);
        let eb = rot.transpose() * ew;

        // A_b in coordinate rates, and the base rates.
        let mut ab = Matrix6::zeros();
        for r in 0..6 {
            for c in 0..3 {
                let mut s_lin = 0.0;
                let mut s_ang = 0.0;
                for k in 0..3 {
                    s_lin += ag[(r, k)] * rot[(c, k)];
                    s_ang += ag[(r, 3 + k)] * eb[(k, c)];
                }
                ab[(r, c)] = s_lin;
                ab[(r, 3 + c)] = s_ang;
            }
        }
        let ab_lu = ab.lu();
        let vj = &u[lay.joint_velocities()..];
        let mut rhs = Vector6::zeros();
        for r in 0..6 {
            let mut s = m * x[r];
            for j in 0..nj {
                s -= ag[(r, 6 + j)] * vj[j];
            }
            rhs[r] = s;
        }
        let vb = ab_lu.solve(&rhs).ok_or_else(|| {
            OcpError::Numerical(
                "the base block of the centroidal momentum matrix is singular".into(),
            )
        })?;
        out.base_rate = vb;
        let pdot = Vector3::new(vb[0], vb[1], vb[2]);
        let edot = Vector3::new(vb[3], vb[4], vb[5]);
        let v_lin_b = rot.transpose() * pdot;
        let w_b = eb * edot;
        ws.v[..3].copy_from_slice(v_lin_b.as_slice());
        ws.v[3..6].copy_from_slice(w_b.as_slice());
        ws.v[6..].copy_from_slice(vj);

        // Dynamics values.
        let mut f_sum = Vector3::zeros();
        let mut tau = Vector3::zeros();
        for (i, ee) in self.ees.iter().enumerate() {
            let o = lay.wrench(i);
            let fi = Vector3::new(u[o], u[o + 1], u[o + 2]);
            let p = *ws.data.frame_position(ee.frame);
            out.ee_pos[i] = p;
            out.ee_rot[i] = *ws.data.frame_rotation(ee.frame);
            f_sum += fi;
            tau += (p - com).cross(&fi);
            if ee.kind == ContactKind::Wrench {
                tau += Vector3::new(u[o + 3], u[o + 4], u[o + 5]);
            }
        }
        let hl = self.gravity + f_sum / m;
        let ha = tau / m;
        out.f.fixed_rows_mut::<3>(Layout::H_LIN).copy_from(&hl);
        out.f.fixed_rows_mut::<3>(Layout::H_ANG).copy_from(&ha);
        out.f.fixed_rows_mut::<6>(Layout::BASE_POS).copy_from(&vb);
        out.f.rows_mut(Layout::JOINTS, nj).copy_from_slice(vj);
        let obj_wrenches = self.object_wrenches(x, u, loads, &out.ee_pos);
        if let Some(obj) = &self.object {
            let (qo, vo) = (self.object_coordinates(x), self.object_velocities(x));
            let mut acc = obj.forward_dynamics(&qo, &vo, &obj_wrenches);
            stop::hold(obj, &qo, &vo, &mut acc);
            out.f.rows_mut(lay.object_q(), lay.no).copy_from(&vo);
            out.f.rows_mut(lay.object_v(), lay.no).copy_from(&acc);
        }

        // End-effector velocities J_i v.
        robot.compute_velocities(&mut ws.data, &ws.v);
        for (i, ee) in self.ees.iter().enumerate() {
            let (vl, va) = robot.frame_velocity(&ws.data, ee.frame);
            out.ee_vel[i].fixed_rows_mut::<3>(0).copy_from(&vl);
            if ee.kind == ContactKind::Wrench {
                out.ee_vel[i].fixed_rows_mut::<3>(3).copy_from(&va);
            }
        }
        if deriv == Derivatives::None {
            return Ok(());
        }

        // D = ∂(T(q) q̇)/∂q_e at fixed q̇ (6 × 3, the Euler columns; other columns are zero).
        let mut d_t = DMatrix::<f64>::zeros(6, 3);
        let s1 = skew(&v_lin_b) * eb;
        let s2 = skew(&w_b) * eb + rot.transpose() * euler::rate_to_world_derivative(&e, &edot);
        d_t.view_mut((0, 0), (3, 3)).copy_from(&s1);
        d_t.view_mut((3, 0), (3, 3)).copy_from(&s2);
        let nq = 6 + nj;
        // Right-multiply a 6-row tangent-space matrix by T: columns 0..3 by Rᵀ, 3..6 by E_B.
        let times_t = |mat: &Matrix6xX<f64>, rows: usize| -> DMatrix<f64> {
            let mut r = DMatrix::zeros(rows, nq);
            for i in 0..rows {
                for c in 0..3 {
                    let mut a = 0.0;
                    let mut b = 0.0;
                    for k in 0..3 {
                        a += mat[(i, k)] * rot[(c, k)];
                        b += mat[(i, 3 + k)] * eb[(k, c)];
                    }
                    r[(i, c)] = a;
                    r[(i, 3 + c)] = b;
                }
                for j in 0..nj {
                    r[(i, 6 + j)] = mat[(i, 6 + j)];
                }
            }
            r
        };
        // Add A[:, 0..6] · D into the Euler columns of `dst`.
        let add_base_d = |mat: &Matrix6xX<f64>, rows: usize, dst: &mut DMatrix<f64>| {
            for i in 0..rows {
                for c in 0..3 {
                    let mut s = 0.0;
                    for k in 0..6 {
                        s += mat[(i, k)] * d_t[(k, c)];
                    }
                    dst[(i, 3 + c)] += s;
                }
            }
        };

        // M_q = ∂(A_G T q̇)/∂q_e; ∂v_b/∂q_e = −A_b⁻¹ M_q.
        robot.centroidal_momentum_derivative(&mut ws.data, &mut ws.dagv);
        let mut mq = times_t(&ws.dagv, 6);
        add_base_d(&ag, 6, &mut mq);
        let ab_inv = ab_lu.try_inverse().ok_or_else(|| {
            OcpError::Numerical(
                "the base block of the centroidal momentum matrix is singular".into(),
            )
        })?;
        let ab_inv_d = DMatrix::from_fn(6, 6, |r, c| ab_inv[(r, c)]);
        let dvb_dq = -(&ab_inv_d * &mq);
        let aj = DMatrix::from_fn(6, nj, |r, c| ag[(r, 6 + c)]);
        let dvb_dvj = -(&ab_inv_d * &aj);

        // q̇_e Jacobians: rows (ṗ, ė, q̇_j) w.r.t. x and u.
        let nu = lay.nu();
        let ovj = lay.joint_velocities();
        let cq = lay.configuration();
        let mut qdot_x = DMatrix::<f64>::zeros(nq, nx);
        let mut qdot_u = DMatrix::<f64>::zeros(nq, nu);
        qdot_x.view_mut((0, 0), (6, 6)).copy_from(&(&ab_inv_d * m));
        qdot_x.view_mut((0, cq), (6, nq)).copy_from(&dvb_dq);
        qdot_u.view_mut((0, ovj), (6, nj)).copy_from(&dvb_dvj);
        for j in 0..nj {
            qdot_u[(6 + j, ovj + j)] = 1.0;
        }

        out.fx.fill(0.0);
        out.fu.fill(0.0);
        out.fx.view_mut((cq, 0), (nq, nx)).copy_from(&qdot_x);
        out.fu.view_mut((cq, 0), (nq, nu)).copy_from(&qdot_u);

        // ∂ḣ̄/∂u and ∂ḣ̄_ang/∂q_e; end-effector position and velocity Jacobians.
        let j_com = {
            let mut jc = DMatrix::<f64>::zeros(3, nq);
            let agt = times_t(&ag, 3);
            jc.copy_from(&(agt / m));
            jc
        };
        for (i, ee) in self.ees.iter().enumerate() {
            let o = lay.wrench(i);
            let fi = Vector3::new(u[o], u[o + 1], u[o + 2]);
            let r = out.ee_pos[i] - com;
            for a in 0..3 {
                out.fu[(Layout::H_LIN + a, o + a)] = 1.0 / m;
            }
            let sr = skew(&r) / m;
            out.fu.view_mut((Layout::H_ANG, o), (3, 3)).copy_from(&sr);
            if ee.kind == ContactKind::Wrench {
                for a in 0..3 {
                    out.fu[(Layout::H_ANG + a, o + 3 + a)] = 1.0 / m;
                }
            }
            robot.frame_jacobian(&ws.data, ee.frame, &mut ws.jac);
            let jt = times_t(&ws.jac, 6);
            // ∂ḣ̄_ang/∂q_e += −(1/m) [f]× (J_lin T − J_com).
            let jrel = jt.rows(0, 3) - &j_com;
            let contrib = -(skew(&fi) / m) * jrel;
            let mut blk = out.fx.view_mut((Layout::H_ANG, cq), (3, nq));
            blk += contrib;
            out.ee_pos_x[i].fill(0.0);
            out.ee_pos_x[i]
                .view_mut((0, cq), (3, nq))
                .copy_from(&jt.rows(0, 3));
            out.ee_rot_x[i].fill(0.0);
            out.ee_rot_x[i]
                .view_mut((0, cq), (3, nq))
                .copy_from(&jt.rows(3, 3));
            // Velocity: ∂(J T q̇)/∂q_e|q̇ + (J T) ∂q̇/∂(x, u).
            robot.frame_velocity_derivative(&ws.data, ee.frame, &mut ws.djv);
            let rows = out.ee_vel[i].len();
            let mut dv = times_t(&ws.djv, rows);
            add_base_d(&ws.jac, rows, &mut dv);
            let jt_rows = jt.rows(0, rows);
            let vx = jt_rows * &qdot_x;
            let vu = jt_rows * &qdot_u;
            out.ee_vel_x[i].copy_from(&vx);
            let mut blk = out.ee_vel_x[i].view_mut((0, cq), (rows, nq));
            blk += dv;
            out.ee_vel_u[i].copy_from(&vu);
        }
        self.object_derivatives(x, u, loads, &obj_wrenches, out);
        Ok(())
    }

    /// The object rows `(q̇_o, v̇_o)` of `f`, `∂f/∂x`, `∂f/∂u` at `(x, u)` with the end-effector
    /// positions (and, for `First`, their Jacobians `ee_pos_x`) taken as already in `out`; the
    /// other rows of `out` are left as they are. Used by the object substeps of
    /// [`super::integrator::Shooting`], which freeze the robot within an interval.
    pub fn evaluate_object(
        &self,
        x: &[f64],
        u: &[f64],
        loads: &[ObjectLoad],
        deriv: Derivatives,
        out: &mut NodeEval,
    ) -> Result<(), OcpError> {
        let Some(obj) = &self.object else {
            return Ok(());
        };
        let lay = &self.layout;
        let (oq, no) = (lay.object_q(), lay.no);
        if x[oq..oq + 2 * no].iter().any(|v| !v.is_finite()) {
            return Err(OcpError::Numerical("object state is not finite".into()));
        }
        let wrenches = self.object_wrenches(x, u, loads, &out.ee_pos);
        let (qo, vo) = (self.object_coordinates(x), self.object_velocities(x));
        let mut acc = obj.forward_dynamics(&qo, &vo, &wrenches);
        stop::hold(obj, &qo, &vo, &mut acc);
        out.f.rows_mut(lay.object_q(), no).copy_from(&vo);
        out.f.rows_mut(lay.object_v(), no).copy_from(&acc);
        if deriv == Derivatives::First {
            out.fx.rows_mut(oq, 2 * no).fill(0.0);
            out.fu.rows_mut(oq, 2 * no).fill(0.0);
            self.object_derivatives(x, u, loads, &wrenches, out);
        }
        Ok(())
    }

    /// Stiffness `max |∂v̇_o/∂v_o|` (row-sum bound, 1/s) of the free object at rest, where the
    /// smoothed stiction `tanh(v/ε)` is steepest; zero without an object.
    pub fn object_stiffness(&self) -> f64 {
        let Some(obj) = &self.object else {
            return 0.0;
        };
        let n = obj.nq();
        let z = DVector::zeros(n);
        let d = obj.forward_dynamics_derivatives(&z, &z, &[]);
        (0..n)
            .map(|i| d.d_v.row(i).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// The wrenches `w_{o,e}` the object receives from the active contacts (module doc).
    fn object_wrenches(
        &self,
        x: &[f64],
        u: &[f64],
        loads: &[ObjectLoad],
        ee_pos: &[Vector3<f64>],
    ) -> Vec<AppliedWrench> {
        let Some(obj) = &self.object else {
            return Vec::new();
        };
        let qo = self.object_coordinates(x);
        loads
            .iter()
            .map(|l| {
                let (f, tau) = self.input_wrench(u, l.ee);
                let a = obj.affordance_pose(&qo, l.affordance).translation.vector;
                let torque = tau + (ee_pos[l.ee] - a).cross(&f);
                AppliedWrench {
                    affordance: l.affordance,
                    wrench: Vector6::new(-f.x, -f.y, -f.z, -torque.x, -torque.y, -torque.z),
                }
            })
            .collect()
    }

    /// Force and torque (zero for point contacts) of end effector `e` in `u`.
    fn input_wrench(&self, u: &[f64], e: usize) -> (Vector3<f64>, Vector3<f64>) {
        let o = self.layout.wrench(e);
        let f = Vector3::new(u[o], u[o + 1], u[o + 2]);
        let tau = if self.ees[e].kind == ContactKind::Wrench {
            Vector3::new(u[o + 3], u[o + 4], u[o + 5])
        } else {
            Vector3::zeros()
        };
        (f, tau)
    }

    /// Rows `(q̇_o, v̇_o)` of `∂f/∂x`, `∂f/∂u` (needs `out.ee_pos_x` already written).
    fn object_derivatives(
        &self,
        x: &[f64],
        u: &[f64],
        loads: &[ObjectLoad],
        wrenches: &[AppliedWrench],
        out: &mut NodeEval,
    ) {
        let Some(obj) = &self.object else { return };
        let lay = &self.layout;
        let (no, oq, ov) = (lay.no, lay.object_q(), lay.object_v());
        let (qo, vo) = (self.object_coordinates(x), self.object_velocities(x));
        let d = obj.forward_dynamics_derivatives(&qo, &vo, wrenches);
        for i in 0..no {
            out.fx[(oq + i, ov + i)] = 1.0;
        }
        out.fx.view_mut((ov, oq), (no, no)).copy_from(&d.d_q);
        out.fx.view_mut((ov, ov), (no, no)).copy_from(&d.d_v);
        for (l, dw) in loads.iter().zip(&d.d_wrench) {
            // dw = M⁻¹ J_cᵀ (no × 6); w = −(f, τ + (p_e − a_c) × f).
            let (f, _) = self.input_wrench(u, l.ee);
            let a_jac = obj.affordance_jacobian(&qo, l.affordance);
            let a = obj.affordance_pose(&qo, l.affordance).translation.vector;
            let r = out.ee_pos[l.ee] - a;
            let dw_lin = dw.columns(0, 3).into_owned();
            let dw_ang = dw.columns(3, 3).into_owned();
            let sf = skew(&f);
            // Through a_c(q_o): ∂w_ang/∂q_o = −[f]× J_lin.
            let jl = DMatrix::from_fn(3, no, |i, j| a_jac[(i, j)]);
            let mut blk = out.fx.view_mut((ov, oq), (no, no));
            blk -= &dw_ang * (sf * &jl);
            // Through p_e(x): ∂w_ang/∂x = [f]× ∂p_e/∂x.
            let cross = &dw_ang * (sf * &out.ee_pos_x[l.ee]);
            let mut blk = out.fx.rows_mut(ov, no);
            blk += cross;
            // Inputs: ∂w/∂f = (−I, −[r]×), ∂w/∂τ = (0, −I).
            let o = lay.wrench(l.ee);
            let df = -(&dw_lin) - &dw_ang * skew(&r);
            out.fu.view_mut((ov, o), (no, 3)).copy_from(&df);
            if self.ees[l.ee].kind == ContactKind::Wrench {
                out.fu.view_mut((ov, o + 3), (no, 3)).copy_from(&(-&dw_ang));
            }
        }
    }
}

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}
