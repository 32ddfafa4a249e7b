//! Shared fixtures of the OCP tests: the locobot model and a nominal standing posture.
#![allow(dead_code)]

pub mod objects;

use std::path::PathBuf;

use locoman_model::{LoadOptions, load_urdf};
use locoman_planner::ocp::{CentroidalModel, ContactKind, ObjectLoad};
use nalgebra::{DVector, Vector3};

pub const FEET: [&str; 4] = ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"];

pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// locobot with its four feet (point contacts) and the gripper (wrench contact).
pub fn locobot() -> CentroidalModel {
    let path = workspace().join("examples/robots/locobot/locobot.urdf");
    let robot = load_urdf(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut ees: Vec<(&str, ContactKind)> = FEET.iter().map(|f| (*f, ContactKind::Point)).collect();
    ees.push(("gripper", ContactKind::Wrench));
    CentroidalModel::new(robot, &ees).unwrap()
}

/// Nominal joint posture: legs bent (knee = −2·hip so feet sit under the hips), arm folded.
pub fn nominal_joints(model: &CentroidalModel) -> Vec<f64> {
    let robot = model.robot();
    robot
        .joints
        .iter()
        .map(|j| {
            let n = j.name.as_str();
            let front = n.starts_with("LF") || n.starts_with("RF");
            match () {
                _ if n.ends_with("HAA") => 0.0,
                _ if n.ends_with("HFE") => {
                    if front {
                        0.6
                    } else {
                        -0.6
                    }
                }
                _ if n.ends_with("KFE") => {
                    if front {
                        -1.2
                    } else {
                        1.2
                    }
                }
                _ if n == "arm_j2" => -0.3,
                _ if n == "arm_j3" => 2.4,
                _ if n == "arm_j5" => -0.5,
                _ => 0.0,
            }
        })
        .collect()
}

/// A random-ish but deterministic state and input near the nominal posture, with motion.
pub fn generic_point(model: &CentroidalModel) -> (DVector<f64>, DVector<f64>) {
    let lay = model.layout();
    let qj: Vec<f64> = nominal_joints(model)
        .iter()
        .enumerate()
        .map(|(i, q)| q + 0.1 * ((i as f64) * 1.7).sin())
        .collect();
    let mut x = model
        .state_at_rest(
            Vector3::new(0.3, -0.2, 0.5),
            Vector3::new(0.4, 0.1, -0.15),
            &qj,
        )
        .unwrap();
    for i in 0..6 {
        x[i] = 0.2 * ((i as f64) * 0.9 + 0.3).cos();
    }
    let mut u = DVector::zeros(lay.nu());
    for i in 0..lay.nu() {
        u[i] = 40.0 * ((i as f64) * 1.3 + 0.2).sin();
    }
    let o = lay.joint_velocities();
    for j in 0..lay.nj {
        u[o + j] = 0.8 * ((j as f64) * 2.1).cos();
    }
    (x, u)
}

use locoman_planner::ocp::{Derivatives, OcpStructure, PeriodicGait, Phase, PhaseKind, Se2};

pub const MU: f64 = 0.6;

/// The standing state: nominal posture with the feet on the ground at z = 0, zero momentum.
pub fn standing_state(model: &CentroidalModel) -> DVector<f64> {
    let qj = nominal_joints(model);
    let x = model
        .state_at_rest(Vector3::zeros(), Vector3::zeros(), &qj)
        .unwrap();
    let mut ws = model.workspace();
    let mut ev = model.node_eval();
    let u = DVector::zeros(model.layout().nu());
    model
        .evaluate(
            &mut ws,
            x.as_slice(),
            u.as_slice(),
            Derivatives::None,
            &mut ev,
        )
        .unwrap();
    let lowest = (0..4).map(|e| ev.ee_pos[e].z).fold(f64::INFINITY, f64::min);
    model
        .state_at_rest(Vector3::new(0.0, 0.0, -lowest), Vector3::zeros(), &qj)
        .unwrap()
}

/// A segment structure: feet follow `feet` phases, the arm is free; target `target`.
pub fn structure(
    model: &CentroidalModel,
    horizon: f64,
    dt: f64,
    feet: Vec<Vec<Phase>>,
    target: Se2,
) -> OcpStructure {
    let x0 = standing_state(model);
    let mut contacts = feet;
    contacts.push(vec![Phase {
        t0: 0.0,
        t1: horizon,
        kind: PhaseKind::Free,
    }]);
    OcpStructure::new(horizon, dt, contacts, nominal_joints(model), x0[8], target)
}

/// All four feet in stance over the horizon.
pub fn standing_structure(model: &CentroidalModel, horizon: f64, dt: f64) -> OcpStructure {
    let stance = vec![Phase {
        t0: 0.0,
        t1: horizon,
        kind: PhaseKind::Stance {
            ground_height: 0.0,
            mu: MU,
        },
    }];
    structure(model, horizon, dt, vec![stance; 4], Se2::default())
}

/// A trot (period 0.7 s: LF+RH swing, then RF+LH) starting at `t_start`, towards `target`.
pub fn trot_structure(
    model: &CentroidalModel,
    horizon: f64,
    dt: f64,
    t_start: f64,
    target: Se2,
) -> OcpStructure {
    let gait = PeriodicGait::trot(0.7);
    let feet = (0..4)
        .map(|f| gait.phases(f, t_start, horizon, 0.0, MU))
        .collect();
    structure(model, horizon, dt, feet, target)
}

use locoman_planner::ocp::{SegmentResult, Shooting};
use nalgebra::UnitQuaternion;

/// Model configuration of an OCP state, built here independently of the OCP code
/// (nalgebra's roll-pitch-yaw constructor is the ZYX convention `Rz(ψ) Ry(θ) Rx(φ)`).
pub fn configuration(model: &CentroidalModel, x: &DVector<f64>) -> Vec<f64> {
    let nj = model.layout().nj;
    let r = UnitQuaternion::from_euler_angles(x[11], x[10], x[9]);
    let mut q = vec![x[6], x[7], x[8], r.i, r.j, r.k, r.w];
    q.extend_from_slice(&x.as_slice()[12..12 + nj]);
    q
}

/// CoM and end-effector positions of a state through locoman-model directly.
pub fn kinematics(model: &CentroidalModel, x: &DVector<f64>) -> (Vector3<f64>, Vec<Vector3<f64>>) {
    let robot = model.robot();
    let mut data = locoman_model::KinematicsData::new(robot);
    robot.forward_kinematics(&mut data, &configuration(model, x));
    robot.centroidal_momentum_matrix(&mut data);
    let feet = model
        .end_effectors()
        .iter()
        .map(|e| *data.frame_position(e.frame))
        .collect();
    (*data.com(), feet)
}

/// An independent implementation of `ẋ = f(x, u)` on locoman-model (no OCP code): forces and
/// CoM lever arms from forward kinematics; the base twist from `A_G v = m h̄` solved in the
/// model's own velocity coordinates, then mapped to ZYX Euler rates through
/// `ω_W = [e_z, Rz e_y, Rz Ry e_x] ė` built from nalgebra rotations.
pub fn independent_rate(
    model: &CentroidalModel,
    x: &DVector<f64>,
    u: &DVector<f64>,
) -> DVector<f64> {
    independent_rate_with(model, x, u, &[])
}

/// [`independent_rate`] with an object driven by `loads`: the object's generalised force is
/// built from the Jacobian of the *contact point* `p_e` (from the robot's forward kinematics)
/// as a point of the object body, `Σ −J_pᵀ (f, τ)`, not from the OCP's wrench transport to
/// the affordance origin; `v̇_o = M_o⁻¹ (τ_passive + that)`.
pub fn independent_rate_with(
    model: &CentroidalModel,
    x: &DVector<f64>,
    u: &DVector<f64>,
    loads: &[ObjectLoad],
) -> DVector<f64> {
    let robot = model.robot();
    let lay = model.layout();
    let nj = lay.nj;
    let m = model.mass();
    let mut data = locoman_model::KinematicsData::new(robot);
    robot.forward_kinematics(&mut data, &configuration(model, x));
    robot.centroidal_momentum_matrix(&mut data);
    let com = *data.com();
    let ag = data.centroidal_momentum_matrix().clone();
    let mut f_sum = Vector3::zeros();
    let mut tau = Vector3::zeros();
    for (e, ee) in model.end_effectors().iter().enumerate() {
        let o = lay.wrench(e);
        let f = Vector3::new(u[o], u[o + 1], u[o + 2]);
        f_sum += f;
        tau += (data.frame_position(ee.frame) - com).cross(&f);
        if lay.contacts[e].dim() == 6 {
            tau += Vector3::new(u[o + 3], u[o + 4], u[o + 5]);
        }
    }
    let vj = u.rows(lay.joint_velocities(), nj);
    let ab = ag.columns(0, 6).into_owned();
    let rhs = DVector::from_fn(6, |i, _| m * x[i]) - ag.columns(6, nj) * vj;
    let vb = nalgebra::DMatrix::from_fn(6, 6, |r, c| ab[(r, c)])
        .lu()
        .solve(&rhs)
        .expect("regular A_b");
    let rot = UnitQuaternion::from_euler_angles(x[11], x[10], x[9]);
    let pdot = rot * Vector3::new(vb[0], vb[1], vb[2]);
    let w_world = rot * Vector3::new(vb[3], vb[4], vb[5]);
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), x[9]);
    let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), x[10]);
    let ew =
        nalgebra::Matrix3::from_columns(&[Vector3::z(), rz * Vector3::y(), rz * ry * Vector3::x()]);
    let edot = ew.lu().solve(&w_world).expect("regular Euler map");
    let mut f = DVector::zeros(lay.nx());
    f.fixed_rows_mut::<3>(0)
        .copy_from(&(model.gravity() + f_sum / m));
    f.fixed_rows_mut::<3>(3).copy_from(&(tau / m));
    f.fixed_rows_mut::<3>(6).copy_from(&pdot);
    f.fixed_rows_mut::<3>(9).copy_from(&edot);
    f.rows_mut(12, nj).copy_from(&vj);
    if let Some(obj) = model.object() {
        let (oq, ov, no) = (lay.object_q(), lay.object_v(), lay.no);
        let qo = DVector::from_column_slice(&x.as_slice()[oq..oq + no]);
        let vo = DVector::from_column_slice(&x.as_slice()[ov..ov + no]);
        let mut tau = obj.passive_force(&qo, &vo).force;
        let body = obj.body_pose(&qo);
        for l in loads {
            let ee = &model.end_effectors()[l.ee];
            let p = data.frame_position(ee.frame);
            let local = body.inverse() * nalgebra::Isometry3::translation(p.x, p.y, p.z);
            let jp = obj.frame_jacobian(&qo, &local);
            let o = lay.wrench(l.ee);
            let mut w = nalgebra::Vector6::zeros();
            for i in 0..lay.contacts[l.ee].dim() {
                w[i] = -u[o + i];
            }
            tau += jp.transpose() * w;
        }
        let acc = obj.mass_matrix().lu().solve(&tau).expect("M_o ≻ 0");
        f.rows_mut(oq, no).copy_from(&vo);
        f.rows_mut(ov, no).copy_from(&acc);
    }
    f
}

/// An end effector's position in the affordance frame, from locoman-model kinematics and the
/// object model directly.
pub fn relative_position(
    model: &CentroidalModel,
    x: &DVector<f64>,
    ee: usize,
    aff: usize,
) -> Vector3<f64> {
    let obj = model.object().unwrap();
    let (_, pos) = kinematics(model, x);
    let lay = model.layout();
    let qo = DVector::from_column_slice(&x.as_slice()[lay.object_q()..lay.object_q() + lay.no]);
    let pose = obj.affordance_pose(&qo, aff);
    pose.rotation.inverse() * (pos[ee] - pose.translation.vector)
}

/// What the physical checks measured.
#[derive(Debug, Default)]
pub struct Physics {
    /// Defects re-integrated with a fresh `Shooting` of the library.
    pub max_defect: f64,
    /// `|m Δv_com/dt − (Σ f + m g)|` with the independent rate (Heun), N.
    pub max_linear_balance: f64,
    /// `|ΔL/dt − mean Σ (p_i − c) × f_i|` with the independent rate (Heun), N·m.
    pub max_angular_balance: f64,
    /// Base pose and joint steps against the independent kinematics, (m|rad)/s.
    pub max_kinematic_mismatch: f64,
    pub max_cone_violation: f64,
    pub min_normal_force: f64,
    pub max_swing_force: f64,
    pub max_stance_speed: f64,
    /// `|p_z − ground height|` of stance feet at the nodes of their stance phases, m
    /// (see [`assert_grounded`]).
    pub max_stance_height_error: f64,
    pub max_joint_limit_violation: f64,
    pub max_swing_height: f64,
    /// `|M_o Δv_o/dt − mean(τ_passive + Σ J_pᵀ w)|` with the independent rate (Heun).
    pub max_object_balance: f64,
    /// Object contact: cone violation in the affordance frame, smallest normal force, torque,
    /// and relative velocity `|Δr|/dt` of the end effector in the affordance frame.
    pub max_contact_cone_violation: f64,
    pub min_contact_normal_force: f64,
    pub max_contact_torque: f64,
    pub max_contact_relative_speed: f64,
}

/// The physical-consistency checks of issue 5 on a solved segment, each by an evaluation
/// separate from the solver's residuals:
/// - defects re-integrated with a fresh [`Shooting`];
/// - Newton–Euler and kinematics: each interval re-integrated (Heun, as the transcription) with
///   [`independent_rate`]; `m Δh̄ / dt` against the mean contact wrench plus gravity, and the
///   base/joint steps against the independently recovered base twist;
/// - cones and unilaterality on the stance forces; zero wrench in swing and free phases;
/// - stance-foot speed and height from locoman-model foot positions at consecutive nodes;
/// - joint limits at every node.
pub fn check_physics(model: &CentroidalModel, s: &OcpStructure, r: &SegmentResult) -> Physics {
    let tr = &r.trajectory;
    let n = tr.u.len();
    let m = model.mass();
    let lay = model.layout();
    let mut p = Physics {
        min_normal_force: f64::INFINITY,
        min_contact_normal_force: f64::INFINITY,
        ..Default::default()
    };
    let mut ws = model.workspace();
    let mut sh = Shooting::new(model);
    let kin: Vec<_> = tr.x.iter().map(|x| kinematics(model, x)).collect();
    for k in 0..n {
        let (x, u) = (&tr.x[k], &tr.u[k]);
        let loads = s.object_loads(k);
        sh.step_with(
            model,
            &mut ws,
            s.scheme,
            x,
            u,
            &loads,
            s.dt,
            Derivatives::None,
        )
        .unwrap();
        p.max_defect = p.max_defect.max((&sh.x_next - &tr.x[k + 1]).amax());
        let f1 = independent_rate_with(model, x, u, &loads);
        let x_pred = x + &f1 * s.dt;
        let f2 = independent_rate_with(model, &x_pred, u, &loads);
        let mean = (&f1 + &f2) * 0.5;
        let step = (&tr.x[k + 1] - x) / s.dt;
        let mut res = &step - &mean;
        // A stiff object is integrated in substeps with the robot frozen at x_k (module doc of
        // `integrator`): re-integrate the object rows the same way with the independent rate.
        let m_sub = sh.object_substeps(s.dt);
        if m_sub > 1 {
            let (oq, nz) = (lay.object_q(), 2 * lay.no);
            let h = s.dt / m_sub as f64;
            let mut xs = x.clone();
            for _ in 0..m_sub {
                let k1 = independent_rate_with(model, &xs, u, &loads);
                let mut x2 = xs.clone();
                x2.rows_mut(oq, nz).axpy(h, &k1.rows(oq, nz), 1.0);
                let k2 = independent_rate_with(model, &x2, u, &loads);
                let inc = (k1.rows(oq, nz) + k2.rows(oq, nz)) * (0.5 * h);
                xs.rows_mut(oq, nz).axpy(1.0, &inc, 1.0);
            }
            let r_obj = (tr.x[k + 1].rows(oq, nz) - xs.rows(oq, nz)) / s.dt;
            res.rows_mut(oq, nz).copy_from(&r_obj);
        }
        p.max_linear_balance = p.max_linear_balance.max(res.rows(0, 3).amax() * m);
        p.max_angular_balance = p.max_angular_balance.max(res.rows(3, 3).amax() * m);
        p.max_kinematic_mismatch = p.max_kinematic_mismatch.max(res.rows(6, 6 + lay.nj).amax());
        if lay.no > 0 {
            let mo = model.object().unwrap().mass_matrix();
            p.max_kinematic_mismatch = p
                .max_kinematic_mismatch
                .max(res.rows(lay.object_q(), lay.no).amax());
            let bal = mo * res.rows(lay.object_v(), lay.no);
            p.max_object_balance = p.max_object_balance.max(bal.amax());
        }
        for e in 0..lay.n_ee() {
            let o = lay.wrench(e);
            let f = Vector3::new(u[o], u[o + 1], u[o + 2]);
            match s.phase(e, k).kind {
                PhaseKind::Stance { mu, ground_height } => {
                    for kn in [k, k + 1] {
                        let dz = (kin[kn].1[e].z - ground_height).abs();
                        p.max_stance_height_error = p.max_stance_height_error.max(dz);
                    }
                    p.max_cone_violation = p.max_cone_violation.max(f.x.hypot(f.y) - mu * f.z);
                    p.min_normal_force = p.min_normal_force.min(f.z);
                    let v = (kin[k + 1].1[e] - kin[k].1[e]).norm() / s.dt;
                    p.max_stance_speed = p.max_stance_speed.max(v);
                }
                PhaseKind::Swing { .. } => {
                    p.max_swing_force = p.max_swing_force.max(f.amax());
                    p.max_swing_height = p.max_swing_height.max(kin[k].1[e].z);
                }
                PhaseKind::Free | PhaseKind::Release { .. } => {
                    p.max_swing_force = p
                        .max_swing_force
                        .max(u.rows(o, lay.contacts[e].dim()).amax())
                }
                PhaseKind::Prehensile { affordance, .. } => {
                    let r0 = relative_position(model, x, e, affordance);
                    let r1 = relative_position(model, &tr.x[k + 1], e, affordance);
                    p.max_contact_relative_speed =
                        p.max_contact_relative_speed.max((r1 - r0).norm() / s.dt);
                }
                PhaseKind::Nonprehensile { affordance, mu, .. } => {
                    let obj = model.object().unwrap();
                    let qo = DVector::from_column_slice(
                        &x.as_slice()[lay.object_q()..lay.object_q() + lay.no],
                    );
                    let pose = obj.affordance_pose(&qo, affordance);
                    let fc = pose.rotation.inverse() * f;
                    p.max_contact_cone_violation = p
                        .max_contact_cone_violation
                        .max(fc.x.hypot(fc.y) - mu * fc.z);
                    p.min_contact_normal_force = p.min_contact_normal_force.min(fc.z);
                    if lay.contacts[e].dim() == 6 {
                        p.max_contact_torque = p.max_contact_torque.max(u.rows(o + 3, 3).amax());
                    }
                    let r0 = relative_position(model, x, e, affordance);
                    let r1 = relative_position(model, &tr.x[k + 1], e, affordance);
                    p.max_contact_relative_speed =
                        p.max_contact_relative_speed.max((r1 - r0).norm() / s.dt);
                }
            }
        }
    }
    let robot = model.robot();
    for x in &tr.x {
        for (j, joint) in robot.joints.iter().enumerate() {
            let q = x[12 + j];
            if joint.limits.lower.is_finite()
                && joint.limits.upper.is_finite()
                && joint.limits.lower < joint.limits.upper
            {
                let v = (joint.limits.lower - q)
                    .max(q - joint.limits.upper)
                    .max(0.0);
                p.max_joint_limit_violation = p.max_joint_limit_violation.max(v);
            }
        }
    }
    p
}

/// The bounds every converged segment must meet (issue 5, "Physical consistency"): defects
/// ≤ 1e-6, so the re-integrated balances hold to `1e-6 · m / dt`-level residuals.
pub fn assert_physical(model: &CentroidalModel, dt: f64, p: &Physics) {
    let tol_rate = 2e-6 / dt;
    assert!(p.max_defect <= 1e-6, "defects: {p:?}");
    assert!(
        p.max_linear_balance <= tol_rate * model.mass(),
        "linear Newton–Euler: {p:?}"
    );
    assert!(
        p.max_angular_balance <= tol_rate * model.mass(),
        "angular Newton–Euler: {p:?}"
    );
    assert!(
        p.max_kinematic_mismatch <= tol_rate,
        "base/joint kinematics: {p:?}"
    );
    assert!(
        p.max_cone_violation <= 1e-9 && p.min_normal_force >= -1e-9,
        "friction cones: {p:?}"
    );
    assert!(p.max_swing_force <= 1e-9, "zero wrench off contact: {p:?}");
    assert!(p.max_stance_speed <= 1e-3, "stance feet still: {p:?}");
    assert!(p.max_joint_limit_violation <= 1e-9, "joint limits: {p:?}");
}

/// Feet carrying force are on the ground: every stance foot within 1 mm of its ground
/// height (the touchdown row lands swings exactly; a segment's start state must be grounded).
pub fn assert_grounded(p: &Physics) {
    assert!(
        p.max_stance_height_error <= 1e-3,
        "stance feet on the ground: {p:?}"
    );
}

/// The object-contact bounds of issue 5 on a converged pushing segment: the object's
/// Newton–Euler balance (independent contact-point Jacobian), forces in the affordance cone
/// and unilateral, no torque at a nonprehensile contact, relative velocity ≤ 1e-3.
pub fn assert_object_physical(model: &CentroidalModel, dt: f64, p: &Physics) {
    assert_physical(model, dt, p);
    assert!(
        p.max_object_balance <= 2e-6 / dt,
        "object Newton–Euler: {p:?}"
    );
    // The affordance cone turns with the object, so the QP sees it linearised: at a
    // converged point it holds to the SQP's feasibility tolerance (1e-6), not exactly.
    assert!(
        p.max_contact_cone_violation <= 1e-6 && p.min_contact_normal_force >= -1e-6,
        "object contact cone: {p:?}"
    );
    assert!(p.max_contact_torque <= 1e-12, "nonprehensile torque: {p:?}");
    assert!(p.max_contact_relative_speed <= 1e-3, "sticking: {p:?}");
}
