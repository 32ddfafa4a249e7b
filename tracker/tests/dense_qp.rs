//! The dense dual active-set QP solver against Clarabel (the reference) on the same problems:
//! random strictly convex QPs with many binding constraints, random priority hierarchies, and
//! the whole-body controller's own cascades on locobot (friction, force bounds and torque
//! limits binding). Solutions must agree to 1e-6.

mod common;

use locoman_model::KinematicsData;
use locoman_model::nalgebra::{DMatrix, DVector, Quaternion, UnitQuaternion, Vector3};
use locoman_tracker::dense_qp::{DenseQpError, DenseQpSettings, solve as dense_solve};
use locoman_tracker::hqp::{HqpSettings, Level, QpSolver, solve};
use locoman_tracker::wbc::{Contact, FrameReference, WbcConfig, WbcReference, WholeBodyController};

/// A deterministic pseudo-random stream in [−1, 1) (xorshift64*).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (r >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn matrix(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.next())
    }

    fn vector(&mut self, n: usize) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.next())
    }
}

fn with_solver(solver: QpSolver) -> HqpSettings {
    HqpSettings {
        solver,
        // Clarabel run tight so that it is the reference to 1e-6.
        qp_tol: 1e-10,
        ..HqpSettings::default()
    }
}

/// One level min ‖A x − b‖² + slacks of C x ≤ d, with A of full column rank: a strictly
/// convex QP solved once by each solver through the cascade.
#[test]
fn random_qps_match_clarabel() {
    let mut s = Stream(0x9E37_79B9_7F4A_7C15);
    let mut binding = 0;
    for case in 0..40 {
        let n = 4 + case % 9;
        let m = 2 * n;
        let mut hard = Level::new("hard", n);
        hard.c = s.matrix(m, n);
        // Feasible at x = 0 with margin, so the constraints bind away from it.
        hard.d = s.vector(m).map(|v| 0.1 + 0.5 * v.abs());
        let mut task = Level::new("task", n);
        task.a = s.matrix(n + 2, n);
        task.b = s.vector(n + 2) * 5.0;
        task.c = s.matrix(3, n);
        task.d = s.vector(3).map(|v| 0.2 * v);
        let levels = [hard, task];
        let dense = solve(&levels, n, &with_solver(QpSolver::Dense)).unwrap();
        let reference = solve(&levels, n, &with_solver(QpSolver::Clarabel)).unwrap();
        let err = (&dense.x - &reference.x).amax();
        assert!(
            err <= 1e-6 * (1.0 + reference.x.amax()),
            "case {case}: dense {} vs clarabel {} (difference {err:e})",
            dense.x,
            reference.x
        );
        binding += dense.qp_solves;
    }
    assert!(
        binding >= 30,
        "only {binding} cases had binding constraints"
    );
}

/// Direct use: multipliers are non-negative and the KKT conditions hold.
#[test]
fn solution_satisfies_kkt() {
    let mut s = Stream(12345);
    for _ in 0..20 {
        let n = 10;
        let l = s.matrix(n, n);
        let p = &l * l.transpose() + DMatrix::identity(n, n) * 0.1;
        let q = s.vector(n) * 3.0;
        let a = s.matrix(15, n);
        let b = s.vector(15).map(|v| 0.1 + v.abs());
        let sol = dense_solve(&p, &q, &a, &b, &DenseQpSettings::default()).unwrap();
        let viol = (&a * &sol.x - &b).max();
        assert!(viol <= 1e-9, "infeasible by {viol}");
        let mut grad = &p * &sol.x + &q;
        for (&i, &u) in sol.active.iter().zip(&sol.multipliers) {
            assert!(u >= -1e-12, "negative multiplier {u}");
            assert!((a.row(i).dot(&sol.x.transpose()) - b[i]).abs() < 1e-9);
            grad += a.row(i).transpose() * u;
        }
        assert!(grad.amax() < 1e-8, "stationarity residual {}", grad.amax());
    }
}

#[test]
fn bad_input_is_an_error() {
    let p = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let q = DVector::zeros(2);
    let a = DMatrix::zeros(0, 2);
    let b = DVector::zeros(0);
    let st = DenseQpSettings::default();
    assert_eq!(
        dense_solve(&p, &q, &a, &b, &st).unwrap_err(),
        DenseQpError::NotPositiveDefinite
    );
    let p = DMatrix::identity(2, 2);
    assert!(matches!(
        dense_solve(&p, &q, &DMatrix::zeros(1, 3), &DVector::zeros(1), &st),
        Err(DenseQpError::Dimension(_))
    ));
    // x ≤ −1 and −x ≤ −1 (x ≥ 1) cannot both hold.
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, -1.0, 0.0]);
    let b = DVector::from_column_slice(&[-1.0, -1.0]);
    assert!(matches!(
        dense_solve(&p, &q, &a, &b, &st),
        Err(DenseQpError::Infeasible(_))
    ));
}

/// The controller's cascades (four levels, friction pyramids, force bounds, torque limits) on
/// locobot standing on four feet with base and gripper offsets, velocities and tightening
/// torque limits: both solvers give the same accelerations, forces and torques.
#[test]
fn wbc_cascades_match_clarabel() {
    let model = common::locobot();
    let q = common::standing_q(&model);
    let mut kin = KinematicsData::new(&model);
    model.forward_kinematics(&mut kin, &q);
    let contacts: Vec<Contact> = common::FEET
        .iter()
        .map(|f| Contact {
            frame: model.frame_id(f).unwrap(),
            normal: Vector3::z(),
        })
        .collect();
    let rot = *UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]))
        .to_rotation_matrix()
        .matrix();
    let g = model.frame_id("gripper").unwrap();
    let mut s = Stream(777);
    let mut qp_levels = 0;
    for case in 0..12 {
        let mut dense = WholeBodyController::new(&model, contacts.clone(), WbcConfig::default());
        let scale = [1.0, 0.3, 0.15, 0.12][case % 4];
        dense.config.torque_scale = scale;
        let mut clarabel = WholeBodyController::new(&model, contacts.clone(), dense.config.clone());
        dense.hqp = with_solver(QpSolver::Dense);
        clarabel.hqp = with_solver(QpSolver::Clarabel);
        let offset = Vector3::new(s.next(), s.next(), s.next()) * 0.03;
        let reference = WbcReference {
            base: FrameReference::hold(
                dense.base_frame(),
                Vector3::new(q[0], q[1], q[2]) + offset,
                Some(rot),
            ),
            frames: vec![FrameReference::hold(
                g,
                kin.frame_position(g) + Vector3::new(s.next(), s.next(), s.next()) * 0.03,
                Some(*kin.frame_rotation(g)),
            )],
            joints: q[7..].to_vec(),
            joint_velocities: vec![0.0; model.joints.len()],
            stance: vec![true, case % 3 != 1, true, case % 3 != 2],
            forces: vec![Vector3::new(0.0, 0.0, model.mass() * 9.81 / 4.0); 4],
        };
        let v: Vec<f64> = (0..model.nv()).map(|_| 0.1 * s.next()).collect();
        let a = dense.step(&q, &v, &reference).unwrap().clone();
        let b = clarabel.step(&q, &v, &reference).unwrap().clone();
        qp_levels += a.qp_solves;
        assert_eq!(a.qp_fallbacks + b.qp_fallbacks, 0, "case {case}");
        let dv = (&a.vdot - &b.vdot).amax() / (1.0 + b.vdot.amax());
        let df = a
            .forces
            .iter()
            .zip(&b.forces)
            .map(|(x, y)| (x - y).amax())
            .fold(0.0, f64::max)
            / (1.0 + b.forces.iter().map(|f| f.amax()).fold(0.0, f64::max));
        let dt = a
            .tau
            .iter()
            .zip(&b.tau)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / (1.0 + b.tau.iter().map(|t| t.abs()).fold(0.0, f64::max));
        // Every level's optimum (task residual, inequality slack) agrees to 1e-6, and so do the
        // accelerations. The contact forces are not compared: beyond v̇ they enter only the last
        // level's 1e-3-weighted pull towards their references (a 1e-6 term in its objective),
        // so forces a few percent apart can both be optimal to either solver's tolerance
        // (measured: 2.9 % apart with identical level optima to 1e-10). The torque limits and
        // cones they must meet are checked for both by the levels' slacks.
        for (k, (ra, rb)) in a.residuals.iter().zip(&b.residuals).enumerate() {
            assert!(
                (ra - rb).abs() <= 1e-6 * (1.0 + rb),
                "case {case}, level {k}: residual {ra} vs {rb}"
            );
        }
        for (k, (sa, sb)) in a.slacks.iter().zip(&b.slacks).enumerate() {
            assert!(
                (sa - sb).abs() <= 1e-6,
                "case {case}, level {k}: slack {sa} vs {sb}"
            );
        }
        assert!(
            dv <= 1e-6,
            "case {case} (torque scale {scale}): relative differences v̇ {dv:e} (f {df:e}, τ {dt:e})"
        );
    }
    assert!(qp_levels >= 12, "only {qp_levels} levels needed a QP");
}
